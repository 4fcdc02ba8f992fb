// brickray command line: render, bench, serve, info, compare, simulate. Errors become one sentence
// on stderr and exit 2 (usage) or 1 (input/output); internal invariant failures exit 3.
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>

#include "app/Launcher.h"
#include "app/Options.h"
#include "app/Simulate.h"
#include "app/Verdict.h"
#include "composite/Compositor.h"
#include "composite/MpiCommunicator.h"
#include "deliver/ImageCompare.h"
#include "deliver/ImageFile.h"
#include "core/Error.h"
#include "read/Info.h"

namespace {

void addCommon(CLI::App* c, br::Options& o) {
  c->add_option("INPUT", o.scene.input, "file or builtin:NAME[:N|:NXxNYxNZ]")->required();
  c->add_option("--out,-o", o.out, "output image (.png, .jpg)");
  c->add_option("--size", o.size, "image size WxH (default 1024x933)");
  c->add_option("--colormap", o.scene.transfer.colormap, "colour-map name or ParaView JSON file");
  c->add_option("--opacity", o.scene.transfer.opacity, "opacity spec (docs/transfer-function.md)");
  c->add_option("--range", o.scene.transfer.range, "value range LO:HI (default: the data's)");
  c->add_option("--view", o.viewFile, "VisIt View3D JSON file");
  c->add_option("--azimuth", o.azimuth, "degrees about the view up vector");
  c->add_option("--elevation", o.elevation, "degrees about the horizontal screen axis");
  c->add_option("--zoom", o.zoom, "multiplies imageZoom");
  c->add_flag_callback(
      "--perspective", [&o] { o.perspective = true; }, "perspective projection");
  c->add_flag_callback(
      "--ortho", [&o] { o.perspective = false; }, "orthographic projection");
  c->add_option("--sampling-rate", o.render.samplingRate, "samples per minimum spacing");
  c->add_option("--opacity-unit", o.render.opacityUnit,
                "opacity unit distance (default: min spacing)");
  c->add_flag("--shade", o.render.shade, "gradient shading (Blinn-Phong headlight)");
  c->add_flag("--jitter", o.render.jitter, "per-pixel jittered lattice offset");
  c->add_option("--background", o.background, "R,G,B in 0..1 or #rrggbb");
  c->add_option("--threads", o.threads, "threads per rank (default: all cores)");
  c->add_option("--bricks-per-rank", o.scene.bricksPerRank,
                "bricks per rank (k-d split; default 1 for one rank, 4 with more)")
      ->check(CLI::Range(1, 4096));  // not given: 0, the default
  c->add_option("--brick-assignment", o.assignment,
                "spread|contiguous: each rank's bricks all over the volume (default) or one box");
  c->add_option("--opacity-exchange", o.opacityExchange,
                "on|off: rear bricks skip what other ranks' front bricks hide (default on)");
  c->add_option("--ghost", o.scene.ghost, "ghost layers per brick face");
  std::string compositors;  // the registry's names
  for (const std::string& n : br::compositorNames())
    compositors += (compositors.empty() ? "" : "|") + n;
  c->add_option("--compositor", o.compositor, compositors);
  c->add_option("--renderer", o.rendererName,
                "brickray|sort-middle|slivr (the baselines: docs/design.md §8)");
  c->add_option("--simd", o.simd, "scalar|native");
  c->add_option("--ert", o.render.ert, "early ray termination opacity (1 disables)");
  c->add_option("--empty-skip", o.render.skipEmpty, "macrocell empty-space skipping (1/0)");
  c->add_option("--io", o.io, "collective|independent");
  c->add_option("--stats", o.stats, "write stats JSON");
  c->add_option(
      "--scale", o.scale,
      "SX,SY,SZ: scale world x, y, z (VisIt's axis3DScales), e.g. 1,1,0.01 for depth in m");
  c->add_option("--memory-check", o.memoryCheck,
                "on|off: refuse bricks larger than the memory this rank has (default on)");
  c->add_option("--var", o.scene.open.variable, "variable to render");
  c->add_option("--time", o.scene.open.timeStep, "time step");
  c->add_flag("--force,-f", o.force, "overwrite output files brickray did not write");
  c->add_flag("--quiet,-q", o.quiet, "print only errors");
}

struct InfoArgs {
  std::string input;
  br::OpenOptions open;
};

CLI::App* addInfo(CLI::App& app, InfoArgs& a) {
  auto* info = app.add_subcommand("info", "print a volume's metadata");
  info->add_option("INPUT", a.input, "file or builtin:NAME")->required();
  info->add_option("--var", a.open.variable, "variable");
  info->add_option("--time", a.open.timeStep, "time step");
  return info;
}

struct CompareArgs {
  std::string a, b, diff;
  int tolerance = 1;
};

CLI::App* addCompare(CLI::App& app, CompareArgs& a) {
  auto* compare = app.add_subcommand("compare", "compare two PNG images channel by channel");
  compare->add_option("A", a.a, "first PNG")->required();
  compare->add_option("B", a.b, "second PNG")->required();
  compare
      ->add_option("--tolerance", a.tolerance,
                   "largest allowed difference in 8-bit levels (default 1)")
      ->check(CLI::Range(0, 255));
  compare->add_option("--diff", a.diff, "write the amplified difference as a PNG");
  return compare;
}

CLI::App* addSimulate(CLI::App& app, br::SimulateArgs& a) {
  auto* sim = app.add_subcommand(
      "simulate", "replay a compositor's schedule over a network model (time and bytes a round)");
  sim->add_option("--ranks", a.ranks, "rank count P (one rank a node)")->required();
  sim->add_option("--image", a.image, "image size WxH (default 1024x933)");
  sim->add_option("--compositor", a.compositor, "a scheduled compositor")->required();
  sim->add_option("--active", a.active,
                  "fraction of each partial image's pixels that are active "
                  "(default 1)");
  sim->add_option("--network", a.network,
                  "network model JSON (bench/networks/*.json) or 'local' (default)");
  sim->add_option("--calibration", a.calibration,
                  "stats JSON of a local `bench` run: replay the cost model's operations at its "
                  "calibrated unit costs (and, at its rank count and image, its median frame's "
                  "layout)");
  sim->add_flag("--json", a.json, "print JSON instead of a table");
  return sim;
}

// Exit 0 when every channel of every pixel is within the tolerance, 4 when not.
int runCompare(const CompareArgs& c) {
  br::ImageLevels a = br::readPngLevels(c.a), b = br::readPngLevels(c.b);
  br::ImageDiff d = br::imageDiff(a, b, c.tolerance);
  if (!c.diff.empty()) br::writeDiffPng(a, b, c.diff);
  std::cout << "max difference " << d.maxDiff << " level(s), " << d.pixelsOver << " pixel(s) over "
            << c.tolerance << "\n";
  return d.maxDiff <= c.tolerance ? 0 : 4;
}

// CLI11 would call an unknown first word a stray positional argument: say what it is instead.
bool knownCommand(int argc, char** argv, bool root) {
  if (argc < 2 || argv[1][0] == '-') return true;
  std::string cmd = argv[1];
  if (cmd == "render" || cmd == "bench" || cmd == "serve" || cmd == "info" || cmd == "compare" ||
      cmd == "simulate")
    return true;
  if (root)
    std::cerr << "brickray: unknown command '" << cmd
              << "'; the commands are render, bench, serve, info, compare and simulate (see "
                 "brickray --help)\n";
  return false;
}

// Runs step and turns what it throws into the exit status: 2 usage, 1 input or output, 3 an
// internal error. Library errors were agreed on by every rank, so rank 0 alone prints them;
// anything else may have left other ranks in a collective, so the job is ended.
template <typename F>
int exitStatusOf(br::Communicator& comm, F&& step) {
  const bool root = comm.rank() == 0;
  try {
    return step();
  } catch (const br::UsageError& e) {
    if (root) std::cerr << "brickray: " << e.what() << "\n";
    return 2;
  } catch (const br::Error& e) {
    if (root) std::cerr << "brickray: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "brickray: out of memory on rank " << comm.rank()
              << ": the volume or image is too large for this machine\n";
    if (comm.size() > 1) std::abort();  // other ranks may wait in a collective: end the job
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "brickray: internal error on rank " << comm.rank() << ": " << e.what() << "\n";
    if (comm.size() > 1) std::abort();
    return 3;
  }
}

// threadsAllowed false: one thread per rank whatever --threads says (MPI_THREAD_SINGLE).
int run(int argc, char** argv, br::Communicator& comm, bool threadsAllowed) {
  const bool root = comm.rank() == 0;
  CLI::App app{"brickray: data-distributed volume rendering of structured scientific volumes"};
  app.require_subcommand(1);
  br::Options o;
  auto* render = app.add_subcommand("render", "render one image");
  addCommon(render, o);
  auto* bench =
      app.add_subcommand("bench", "the frame-rate protocol: first frame, then N rotating frames");
  addCommon(bench, o);
  bench->add_option("--frames", o.frames, "timed frames (default 36)");
  auto* serve = app.add_subcommand(
      "serve", "serve the interactive viewer (docs/serve.md) until Ctrl-C or SIGTERM");
  addCommon(serve, o);
  serve->add_option("--port", o.port, "TCP port (default 8080; 0: a free port)");
  serve->add_option("--bind", o.bind, "address to listen on (default 127.0.0.1, loopback only)");
  serve->add_option("--target-ms", o.targetMs,
                    "interactive frame time the resolution adapts to (default 50)");
  serve->add_option("--viewer", o.viewer,
                    "folder of the viewer's page (default: share/brickray/viewer)");
  InfoArgs infoArgs;
  auto* info = addInfo(app, infoArgs);
  CompareArgs compareArgs;
  auto* compare = addCompare(app, compareArgs);
  br::SimulateArgs simulateArgs;
  auto* simulate = addSimulate(app, simulateArgs);
  // Every rank parses the same command line, so every rank reaches the same verdict here.
  if (!knownCommand(argc, argv, root)) return 2;
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return root ? app.exit(e) : 0;
  } catch (const CLI::CallForAllHelp& e) {
    return root ? app.exit(e) : 0;
  } catch (const CLI::ParseError& e) {
    if (root) std::cerr << "brickray: " << e.what() << " (see brickray --help)\n";
    return 2;
  }
  return exitStatusOf(comm, [&] {
    if (*info) {
      if (root) br::printInfo(infoArgs.input, infoArgs.open, std::cout);
      return 0;
    }
    if (*compare) return root ? runCompare(compareArgs) : 0;
    if (*simulate) return root ? br::runSimulate(simulateArgs, std::cout) : 0;
    if (*serve && (serve->count("--out") || serve->count("--stats")))
      throw br::UsageError("--out and --stats do not apply to serve: the viewer saves the still");
    br::agree(comm, [&] { br::validate(o); });
    if (!threadsAllowed) {
      if (root && !o.quiet)
        std::cerr << "brickray: note: this MPI provides MPI_THREAD_SINGLE only (brickray needs "
                     "MPI_THREAD_FUNNELED for threads): running one thread per rank.\n";
      o.threads = 1;
      o.scene.showProgress = false;
    }
    if (*serve) return br::runServe(o, comm);
    return *render ? br::runRender(o, comm) : br::runBench(o, comm);
  });
}

}  // namespace

int main(int argc, char** argv) {
  const br::Launch launch = br::detectLaunch([](const char* v) { return std::getenv(v); });
#ifdef BRICKRAY_HAVE_MPI
  // A plain start runs as one process without initialising MPI.
  if (launch.underLauncher) {
    br::MpiSession mpi(&argc, &argv);
    int code = 0;
    {
      br::MpiCommunicator comm;
      // MPI is called from the main thread only (MPI_THREAD_FUNNELED); a library that cannot
      // promise even that gets one thread per rank and no progress thread.
      code = run(argc, argv, comm, mpi.providedThreadLevel() >= MPI_THREAD_FUNNELED);
    }
    return code;
  }
#else
  if (std::string why = br::refuseWithoutMpi(launch); !why.empty()) {
    if (launch.rank == 0) std::cerr << "brickray: " << why << "\n";
    return 2;
  }
#endif
  br::SingleProcess comm;
  return run(argc, argv, comm, true);
}

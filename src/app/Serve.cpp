// brickray serve (docs/serve.md): every rank holds its bricks for the whole session; rank 0 also
// runs the HTTP/WebSocket server and the Hub (src/serve). Each frame's command (kind, whole state,
// size) goes from rank 0 to every rank, and every rank renders and composites it as render does
// (src/app/Frame.h). MPI is called from the main thread only; the server thread never calls it.
#include <pthread.h>
#include <sched.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include "app/Options.h"
#include "app/RankThreads.h"
#include "app/ServeBroadcast.h"
#include "app/ServeHistogram.h"
#include "app/Verdict.h"
#include "composite/Compositor.h"
#include "core/Clock.h"
#include "core/ColorMaps.h"
#include "core/Error.h"
#include "deliver/ImageFile.h"
#include "deliver/JpegEncoder.h"
#include "serve/Hub.h"
#include "serve/Server.h"
#include "serve/StaticFiles.h"
#include "serve/Token.h"

namespace br {
namespace {

std::atomic<bool> gStop{false};
extern "C" void onStopSignal(int) {
  gStop.store(true);
}

void installStopSignals() {
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);  // a client gone mid-write is an error code, not a signal
}

double currentRssBytes() {
  std::ifstream in("/proc/self/statm");
  double pages = 0, resident = 0;
  in >> pages >> resident;
  return resident * double(sysconf(_SC_PAGESIZE));
}

// The interactive frames' resolution: a scale of the full size, adapted after each frame so that
// a frame's whole cycle on rank 0 (the command's broadcast, render, composite, encode, hand-over)
// takes about 90% of the target (time goes with the pixels, the square of the scale), half-way
// towards the ideal each time so that one slow frame does not make the next blurred. Aiming under
// the target keeps the displayed rate at or above 1/target despite frame-to-frame noise: aimed at
// the target itself, half the frames were slower and a 50 ms target showed 19.4 frames/s.
class ResolutionScale {
 public:
  explicit ResolutionScale(double targetSeconds) : target_(0.9 * targetSeconds) {}
  void afterStill(double seconds) {
    if (!adapted_) scale_ = ideal(1.0, seconds);
  }
  void afterFrame(double seconds) {
    adapted_ = true;
    scale_ = std::clamp(0.5 * scale_ + 0.5 * ideal(scale_, seconds), kMin, 1.0);
  }
  int side(int full) const { return std::max(1, int(std::lround(full * scale_))); }
  double scale() const { return scale_; }

 private:
  static constexpr double kMin = 0.1;
  double ideal(double at, double seconds) const {
    return std::clamp(at * std::sqrt(target_ / std::max(seconds, 1e-4)), kMin, 1.0);
  }
  double target_, scale_ = 0.5;
  bool adapted_ = false;
};

// What one rank holds for the session: its bricks, threads and compositor.
struct ServeRank {
  ServeRank(Options& opt, Communicator& c)
      : o(opt), comm(c), threads(o.threads > 0 ? o.threads : tbb::info::default_concurrency()) {
    SceneOptions so = o.scene;
    so.transfer.range.clear();  // so that scene.lo/hi are the data's range
    scene = threads.run([&] { return loadScene(so, comm); });
    double fewest = threads.running();
    comm.allreduceMin(&fewest, 1);
    threadsRunning = int(fewest);
    loaded();
    rules.timeSteps = scene.info.timeSteps;
    rules.variables = scene.info.variables;
    rules.variable = scene.info.variable;
    rules.axis3DScales = o.scene.axisScales;
    rules.compositors = compositorNames();
  }

  void loaded() {
    dataLo = scene.lo, dataHi = scene.hi;
    step = scene.info.timeStep, variable = scene.info.variable;
  }

  // Collective: reads another time step or variable when the state asks for one.
  void ensureInput(const FrameState& f, Hub* hub) {
    if (f.timeStep == step && f.variable == variable) return;
    SceneOptions so = o.scene;
    so.transfer.range.clear();
    so.open.timeStep = f.timeStep, so.open.variable = f.variable;
    so.showProgress = false, so.quiet = true;
    try {
      Scene next = threads.run([&] { return loadScene(so, comm); });
      scene = std::move(next);
    } catch (const Error&) {
      if (hub) hub->revertInput(step, variable);
      throw;
    }
    loaded();
    if (hub) hub->setInfo(info());
  }

  // Collective: renders f at width x height; the image lands on rank 0.
  void render(const FrameState& f, int width, int height) {
    scene.transfer = buildTransferFunction(f.transfer);
    if (scene.hasValues) {
      scene.lo = scene.transfer.hasRange ? scene.transfer.lo : dataLo;
      scene.hi = scene.transfer.hasRange ? scene.transfer.hi : dataHi;
    }
    RenderSettings rs = o.render;
    rs.samplingRate = f.samplingRate, rs.ert = f.ert, rs.shade = f.shade,
    rs.skipEmpty = f.skipEmpty;
    if (comm.size() > 1 && (!compositor || compositorName != f.compositor))
      compositor = makeCompositor(f.compositor), compositorName = f.compositor;
    threads.run(
        [&] { renderFrame(scene, comm, compositor.get(), f.view, width, height, rs, frame); });
  }

  Json info() const {
    const VolumeInfo& i = scene.info;
    Json j;
    j["input"] = o.scene.input;
    j["format"] = scene.format;
    j["dims"] = {i.dims.x, i.dims.y, i.dims.z};
    j["spacing"] = {i.spacing.x, i.spacing.y, i.spacing.z};
    j["origin"] = {i.origin.x, i.origin.y, i.origin.z};
    j["centering"] = centeringName(i.centering);
    j["scalarType"] = scalarName(i.type);
    j["range"] = {dataLo, dataHi};
    j["variables"] = i.variables.empty() ? std::vector<std::string>{i.variable} : i.variables;
    j["variable"] = i.variable;
    j["timeSteps"] = i.timeSteps;
    j["ranks"] = comm.size();
    j["threads"] = threadsRunning;
    j["compositors"] = compositorNames();
    j["colormaps"] = colorMapNames();
    j["maxImage"] = rules.maxImage;
    j["fixedArgs"] = fixedArgs();
    return j;
  }

  // The options the still depends on that the state does not carry, as `render` arguments.
  std::vector<std::string> fixedArgs() const {
    std::vector<std::string> a;
    if (o.render.jitter) a.push_back("--jitter");
    if (o.render.opacityUnit > 0) {
      std::ostringstream s;
      s.precision(17);
      s << o.render.opacityUnit;
      a.insert(a.end(), {"--opacity-unit", s.str()});
    }
    if (!o.scale.empty()) a.insert(a.end(), {"--scale", o.scale});
    if (o.render.simd == SimdMode::Scalar) a.insert(a.end(), {"--simd", "scalar"});
    // Not --ghost: the engine loads ghost >= 2 (for shading), and the picture does not depend on
    // it (docs/design.md section 2; tested bit for bit, Distributed.PictureDoesNotDependOnGhost).
    return a;
  }

  Options& o;
  Communicator& comm;
  RankThreads threads;
  Scene scene;
  int threadsRunning = 1;
  double dataLo = 0, dataHi = 1;
  int step = 0;
  std::string variable;
  StateRules rules;
  std::string compositorName;
  std::unique_ptr<Compositor> compositor;
  Frame frame;
};

// The state the command line describes: what `render` with the same options draws.
FrameState initialState(const Options& o, const ServeRank& r) {
  FrameState f;
  f.view = initialView(o, r.scene);
  const TransferFunctionSpec& t = o.scene.transfer;
  if (namedColorMap(t.colormap) || t.colormap.empty()) {
    f.transfer.colormap = t.colormap.empty() ? "cool-to-warm" : t.colormap;
  } else {  // a ParaView file (loadScene has read and checked it): its object goes in the state
    std::ifstream in(t.colormap, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    Json j = Json::parse(text.str());
    f.transfer.colormapJson = (j.is_array() ? j[0] : j).dump();
  }
  f.transfer.opacity = t.opacity;
  if (!t.range.empty()) {
    TransferFunction tf = buildTransferFunction(t);
    f.transfer.range = rangeText(tf.lo, tf.hi);
  }
  f.samplingRate = o.render.samplingRate, f.ert = o.render.ert;
  f.shade = o.render.shade, f.skipEmpty = o.render.skipEmpty;
  for (size_t k = 0; k < 3; ++k) f.background[k] = o.backgroundRgb[k];
  f.compositor = o.compositor;
  f.width = o.width, f.height = o.height;
  f.timeStep = r.step, f.variable = r.variable;
  return f;
}

// VisIt's reset view of the volume (resetView), with the scales of the start.
View3D defaultViewOf(const Options& o, const Scene& s) {
  View3D v = defaultView(s.info.domain());
  v.axis3DScales = o.scene.axisScales;
  return v;
}

std::string hostForUrl(const std::string& bind) {
  if (bind == "0.0.0.0" || bind == "::") {
    char name[256] = {};
    if (gethostname(name, sizeof name - 1) == 0 && name[0]) return name;
    return bind == "::" ? "[::1]" : "127.0.0.1";
  }
  return bind.find(':') != std::string::npos ? "[" + bind + "]" : bind;
}

bool isLoopback(const std::string& bind) {
  return bind.rfind("127.", 0) == 0 || bind == "::1";
}

// Rank 0's lossless stills: each still's PNG is made on a thread of its own at the lowest
// scheduling priority (SCHED_IDLE) and handed to the hub when done. So it never delays the
// next frame (the frame loop goes on after the JPEG preview), nor, where the page runs on the
// engine's cores, the page's decoding of that preview: on the 2-core developer machine the PNG
// on both cores right after the preview added 5-10 ms to the preview's decode (docs/perf.md).
// One thread, not the rank's: oneTBB's workers keep their priority, and an unprivileged thread
// cannot return from SCHED_IDLE. One slot: a still posted while another waits replaces it (the
// hub answers /still.png waiters of older versions with the newer still).
class LosslessStills {
 public:
  explicit LosslessStills(Hub& hub) : hub_(hub), thread_([this] { loop(); }) {}
  ~LosslessStills() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }
  // rgb: the still's 8-bit picture, taken by swapping: rgb gets back a buffer the thread is
  // done with, so that the frame loop converts into memory already faulted in (a fresh 2.8 MB
  // buffer cost 6-17 ms a frame on rank 0 under mpirun -np 2). preview: the JPEG's result.
  void post(const HubJob& job, FrameResult preview, uint64_t previewId,
            std::vector<unsigned char>& rgb) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_.job = job, pending_.result = std::move(preview), pending_.previewId = previewId;
      pending_.rgb.swap(rgb);  // rgb: the replaced still's buffer, if one waited
      if (rgb.capacity() < spare_.capacity()) rgb.swap(spare_);
      has_ = true;
    }
    wake_.notify_one();
  }

 private:
  struct Pending {
    HubJob job;
    FrameResult result;
    uint64_t previewId = 0;
    std::vector<unsigned char> rgb;
  };
  void loop() {
    sched_param idle{};
    pthread_setschedparam(pthread_self(), SCHED_IDLE, &idle);  // if refused: normal priority
    tbb::task_arena alone(1);  // the PNG's strips on this thread only, not on oneTBB's workers
    for (;;) {
      Pending p;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return quit_ || has_; });
        if (quit_) return;
        p = std::move(pending_);
        has_ = false;
      }
      // Until the pages have drawn the preview (at most 250 ms): a page on these cores decoded
      // it 4-6 ms slower with the PNG running, even at idle priority.
      if (p.previewId) hub_.awaitDrawn(p.previewId, std::chrono::milliseconds(250));
      const auto t = Clock::now();
      try {
        FrameResult& res = p.result;
        res.format = "png", res.parts.clear();
        res.bytes = std::make_shared<const std::vector<unsigned char>>(
            alone.execute([&] { return pngBytes(p.rgb, res.width, res.height); }));
        res.stats["encode_s"] = secondsSince(t);
        res.stats["bytes"] = res.bytes->size();
        hub_.frameDone(p.job, res);
      } catch (const Error& e) {
        hub_.failed(p.job, e.what());
      }
      std::lock_guard<std::mutex> lock(mutex_);
      if (spare_.capacity() < p.rgb.capacity()) spare_.swap(p.rgb);
    }
  }
  Hub& hub_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool quit_ = false, has_ = false;
  Pending pending_;
  std::vector<unsigned char> spare_;  // a picture buffer done with, for the frame loop
  std::thread thread_;                // last: starts once the members above exist
};

// Rank 0's side of one frame after the render: encode, time, hand to the hub.
struct Delivery {
  JpegEncoder jpeg;
  ResolutionScale scale;
  LosslessStills lossless;
  std::vector<unsigned char> rgb;  // every frame's 8-bit picture, in one buffer
  Delivery(double targetMs, Hub& hub) : scale(targetMs / 1000), lossless(hub) {}

  // cycleStart: when rank 0 took the job from the hub.
  void deliver(ServeRank& r, Hub& hub, const HubJob& job, const FrameState& f, double rss,
               Clock::time_point cycleStart) {
    const Frame& fr = r.frame;
    const auto t = Clock::now();
    const std::array<float, 3> bg{float(f.background[0]), float(f.background[1]),
                                  float(f.background[2])};
    const bool still = job.kind == HubJob::Kind::Still;
    FrameResult res;
    res.width = fr.image.width, res.height = fr.image.height, res.still = still;
    res.format = "jpeg";
    // Interactive frames at quality 80; a still first as JPEG at 90 (the lowest quality a still may
    // have; at 95 it had 40% more bytes and decoded 1-3 ms slower), which the page decodes in a
    // fraction of the PNG's time, then losslessly as PNG (what /still.png serves and `render`
    // writes), which replaces it on screen. A JPEG of 448 rows or more goes in parts of at least
    // 224 rows (at most 8), each converted to 8 bits and encoded by one of the rank's threads in
    // one pass (the rows still in its cache), and decoded by the page at once; a picture in one
    // part is converted on all the rank's threads first.
    const int parts = std::clamp(res.height / 224, 1, 8);
    std::function<void(int, int)> fill;
    if (parts > 1) {
      rgb.resize(size_t(res.width) * size_t(res.height) * 3);  // one buffer, reused
      fill = [&](int y, int rows) { finalRgbRows(fr.image, bg, rgb, y, rows); };
    } else {
      r.threads.run([&] { finalRgb(fr.image, bg, rgb); });
    }
    r.threads.run([&] {
      res.bytes = std::make_shared<const std::vector<unsigned char>>(
          jpeg.encode(rgb, res.width, res.height, still ? 90 : 80, parts, &res.parts, fill));
    });
    res.stats = stats(r, fr, still, rss, secondsSince(t), res.bytes->size());
    const uint64_t id = hub.frameDone(job, res);
    if (still) {
      scale.afterStill(secondsSince(cycleStart));
      lossless.post(job, std::move(res), id, rgb);
    } else {
      scale.afterFrame(secondsSince(cycleStart));
    }
  }

  Json stats(const ServeRank& r, const Frame& fr, bool still, double rss, double encode,
             size_t bytes) const {
    return {{"render_s", fr.times.renderMax},
            {"composite_s", fr.times.compositeMax},
            {"wait_s", fr.times.waitMax},
            {"frame_s", fr.times.total},
            {"encode_s", encode},
            {"bytes", bytes},
            {"ranks", r.comm.size()},
            {"threads", r.threadsRunning},
            {"samples", fr.samples},
            {"rss_bytes", rss},
            {"read_s", r.scene.readSeconds},
            {"composite_bytes", fr.bytesSentTotal},
            {"compositor", r.comm.size() > 1 ? fr.report.algorithm : "local"},
            {"scale", still ? 1.0 : scale.scale()}};
  }
};

std::string commandText(const HubJob& job, const ResolutionScale& scale) {
  Json c;
  switch (job.kind) {
    case HubJob::Kind::Quit:
      return Json{{"kind", "quit"}}.dump();
    case HubJob::Kind::Histogram:
      c["kind"] = "histogram";
      break;
    case HubJob::Kind::Still:
      c["kind"] = "still";
      break;
    case HubJob::Kind::Frame:
      c["kind"] = "frame";
      break;
  }
  c["state"] = job.state;
  c["bins"] = job.bins;
  const int w = job.state["size"][0].get<int>(), h = job.state["size"][1].get<int>();
  const bool full = job.kind != HubJob::Kind::Frame;
  c["width"] = full ? w : scale.side(w);
  c["height"] = full ? h : scale.side(h);
  return c.dump();
}

// Collective: one command on every rank.
void execute(ServeRank& r, const Json& c, Hub* hub, const HubJob& job, Delivery* d,
             Clock::time_point cycleStart) {
  FrameState f;
  agree(r.comm, [&] { f = parseState(c["state"], r.rules); });
  r.ensureInput(f, hub);
  if (c["kind"] == "histogram") {
    const int bins = c["bins"].get<int>();
    std::vector<double> counts =
        r.threads.run([&] { return ownedValueCounts(r.scene, bins, r.dataLo, r.dataHi); });
    r.comm.allreduceSum(counts.data(), bins);
    if (hub) {
      Json h{{"type", "histogram"}, {"bins", bins}, {"lo", r.dataLo}, {"hi", r.dataHi}};
      Json list = Json::array();
      for (double v : counts) list.push_back(int64_t(v));
      h["counts"] = std::move(list);
      hub->histogramDone(job, h);
    }
    return;
  }
  r.render(f, c["width"].get<int>(), c["height"].get<int>());
  double rss = currentRssBytes();
  r.comm.allreduceMax(&rss, 1);
  if (hub) d->deliver(r, *hub, job, f, rss, cycleStart);
}

}  // namespace

int runServe(Options& o, Communicator& comm) {
  agree(comm, [&] {
    if (o.width > 8192 || o.height > 8192)
      throw UsageError("--size " + o.size + " is too large for serve (at most 8192 a side)");
    if (!(o.targetMs >= 1 && o.targetMs <= 10000))
      throw UsageError("--target-ms must be between 1 and 10000");
    if (o.port < 0 || o.port > 65535) throw UsageError("--port must be between 0 and 65535");
  });
  o.scene.ghost = std::max(o.scene.ghost, 2);  // the viewer may turn shading on
  installStopSignals();
  const bool root = comm.rank() == 0;
  ServeRank rank(o, comm);
  std::unique_ptr<Hub> hub;
  std::unique_ptr<Server> server;
  std::unique_ptr<Delivery> delivery;
  agree(comm, [&] {
    if (!root) return;
    std::error_code ec;
    const std::string viewer = o.viewer.empty() ? findViewerFolder().string()
                                                : std::filesystem::canonical(o.viewer, ec).string();
    if (!o.viewer.empty() && (ec || !std::filesystem::is_directory(viewer, ec)))
      throw UsageError("--viewer " + o.viewer + " is not a folder");
    if (viewer.empty())
      throw InputError(
          "the viewer's folder share/brickray/viewer was found neither next to the brickray "
          "executable nor in its install prefix");
    hub = std::make_unique<Hub>(stateJson(initialState(o, rank)), rank.info(), rank.rules,
                                defaultViewOf(o, rank.scene), ServeLimits{});
    ServerConfig cfg;
    cfg.bind = o.bind, cfg.port = o.port, cfg.viewerFolder = viewer, cfg.token = makeToken();
    server = std::make_unique<Server>(cfg, hub->handlers());
    hub->attach(server.get());
    delivery = std::make_unique<Delivery>(o.targetMs, *hub);
    if (!isLoopback(o.bind))
      std::cerr << "brickray: warning: --bind " << o.bind
                << " serves to other machines: anyone who reaches this port with the token gets "
                   "in (the default 127.0.0.1 with an SSH tunnel is safer).\n";
    server->start();
    std::cout << "brickray: serving on http://" << hostForUrl(o.bind) << ":" << server->port()
              << "/?token=" << cfg.token << "  (Ctrl-C stops)" << std::endl;
  });
  for (;;) {
    HubJob job;
    std::string cmd;
    if (root) job = hub->next(gStop);
    const auto cycleStart = Clock::now();
    if (root) cmd = commandText(job, delivery->scale);
    broadcastCommand(comm, cmd, gStop);
    const Json c = Json::parse(cmd);
    if (c["kind"] == "quit") break;
    try {
      execute(rank, c, hub.get(), job, delivery.get(), cycleStart);
    } catch (const Error& e) {  // agreed by every rank: the viewer hears it, the engine goes on
      if (root) hub->failed(job, e.what());
    }
  }
  if (root) {
    delivery.reset();  // the lossless thread hands to the hub, which sends through the server
    server->stop();
    hub->dropWaiters();
  }
  return 0;
}

}  // namespace br

// render and bench: option checks, the view, the frame loop of the benchmark protocol
// (docs/design.md §7) and delivery of the image and the stats file.
#include <tbb/info.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <numeric>

#include "app/Options.h"
#include "app/Progress.h"
#include "app/RankThreads.h"
#include "app/Verdict.h"
#include "composite/Compositor.h"
#include "core/Error.h"
#include "core/ViewFile.h"
#include "deliver/Background.h"
#include "deliver/ImageFile.h"
#include "deliver/StatsFile.h"
#include "render/RayMarch.h"

namespace br {
namespace {

void parseSize(const std::string& s, int& w, int& h) {
  long long a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%lld%c%lld%c", &a, &x, &b, &extra) != 3 || (x != 'x' && x != 'X'))
    throw UsageError("--size must be WIDTHxHEIGHT, e.g. 1024x933, not '" + s + "'");
  if (a < 1 || b < 1) throw UsageError("--size " + s + " must be at least 1x1 pixels");
  if (a > 32768 || b > 32768 || a * b > (1LL << 28))
    throw UsageError("--size " + s + " is too large (at most 32768 per side and 2^28 pixels)");
  w = int(a), h = int(b);
}

// --scale SX,SY,SZ: three positive finite numbers.
Vec3 parseScale(const std::string& text) {
  Vec3 v;
  char c1 = 0, c2 = 0, extra = 0;
  const int n = std::sscanf(text.c_str(), "%lf%c%lf%c%lf%c", &v.x, &c1, &v.y, &c2, &v.z, &extra);
  bool ok = n == 5 && c1 == ',' && c2 == ',';
  for (int a = 0; a < 3 && ok; ++a) ok = v[a] > 0 && std::isfinite(v[a]);
  if (!ok)
    throw UsageError("--scale must be three positive numbers SX,SY,SZ (e.g. 1,1,0.01), not '" +
                     text + "'");
  return v;
}

void oneOf(const std::string& flag, const std::string& v, const std::vector<std::string>& allowed) {
  for (const auto& a : allowed)
    if (v == a) return;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  throw UsageError(flag + " must be one of " + list + ", not '" + v + "'");
}

int threadCount(const Options& o) {
  return o.threads > 0 ? o.threads : tbb::info::default_concurrency();
}

RunStats baseStats(const Options& o, const Scene& s) {
  RunStats r;
  r.input = o.scene.input;
  r.dims = s.info.dims;
  r.type = scalarName(s.info.type);
  r.width = o.width, r.height = o.height;
  r.bricks = int(s.decomposition.bricks.size());
  r.renderer = o.rendererName;
  r.compositor = "local";  // one rank: bricks composited in shared memory only
  // The baselines' samplers are plain scalar C++ whatever --simd says.
  r.simd = o.render.simd == SimdMode::Scalar || o.rendererName != "brickray"
               ? "scalar"
               : std::string(simdTargetName());
  r.readSeconds = s.readSeconds;
  r.io = ioMethodName(s.io);
  r.readBytesMax = s.readBytesMax, r.readBytesTotal = s.readBytesTotal;
  r.readPeakRssMax = s.readPeakRssMax;
  return r;
}

// The stages of `t` (one frame, or a sum over n frames) into r as means over frames.
void setStages(RunStats& r, const StageTimes& t, const CompositeReport& c, double n) {
  r.metadata = t.metadata / n, r.overhead = t.overhead / n, r.render = t.render / n;
  r.wait = t.wait / n, r.composite = t.composite / n, r.other = t.other / n;
  r.renderMin = t.renderMin / n, r.renderMax = t.renderMax / n;
  r.samplesPerRankMin = t.samplesMin / n, r.samplesPerRankMax = t.samplesMax / n;
  r.waitMax = t.waitMax / n, r.compositeMax = t.compositeMax / n;
  r.compositeCpuMax = t.compositeCpu / n;
  r.costAlpha = c.costs.alpha;
  r.costBytesPerSecond = c.costs.secondsPerByte > 0 ? 1 / c.costs.secondsPerByte : 0;
  r.costSecondsPerPixel = c.costs.secondsPerPixel;
  r.costSecondsPerPixelCopied = c.costs.secondsPerPixelCopied;
  r.compositePredicted = c.predictedSeconds / n;
}

void addStages(StageTimes& sum, const StageTimes& t) {
  sum.metadata += t.metadata, sum.overhead += t.overhead, sum.render += t.render;
  sum.wait += t.wait, sum.composite += t.composite, sum.other += t.other;
  sum.renderMin += t.renderMin, sum.renderMax += t.renderMax;
  sum.samplesMin += t.samplesMin, sum.samplesMax += t.samplesMax;
  sum.waitMax += t.waitMax, sum.compositeMax += t.compositeMax;
  sum.compositeCpu += t.compositeCpu;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The baselines run as VisIt's did (docs/design.md §8): one thread per rank, their own exchange
// instead of a --compositor, no jitter. Options that would not apply are refused.
void validateBaseline(Options& o) {
  const std::string& r = o.rendererName;
  if (o.threads > 1)
    throw UsageError("--renderer " + r +
                     " runs one thread per rank, as VisIt's did: use one rank per core (mpirun "
                     "-np N) instead of --threads " +
                     std::to_string(o.threads));
  o.threads = 1;
  if (o.compositor != "auto" && !(r == "slivr" && o.compositor == "direct-send"))
    throw UsageError("--renderer " + r + " composites with its own " +
                     (r == "slivr" ? "direct send" : "sample exchange") + ", so --compositor " +
                     o.compositor + " does not apply");
  if (o.render.jitter) throw UsageError("--jitter is not available with --renderer " + r);
}

}  // namespace

void validate(Options& o) {
  parseSize(o.size, o.width, o.height);
  oneOf("--simd", o.simd, {"scalar", "native"});
  o.render.simd = o.simd == "scalar" ? SimdMode::Scalar : SimdMode::Native;
  oneOf("--compositor", o.compositor, compositorNames());
  if (!o.io.empty()) oneOf("--io", o.io, {"collective", "independent"});
  o.scene.io = o.io == "independent" ? IoMode::Independent : IoMode::Collective;
  oneOf("--renderer", o.rendererName, rendererNames());
  if (o.rendererName != "brickray") validateBaseline(o);
  if (!(o.render.samplingRate > 0) || o.render.samplingRate > 64)
    throw UsageError("--sampling-rate must be greater than 0 and at most 64");
  if (!(o.render.ert > 0) || o.render.ert > 1)
    throw UsageError("--ert must be in (0, 1]; 1 turns early ray termination off");
  if (!(o.render.opacityUnit >= 0) || !std::isfinite(o.render.opacityUnit))
    throw UsageError("--opacity-unit must be a positive number (0: the minimum spacing)");
  if (o.threads < 0 || o.threads > 4096) throw UsageError("--threads must be between 0 and 4096");
  if (o.scene.bricksPerRank < 0 || o.scene.bricksPerRank > 4096)
    throw UsageError("--bricks-per-rank must be between 1 and 4096");
  oneOf("--brick-assignment", o.assignment, {"spread", "contiguous"});
  o.scene.assignment =
      o.assignment == "contiguous" ? BrickAssignment::Contiguous : BrickAssignment::Spread;
  oneOf("--opacity-exchange", o.opacityExchange, {"on", "off"});
  o.scene.opacityExchange = o.opacityExchange == "on";
  if (o.scene.ghost < 1 || o.scene.ghost > 8) throw UsageError("--ghost must be between 1 and 8");
  if (o.render.shade) o.scene.ghost = std::max(o.scene.ghost, 2);  // central differences
  if (o.frames < 1 || o.frames > 100000) throw UsageError("--frames must be between 1 and 100000");
  if (!(o.zoom > 0) || !std::isfinite(o.zoom)) throw UsageError("--zoom must be a positive number");
  if (!std::isfinite(o.azimuth) || !std::isfinite(o.elevation))
    throw UsageError("--azimuth and --elevation must be finite numbers");
  if (o.scene.open.timeStep < 0) throw UsageError("--time must be 0 or more");
  o.backgroundRgb = parseBackground(o.background);
  o.scene.showProgress = !o.quiet;
  o.scene.quiet = o.quiet;
  oneOf("--memory-check", o.memoryCheck, {"on", "off"});
  o.scene.memoryCheck = o.memoryCheck == "on";
  if (!o.scale.empty()) o.scene.axisScales = parseScale(o.scale);
  if (!o.viewFile.empty()) {
    // A view file's focus and scales are in scaled world units: its axis3DScales and --scale
    // must be the same (a file without the key takes --scale's).
    View3D given;
    given.axis3DScales = o.scene.axisScales;
    const Vec3 fromFile = readViewFile(o.viewFile, given).axis3DScales;
    const Vec3& asked = o.scene.axisScales;
    if (!o.scale.empty() &&
        (fromFile.x != asked.x || fromFile.y != asked.y || fromFile.z != asked.z))
      throw UsageError("--scale " + o.scale + " differs from the axis3DScales of the view file '" +
                       o.viewFile + "'; give one of them, or the same scales in both");
    o.scene.axisScales = fromFile;
  }
}

View3D initialView(const Options& o, const Scene& s) {
  // Keys a view file leaves out come from the view that fits the volume (its scaled bounds).
  View3D fit = defaultView(s.info.domain());
  fit.axis3DScales = o.scene.axisScales;
  View3D v = o.viewFile.empty() ? fit : readViewFile(o.viewFile, fit);
  if (o.perspective) v.perspective = *o.perspective;
  v = orbit(v, o.azimuth, o.elevation);
  v.imageZoom *= o.zoom;
  return v;
}

namespace {

// One line when the read did not run as --io asked. Only an --io the user gave is compared: the
// default applies where it can, and a reader that has no parallel path is not worth a warning
// on every run (the stats' io says what ran either way).
void noteIoMethod(const Options& o, const Scene& s, Communicator& comm) {
  const std::string used = ioMethodName(s.io);
  if (o.io.empty() || o.quiet || comm.rank() != 0 || used == o.io) return;
  std::string why;
  if (s.io != IoMethod::PerRank)
    why = "the " + s.format + " reader's library read " + used;
  else if (comm.size() == 1)
    why = "one rank reads its bricks on its own";
  else
    why = "the " + s.format + " reader has no parallel read, so each rank read its own bricks";
  std::cerr << "brickray: note: --io " << o.io << " did not apply: " << why << " (io: " << used
            << ").\n";
}

// What one rank needs for frames: its bricks and, when there are several ranks, a compositor.
struct Session {
  Session(Options& o, Communicator& c)
      : threads(threadCount(o)),
        comm(c),
        scene(threads.run([&] { return loadScene(o.scene, c); })) {
    if (o.rendererName != "brickray")
      baseline = makeBaseline(o.rendererName);
    else if (c.size() > 1)
      compositor = makeCompositor(o.compositor);
    // What ran, where it is not what was asked: the fewest threads any rank has, and the
    // bricks the decomposition made (it splits further until every brick fits 32-bit offsets).
    double fewest = threads.running();
    comm.allreduceMin(&fewest, 1);
    threadsRunning = int(fewest);
    const bool say = !o.quiet && c.rank() == 0;
    if (say && threadsRunning != threads.asked())
      std::cerr << "brickray: note: " << threads.asked() << " thread(s) per rank asked, "
                << threadsRunning << " ran (oneTBB's limit on this machine).\n";
    const int perRank =
        o.scene.bricksPerRank > 0 ? o.scene.bricksPerRank : defaultBricksPerRank(c.size());
    const size_t asked = size_t(perRank) * size_t(c.size());
    if (say && scene.decomposition.bricks.size() != asked)
      std::cerr << "brickray: note: --bricks-per-rank " << perRank << " asked, "
                << scene.decomposition.bricks.size() / size_t(c.size())
                << " ran, so that every brick's values fit 32-bit offsets.\n";
    noteIoMethod(o, scene, c);
  }
  RankThreads threads;
  Communicator& comm;
  Scene scene;
  int threadsRunning = 1;  // the fewest threads that joined any rank's arena
  std::unique_ptr<Compositor> compositor;
  std::unique_ptr<BaselineRenderer> baseline;  // --renderer sort-middle|slivr
  Frame frame;
  void render(const View3D& v, const Options& o) {
    // The rank's calls into the communicator stay on this thread: execute runs f on it.
    threads.run([&] {
      if (baseline)
        renderFrame(scene, comm, *baseline, v, o.width, o.height, o.render, frame);
      else
        renderFrame(scene, comm, compositor.get(), v, o.width, o.height, o.render, frame);
    });
  }
};

// What one frame of a bench run gave the calibration block: the layout its prediction replayed
// and this rank's work before the compositor.
struct FrameLayout {
  std::vector<int> owners;
  PartialsLayout layout;
  OpCounts local;
};

// Collective: the cost model's calibration (RunStats::costOps ...): the costs calibrated after
// the last frame, `c`'s layout (the costs and layout every rank shares) and each rank's
// local work in that frame (an exact sum: each rank fills its own slots).
void calibrationStats(RunStats& r, const CommCosts& costs, const FrameLayout& c,
                      Communicator& comm) {
  for (int k = 0; k < kCostOps; ++k) {
    r.costOpNames.push_back(costOpName(CostOp(k)));
    r.costOps.insert(r.costOps.end(), {costs.op[k].fixed, costs.op[k].perN, costs.op[k].perM});
  }
  r.layoutOwners = c.owners;
  for (const Rect& q : c.layout.rects)
    r.layoutRects.insert(r.layoutRects.end(), {q.x0, q.y0, q.x1, q.y1});
  r.layoutActive = c.layout.active;
  r.localOps.assign(size_t(comm.size()) * kCostOps * 3, 0.0);
  for (int k = 0; k < kCostOps; ++k) {
    double* o = r.localOps.data() + (size_t(comm.rank()) * kCostOps + size_t(k)) * 3;
    o[0] = c.local.calls[k], o[1] = c.local.n[k], o[2] = c.local.m[k];
  }
  comm.allreduceSum(r.localOps.data(), int(r.localOps.size()));
}

// Fills the figures every run reports; collective (memory is max and sum over ranks).
void finishStats(RunStats& r, Session& ss) {
  r.ranks = ss.comm.size();
  r.threadsPerRank = ss.threadsRunning;
  r.bricksPerRank = r.bricks / r.ranks;
  if (ss.compositor) {
    r.compositor = ss.frame.report.algorithm;
    if (!ss.frame.report.reason.empty()) r.compositorReason = ss.frame.report.reason;
  }
  if (ss.baseline) r.compositor = ss.frame.report.algorithm;  // its own exchange, at any P
  double rss[2] = {peakRssBytes(), 0};
  rss[1] = rss[0];
  ss.comm.allreduceMax(rss, 1);
  ss.comm.allreduceSum(rss + 1, 1);
  r.peakRssMax = rss[0], r.peakRssSum = rss[1];
}

// Rank 0 writes; every rank learns whether it worked.
template <typename F>
void onRoot(Communicator& comm, F&& write) {
  agree(comm, [&] {
    if (comm.rank() == 0) write();
  });
}

}  // namespace

int runRender(Options& o, Communicator& comm) {
  // Fail before reading or rendering when the outputs could not be written.
  onRoot(comm, [&] {
    checkImagePath(o.out, o.force);
    if (!o.stats.empty()) checkStatsPath(o.stats, o.force);
  });
  Session ss(o, comm);
  Frame& f = ss.frame;
  ss.render(initialView(o, ss.scene), o);
  onRoot(comm, [&] { writeImage(f.image, o.backgroundRgb, o.out, o.force); });
  RunStats r = baseStats(o, ss.scene);
  r.firstFrame = r.meanFrame = r.medianFrame = f.times.total;
  r.fps = f.times.total > 0 ? 1.0 / f.times.total : 0;
  r.frameSeconds = {f.times.total};
  r.compositeCpuMaxMedian = f.times.compositeCpu;
  r.compositePredictedMedian = f.report.predictedSeconds;
  r.samplesPerFrame = double(f.samples);
  r.samplesPerSecond = f.times.render > 0 ? double(f.samples) / f.times.render : 0;
  setStages(r, f.times, f.report, 1);
  r.compositeBytesSentMax = f.bytesSentMax, r.compositeBytesSentTotal = f.bytesSentTotal;
  finishStats(r, ss);
  if (!o.stats.empty()) onRoot(comm, [&] { writeStats(r, o.stats, o.force); });
  if (!o.quiet && comm.rank() == 0)
    std::cout << "wrote " << o.out << " (" << o.width << "x" << o.height << ", "
              << ss.scene.decomposition.bricks.size() << " brick(s) on " << comm.size()
              << " rank(s), " << f.times.total << " s)\n";
  return 0;
}

int runBench(Options& o, Communicator& comm) {
  if (!o.stats.empty()) onRoot(comm, [&] { checkStatsPath(o.stats, o.force); });
  Session ss(o, comm);
  Frame& f = ss.frame;
  const Scene& s = ss.scene;
  View3D v0 = initialView(o, s);
  // The first frame pays set-up (buffers, first classification); the read is reported apart.
  ss.render(v0, o);
  double first = f.times.total;
  // Rotate about X for the first half of the frames and about Y for the rest, a full turn each.
  int nx = o.frames / 2, ny = o.frames - nx;
  std::vector<double> frameS, compositeCpuS, predictedS;
  std::vector<FrameLayout> layouts;
  RunStats r = baseStats(o, s);
  StageTimes sum;
  double samples = 0, sentMax = 0, sentTotal = 0, predicted = 0;
  bool progress = stderrIsTerminal() && !o.quiet && comm.rank() == 0;
  for (int i = 0; i < o.frames; ++i) {
    View3D v = i < nx ? rotateAboutAxis(v0, 0, 360.0 * (i + 1) / nx)
                      : rotateAboutAxis(v0, 1, 360.0 * (i - nx + 1) / ny);
    ss.render(v, o);
    frameS.push_back(f.times.total);
    compositeCpuS.push_back(f.times.compositeCpu);
    if (ss.compositor) r.compositorFrames.push_back(f.report.algorithm);
    addStages(sum, f.times);
    predicted += f.report.predictedSeconds;
    predictedS.push_back(f.report.predictedSeconds);
    layouts.push_back({f.report.owners, f.report.layout, f.localOps});
    samples += double(f.samples);
    sentMax = std::max(sentMax, f.bytesSentMax), sentTotal += f.bytesSentTotal;
    if (progress) std::fprintf(stderr, "\rbench: frame %d/%d", i + 1, o.frames);
  }
  if (progress) std::fprintf(stderr, "\n");
  int n = o.frames;
  if (ss.compositor) r.compositeCpuFrames = compositeCpuS;
  r.frames = n;
  r.firstFrame = first;
  r.meanFrame = std::accumulate(frameS.begin(), frameS.end(), 0.0) / n;
  r.medianFrame = median(frameS);
  r.compositeCpuMaxMedian = median(compositeCpuS);
  r.compositePredictedMedian = median(predictedS);
  r.fps = r.meanFrame > 0 ? 1.0 / r.meanFrame : 0;
  r.frameSeconds = frameS;
  r.samplesPerFrame = samples / n;
  r.samplesPerSecond = sum.render > 0 ? samples / sum.render : 0;
  CompositeReport last = f.report;
  last.predictedSeconds = predicted;  // summed over the frames, as the stages are
  setStages(r, sum, last, n);
  // Per frame: the busiest rank's bytes (max over frames) and all ranks' bytes (mean).
  r.compositeBytesSentMax = sentMax, r.compositeBytesSentTotal = sentTotal / n;
  // The simulator replays the layout of the frame whose prediction is the median (the lower
  // middle of an even count; predictedS is the same on every rank), as the figures it is held
  // against are medians over the turn's frames: the last frame (the start view again) is one view.
  if (ss.compositor && comm.size() > 1 && !layouts.empty()) {
    std::vector<size_t> byPredicted(layouts.size());
    std::iota(byPredicted.begin(), byPredicted.end(), size_t(0));
    std::stable_sort(byPredicted.begin(), byPredicted.end(),
                     [&](size_t a, size_t b) { return predictedS[a] < predictedS[b]; });
    calibrationStats(r, f.report.costs, layouts[byPredicted[(layouts.size() - 1) / 2]], comm);
  }
  finishStats(r, ss);
  if (!o.stats.empty()) onRoot(comm, [&] { writeStats(r, o.stats, o.force); });
  if (!o.quiet && comm.rank() == 0) {
    std::printf("input            %s (%lldx%lldx%lld %s), %d brick(s) on %d rank(s)\n",
                o.scene.input.c_str(), (long long)s.info.dims.x, (long long)s.info.dims.y,
                (long long)s.info.dims.z, scalarName(s.info.type), r.bricks, r.ranks);
    std::printf(
        "image            %dx%d, renderer %s, %d thread(s) per rank, simd %s, compositor %s\n",
        o.width, o.height, r.renderer.c_str(), r.threadsPerRank, r.simd.c_str(),
        r.compositor.c_str());
    std::printf("read             %.4f s\n", s.readSeconds);
    std::printf("first frame      %.4f s (set-up + frame; %.2f x the mean)\n", r.firstFrame,
                r.firstFrame / r.meanFrame);
    std::printf("frames           %d: mean %.4f s, median %.4f s, %.2f fps\n", n, r.meanFrame,
                r.medianFrame, r.fps);
    std::printf(
        "stages (mean)    metadata %.5f  overhead %.5f  render %.5f  wait %.5f  composite %.5f  "
        "other %.5f s\n",
        r.metadata, r.overhead, r.render, r.wait, r.composite, r.other);
    if (r.ranks > 1) {
      std::printf(
          "over ranks       render %.5f .. %.5f s, samples %.3g .. %.3g, wait max %.5f s, "
          "composite max %.5f s\n",
          r.renderMin, r.renderMax, r.samplesPerRankMin, r.samplesPerRankMax, r.waitMax,
          r.compositeMax);
    }
    if (r.ranks > 1 && ss.compositor) {  // the baselines run no cost model
      std::printf(
          "cost model       alpha %.3g s, beta %.3g B/s, %.3g s/pixel blended, %.3g s/pixel "
          "copied: composite predicted %.5f s (CPU max %.5f s)\n",
          r.costAlpha, r.costBytesPerSecond, r.costSecondsPerPixel, r.costSecondsPerPixelCopied,
          r.compositePredicted, r.compositeCpuMax);
    }
    std::printf("samples          %.3g per frame, %.3g per s of render (%.3g per s per thread)\n",
                r.samplesPerFrame, r.samplesPerSecond,
                r.samplesPerSecond / (double(r.threadsPerRank) * r.ranks));
    if (r.ranks > 1)
      std::printf("composite bytes  %.0f max per rank, %.0f total per frame\n",
                  r.compositeBytesSentMax, r.compositeBytesSentTotal);
    std::printf("peak rss         %.1f MiB max per rank, %.1f MiB summed\n",
                r.peakRssMax / (1024.0 * 1024.0), r.peakRssSum / (1024.0 * 1024.0));
  }
  return 0;
}

}  // namespace br

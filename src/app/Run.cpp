// render and bench: option checks, the view, the frame loop of the benchmark protocol
// (DESIGN.md section 7) and delivery of the image and the stats file.
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <numeric>

#include "app/Options.h"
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

template <typename T>
void oneOf(const std::string& flag, const std::string& v, std::initializer_list<T> allowed) {
  for (const auto& a : allowed)
    if (v == a) return;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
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
  r.threadsPerRank = threadCount(o);
  r.bricks = int(s.decomposition.bricks.size());
  r.renderer = o.rendererName;
  r.compositor = o.compositor == "auto" ? "local" : o.compositor;
  r.simd = o.render.simd == SimdMode::Scalar ? "scalar" : std::string(simdTargetName());
  r.readSeconds = s.readSeconds;
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

void validate(Options& o) {
  parseSize(o.size, o.width, o.height);
  oneOf(std::string("--simd"), o.simd, {"scalar", "native"});
  o.render.simd = o.simd == "scalar" ? SimdMode::Scalar : SimdMode::Native;
  oneOf(std::string("--compositor"), o.compositor,
        {"auto", "direct-send", "binary-swap", "radix-k", "tree", "reduce"});
  oneOf(std::string("--io"), o.io, {"collective", "independent"});
  if (o.rendererName != "brickray")
    throw UsageError("--renderer " + o.rendererName +
                     " is not available; this build has the brickray ray caster only");
  if (!(o.render.samplingRate > 0) || o.render.samplingRate > 64)
    throw UsageError("--sampling-rate must be greater than 0 and at most 64");
  if (!(o.render.ert > 0) || o.render.ert > 1)
    throw UsageError("--ert must be in (0, 1]; 1 turns early ray termination off");
  if (o.render.opacityUnit < 0) throw UsageError("--opacity-unit must be positive");
  if (o.threads < 0 || o.threads > 4096) throw UsageError("--threads must be between 0 and 4096");
  if (o.scene.bricksPerRank < 1 || o.scene.bricksPerRank > 4096)
    throw UsageError("--bricks-per-rank must be between 1 and 4096");
  if (o.scene.ghost < 1 || o.scene.ghost > 8) throw UsageError("--ghost must be between 1 and 8");
  if (o.render.shade) o.scene.ghost = std::max(o.scene.ghost, 2);  // central differences
  if (o.frames < 1 || o.frames > 100000) throw UsageError("--frames must be between 1 and 100000");
  if (!(o.zoom > 0) || !std::isfinite(o.zoom)) throw UsageError("--zoom must be a positive number");
  if (!std::isfinite(o.azimuth) || !std::isfinite(o.elevation))
    throw UsageError("--azimuth and --elevation must be finite numbers");
  if (o.scene.open.timeStep < 0) throw UsageError("--time must be 0 or more");
  o.backgroundRgb = parseBackground(o.background);
  if (!o.viewFile.empty()) o.scene.axisScales = readViewFile(o.viewFile).axis3DScales;
}

View3D initialView(const Options& o, const Scene& s) {
  // Keys a view file leaves out come from the view that fits the volume.
  View3D fit = defaultView(s.info.domain());
  View3D v = o.viewFile.empty() ? fit : readViewFile(o.viewFile, fit);
  if (o.perspective) v.perspective = *o.perspective;
  v = orbit(v, o.azimuth, o.elevation);
  v.imageZoom *= o.zoom;
  return v;
}

int runRender(Options& o) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(threadCount(o)));
  SingleProcess comm;
  Scene s = loadScene(o.scene, comm);
  Frame f;
  renderFrame(s, initialView(o, s), o.width, o.height, o.render, f);
  writeImage(f.image, o.backgroundRgb, o.out, o.force);
  if (!o.stats.empty()) {
    RunStats r = baseStats(o, s);
    r.firstFrame = r.meanFrame = r.medianFrame = f.times.total;
    r.fps = f.times.total > 0 ? 1.0 / f.times.total : 0;
    r.frameSeconds = {f.times.total};
    r.samplesPerFrame = double(f.samples);
    r.samplesPerSecond = f.times.render > 0 ? double(f.samples) / f.times.render : 0;
    r.metadata = f.times.metadata, r.overhead = f.times.overhead, r.render = f.times.render;
    r.composite = f.times.composite, r.other = f.times.other;
    r.peakRssMax = r.peakRssSum = peakRssBytes();
    writeStats(r, o.stats, o.force);
  }
  if (!o.quiet)
    std::cout << "wrote " << o.out << " (" << o.width << "x" << o.height << ", "
              << s.decomposition.bricks.size() << " brick(s), " << f.times.total << " s)\n";
  return 0;
}

int runBench(Options& o) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(threadCount(o)));
  SingleProcess comm;
  Scene s = loadScene(o.scene, comm);
  View3D v0 = initialView(o, s);
  Frame f;
  // The first frame pays set-up (buffers, first classification); the read is reported apart.
  renderFrame(s, v0, o.width, o.height, o.render, f);
  double first = f.times.total;
  // Rotate about X for the first half of the frames and about Y for the rest, a full turn each.
  int nx = o.frames / 2, ny = o.frames - nx;
  std::vector<double> frameS;
  StageTimes sum;
  double samples = 0;
  bool progress = isatty(2) && !o.quiet;
  for (int i = 0; i < o.frames; ++i) {
    View3D v = i < nx ? rotateAboutAxis(v0, 0, 360.0 * (i + 1) / nx)
                      : rotateAboutAxis(v0, 1, 360.0 * (i - nx + 1) / ny);
    renderFrame(s, v, o.width, o.height, o.render, f);
    frameS.push_back(f.times.total);
    sum.metadata += f.times.metadata, sum.overhead += f.times.overhead;
    sum.render += f.times.render, sum.composite += f.times.composite, sum.other += f.times.other;
    samples += double(f.samples);
    if (progress) std::fprintf(stderr, "\rbench: frame %d/%d", i + 1, o.frames);
  }
  if (progress) std::fprintf(stderr, "\n");
  int n = o.frames;
  RunStats r = baseStats(o, s);
  r.frames = n;
  r.firstFrame = first;
  r.meanFrame = std::accumulate(frameS.begin(), frameS.end(), 0.0) / n;
  r.medianFrame = median(frameS);
  r.fps = r.meanFrame > 0 ? 1.0 / r.meanFrame : 0;
  r.frameSeconds = frameS;
  r.samplesPerFrame = samples / n;
  r.samplesPerSecond = sum.render > 0 ? samples / sum.render : 0;
  r.metadata = sum.metadata / n, r.overhead = sum.overhead / n, r.render = sum.render / n;
  r.composite = sum.composite / n, r.other = sum.other / n;
  r.peakRssMax = r.peakRssSum = peakRssBytes();
  if (!o.stats.empty()) writeStats(r, o.stats, o.force);
  if (!o.quiet) {
    std::printf("input            %s (%lldx%lldx%lld %s), %d brick(s)\n", o.scene.input.c_str(),
                (long long)s.info.dims.x, (long long)s.info.dims.y, (long long)s.info.dims.z,
                scalarName(s.info.type), r.bricks);
    std::printf("image            %dx%d, %d thread(s), simd %s\n", o.width, o.height,
                r.threadsPerRank, r.simd.c_str());
    std::printf("read             %.4f s\n", s.readSeconds);
    std::printf("first frame      %.4f s (set-up + frame; %.2f x the mean)\n", r.firstFrame,
                r.firstFrame / r.meanFrame);
    std::printf("frames           %d: mean %.4f s, median %.4f s, %.2f fps\n", n, r.meanFrame,
                r.medianFrame, r.fps);
    std::printf(
        "stages (mean)    metadata %.5f  overhead %.5f  render %.5f  composite %.5f  other %.5f "
        "s\n",
        r.metadata, r.overhead, r.render, r.composite, r.other);
    std::printf("samples          %.3g per frame, %.3g per s of render (%.3g per s per thread)\n",
                r.samplesPerFrame, r.samplesPerSecond, r.samplesPerSecond / r.threadsPerRank);
    std::printf("peak rss         %.1f MiB\n", r.peakRssMax / (1024.0 * 1024.0));
  }
  return 0;
}

}  // namespace br

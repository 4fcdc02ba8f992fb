#include "app/Frame.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "composite/LocalComposite.h"
#include "core/Error.h"
#include "render/Raycaster.h"

namespace br {
namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The kernel indexes a brick with 32-bit offsets: split further until every brick fits.
Decomposition decompose(const VolumeInfo& info, int count, int ghost) {
  for (;;) {
    Decomposition d = kdDecompose(info, count);
    bool fits = std::all_of(d.bricks.begin(), d.bricks.end(), [&](const Box3i& b) {
      return storedBox(info, b, ghost).count() * int64_t(scalarSize(info.type)) <
             (int64_t(1) << 31) - 64;
    });
    if (fits) return d;
    count *= 2;
  }
}
}  // namespace

Scene loadScene(const SceneOptions& o, Communicator& comm) {
  auto t0 = Clock::now();
  std::unique_ptr<VolumeSource> src = openVolume(o.input, o.open);
  Scene s = loadScene(*src, o, comm);
  s.readSeconds = since(t0);
  return s;
}

Scene loadScene(VolumeSource& src, const SceneOptions& o, Communicator& comm) {
  auto t0 = Clock::now();
  Scene s;
  s.input = o.input;
  s.info = src.info();
  for (int a = 0; a < 3; ++a) {
    s.info.origin[a] *= o.axisScales[a];
    s.info.spacing[a] *= o.axisScales[a];
    if (!(s.info.spacing[a] > 0) || !std::isfinite(s.info.spacing[a]))
      throw InputError("the spacing of " + o.input + " must be positive and finite");
  }
  s.transfer = buildTransferFunction(o.transfer);
  // Every rank computes the same decomposition and takes its own bricks (one rank here).
  int total = o.bricksPerRank * comm.size();
  s.decomposition = decompose(s.info, total, o.ghost);
  double range[2] = {1e300, 1e300};  // {min, -max} so one allreduceMin serves both
  for (size_t id = 0; id < s.decomposition.bricks.size(); ++id) {
    if (int(id) % comm.size() != comm.rank()) continue;
    Brick b;
    b.id = int(id);
    b.owned = s.decomposition.bricks[id];
    b.stored = storedBox(s.info, b.owned, o.ghost);
    b.world = cellsToWorld(s.info, b.owned);
    b.type = s.info.type;
    b.allocate();
    src.read(b.stored, b.data.data());
    computeValueRange(b, s.info);
    if (b.hasValues)
      range[0] = std::min(range[0], b.minValue), range[1] = std::min(range[1], -b.maxValue);
    s.cells.emplace_back(b, s.info);
    s.bricks.push_back(std::move(b));
  }
  comm.allreduceMin(range, 2);
  s.hasValues = range[0] <= -range[1];
  s.lo = s.hasValues ? range[0] : 0;
  s.hi = s.hasValues ? -range[1] : 1;
  if (s.transfer.hasRange) s.lo = s.transfer.lo, s.hi = s.transfer.hi;
  s.readSeconds = since(t0);
  return s;
}

void renderFrame(Scene& s, const View3D& view, int width, int height, const RenderSettings& rs,
                 Frame& f) {
  auto tFrame = Clock::now();
  // metadata: camera, screen-space bounds and visibility order.
  auto t = Clock::now();
  Camera cam(view, width, height);
  std::vector<int> order = visibilityOrder(s.decomposition, s.info, cam);
  f.times.metadata = since(t);

  // overhead: hand the frame's parameters to the renderer (classification, macrocells).
  t = Clock::now();
  FrameSampling fs = prepareSampling(s.transfer, s.lo, s.hi, s.info, rs);
  if (!s.hasValues) std::fill(fs.table.begin(), fs.table.end(), 0.0f);  // all NaN: transparent
  if (rs.skipEmpty)
    tbb::parallel_for(size_t(0), s.cells.size(),
                      [&](size_t i) { classifyMacrocells(s.cells[i], fs); });
  f.times.overhead = since(t);

  // render: every brick into its partial image (bricks and tiles in parallel).
  t = Clock::now();
  std::vector<PartialImage>& partials = f.partials;
  partials.resize(s.decomposition.bricks.size());
  std::vector<MarchStats> stats(s.bricks.size());
  tbb::parallel_for(size_t(0), s.bricks.size(), [&](size_t i) {
    const Brick& b = s.bricks[i];
    stats[i] = renderBrick(b, rs.skipEmpty ? &s.cells[i] : nullptr, s.info, cam, fs, rs,
                           partials[size_t(b.id)]);
  });
  f.samples = 0;
  for (const auto& m : stats) f.samples += m.samples;
  f.times.render = since(t);

  // composite: front-to-back over in visibility order.
  t = Clock::now();
  if (f.image.width != width || f.image.height != height)
    f.image = Image(width, height);
  else
    std::fill(f.image.rgba.begin(), f.image.rgba.end(), 0.0f);
  compositeInOrder(partials, order, f.image);
  f.times.composite = since(t);

  f.times.total = since(tFrame);
  f.times.other = std::max(0.0, f.times.total - f.times.metadata - f.times.overhead -
                                    f.times.render - f.times.composite);
}

}  // namespace br

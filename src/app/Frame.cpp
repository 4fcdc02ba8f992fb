#include "app/Frame.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "composite/CostLedger.h"
#include "composite/LocalComposite.h"
#include "composite/Schedule.h"
#include "core/Clock.h"
#include "core/Error.h"
#include "deliver/StatsFile.h"
#include "app/MemoryCheck.h"
#include "app/OpacityExchange.h"
#include "app/Progress.h"
#include "app/Verdict.h"
#include "render/Raycaster.h"

namespace br {
namespace {
// The kernel indexes a brick with 32-bit offsets: split further until every brick fits.
Decomposition decompose(const VolumeInfo& info, int ranks, int count, int ghost,
                        BrickAssignment assignment) {
  if (count < 1) count = defaultBricksPerRank(ranks);
  for (;;) {
    Decomposition d = assignment == BrickAssignment::Spread ? spreadDecompose(info, ranks, count)
                                                            : kdDecompose(info, ranks, count);
    bool fits = std::all_of(d.bricks.begin(), d.bricks.end(), [&](const Box3i& b) {
      return storedBox(info, b, ghost).count() * int64_t(scalarSize(info.type)) <
             (int64_t(1) << 31) - 64;
    });
    if (fits) return d;
    count *= 2;
  }
}
}  // namespace

int defaultBricksPerRank(int ranks) {
  return ranks > 1 ? 4 : 1;
}

Scene loadScene(const SceneOptions& o, Communicator& comm) {
  auto t0 = Clock::now();
  std::unique_ptr<VolumeSource> src;
  agree(comm, [&] { src = openVolume(o.input, o.open); });
  const double open = secondsSince(t0);
  if (comm.rank() == 0 && !o.quiet)
    for (const std::string& note : src->notes()) std::cerr << "brickray: note: " << note << "\n";
  Scene s = loadScene(*src, o, comm);
  // read_s: opening the input plus reading this rank's bricks, the slowest rank's; the peak
  // RSS so far shows whether any reader held more than its bricks.
  double m[3] = {open + s.readSeconds, s.readBytes, peakRssBytes()};
  double total = s.readBytes;
  comm.allreduceMax(m, 3);
  comm.allreduceSum(&total, 1);
  s.readSeconds = m[0], s.readBytesMax = m[1], s.readPeakRssMax = m[2], s.readBytesTotal = total;
  return s;
}

Scene loadScene(VolumeSource& src, const SceneOptions& o, Communicator& comm) {
  Scene s;
  s.input = o.input;
  s.opacityExchange = o.opacityExchange;
  s.format = src.formatName();
  s.info = src.info();
  for (int a = 0; a < 3; ++a) {
    s.info.origin[a] *= o.axisScales[a];
    s.info.spacing[a] *= o.axisScales[a];
    if (!(s.info.spacing[a] > 0) || !std::isfinite(s.info.spacing[a]))
      throw InputError("the spacing of " + o.input + " must be positive and finite");
  }
  agree(comm, [&] {
    s.transfer = buildTransferFunction(o.transfer);
    // Every rank computes the same decomposition and takes its own bricks.
    s.decomposition = decompose(s.info, comm.size(), o.bricksPerRank, o.ghost, o.assignment);
  });
  s.rank = comm.rank();
  s.ranks = comm.size();
  // Every rank allocates its bricks, then all ranks read together (collective I/O needs each
  // rank in the same call), and only then are the bricks' value ranges taken. Before that, the
  // bricks must fit into the memory left: a header may declare far more than the file holds.
  agree(comm, [&] {
    if (o.memoryCheck) {
      int64_t need = 0;
      for (size_t id = 0; id < s.decomposition.bricks.size(); ++id)
        if (s.decomposition.rankOf(int(id)) == comm.rank())
          need += storedBox(s.info, s.decomposition.bricks[id], o.ghost).count() *
                  int64_t(scalarSize(s.info.type));
      const std::string why = memoryVerdict(need, currentMemoryRoom(), ranksOnThisMachine(),
                                            comm.rank(), "bricks of " + o.input);
      if (!why.empty()) throw InputError(why);
    }
    for (size_t id = 0; id < s.decomposition.bricks.size(); ++id) {
      if (s.decomposition.rankOf(int(id)) != comm.rank()) continue;
      Brick b;
      b.id = int(id);
      b.owned = s.decomposition.bricks[id];
      b.stored = storedBox(s.info, b.owned, o.ghost);
      b.world = cellsToWorld(s.info, b.owned);
      b.type = s.info.type;
      b.allocate();
      s.bricks.push_back(std::move(b));
    }
  });
  // read: the stage timed on its own (read_s), with a progress line on rank 0's terminal.
  const auto tRead = Clock::now();
  agree(comm, [&] {
    std::vector<BoxRead> reads;
    int64_t bytes = 0;
    for (Brick& b : s.bricks) {
      reads.push_back({b.stored, b.data.data()});
      bytes += b.stored.count() * int64_t(scalarSize(s.info.type));
    }
    s.readBytes = double(bytes);
    ReadProgress progress(o.input, bytes, o.showProgress && comm.rank() == 0 && stderrIsTerminal());
    src.readBoxes(reads, IoContext{&comm, o.io, progress.counter(), &s.io});
  });
  s.readSeconds = secondsSince(tRead);
  double range[2] = {1e300, 1e300};  // {min, -max} so one allreduceMin serves both
  agree(comm, [&] {
    for (Brick& b : s.bricks) {
      computeValueRange(b, s.info);
      if (b.hasValues)
        range[0] = std::min(range[0], b.minValue), range[1] = std::min(range[1], -b.maxValue);
      s.cells.emplace_back(b, s.info);
    }
  });
  comm.allreduceMin(range, 2);
  s.hasValues = range[0] <= -range[1];
  s.lo = s.hasValues ? range[0] : 0;
  s.hi = s.hasValues ? -range[1] : 1;
  if (s.transfer.hasRange) s.lo = s.transfer.lo, s.hi = s.transfer.hi;
  return s;
}

void renderFrame(Scene& s, const View3D& view, int width, int height, const RenderSettings& rs,
                 Frame& f) {
  SingleProcess one;
  renderFrame(s, one, nullptr, view, width, height, rs, f);
}

void renderFrame(Scene& s, Communicator& comm, Compositor* compositor, const View3D& view,
                 int width, int height, const RenderSettings& rs, Frame& f) {
  auto tFrame = Clock::now();
  // metadata: camera, screen-space bounds and visibility order (the same on every rank).
  auto t = Clock::now();
  Camera cam(view, width, height);
  std::vector<int> order = visibilityOrder(s.decomposition, s.info, cam);
  const bool distributed = comm.size() > 1;
  // Every brick's rectangle, and the runs of the order one rank holds (the compositors'
  // positions, design.md §5), the same on every rank.
  std::vector<Rect> brickRects;
  for (const Box3i& box : s.decomposition.bricks)
    brickRects.push_back(screenRect(cellsToWorld(s.info, box), cam));
  std::vector<Fragment> fragments;
  std::vector<int> kdOrder;
  std::vector<int> owners;
  std::vector<Rect> fragmentRects;
  if (distributed) {
    kdOrder = order;
    order = groupedVisibilityOrder(s.decomposition, s.info, cam, order, brickRects);
    fragments = fragmentsInOrder(s.decomposition, order);
    for (const Fragment& fr : fragments) {
      Rect r;
      for (int b : fr.bricks) r = boundingUnion(r, brickRects[size_t(b)]);
      owners.push_back(fr.rank);
      fragmentRects.push_back(r);
    }
  }
  const bool ordered = distributed && s.opacityExchange && rs.ert < 1.0;
  f.times.metadata = secondsSince(t);

  // overhead: hand the frame's parameters to the renderer (classification, macrocells).
  t = Clock::now();
  FrameSampling fs = prepareSampling(s.transfer, s.lo, s.hi, s.info, rs);
  if (!s.hasValues) std::fill(fs.table.begin(), fs.table.end(), 0.0f);  // all NaN: transparent
  if (rs.skipEmpty)
    tbb::parallel_for(size_t(0), s.cells.size(),
                      [&](size_t i) { classifyMacrocells(s.cells[i], fs); });
  f.times.overhead = secondsSince(t);

  // render: this rank's bricks into their partial images (bricks and tiles in parallel).
  t = Clock::now();
  std::vector<PartialImage>& partials = f.partials;
  partials.resize(s.decomposition.bricks.size());
  std::vector<MarchStats> stats(s.bricks.size());
  double opacityWait = 0;
  if (ordered) {
    // Front to back with the ranks' opacities: rear bricks skip what front ones hide. Who
    // waits for whom follows the k-d order (the regrouped one may put bricks that share no ray
    // before one another, which would only add waits).
    OrderedRenderResult r =
        renderInVisibilityOrder({&s.bricks, &s.cells, &s.decomposition, &s.info, &cam, &fs, &rs},
                                occlusionGraph(kdOrder, brickRects), comm, partials);
    stats.assign(1, r.stats);
    opacityWait = r.waitSeconds;
  } else {
    tbb::parallel_for(size_t(0), s.bricks.size(), [&](size_t i) {
      const Brick& b = s.bricks[i];
      stats[i] = renderBrick(b, rs.skipEmpty ? &s.cells[i] : nullptr, s.info, cam, fs, rs,
                             partials[size_t(b.id)]);
    });
  }
  double samples = 0;
  for (const auto& m : stats) samples += double(m.samples);
  // Time spent waiting for other ranks' opacity is idle time: it goes to `wait`, not `render`.
  f.times.render = secondsSince(t) - opacityWait;

  // composite: this rank's bricks in shared memory, then across ranks (result on rank 0).
  t = Clock::now();
  const double cpu0 = processCpuSeconds(), spun0 = comm.spunSeconds();
  // The compositing work done here is timed into the compositor's ledger and predicted with its
  // model (`local`), as the work it does itself.
  CostLedger* ledger = distributed && compositor ? compositor->ledger() : nullptr;
  OpCounts local;
  auto localOp = [&](CostOp kind, double n, auto&& op) {  // timed and counted
    OpTimer t(ledger);
    op();
    t.done(kind, n);
    local.add(kind, n);
  };
  // Only rank 0 holds the full image; the other ranks' memory is their bricks and partials.
  auto clearOut = [&] {
    if (f.image.width != width || f.image.height != height)
      f.image = Image(width, height);
    else
      std::fill(f.image.rgba.begin(), f.image.rgba.end(), 0.0f);
  };
  if (!distributed)
    clearOut();
  else if (s.rank != 0)
    f.image = Image();
  else
    localOp(CostOp::Clear, double(width) * height, clearOut);
  f.times.wait = 0;
  double spread[4] = {f.times.render, -f.times.render, samples, -samples};
  if (!distributed) {
    compositeInOrder(partials, order, f.image);
    f.times.composite = secondsSince(t);
    f.times.compositeCpu = processCpuSeconds() - cpu0;
  } else {
    // This rank's fragments: a run of one brick is that brick's partial image; longer runs are
    // blended here, in shared memory.
    // The fragment images are kept between frames (never fewer), so their pages stay mapped.
    std::vector<const PartialImage*> mine;
    size_t used = 0;
    const size_t runs =
        size_t(std::count_if(fragments.begin(), fragments.end(), [&](const Fragment& fr) {
          return fr.rank == s.rank && fr.bricks.size() > 1;
        }));
    if (f.fragments.size() < runs) f.fragments.resize(runs);  // sized first: `mine` points in
    for (size_t i = 0; i < fragments.size(); ++i) {
      const Fragment& fr = fragments[i];
      if (fr.rank != s.rank) continue;
      if (fr.bricks.size() == 1) {
        mine.push_back(&partials[size_t(fr.bricks[0])]);
        continue;
      }
      PartialImage& img = f.fragments[used++];
      const Rect& rect = fragmentRects[i];
      localOp(CostOp::Clear, double(rect.area()), [&] {
        resetWithinImage(img, rect, {0, 0, width, height});
      });
      double blended = 0;
      for (int b : fr.bricks)
        blended += double(partials[size_t(b)].rect.intersect(img.rect).area());
      localOp(CostOp::LocalBlend, blended, [&] { compositeInOrder(partials, fr.bricks, img); });
      mine.push_back(&img);
    }
    double localWall = secondsSince(t), localCpu = processCpuSeconds() - cpu0;
    const double spunLocal = comm.spunSeconds() - spun0;
    // wait: this rank idle until the slowest rank's partial image is ready (load imbalance),
    // timed as the time in a collective right after the rank's own bricks are composited. It
    // does not change the schedule: every compositor starts with a collective anyway (the
    // executor agrees on its arguments through firstFailure, auto sums the active pixels), so
    // without this one the same idle time would hide inside `composite`. It carries the spread
    // of render time and samples over ranks. (Timing the first receive of each round instead
    // would mix in the sender's encoding and the transfer, which are compositing work.)
    t = Clock::now();
    comm.allreduceMax(spread, 4);
    f.times.wait = opacityWait + secondsSince(t);
    t = Clock::now();
    const double cpu1 = processCpuSeconds(), spun1 = comm.spunSeconds();
    uint64_t before = comm.bytesSent();
    f.report =
        compositor->compositeFragments(comm, mine, owners, fragmentRects, width, height, f.image);
    f.bytesSent = double(comm.bytesSent() - before);
    f.times.composite = localWall + secondsSince(t);
    // Work: CPU seconds less the CPU seconds spent waiting (both CPU clocks: a rank descheduled
    // while it waited neither spun nor worked).
    f.times.compositeCpu = std::max(
        0.0, localCpu + processCpuSeconds() - cpu1 - spunLocal - (comm.spunSeconds() - spun1));
    // The model's time for this rank's clearing and blending here, at the costs it predicted
    // the compositor's part with (summarizeFrame keeps the largest over ranks).
    f.report.predictedSeconds += local.seconds(f.report.costs);
    f.localOps = local;
  }
  f.times.total = secondsSince(tFrame);
  f.times.renderMax = spread[0], f.times.renderMin = -spread[1];
  f.times.samplesMax = spread[2], f.times.samplesMin = -spread[3];
  summarizeFrame(comm, samples, f);
}

void summarizeFrame(Communicator& comm, double samples, Frame& f) {
  f.times.waitMax = f.times.wait, f.times.compositeMax = f.times.composite;
  if (comm.size() > 1) {
    // Per stage the mean over ranks, so that the stages add up (docs/design.md §7); the frame's
    // time is the slowest rank's; samples and bytes summed over ranks.
    double sums[7] = {f.times.metadata,  f.times.overhead, f.times.render, f.times.wait,
                      f.times.composite, samples,          f.bytesSent};
    double m[6] = {f.times.total,     f.bytesSent,          f.times.wait,
                   f.times.composite, f.times.compositeCpu, f.report.predictedSeconds};
    comm.allreduceSum(sums, 7);
    comm.allreduceMax(m, 6);
    const double P = double(comm.size());
    f.times.metadata = sums[0] / P, f.times.overhead = sums[1] / P, f.times.render = sums[2] / P;
    f.times.wait = sums[3] / P, f.times.composite = sums[4] / P;
    samples = sums[5], f.bytesSentTotal = sums[6];
    f.times.total = m[0], f.bytesSentMax = m[1], f.times.waitMax = m[2],
    f.times.compositeMax = m[3], f.times.compositeCpu = m[4], f.report.predictedSeconds = m[5];
  }
  f.samples = uint64_t(samples);
  f.times.other = std::max(0.0, f.times.total - f.times.metadata - f.times.overhead -
                                    f.times.render - f.times.wait - f.times.composite);
}

}  // namespace br

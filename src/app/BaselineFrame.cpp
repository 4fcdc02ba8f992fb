// One frame by a baseline renderer (--renderer sort-middle|slivr): the same metadata and
// overhead stages as brickray's frame (Frame.cpp), then the baseline's own render, wait and
// composite, reported with the same figures.
#include "app/Frame.h"
#include "core/Clock.h"

namespace br {

void renderFrame(Scene& s, Communicator& comm, BaselineRenderer& baseline, const View3D& view,
                 int width, int height, const RenderSettings& rs, Frame& f) {
  auto tFrame = Clock::now();
  // metadata: camera and visibility order of the bricks.
  auto t = Clock::now();
  Camera cam(view, width, height);
  BaselineFrame in{&s.info,
                   &s.decomposition,
                   &s.bricks,
                   &cam,
                   nullptr,
                   &rs,
                   visibilityOrder(s.decomposition, s.info, cam)};
  f.times.metadata = secondsSince(t);
  // overhead: the classification table (the baselines skip no empty space: no macrocells).
  t = Clock::now();
  FrameSampling fs = prepareSampling(s.transfer, s.lo, s.hi, s.info, rs);
  if (!s.hasValues) std::fill(fs.table.begin(), fs.table.end(), 0.0f);  // all NaN: transparent
  in.sampling = &fs;
  f.times.overhead = secondsSince(t);
  // render, wait, composite: the baseline's own; the image lands on rank 0.
  const BaselineReport rep = baseline.render(in, comm, f.image);
  f.times.render = rep.render, f.times.wait = rep.wait, f.times.composite = rep.composite;
  f.bytesSent = rep.bytesSent;
  f.report = CompositeReport();
  f.report.algorithm = baseline.exchangeName();
  f.times.total = secondsSince(tFrame);
  double spread[4] = {rep.render, -rep.render, double(rep.samples), -double(rep.samples)};
  comm.allreduceMax(spread, 4);
  f.times.renderMax = spread[0], f.times.renderMin = -spread[1];
  f.times.samplesMax = spread[2], f.times.samplesMin = -spread[3];
  summarizeFrame(comm, double(rep.samples), f);
}

}  // namespace br

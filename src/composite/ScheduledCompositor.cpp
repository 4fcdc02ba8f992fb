// The one compositor over the schedule registry (Algorithms.h).
#include "composite/Algorithms.h"
#include "core/Error.h"

namespace br {

ScheduledCompositor::ScheduledCompositor(const ScheduleEntry& entry, CommCosts* costs,
                                         CostCalibration* calibration, ScheduleBuffers* buffers)
    : entry_(entry),
      costs_(costs ? costs : &ownCosts_),
      calibration_(calibration ? calibration : &ownCalibration_),
      buffers_(buffers ? buffers : &ownBuffers_),
      measured_(costs != nullptr) {}

CompositeReport ScheduledCompositor::compositeFragments(
    Communicator& comm, const std::vector<const PartialImage*>& mine,
    const std::vector<int>& owners, const std::vector<Rect>& rects, int width, int height,
    Image& out) {
  return run(comm, mine, owners, width, height, out,
             measureLayout(comm, mine, owners, rects, ledger()));
}

CompositeReport ScheduledCompositor::run(Communicator& comm,
                                         const std::vector<const PartialImage*>& mine,
                                         const std::vector<int>& owners, int width, int height,
                                         Image& out, const PartialsLayout& layout) {
  const int F = int(owners.size());  // positions: one per rank, or more (fragments)
  const int rank0 = firstPositionsOf(owners, comm.size())[0];
  const int root = entry_.usesRank0Position ? rank0 : 0;
  const Schedule& s =
      cache_.get(F, width, height, root, [&] { return entry_.build(F, width, height, root); });
  if (!measured_) {
    *costs_ = startupCosts(comm, width, height);
    measured_ = true;
  }
  // The cost model's prediction of this rank's work in this frame, from the costs calibrated on
  // the frames before it (the same bits on every rank): the schedule over this frame's layout
  // plus the scan that counted its active pixels.
  OpCounts scan;
  scan.add(CostOp::Scan, scannedPixels(layout, owners, comm.rank()));
  const std::vector<double> work = predictRankSeconds(
      s, *costs_, activeFraction(layout, width, height), rank0, &owners, &layout);
  CompositeReport report;
  report.algorithm = name();
  report.costs = *costs_;
  report.predictedSeconds = scan.seconds(*costs_) + work[size_t(comm.rank())];
  report.owners = owners;
  report.layout = layout;
  runSchedule(comm, s, mine, owners, layout.rects, out, buffers_, &calibration_->ledger());
  calibration_->update(comm, *costs_);
  return report;
}

std::unique_ptr<Compositor> makeScheduledCompositor(const ScheduleEntry& entry) {
  return std::make_unique<ScheduledCompositor>(entry);
}

}  // namespace br

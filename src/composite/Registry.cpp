// The compositors by name (as IceT's select.c picks its strategies): the schedule registry,
// one entry per algorithm file, and "auto", which chooses among its entries per frame.
#include "composite/Algorithms.h"
#include "composite/ScheduleRunner.h"
#include "core/Error.h"

namespace br {

const std::vector<ScheduleEntry>& scheduleRegistry() {
  static const std::vector<ScheduleEntry> entries = {
      {"direct-send", [](int P, int W, int H, int) { return directSendSchedule(P, W, H); }, false},
      {"binary-swap", [](int P, int W, int H, int) { return binarySwapSchedule(P, W, H); }, false},
      {"radix-k", [](int P, int W, int H, int) { return radixKSchedule(P, W, H); }, false},
      {"tree", [](int P, int W, int H, int) { return treeSchedule(P, W, H); }, false},
      {"reduce", [](int P, int W, int H, int root) { return reduceSchedule(P, W, H, root); }, true},
  };
  return entries;
}

const ScheduleEntry& scheduleEntry(const std::string& name) {
  for (const ScheduleEntry& e : scheduleRegistry())
    if (name == e.name) return e;
  throw InternalError("no schedule named '" + name + "'");
}

Schedule scheduleByName(const std::string& name, int ranks, int width, int height,
                        int rank0Position) {
  return scheduleEntry(name).build(ranks, width, height, rank0Position);
}

const std::vector<std::string>& scheduledAlgorithms() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const ScheduleEntry& e : scheduleRegistry()) n.push_back(e.name);
    return n;
  }();
  return names;
}

std::vector<std::string> compositorNames() {
  std::vector<std::string> names = scheduledAlgorithms();
  names.push_back("auto");
  return names;
}

std::vector<Rect> rectsByPosition(const std::vector<int>& order, const std::vector<Rect>& rects) {
  std::vector<Rect> out;
  for (int r : order) {
    BR_CHECK(r >= 0 && size_t(r) < rects.size());
    out.push_back(rects[size_t(r)]);
  }
  return out;
}

CompositeReport Compositor::composite(Communicator& comm, const PartialImage& mine,
                                      const std::vector<int>& order, const std::vector<Rect>& rects,
                                      int width, int height, Image& out) {
  positionsOf(order, comm.size());  // checks that order lists every rank once
  return compositeFragments(comm, {&mine}, order, rectsByPosition(order, rects), width, height,
                            out);
}

std::unique_ptr<Compositor> makeCompositor(const std::string& name) {
  if (name == "auto") return makeAutoCompositor();
  for (const ScheduleEntry& e : scheduleRegistry())
    if (name == e.name) return makeScheduledCompositor(e);
  std::string all;
  for (const std::string& n : compositorNames()) all += (all.empty() ? "" : ", ") + n;
  throw UsageError("unknown compositor '" + name + "'; expected one of " + all + ".");
}

}  // namespace br

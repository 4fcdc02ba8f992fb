// The compositors by name (as IceT's select.c picks its strategies) and their schedules.
#include "composite/Algorithms.h"
#include "composite/Schedule.h"
#include "core/Error.h"

namespace br {

const std::vector<std::string>& scheduledAlgorithms() {
  static const std::vector<std::string> names = {"direct-send", "binary-swap", "radix-k", "tree",
                                                 "reduce"};
  return names;
}

Schedule scheduleByName(const std::string& name, int ranks, int width, int height,
                        int rank0Position) {
  if (name == "direct-send") return directSendSchedule(ranks, width, height);
  if (name == "binary-swap") return binarySwapSchedule(ranks, width, height);
  if (name == "radix-k") return radixKSchedule(ranks, width, height);
  if (name == "tree") return treeSchedule(ranks, width, height);
  if (name == "reduce") return reduceSchedule(ranks, width, height, rank0Position);
  throw InternalError("no schedule named '" + name + "'");
}

std::vector<std::string> compositorNames() {
  std::vector<std::string> names = scheduledAlgorithms();
  names.push_back("auto");
  return names;
}

std::unique_ptr<Compositor> makeCompositor(const std::string& name) {
  if (name == "direct-send") return makeDirectSend();
  if (name == "binary-swap") return makeBinarySwap();
  if (name == "radix-k") return makeRadixK();
  if (name == "tree") return makeTreeComposite();
  if (name == "reduce") return makeReduceComposite();
  if (name == "auto") return makeAutoCompositor();
  std::string all;
  for (const std::string& n : compositorNames()) all += (all.empty() ? "" : ", ") + n;
  throw UsageError("unknown compositor '" + name + "'; expected one of " + all + ".");
}

}  // namespace br

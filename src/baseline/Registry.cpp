// The renderers by name: brickray's own (in app) and the two baselines.
#include "baseline/Baseline.h"
#include "core/Error.h"

namespace br {
namespace baseline {
std::unique_ptr<BaselineRenderer> makeSortMiddle(const BaselineOptions& o);
std::unique_ptr<BaselineRenderer> makeSlivr();
}  // namespace baseline

std::vector<std::string> rendererNames() {
  return {"brickray", "sort-middle", "slivr"};
}

std::unique_ptr<BaselineRenderer> makeBaseline(const std::string& name,
                                               const BaselineOptions& options) {
  if (name == "sort-middle") return baseline::makeSortMiddle(options);
  if (name == "slivr") return baseline::makeSlivr();
  throw UsageError("--renderer " + name + " is not a baseline (sort-middle, slivr)");
}

}  // namespace br

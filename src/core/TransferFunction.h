// The transfer function: a 1024-entry RGBA table over the value range [lo, hi] (docs/design.md
// §4).
#pragma once
#include <array>
#include <string>
#include <vector>

namespace br {

struct TransferFunction {
  static constexpr int kSize = 1024;
  // Straight (not premultiplied) RGBA in [0, 1]; entry i is u = i / (kSize - 1). Alpha is the
  // opacity over one opacity unit distance (Delta t_ref); the renderer corrects it per step.
  std::vector<std::array<float, 4>> table = std::vector<std::array<float, 4>>(kSize);
  // Value range mapped onto u in [0, 1]; when hasRange is false the data range is used.
  double lo = 0, hi = 1;
  bool hasRange = false;
};

// A colour-map name (see colorMapNames()) or a ParaView colour-map JSON file.
// Opacity SPEC syntax is documented in docs/transfer-function.md. Throws UsageError/InputError.
struct TransferFunctionSpec {
  std::string colormap = "cool-to-warm";
  std::string opacity;  // empty: the default ramp
  std::string range;    // "LO:HI" or empty for the data range
  // A ParaView colour map's JSON text held in memory (brickray serve's state); when set it is
  // used instead of `colormap`. Last, so that {colormap, opacity, range} keeps its meaning.
  std::string colormapJson{};
};
TransferFunction buildTransferFunction(const TransferFunctionSpec& spec);
std::vector<std::string> colorMapNames();

}  // namespace br

#include "deliver/ImageCompare.h"

#include <algorithm>
#include <cstdlib>

#include "core/Error.h"

namespace br {
namespace {

void checkSizes(const ImageLevels& a, const ImageLevels& b) {
  if (a.width != b.width || a.height != b.height)
    throw InputError("the images differ in size: " + std::to_string(a.width) + "x" +
                     std::to_string(a.height) + " against " + std::to_string(b.width) + "x" +
                     std::to_string(b.height) + ".");
}

}  // namespace

ImageDiff imageDiff(const ImageLevels& a, const ImageLevels& b, int tolerance) {
  checkSizes(a, b);
  ImageDiff d;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const size_t i = (size_t(y) * size_t(a.width) + size_t(x)) * 4;
      int worst = 0;
      for (size_t k = 0; k < 4; ++k)
        worst = std::max(worst, std::abs(a.rgba[i + k] - b.rgba[i + k]));
      if (worst > tolerance) ++d.pixelsOver;
      if (worst > d.maxDiff) d.maxDiff = worst, d.worstX = x, d.worstY = y;
    }
  return d;
}

void writeDiffPng(const ImageLevels& a, const ImageLevels& b, const std::string& path, int gain) {
  checkSizes(a, b);
  Image out(a.width, a.height);
  for (size_t i = 0; i < out.rgba.size(); i += 4) {
    int da = std::abs(a.rgba[i + 3] - b.rgba[i + 3]);
    for (size_t k = 0; k < 3; ++k)
      out.rgba[i + k] =
          float(std::min(255, gain * (std::abs(a.rgba[i + k] - b.rgba[i + k]) + da))) / 255.0f;
    out.rgba[i + 3] = 1;
  }
  writeImage(out, {0, 0, 0}, path, false);
}

}  // namespace br

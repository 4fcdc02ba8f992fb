#include "deliver/ImageCompare.h"

#include <algorithm>
#include <cmath>

#include "core/Error.h"
#include "deliver/ImageFile.h"

namespace br {
namespace {

void checkSizes(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height)
    throw InputError("the images differ in size: " + std::to_string(a.width) + "x" +
                     std::to_string(a.height) + " against " + std::to_string(b.width) + "x" +
                     std::to_string(b.height) + ".");
}

}  // namespace

ImageDiff imageDiff(const Image& a, const Image& b, double tolerance) {
  checkSizes(a, b);
  ImageDiff d;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const float *p = a.pixel(x, y), *q = b.pixel(x, y);
      double worst = 0;
      for (int k = 0; k < 4; ++k) {
        double diff = std::abs(double(p[k]) - double(q[k])) * 255.0;
        if (std::isnan(diff)) diff = HUGE_VAL;  // a NaN on one side is as different as it gets
        worst = std::max(worst, diff);
      }
      if (worst > tolerance) ++d.pixelsOver;
      if (worst > d.maxDiff) d.maxDiff = worst, d.worstX = x, d.worstY = y;
    }
  return d;
}

void writeDiffPng(const Image& a, const Image& b, const std::string& path, float gain) {
  checkSizes(a, b);
  Image out(a.width, a.height);
  for (size_t i = 0; i < out.rgba.size(); i += 4) {
    float da = std::abs(a.rgba[i + 3] - b.rgba[i + 3]);
    for (int k = 0; k < 3; ++k)
      out.rgba[i + size_t(k)] =
          std::min(1.0f, gain * (std::abs(a.rgba[i + size_t(k)] - b.rgba[i + size_t(k)]) + da));
    out.rgba[i + 3] = 1;
  }
  writeImage(out, {0, 0, 0}, path, false);
}

}  // namespace br

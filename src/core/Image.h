// Framebuffers: the final Image and the PartialImage a brick renders over its screen rectangle.
// Both hold premultiplied float RGBA, 4 floats per pixel, row 0 at the top of the picture.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/HugePages.h"

namespace br {

// Zeroed n floats in v, its storage asked for transparent huge pages before the first write when
// it must grow: a first frame faulted in its two 15 MB framebuffers 4 KiB at a time (~7400 faults,
// most of the first frame's excess over a later frame of the same view, docs/perf.md).
inline void assignZeroed(std::vector<float>& v, size_t n) {
  if (v.capacity() < n) {
    std::vector<float>().swap(v);
    v.reserve(n);
    adviseGrownBuffer(v.data(), n * sizeof(float));
  }
  v.assign(n, 0.0f);
}

// Half-open pixel rectangle [x0, x1) x [y0, y1).
struct Rect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  int64_t area() const { return empty() ? 0 : int64_t(width()) * height(); }
  Rect intersect(const Rect& o) const {
    return {std::max(x0, o.x0), std::max(y0, o.y0), std::min(x1, o.x1), std::min(y1, o.y1)};
  }
  friend bool operator==(const Rect&, const Rect&) = default;
};

struct Image {
  int width = 0, height = 0;
  std::vector<float> rgba;  // premultiplied until the background is applied at delivery
  Image() = default;
  Image(int w, int h) : width(w), height(h) { assignZeroed(rgba, size_t(w) * size_t(h) * 4); }
  float* pixel(int x, int y) { return rgba.data() + (size_t(y) * width + x) * 4; }
  const float* pixel(int x, int y) const { return rgba.data() + (size_t(y) * width + x) * 4; }
};

// What one brick contributes: premultiplied RGBA over `rect` only (transparent where no ray hit).
struct PartialImage {
  Rect rect;
  int brick = -1;
  std::vector<float> rgba;
  // Floats of rgba's storage written since it was allocated: its pages beyond are not mapped yet.
  size_t written = 0;
  // Transparent over r. A reset that writes room of the storage no reset wrote before faults
  // in its pages as a growth does (a P = 3 tree frame's clear of 7 MB took 12 ms where the
  // same clear over written pages takes 0.6 ms, docs/perf.md), so it counts as one
  // (buffersGrown) and the cost calibration leaves the operation out of its fit.
  void reset(const Rect& r) {
    rect = r;
    const size_t n = size_t(r.area()) * 4;
    if (rgba.capacity() < n)
      written = 0;  // assignZeroed allocates afresh, and counts it
    else if (n > written)
      ++buffersGrown();
    assignZeroed(rgba, n);
    written = std::max(written, n);
  }
  float* pixel(int x, int y) {
    return rgba.data() + (size_t(y - rect.y0) * rect.width() + (x - rect.x0)) * 4;
  }
  const float* pixel(int x, int y) const {
    return rgba.data() + (size_t(y - rect.y0) * rect.width() + (x - rect.x0)) * 4;
  }
};

}  // namespace br

#include "composite/LocalComposite.h"

#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/HugePages.h"

namespace br {
namespace {

// Blends partials front to back into a target covering `area`, whose pixel (x, y) is at
// pixel(x, y). Threads own disjoint row ranges of the target, so no pixel is written twice.
template <typename Target>
void blendInto(const std::vector<PartialImage>& partials, const std::vector<int>& order,
               const Rect& area, Target& out) {
  tbb::parallel_for(tbb::blocked_range<int>(area.y0, area.y1, 8),
                    [&](const tbb::blocked_range<int>& rows) {
                      for (int id : order) {
                        const PartialImage& p = partials[size_t(id)];
                        Rect r = p.rect.intersect({area.x0, rows.begin(), area.x1, rows.end()});
                        if (r.empty()) continue;
                        for (int y = r.y0; y < r.y1; ++y) {
                          float* o = out.pixel(r.x0, y);
                          const float* s = p.pixel(r.x0, y);
                          for (int x = r.x0; x < r.x1; ++x, o += 4, s += 4) {
                            // Front-to-back over: what is already in `o` lies in front of `s`.
                            float t = 1.0f - o[3];
                            o[0] += t * s[0];
                            o[1] += t * s[1];
                            o[2] += t * s[2];
                            o[3] += t * s[3];
                          }
                        }
                      }
                    });
}

}  // namespace

void resetWithinImage(PartialImage& buf, const Rect& r, const Rect& image) {
  const size_t floats = r.empty() ? 0 : size_t(r.area()) * 4;
  if (buf.rgba.capacity() < floats) {
    buf.rgba.clear();
    buf.rgba.reserve(std::max(floats, size_t(image.area()) * 4));
    buf.written = 0;  // reset below counts the growth, as the first write of the room
    adviseHugePages(buf.rgba.data(), buf.rgba.capacity() * sizeof(float));
  }
  buf.reset(r);
}

void compositeInOrder(const std::vector<PartialImage>& partials, const std::vector<int>& order,
                      Image& out) {
  blendInto(partials, order, Rect{0, 0, out.width, out.height}, out);
}

void compositeInOrder(const std::vector<PartialImage>& partials, const std::vector<int>& order,
                      PartialImage& out) {
  if (!out.rect.empty()) blendInto(partials, order, out.rect, out);
}

}  // namespace br

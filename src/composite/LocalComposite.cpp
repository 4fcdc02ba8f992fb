#include "composite/LocalComposite.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace br {

void compositeInOrder(const std::vector<PartialImage>& partials, const std::vector<int>& order,
                      Image& out) {
  tbb::parallel_for(tbb::blocked_range<int>(0, out.height, 8),
                    [&](const tbb::blocked_range<int>& rows) {
                      for (int id : order) {
                        const PartialImage& p = partials[size_t(id)];
                        Rect r = p.rect.intersect({0, rows.begin(), out.width, rows.end()});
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

}  // namespace br

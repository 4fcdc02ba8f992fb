#include "render/Brick.h"

#include <sys/mman.h>

#include <cstdlib>
#include <new>

#include <cmath>
#include <cstdint>
#include <limits>

namespace br {

void* allocateLarge(size_t bytes) {
  constexpr size_t kHuge = size_t(2) << 20;
  if (bytes < 2 * kHuge) {
    void* p = std::malloc(bytes ? bytes : 1);
    if (!p) throw std::bad_alloc();
    return p;
  }
  const size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
  void* p = std::aligned_alloc(kHuge, rounded);
  if (!p) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
  ::madvise(p, rounded, MADV_HUGEPAGE);  // advice only: without THP this changes nothing
#endif
  return p;
}

void freeLarge(void* p) {
  std::free(p);
}
namespace {
template <typename T>
void scan(const T* v, size_t n, double& lo, double& hi, bool& any) {
  double l = std::numeric_limits<double>::infinity(), h = -l;
  for (size_t i = 0; i < n; ++i) {
    double x = double(v[i]);
    if (x < l) l = x;
    if (x > h) h = x;
  }
  any = l <= h;  // false when every value is NaN (comparisons with NaN fail)
  lo = l, hi = h;
}
}  // namespace

void computeValueRange(Brick& b, const VolumeInfo& info) {
  size_t n = size_t(b.stored.count());
  double lo = 0, hi = 0;
  bool any = false;
  const void* p = b.data.data();
  visitScalarType(b.type,
                  [&](auto zero) { scan(static_cast<const decltype(zero)*>(p), n, lo, hi, any); });
  double a = lo * info.valueScale + info.valueOffset, c = hi * info.valueScale + info.valueOffset;
  b.minValue = std::fmin(a, c);
  b.maxValue = std::fmax(a, c);
  b.hasValues = any;
}

}  // namespace br

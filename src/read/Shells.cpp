// Concentric spherical shells: three thin Gaussian shells at radii 0.3, 0.55 and 0.8 with peak
// values 1, 0.66 and 0.33, so that a transfer function with a bump per peak shows three nested
// surfaces, each in its own colour, the outer ones seen through.
#include <algorithm>
#include <cmath>

#include "read/Builtin.h"

namespace br {

namespace {

struct Shell {
  double radius, peak;
};
constexpr Shell kShells[] = {{0.3, 1.0}, {0.55, 0.66}, {0.8, 0.33}};
constexpr double kWidth = 0.06;  // Gaussian width: about four values at the default 128^3

float shells(double x, double y, double z) {
  const double r = std::sqrt(x * x + y * y + z * z);
  double v = 0.0;
  for (const Shell& s : kShells) {
    const double d = (r - s.radius) / kWidth;
    v = std::max(v, s.peak * std::exp(-d * d));
  }
  return float(v);
}

}  // namespace

BuiltinGenerator shellsGenerator() {
  return {"shells", "three nested spherical shells with peak values 1, 0.66, 0.33", 128, shells};
}

}  // namespace br

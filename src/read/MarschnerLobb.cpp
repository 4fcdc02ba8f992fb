// The Marschner–Lobb test signal (Marschner & Lobb, "An evaluation of reconstruction filters
// for volume rendering", 1994): a slow ramp in z modulated by a fast radial ring in x, y, whose
// rings show how much a reconstruction filter blurs or aliases.
#include <cmath>
#include <numbers>

#include "read/Builtin.h"

namespace br {

namespace {

constexpr double kFm = 6.0;      // ring frequency f_M
constexpr double kAlpha = 0.25;  // ring amplitude

float marschnerLobb(double x, double y, double z) {
  const double pi = std::numbers::pi;
  const double r = std::sqrt(x * x + y * y);
  const double rho = std::cos(2.0 * pi * kFm * std::cos(pi * r / 2.0));
  return float((1.0 - std::sin(pi * z / 2.0) + kAlpha * (1.0 + rho)) / (2.0 * (1.0 + kAlpha)));
}

}  // namespace

BuiltinGenerator marschnerLobbGenerator() {
  return {"marschner-lobb", "Marschner-Lobb test signal on [-1,1]^3 (f_M = 6, alpha = 0.25)", 256,
          marschnerLobb};
}

}  // namespace br

// Smooth deterministic value noise: random values on integer lattices hashed from the lattice
// coordinates (no state, no seed table), blended with a C2 quintic, four octaves summed and
// scaled into [0, 1]. It gives a volume with structure at every scale for tests and benchmarks.
#include <cmath>
#include <cstdint>

#include "read/Builtin.h"

namespace br {

namespace {

constexpr int kOctaves = 4;
constexpr double kBaseCells = 4.0;  // lattice cells across [-1,1] at the first octave

// A well-mixed 64-bit hash (the splitmix64 finaliser) of the lattice point, mapped to [0, 1).
double lattice(int64_t i, int64_t j, int64_t k, int octave) {
  uint64_t h = uint64_t(i) * 0x9E3779B97F4A7C15ull ^ uint64_t(j) * 0xC2B2AE3D27D4EB4Full ^
               uint64_t(k) * 0x165667B19E3779F9ull ^ uint64_t(octave) * 0x27D4EB2F165667C5ull;
  h ^= h >> 30;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBull;
  h ^= h >> 31;
  return double(h >> 11) * (1.0 / 9007199254740992.0);
}

double fade(double t) {
  return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

double valueNoise(double x, double y, double z, int octave) {
  const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
  const int64_t i = int64_t(fx), j = int64_t(fy), k = int64_t(fz);
  const double u = fade(x - fx), v = fade(y - fy), w = fade(z - fz);
  double c[2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy) {
      const double a = lattice(i, j + dy, k + dz, octave);
      const double b = lattice(i + 1, j + dy, k + dz, octave);
      c[dz][dy] = a + (b - a) * u;
    }
  const double c0 = c[0][0] + (c[0][1] - c[0][0]) * v;
  const double c1 = c[1][0] + (c[1][1] - c[1][0]) * v;
  return c0 + (c1 - c0) * w;
}

float noise(double x, double y, double z) {
  double sum = 0.0, weight = 0.0, amplitude = 1.0, cells = kBaseCells / 2.0;
  for (int o = 0; o < kOctaves; ++o) {
    // Shift [-1,1] to [0,2] so that lattice cells start at the domain corner.
    sum += amplitude * valueNoise((x + 1.0) * cells, (y + 1.0) * cells, (z + 1.0) * cells, o);
    weight += amplitude;
    amplitude *= 0.5;
    cells *= 2.0;
  }
  return float(sum / weight);
}

}  // namespace

BuiltinGenerator noiseGenerator() {
  return {"noise", "smooth value noise in [0,1], four octaves", 128, noise};
}

}  // namespace br

// The ray caster's settings; every algorithm takes them as arguments (no global state).
#pragma once

namespace br {

enum class SimdMode { Native, Scalar };

struct RenderSettings {
  double samplingRate = 1.0;  // samples per minimum spacing
  double opacityUnit = 0.0;   // Delta t_ref; 0 means the minimum spacing
  double ert = 0.99;          // early ray termination threshold; >= 1 disables it
  bool shade = false;
  bool jitter = false;    // per-pixel lattice offset phi from a hash of the pixel
  bool skipEmpty = true;  // macrocell empty-space skipping (never changes the image)
  SimdMode simd = SimdMode::Native;
  // Lighting (VisIt's defaults), used when shade is on; specular is VisIt's default 0.
  float ambient = 0.4f, diffuse = 0.75f;
  // Testing only: sample each brick from its own entry point instead of the global lattice.
  // This is the seam the global lattice exists to prevent; the negative test uses it.
  bool localLattice = false;
  // Packets of rays the kernel interleaves per loop iteration (1 or 2): the same image bit for
  // bit; two measured slower (docs/perf.md), kept for that comparison in tests and microbench.
  int packets = 1;
  // Testing only: shading's gradient from seven separate reconstructions (7 x 8 values) instead
  // of the shared 32 values; the reference the kernel's gradient is tested against.
  bool separateGradients = false;
  // Software prefetch of the voxel rows 8 samples ahead: -1 (default) for bricks of at least
  // kPrefetchBytes only (ML 1024^3: +10%; 256^3: -6%, docs/perf.md), 0 never, 1 always. The image
  // is the same bit for bit.
  int prefetch = -1;
  static constexpr double kPrefetchBytes = 512.0 * 1024 * 1024;
};

}  // namespace br

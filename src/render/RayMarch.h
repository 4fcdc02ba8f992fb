// The sampling kernel's plain-data parameters and entry point. The kernel is written once over
// a Highway lane type (RayMarch.cpp) and compiled for every x86 target with run-time dispatch;
// SimdMode::Scalar runs the same code with one lane.
#pragma once
#include <cstdint>

#include "core/Camera.h"
#include "core/Image.h"
#include "core/Volume.h"
#include "render/RenderSettings.h"

namespace br {

// Everything one brick's rays need, flattened so the hot loop touches no containers.
struct MarchParams {
  const Camera* camera = nullptr;
  // Brick storage: value (x, y, z) lives at element (x-lo.x) + (y-lo.y)*sx + (z-lo.z)*sx*sy.
  const void* voxels = nullptr;
  ScalarType type = ScalarType::Float32;
  int32_t size[3] = {1, 1, 1};       // stored values per axis
  int32_t storedLo[3] = {0, 0, 0};   // global index of the first stored value
  int32_t strideY = 1, strideZ = 1;  // elements; 0 on an axis one value wide
  int32_t lMax[3] = {0, 0, 0};       // largest local index of a cell's first corner
  // Global lattice of values: value index coordinate = (p - valueOrigin) / spacing, clamped to
  // [0, nMax]; a cell's first corner is at most iMax.
  double valueOrigin[3] = {0, 0, 0};
  double invSpacing[3] = {1, 1, 1};
  float nMax[3] = {0, 0, 0};
  int32_t iMax[3] = {0, 0, 0};
  float gradScale[3] = {0.5f, 0.5f, 0.5f};  // 1 / (2 * spacing): central differences in world units
  // Owned box and macrocells.
  double boxLo[3] = {0, 0, 0}, boxHi[3] = {0, 0, 0};     // world box of the owned cells
  double cellLo[3] = {0, 0, 0}, spacing[3] = {1, 1, 1};  // world position of split cell 0
  int64_t ownedLo[3] = {0, 0, 0}, ownedHi[3] = {0, 0, 0};
  bool zonal = false;
  // Macrocell flags (MacrocellGrid::active), nullptr: no skipping, or no macrocell inactive.
  const uint8_t* active = nullptr;
  int32_t mcCount[3] = {0, 0, 0};
  // With `active`: the world box of the macrocells that hold every inactive one, one macrocell
  // wider on every side. A ray that misses it meets active macrocells only, however the walk's
  // crossings round, so its one interval is its whole segment, without the walk. False
  // missInactive: the box holds the owned box, every ray walks.
  double inactiveLo[3] = {0, 0, 0}, inactiveHi[3] = {0, 0, 0};
  bool missInactive = false;
  int32_t mcCells = 8;
  // Sampling and classification.
  double dt = 1;
  float uScale = 1, uBias = 0;   // u = stored value * uScale + uBias, clamped to [0, 1]
  const float* table = nullptr;  // 1024 entries of premultiplied, opacity-corrected RGBA
  float ert = 0.99f;             // >= 1: no early termination
  bool shade = false;
  bool jitter = false;
  bool localLattice = false;
  float ambient = 0.4f, diffuse = 0.75f;
  int packets = 1;   // packets in flight per loop iteration (1 or 2; the image is the same)
  int prefetch = 0;  // > 0: each step prefetches the voxel rows this many samples ahead
  bool separateGradients = false;  // testing: the gradient's 7 reconstructions one by one
};

struct MarchStats {
  uint64_t samples = 0;  // classified samples
  uint64_t rays = 0;     // rays that met the brick
};

// Ray-casts the pixels of `tile` (inside out.rect) through one brick, writing premultiplied RGBA.
void marchTile(const MarchParams& p, const Rect& tile, PartialImage& out, MarchStats& stats,
               SimdMode mode);
// Testing: how many pixels of `tile` get a camera ray or box segment from the kernel's vector
// set-up (TileRays) that differs in any bit from Camera::ray and the scalar slab test.
int tileRaysMismatches(const MarchParams& p, const Rect& tile, SimdMode mode);
// The name of the SIMD target the native mode runs on (e.g. "AVX3"), and its lane count.
const char* simdTargetName();
int simdLanes();

}  // namespace br

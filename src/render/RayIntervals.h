// The lattice samples one ray takes inside one brick: the range of k from the ray's entry and
// exit, and with empty-space skipping the sub-ranges that cross macrocells the transfer function
// can make visible, from a 3D-DDA over the macrocell grid that visits each macrocell once and only
// as far as the ray gets (a terminated ray stops walking).
#pragma once
#include <cmath>
#include <cstdint>

#include "core/Camera.h"
#include "render/RayMarch.h"

namespace br {

struct LatticeInterval {
  int64_t k0 = 0, k1 = 0;  // samples k0 <= k < k1
};

// The first lattice index k with (k + phi) dt >= t, by the same rule in every brick.
inline int64_t latticeCeil(double t, double dt, double phi) {
  return int64_t(std::ceil(t / dt - phi));
}

// The samples t_k = (k + phi) dt in [t0, t1) that lie in active macrocells (all of them when
// p.active is null), as increasing, disjoint, non-adjacent intervals, one per next() (the
// interval iteration of OpenVKL/OSPRay). A sample is assigned to a macrocell by its t against the
// cell's exact crossing times; one that rounding puts in the neighbouring cell still reads only
// values of the cell's range, which includes a ring of one value around it (MacrocellGrid), so
// skipped samples are always transparent.
class MacrocellWalk {
 public:
  // allActive: the segment meets active macrocells only (one interval, no walk).
  void start(const MarchParams& p, const Ray& r, double t0, double t1, double phi,
             bool allActive = false);
  bool next(LatticeInterval& out);

 private:
  bool run(double& ta, double& tb);  // the next run of active macrocells
  bool advance();
  bool jump(int r);
  const MarchParams* p_ = nullptr;
  const uint8_t* active_ = nullptr;        // p.active, or nullptr without a walk
  double tNext_[3] = {}, tDelta_[3] = {};  // next face crossing per axis, and its step
  double invDelta_[3] = {};
  int64_t m_[3] = {}, step_[3] = {}, indexStep_[3] = {}, index_ = 0;
  double t_ = 0, t1_ = 0, phi_ = 0;
  bool done_ = true;
};

}  // namespace br

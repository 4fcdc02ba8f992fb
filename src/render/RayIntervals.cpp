// Per-ray active lattice intervals: a 3D-DDA (Amanatides-Woo) over the brick's macrocells, so the
// sampling loop never looks a macrocell up.
#include "render/RayIntervals.h"

#include <algorithm>
#include <limits>

namespace br {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

void MacrocellWalk::start(const MarchParams& p, const Ray& r, double t0, double t1, double phi) {
  p_ = &p;
  t_ = t0, t1_ = t1, phi_ = phi;
  done_ = false;
  if (!p.active) return;
  for (int a = 0; a < 3; ++a) {
    // The entry point lies on the box; clamping puts it in the box's outermost macrocell.
    const double w = r.o[a] + t0 * r.d[a];
    int64_t c = int64_t(std::floor((w - p.cellLo[a]) / p.spacing[a]));
    c = std::clamp(c, p.ownedLo[a], p.ownedHi[a] - 1);
    m_[a] = (c - p.ownedLo[a]) / p.mcCells;
    step_[a] = r.d[a] > 0 ? 1 : (r.d[a] < 0 ? -1 : 0);
    // The face by which the ray leaves the macrocell on this axis, then one macrocell further per
    // step. Past the box's last (partial) macrocell the faces overshoot the box, where t1 ends
    // the walk anyway.
    if (step_[a] == 0) {
      tNext_[a] = tDelta_[a] = kInf;
      continue;
    }
    const double inv = 1.0 / r.d[a];
    const int64_t face = p.ownedLo[a] + (m_[a] + (step_[a] > 0 ? 1 : 0)) * p.mcCells;
    tNext_[a] = (p.cellLo[a] + double(face) * p.spacing[a] - r.o[a]) * inv;
    tDelta_[a] = double(p.mcCells) * p.spacing[a] * std::abs(inv);
  }
  index_ = (m_[2] * p.mcCount[1] + m_[1]) * p.mcCount[0] + m_[0];
}

bool MacrocellWalk::run(double& ta, double& tb) {
  if (done_) return false;
  const MarchParams& p = *p_;
  if (!p.active) {
    ta = t_, tb = t1_, done_ = true;
    return true;
  }
  const int64_t stride[3] = {1, p.mcCount[0], int64_t(p.mcCount[0]) * p.mcCount[1]};
  bool inRun = false;
  for (;;) {
    const int a = tNext_[0] <= tNext_[1] ? (tNext_[0] <= tNext_[2] ? 0 : 2)
                                         : (tNext_[1] <= tNext_[2] ? 1 : 2);
    const double tExit = std::min(tNext_[a], t1_);
    if (p.active[index_]) {
      if (!inRun) ta = t_, inRun = true;
    } else if (inRun) {
      tb = t_;  // the run ended where this inactive macrocell starts
      return true;
    }
    if (tExit >= t1_) {
      done_ = true;
      tb = t1_;
      return inRun;
    }
    t_ = std::max(t_, tExit);
    const int64_t mn = m_[a] + step_[a];
    if (mn < 0 || mn >= p.mcCount[a]) {
      // Rounding left the box before t1: the rest belongs to this outermost macrocell.
      tNext_[a] = kInf;
      continue;
    }
    m_[a] = mn;
    index_ += step_[a] * stride[a];
    tNext_[a] += tDelta_[a];
  }
}

bool MacrocellWalk::next(LatticeInterval& out) {
  double ta, tb;
  while (run(ta, tb)) {
    out = {latticeCeil(ta, p_->dt, phi_), latticeCeil(tb, p_->dt, phi_)};
    if (out.k1 > out.k0) return true;  // else a run too short to hold a lattice point
  }
  return false;
}

}  // namespace br

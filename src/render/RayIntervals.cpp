// Per-ray active lattice intervals: a 3D-DDA (Amanatides-Woo) over the brick's macrocells, so the
// sampling loop never looks a macrocell up.
#include "render/RayIntervals.h"

#include <algorithm>
#include <limits>

namespace br {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

void MacrocellWalk::start(const MarchParams& p, const Ray& r, double t0, double t1, double phi,
                          bool allActive) {
  p_ = &p;
  active_ = allActive ? nullptr : p.active;
  t_ = t0, t1_ = t1, phi_ = phi;
  done_ = false;
  if (!active_) return;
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
      invDelta_[a] = 0;
      continue;
    }
    const double inv = 1.0 / r.d[a];
    const int64_t face = p.ownedLo[a] + (m_[a] + (step_[a] > 0 ? 1 : 0)) * p.mcCells;
    tNext_[a] = (p.cellLo[a] + double(face) * p.spacing[a] - r.o[a]) * inv;
    tDelta_[a] = double(p.mcCells) * p.spacing[a] * std::abs(inv);
    invDelta_[a] = std::abs(r.d[a]) / (double(p.mcCells) * p.spacing[a]);
  }
  index_ = (m_[2] * p.mcCount[1] + m_[1]) * p.mcCount[0] + m_[0];
  const int64_t stride[3] = {1, p.mcCount[0], int64_t(p.mcCount[0]) * p.mcCount[1]};
  for (int a = 0; a < 3; ++a) indexStep_[a] = step_[a] * stride[a];
}

// One macrocell further along the ray; false when the ray ends inside the current one. The
// axis is chosen by selects, not branches: the branches of a 3-way minimum mispredicted about
// once a step (docs/perf.md).
inline bool MacrocellWalk::advance() {
  const int b1 = tNext_[1] < tNext_[0];
  const double m01 = std::min(tNext_[0], tNext_[1]);
  const int b2 = tNext_[2] < m01;
  const int a = b1 + b2 * (2 - b1);  // the lowest axis of the earliest crossing
  const double tExit = std::min(m01, tNext_[2]);
  if (tExit >= t1_) return false;
  t_ = std::max(t_, tExit);
  const int64_t mn = m_[a] + step_[a];
  if (mn < 0 || mn >= p_->mcCount[a]) {
    // Rounding left the box before t1: the rest belongs to this outermost macrocell.
    tNext_[a] = kInf;
    return true;
  }
  m_[a] = mn;
  index_ += indexStep_[a];
  tNext_[a] += tDelta_[a];
  return true;
}

// To the last macrocell before the ray leaves the cube of macrocells within `r` of the current
// one (all active); false when the ray ends inside it. Each axis advances by the crossings
// before the cube's exit, at most r and never out of the grid; a crossing that rounding moves
// across the exit time is taken by the next step instead, as a tie would be.
bool MacrocellWalk::jump(int r) {
  double tCube = kInf;
  for (int a = 0; a < 3; ++a) tCube = std::min(tCube, tNext_[a] + double(r) * tDelta_[a]);
  if (tCube >= t1_) return false;
  for (int a = 0; a < 3; ++a) {
    if (!(tNext_[a] < tCube)) continue;
    const int64_t left = step_[a] > 0 ? p_->mcCount[a] - 1 - m_[a] : m_[a];
    const double n = std::ceil((tCube - tNext_[a]) * invDelta_[a]);
    const int64_t k = std::min<int64_t>(std::min<int64_t>(int64_t(n), r), left);
    if (k <= 0) continue;
    m_[a] += k * step_[a];
    index_ += k * indexStep_[a];
    tNext_[a] += double(k) * tDelta_[a];
  }
  return true;
}

bool MacrocellWalk::run(double& ta, double& tb) {
  if (done_) return false;
  const uint8_t* active = active_;
  if (!active) {
    ta = t_, tb = t1_, done_ = true;
    return true;
  }
  while (!active[index_])
    if (!advance()) {
      done_ = true;
      return false;
    }
  ta = t_;
  // Across the run: macrocells with active[i] = d > 2 have only active ones within d - 1 on
  // every axis, so the ray jumps to the cube's far side instead of stepping through it.
  for (uint8_t d; (d = active[index_]) != 0;)
    if (d > 2 ? !jump(d - 1) : !advance()) {
      done_ = true;
      tb = t1_;
      return true;
    }
  tb = t_;  // the run ended where this inactive macrocell starts
  return true;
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

// Fits the cost model's unit costs to the operations the frames timed (CostCalibration.h).
#include "composite/CostCalibration.h"

#include <algorithm>
#include <cmath>

namespace br {
namespace {

constexpr double kScale = 1e-6;  // n and m in millions: the normal equations stay well scaled

void features(const OpSample& s, double x[3]) {
  x[0] = 1, x[1] = s.n * kScale, x[2] = s.m * kScale;
}

// Solves the k x k system (Gaussian elimination with partial pivoting); false when singular.
bool solve(int k, double a[3][3], double b[3], double x[3]) {
  for (int i = 0; i < k; ++i) {
    int p = i;
    for (int r = i + 1; r < k; ++r)
      if (std::abs(a[r][i]) > std::abs(a[p][i])) p = r;
    double scale = 0;
    for (int r = 0; r < k; ++r) scale = std::max(scale, std::abs(a[r][i]));
    if (!(std::abs(a[p][i]) > 1e-12 * scale) || scale == 0) return false;
    for (int c = 0; c < k; ++c) std::swap(a[i][c], a[p][c]);
    std::swap(b[i], b[p]);
    for (int r = 0; r < k; ++r) {
      if (r == i) continue;
      const double f = a[r][i] / a[i][i];
      for (int c = 0; c < k; ++c) a[r][c] -= f * a[i][c];
      b[r] -= f * b[i];
    }
  }
  for (int i = 0; i < k; ++i) x[i] = b[i] / a[i][i];
  return true;
}

}  // namespace

void NormalEquations::add(const OpSample& s) {
  double x[3];
  features(s, x);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) a[i][j] += x[i] * x[j];
    b[i] += x[i] * s.seconds;
  }
  yy += s.seconds * s.seconds;
  count += 1;
}

int opCostTerms(CostOp k) {
  switch (k) {
    case CostOp::Encode:
      return 7;
    case CostOp::Scan:
      return 2;
    default:
      return 3;
  }
}

bool fitOpCost(const NormalEquations& e, int terms, OpCost& out) {
  if (e.count < 1) return false;
  bool found = false;
  double bestRss = 0, best[3] = {0, 0, 0};
  int bestSet = 0;
  for (int set = 1; set < 8; ++set) {
    if ((set & terms) != set) continue;
    int idx[3], k = 0;
    for (int i = 0; i < 3; ++i)
      if (set & (1 << i)) idx[k++] = i;
    double a[3][3] = {}, b[3] = {}, x[3] = {};
    for (int i = 0; i < k; ++i) {
      b[i] = e.b[idx[i]];
      for (int j = 0; j < k; ++j) a[i][j] = e.a[idx[i]][idx[j]];
    }
    if (!solve(k, a, b, x)) continue;
    if (std::any_of(x, x + k, [](double v) { return !(v >= 0); })) continue;
    double full[3] = {0, 0, 0};
    for (int i = 0; i < k; ++i) full[idx[i]] = x[i];
    // Squared residual from the normal equations: yy - 2 b.x + x.A.x.
    double rss = e.yy;
    for (int i = 0; i < 3; ++i) {
      rss -= 2 * e.b[i] * full[i];
      for (int j = 0; j < 3; ++j) rss += full[i] * e.a[i][j] * full[j];
    }
    const double tol = 1e-9 * e.yy;
    const bool better =
        !found || rss < bestRss - tol || (rss <= bestRss + tol && (set & 2) && !(bestSet & 2));
    if (better) {
      found = true, bestRss = rss, bestSet = set;
      std::copy(full, full + 3, best);
    }
  }
  if (!found) return false;
  out = {best[0], best[1] * kScale, best[2] * kScale};
  return true;
}

void CostCalibration::update(Communicator& comm, CommCosts& costs) {
  // The first frames grow the buffers to their largest extent and fault in their pages: their
  // operations cost what no later frame pays, so they are not fitted (the start-up costs stay).
  if (++seen_ <= warmup_) {
    ledger_.clear();
    return;
  }
  frames_.push_back(std::move(ledger_.samples));
  ledger_.clear();
  while (int(frames_.size()) > window_) frames_.pop_front();
  // Per kind: the normal equations of this rank's samples.
  constexpr int kPer = 14;  // a[9], b[3], yy, count
  std::vector<double> pooled(size_t(kCostOps) * kPer, 0.0);
  for (int k = 0; k < kCostOps; ++k) {
    NormalEquations e;
    for (const auto& f : frames_)
      for (const OpSample& s : f)
        if (int(s.op) == k && !s.grew) e.add(s);
    double* p = pooled.data() + size_t(k) * kPer;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) p[3 * i + j] = e.a[i][j];
    for (int i = 0; i < 3; ++i) p[9 + i] = e.b[i];
    p[12] = e.yy, p[13] = e.count;
  }
  comm.allreduceSum(pooled.data(), int(pooled.size()));
  std::vector<double> fitted(size_t(kCostOps) * 4, -1.0);
  if (comm.rank() == 0)
    for (int k = 0; k < kCostOps; ++k) {
      const double* p = pooled.data() + size_t(k) * kPer;
      NormalEquations e;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) e.a[i][j] = p[3 * i + j];
      for (int i = 0; i < 3; ++i) e.b[i] = p[9 + i];
      e.yy = p[12], e.count = p[13];
      OpCost c;
      double* o = fitted.data() + size_t(k) * 4;
      if (fitOpCost(e, opCostTerms(CostOp(k)), c))
        o[0] = 1, o[1] = c.fixed, o[2] = c.perN, o[3] = c.perM;
      else
        o[0] = 0;
    }
  comm.allreduceMax(fitted.data(), int(fitted.size()));
  for (int k = 0; k < kCostOps; ++k) {
    const double* o = fitted.data() + size_t(k) * 4;
    if (o[0] > 0) costs.op[k] = {o[1], o[2], o[3]};
  }
  costs.secondsPerPixel = costs.op[int(CostOp::Blend)].perN;
  costs.secondsPerPixelCopied = costs.op[int(CostOp::Copy)].perN;
  ++costs.calibratedFrames;
}

}  // namespace br

// Rectangle helpers and the group exchange shared by direct-send, binary-swap and radix-k.
#include "composite/Schedule.h"

#include <algorithm>

#include "core/Error.h"

namespace br {

Rect splitRect(const Rect& r, int n, int i) {
  BR_CHECK(n >= 1 && i >= 0 && i < n);
  if (r.empty()) return {};
  const int w = r.width(), h = r.height();
  Rect p = r;
  if (h >= w || h >= n) {
    p.y0 = r.y0 + int(int64_t(h) * i / n);
    p.y1 = r.y0 + int(int64_t(h) * (i + 1) / n);
  } else {
    p.x0 = r.x0 + int(int64_t(w) * i / n);
    p.x1 = r.x0 + int(int64_t(w) * (i + 1) / n);
  }
  return p.empty() ? Rect{} : p;
}

Rect boundingUnion(const Rect& a, const Rect& b) {
  if (a.empty()) return b.empty() ? Rect{} : b;
  if (b.empty()) return a;
  return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

Rect clipRect(const Rect& a, const Rect& b) {
  Rect r = a.intersect(b);
  return r.empty() ? Rect{} : r;
}

bool contains(const Rect& outer, const Rect& inner) {
  if (inner.empty()) return true;
  return inner.x0 >= outer.x0 && inner.y0 >= outer.y0 && inner.x1 <= outer.x1 &&
         inner.y1 <= outer.y1;
}

Schedule startSchedule(int ranks, int width, int height) {
  BR_CHECK(ranks >= 1 && width >= 0 && height >= 0);
  Schedule s;
  s.ranks = ranks;
  s.width = width;
  s.height = height;
  return s;
}

void appendExchangeRounds(Schedule& s, const std::vector<int>& members,
                          const std::vector<int>& radices) {
  const int n = int(members.size());
  int product = 1;
  for (int k : radices) product *= k;
  BR_CHECK_EQ(product, n);
  const Rect image = clipRect({0, 0, s.width, s.height}, {0, 0, s.width, s.height});
  std::vector<Rect> keep =
      s.rounds.empty() ? std::vector<Rect>(size_t(s.ranks), image) : s.rounds.back().keep;
  std::vector<Rect> region(static_cast<size_t>(n));  // what member v holds, all equal at the start
  for (int v = 0; v < n; ++v) region[size_t(v)] = keep[size_t(members[size_t(v)])];
  int stride = 1;  // member v's digit i is (v / stride) % radices[i]
  for (int k : radices) {
    Round round;
    // Sized first: direct-send over 32K ranks lists ~10^8 transfers, which growing by doubling
    // would copy and page in about twice over (docs/perf.md, the simulator).
    size_t transfers = 0;
    for (int base = 0; base < n; ++base) {
      if ((base / stride) % k != 0) continue;
      for (int j = 0; j < k; ++j)
        if (!splitRect(region[size_t(base)], k, j).empty()) transfers += size_t(k - 1);
    }
    round.transfers.reserve(transfers);
    for (int base = 0; base < n; ++base) {
      if ((base / stride) % k != 0) continue;  // visit each group once, from its member 0
      const Rect whole = region[size_t(base)];
      for (int j = 0; j < k; ++j) {
        const int v = base + j * stride;
        const Rect piece = splitRect(whole, k, j);
        region[size_t(v)] = piece;
        keep[size_t(members[size_t(v)])] = piece;
        if (piece.empty()) continue;
        const int to = members[size_t(v)];
        // Members in front of j arrive nearest first, then those behind it nearest first, so
        // each arrival is adjacent to the run already held.
        for (int m = j - 1; m >= 0; --m)
          round.transfers.push_back({members[size_t(base + m * stride)], to, piece, true});
        for (int m = j + 1; m < k; ++m)
          round.transfers.push_back({members[size_t(base + m * stride)], to, piece, false});
      }
    }
    round.keep = keep;
    s.rounds.push_back(std::move(round));
    stride *= k;
  }
}

void finishSchedule(Schedule& s) {
  const Rect image = clipRect({0, 0, s.width, s.height}, {0, 0, s.width, s.height});
  s.owned = s.rounds.empty() ? std::vector<Rect>(size_t(s.ranks), image) : s.rounds.back().keep;
}

}  // namespace br

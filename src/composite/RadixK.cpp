// Radix-k (Peterka et al. 2009, IceT's radixk.c): P = k_1 * k_2 * ... with every k_i <= k
// (default 8, IceT's magic k) unless P has a prime factor above k; in round i, groups of k_i
// ranks split their common region into k_i pieces and each gathers one piece from its group.
// With one round of k = P it is direct-send, with all k_i = 2 binary swap.
#include <algorithm>

#include <numeric>

#include "composite/Schedule.h"
#include "core/Error.h"

namespace br {

std::vector<int> radixKFactors(int ranks, int k) {
  BR_CHECK(ranks >= 1 && k >= 2);
  std::vector<int> big, small;  // prime factors above k each need a round of their own
  for (int n = ranks, f = 2; n > 1;) {
    if (int64_t(f) * f > n) f = n;  // what remains is prime
    if (n % f == 0) {
      (f > k ? big : small).push_back(f);
      n /= f;
    } else {
      ++f;
    }
  }
  std::sort(small.rbegin(), small.rend());
  // The fewest rounds for the small primes: largest first into the bin with the smallest
  // product (balanced groups, e.g. 12 -> {4, 3} rather than {6, 2}).
  std::vector<int> bins;
  for (size_t rounds = small.empty() ? 0 : 1;; ++rounds) {
    bins.assign(rounds, 1);
    bool fits = true;
    for (int p : small) {
      auto b = std::min_element(bins.begin(), bins.end());
      *b *= p;
      fits = fits && *b <= k;
    }
    if (fits) break;
  }
  bins.insert(bins.end(), big.begin(), big.end());
  std::sort(bins.rbegin(), bins.rend());
  return bins;
}

Schedule radixKSchedule(int ranks, int width, int height, int k) {
  Schedule s = startSchedule(ranks, width, height);
  std::vector<int> radices = radixKFactors(ranks, k);
  if (!radices.empty()) {
    std::vector<int> members(static_cast<size_t>(ranks));
    std::iota(members.begin(), members.end(), 0);
    appendExchangeRounds(s, members, radices);
  }
  finishSchedule(s);
  return s;
}

}  // namespace br

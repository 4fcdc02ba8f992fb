#include "baseline/Strips.h"

#include <cstring>

#include "baseline/Baseline.h"
#include "core/Error.h"

namespace br {
namespace baseline {
namespace {
constexpr int kStripTag = 7101;
}

std::vector<int> balancedStrips(const std::vector<double>& weights, int ranks) {
  const int height = int(weights.size());
  std::vector<int> rows(size_t(ranks) + 1, height);
  rows[0] = 0;
  double total = 0;
  for (double w : weights) total += w;
  if (!(total > 0)) {
    for (int r = 1; r < ranks; ++r) rows[size_t(r)] = int(int64_t(r) * height / ranks);
    return rows;
  }
  // Rank r's strip starts after the first row whose running sum reaches r/P of the total.
  double sum = 0;
  int r = 1;
  for (int y = 0; y < height && r < ranks; ++y) {
    sum += weights[size_t(y)];
    while (r < ranks && sum >= total * r / ranks) rows[size_t(r++)] = y + 1;
  }
  return rows;
}

Strips equalStrips(int width, int height, int ranks) {
  return {balancedStrips(std::vector<double>(size_t(height), 0.0), ranks), width};
}

void gatherStrips(Communicator& comm, const Strips& s, std::vector<float> strip, int height,
                  Image& image) {
  const int me = comm.rank();
  const size_t rowFloats = size_t(s.width) * 4;
  BR_CHECK_EQ(strip.size(), size_t(s.rowEnd(me) - s.rowBegin(me)) * rowFloats);
  if (me != 0) {
    Bytes msg(strip.size() * sizeof(float));
    if (!msg.empty()) std::memcpy(msg.data(), strip.data(), msg.size());
    comm.send(0, kStripTag, std::move(msg));
    comm.flush();
    image = Image();
    return;
  }
  if (image.width != s.width || image.height != height) image = Image(s.width, height);
  for (int r = 0; r < comm.size(); ++r) {
    const size_t bytes = size_t(s.rowEnd(r) - s.rowBegin(r)) * rowFloats * sizeof(float);
    float* to = image.rgba.data() + size_t(s.rowBegin(r)) * rowFloats;
    if (r == 0) {
      if (bytes) std::memcpy(to, strip.data(), bytes);
      continue;
    }
    Bytes msg = comm.recv(r, kStripTag);
    BR_CHECK_EQ(msg.size(), bytes);
    if (bytes) std::memcpy(to, msg.data(), bytes);
  }
}

}  // namespace baseline
}  // namespace br

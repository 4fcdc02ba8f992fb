// Image strips shared by the baselines: which rows a rank owns, its strip's pixels, and the
// gather of every strip onto rank 0.
#pragma once
#include <vector>

#include "core/Communicator.h"
#include "core/Image.h"

namespace br::baseline {

// Rows [rows[r], rows[r + 1]) of the image belong to rank r (rows has P + 1 entries).
struct Strips {
  std::vector<int> rows;
  int width = 0;
  int rowBegin(int r) const { return rows[size_t(r)]; }
  int rowEnd(int r) const { return rows[size_t(r) + 1]; }
  Rect rect(int r) const { return {0, rowBegin(r), width, rowEnd(r)}; }
};

// Equal strips of `height` rows over `ranks` ranks.
Strips equalStrips(int width, int height, int ranks);

// Collective: every rank sends its strip's premultiplied RGBA (width x its rows, 4 floats a
// pixel) to rank 0, which assembles them into `image` (resized there; elsewhere left empty).
// Blocks until rank 0 has every strip; sends never wait for the receiver (Communicator).
void gatherStrips(Communicator& comm, const Strips& s, std::vector<float> strip, int height,
                  Image& image);

}  // namespace br::baseline

// Comparing two images as they were delivered (`brickray compare`, the MPI equivalence tests):
// the largest difference of 8-bit levels and a diff PNG to look at when a comparison fails.
#pragma once
#include <cstdint>
#include <string>

#include "deliver/ImageFile.h"

namespace br {

struct ImageDiff {
  int maxDiff = 0;         // largest |a - b| in 8-bit levels over all pixels and RGBA channels
  int64_t pixelsOver = 0;  // pixels where some channel differs by more than the tolerance
  int worstX = -1, worstY = -1;  // where maxDiff occurs (first such pixel); -1 when identical
};

// Compares the 8-bit levels channel by channel, in integers: a one-level difference is exactly
// 1 at every level (comparing levels scaled to floats, 1/255 * 255, was not). Images of
// different sizes throw InputError.
ImageDiff imageDiff(const ImageLevels& a, const ImageLevels& b, int tolerance = 0);

// Writes |a - b| per channel (alpha's difference added to all three), times `gain`, as an
// opaque PNG on black; differences too small to see become visible. Same errors as writeImage.
void writeDiffPng(const ImageLevels& a, const ImageLevels& b, const std::string& path,
                  int gain = 8);

}  // namespace br

// Comparing two images for the renderer's tests: the largest channel difference and a diff PNG
// to look at when a comparison fails.
#pragma once
#include <cstdint>
#include <string>

#include "core/Image.h"

namespace br {

struct ImageDiff {
  double maxDiff = 0;      // largest |a - b| over all pixels and RGBA channels, in 1/255 units
  int64_t pixelsOver = 0;  // pixels where some channel differs by more than the tolerance
  int worstX = -1, worstY = -1;  // where maxDiff occurs (first such pixel); -1 when identical
};

// Compares premultiplied RGBA channel by channel; `tolerance` is in 1/255 units. Images of
// different sizes throw InputError.
ImageDiff imageDiff(const Image& a, const Image& b, double tolerance = 0);

// Writes |a - b| per channel (alpha's difference added to all three), times `gain`, as an
// opaque PNG on black; differences too small to see become visible. Same errors as writeImage.
void writeDiffPng(const Image& a, const Image& b, const std::string& path, float gain = 8);

}  // namespace br

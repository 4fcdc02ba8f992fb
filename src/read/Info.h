// `brickray info INPUT`: a volume's metadata and value range as plain `key: value` lines.
#pragma once
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <utility>

#include "read/VolumeSource.h"

namespace br {

// Minimum and maximum physical value (stored * valueScale + valueOffset), ignoring NaN; both
// NaN when every value is NaN. Streams the volume in z-slabs of at most about slabBytes (at
// least one slice), so memory stays bounded for any volume size.
std::pair<double, double> valueRange(VolumeSource& source, int64_t slabBytes = int64_t(64) << 20);

// The --scale that makes a domain of very unequal extents (aspect ratio over 50, or over 10
// where its axes are in different units, degrees against metres) fit a view: each axis far
// longer than the median extent shrinks to about a quarter of it, each far shorter grows to
// about a tenth, in steps of 1, 2, 5 x 10^k; nullopt when the extents need no scale.
std::optional<Vec3> suggestedScale(const Box3d& domain, bool mixedUnits);

// Opens `input` and prints format, dims, type, centering, origin, spacing, domain, variables,
// time steps, value scale/offset (when not identity), the reader's notes, a suggested --scale and
// the value range. Throws as openVolume does.
void printInfo(const std::string& input, const OpenOptions& opts, std::ostream& out);

}  // namespace br

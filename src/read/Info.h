// `brickray info INPUT`: a volume's metadata and value range as plain `key: value` lines.
#pragma once
#include <cstdint>
#include <ostream>
#include <string>
#include <utility>

#include "read/VolumeSource.h"

namespace br {

// Minimum and maximum physical value (stored * valueScale + valueOffset), ignoring NaN; both
// NaN when every value is NaN. Streams the volume in z-slabs of at most about slabBytes (at
// least one slice), so memory stays bounded for any volume size.
std::pair<double, double> valueRange(VolumeSource& source, int64_t slabBytes = int64_t(64) << 20);

// Opens `input` and prints format, dims, type, centering, origin, spacing, domain, variables,
// time steps, value scale/offset (when not identity) and value range. Throws as openVolume does.
void printInfo(const std::string& input, const OpenOptions& opts, std::ostream& out);

}  // namespace br

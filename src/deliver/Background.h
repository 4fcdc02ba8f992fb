// The --background colour: R,G,B floats in 0..1 or #rrggbb.
#pragma once
#include <array>
#include <string>

namespace br {

// Parses "R,G,B" (each a number in 0..1) or "#rrggbb" (hex, any case); else UsageError.
std::array<float, 3> parseBackground(const std::string& spec);

}  // namespace br

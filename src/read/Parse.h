// Strict parsing of the words that name volumes (sizes in file names, header fields) and
// overflow-checked sizes, shared by the readers so that every reader refuses the same way.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/Vec.h"

namespace br {

std::string trim(std::string_view s);
std::string upperCase(std::string_view s);
std::string lowerCase(std::string_view s);
// At most `n` characters of a header line, then "...", for quoting it in a one-line message.
std::string excerpt(std::string_view s, size_t n = 40);
// A number as a message shows it. double: 10 significant digits, so that two neighbouring
// coordinates that differ are shown different (and a float read as double shows no noise);
// float (a header field): the shortest text that reads back as the same float ("1e+30").
std::string numberText(double v);
std::string numberText(float v);
// Text from a file as it may appear in a one-line message: bytes outside printable ASCII become
// \xNN, so that a binary file given as a header (or a stray control character) cannot cut the
// message at a NUL, break it over lines or drive the terminal.
std::string printableText(std::string_view s);
bool endsWithNoCase(std::string_view s, std::string_view suffix);
// Whitespace-separated words.
std::vector<std::string> splitWords(std::string_view s);

// The whole of s as a decimal integer (optional leading '-'), or nullopt (also on overflow).
std::optional<int64_t> parseInt64(std::string_view s);
// The whole of s as a finite number, or nullopt.
std::optional<double> parseDouble(std::string_view s);
// "NXxNYxNZ" with three positive integers, or nullopt.
std::optional<Vec3i> parseDimsXYZ(std::string_view s);

// dims.x * dims.y * dims.z * valueSize, or nullopt when a dim is < 1 or the product overflows
// int64 (so no size ever wraps silently).
std::optional<int64_t> checkedBytes(const Vec3i& dims, int64_t valueSize);
// a * b, or nullopt on overflow.
std::optional<int64_t> checkedMul(int64_t a, int64_t b);

// "256x256x108", as the Open SciVis file names spell dims.
std::string dimsText(const Vec3i& dims);
// Last path component / everything up to and including the last '/' ("" when there is none),
// so that parentFolder(p) + name names a file beside p.
std::string fileName(const std::string& path);
std::string parentFolder(const std::string& path);

}  // namespace br

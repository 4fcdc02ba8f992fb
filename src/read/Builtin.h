// Generated volumes (builtin:NAME[:N|:NXxNYxNZ]), so that everything runs with no data file.
// Each is float32 and nodal on [-1,1]^3 (origin -1, spacing 2/(n-1) per axis), and each value
// depends only on its index through origin + i * spacing: any sub-box (one rank's brick) is
// generated alone, bit-identical to the same box cut from a whole-volume fill.
#pragma once
#include <cstdint>
#include <string>

namespace br {

struct BuiltinGenerator {
  const char* name;
  const char* description;
  int64_t defaultSize;  // values per axis when the input names no size
  float (*value)(double x, double y, double z);
};

// One per file: MarschnerLobb.cpp, Shells.cpp, Noise.cpp.
BuiltinGenerator marschnerLobbGenerator();
BuiltinGenerator shellsGenerator();
BuiltinGenerator noiseGenerator();

// "marschner-lobb, shells, noise", for messages.
std::string builtinNames();

// Largest builtin accepted: 2^36 values (256 GiB of float32); more is surely a typo.
constexpr int64_t kMaxBuiltinValues = int64_t(1) << 36;

}  // namespace br

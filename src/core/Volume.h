// The volume's metadata (VolumeInfo), scalar types and centering: the nouns every stage shares.
#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/Vec.h"

namespace br {

enum class ScalarType : uint8_t { UInt8, Int8, UInt16, Int16, UInt32, Int32, Float32, Float64 };

size_t scalarSize(ScalarType t);
const char* scalarName(ScalarType t);  // "uint8", "int16", "float32", ...
// Accepts the Open SciVis names (uint8, int16, float32, float64, ...) and common aliases
// (float, double, char, uchar, short, ushort, int, uint).
std::optional<ScalarType> parseScalarName(std::string_view s);
bool isFloating(ScalarType t);

// Calls f with a value of the C++ type that stores t (uint8_t … double) and returns what f
// returns: the one switch over scalar types that every stage uses.
template <typename F>
decltype(auto) visitScalarType(ScalarType t, F&& f) {
  switch (t) {
    case ScalarType::UInt8:
      return f(uint8_t{});
    case ScalarType::Int8:
      return f(int8_t{});
    case ScalarType::UInt16:
      return f(uint16_t{});
    case ScalarType::Int16:
      return f(int16_t{});
    case ScalarType::UInt32:
      return f(uint32_t{});
    case ScalarType::Int32:
      return f(int32_t{});
    case ScalarType::Float32:
      return f(float{});
    case ScalarType::Float64:
      break;
  }
  return f(double{});
}

enum class Centering : uint8_t { Nodal, Zonal };
const char* centeringName(Centering c);

struct VolumeInfo {
  Vec3i dims;  // values per axis (points for nodal data, cells for zonal data)
  ScalarType type = ScalarType::Float32;
  Centering centering = Centering::Nodal;
  Vec3 origin;  // world position of value 0 (nodal) or of the domain corner (zonal)
  Vec3 spacing{1.0, 1.0, 1.0};
  // Physical value = stored value * valueScale + valueOffset (NIfTI scl_slope/scl_inter),
  // so bricks keep the file's scalar type.
  double valueScale = 1.0, valueOffset = 0.0;
  std::string variable = "value";      // the variable being read
  std::vector<std::string> variables;  // every variable in the input
  int timeSteps = 1;
  int timeStep = 0;  // the time step being read

  // World-space domain: nodal spans origin..origin+(n-1)*spacing, zonal origin..origin+n*spacing.
  // A nodal axis with one value gets a slab one spacing thick centred on it, so that a
  // one-voxel-thick volume still renders.
  Box3d domain() const;
  // Cells along each axis of the split space that bricks partition (nodal: n-1, at least 1;
  // zonal: n). Cell c spans domain().lo + c*spacing .. domain().lo + (c+1)*spacing.
  Vec3i cells() const;
  double minSpacing() const;
};

// Value indices a brick must hold to sample its owned cells [owned.lo, owned.hi) exactly as the
// undivided volume would, plus `ghost` extra layers for gradients; clamped to the volume.
Box3i storedBox(const VolumeInfo& info, const Box3i& ownedCells, int ghost);
// World-space box of owned cells (computed the same way for every brick so shared faces match bit
// for bit).
Box3d cellsToWorld(const VolumeInfo& info, const Box3i& cells);

}  // namespace br

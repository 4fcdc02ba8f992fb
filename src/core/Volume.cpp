#include "core/Volume.h"

#include <algorithm>

#include "core/Error.h"

namespace br {

size_t scalarSize(ScalarType t) {
  return visitScalarType(t, [](auto v) { return sizeof(v); });
}

const char* scalarName(ScalarType t) {
  switch (t) {
    case ScalarType::UInt8:
      return "uint8";
    case ScalarType::Int8:
      return "int8";
    case ScalarType::UInt16:
      return "uint16";
    case ScalarType::Int16:
      return "int16";
    case ScalarType::UInt32:
      return "uint32";
    case ScalarType::Int32:
      return "int32";
    case ScalarType::Float32:
      return "float32";
    case ScalarType::Float64:
      return "float64";
  }
  return "?";
}

std::optional<ScalarType> parseScalarName(std::string_view s) {
  struct Name {
    std::string_view name;
    ScalarType type;
  };
  static constexpr Name names[] = {
      {"uint8", ScalarType::UInt8},     {"uchar", ScalarType::UInt8},
      {"int8", ScalarType::Int8},       {"char", ScalarType::Int8},
      {"uint16", ScalarType::UInt16},   {"ushort", ScalarType::UInt16},
      {"int16", ScalarType::Int16},     {"short", ScalarType::Int16},
      {"uint32", ScalarType::UInt32},   {"uint", ScalarType::UInt32},
      {"int32", ScalarType::Int32},     {"int", ScalarType::Int32},
      {"float32", ScalarType::Float32}, {"float", ScalarType::Float32},
      {"float64", ScalarType::Float64}, {"double", ScalarType::Float64},
  };
  for (const auto& n : names)
    if (n.name == s) return n.type;
  return std::nullopt;
}

bool isFloating(ScalarType t) {
  return t == ScalarType::Float32 || t == ScalarType::Float64;
}

const char* centeringName(Centering c) {
  return c == Centering::Nodal ? "nodal" : "zonal";
}

Vec3i VolumeInfo::cells() const {
  Vec3i c;
  for (int a = 0; a < 3; ++a)
    c[a] = centering == Centering::Nodal ? std::max<int64_t>(dims[a] - 1, 1) : dims[a];
  return c;
}

Box3d VolumeInfo::domain() const {
  Box3d b;
  Vec3i c = cells();
  for (int a = 0; a < 3; ++a) {
    double lo = origin[a];
    if (centering == Centering::Nodal && dims[a] == 1) lo -= 0.5 * spacing[a];
    b.lo[a] = lo;
    b.hi[a] = lo + double(c[a]) * spacing[a];
  }
  return b;
}

double VolumeInfo::minSpacing() const {
  return std::min({spacing.x, spacing.y, spacing.z});
}

Box3i storedBox(const VolumeInfo& info, const Box3i& owned, int ghost) {
  // Samples in owned cells [c0, c1) interpolate values c0..c1 (nodal) or c0-1..c1 (zonal, between
  // cell centres); gradients by central differences one spacing away need one more layer. But a
  // sample belongs to the brick by its ray parameter t (in double), while the kernel finds its
  // value-index position in float: a sample just inside the upper face may land just past it.
  // Zonal positions keep half a cell from the stored values' ends; nodal ones reach c1 itself, so
  // a nodal brick holds one more value above, or such a sample (about 1 in 10^5 face crossings)
  // would read a clamped cell and the picture would depend on g. So [c0 - g, c1 + g] nodal and
  // [c0 - g, c1 + g - 1] zonal, g >= 1: both hold every position within half a cell of the box.
  const int g = ghost < 1 ? 1 : ghost;
  const int above = info.centering == Centering::Nodal ? g : g - 1;
  Box3i s;
  for (int a = 0; a < 3; ++a) {
    s.lo[a] = std::clamp<int64_t>(owned.lo[a] - g, 0, info.dims[a] - 1);
    s.hi[a] = std::clamp<int64_t>(owned.hi[a] + above, 0, info.dims[a] - 1) + 1;
  }
  return s;
}

Box3d cellsToWorld(const VolumeInfo& info, const Box3i& cells) {
  Box3d d = info.domain(), w;
  for (int a = 0; a < 3; ++a) {
    w.lo[a] = d.lo[a] + double(cells.lo[a]) * info.spacing[a];
    w.hi[a] = d.lo[a] + double(cells.hi[a]) * info.spacing[a];
  }
  return w;
}

}  // namespace br

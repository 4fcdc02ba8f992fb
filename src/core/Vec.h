// Small fixed-size vector types shared by every stage.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>

namespace br {

// The one definition of pi (C++20 has std::numbers::pi; this keeps one spelling in the tree).
constexpr double kPi = 3.14159265358979323846;

struct Vec3 {
  double x = 0, y = 0, z = 0;
  double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};
inline Vec3 operator+(Vec3 a, Vec3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Vec3 operator-(Vec3 a, Vec3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Vec3 operator*(Vec3 a, double s) {
  return {a.x * s, a.y * s, a.z * s};
}
inline Vec3 operator*(double s, Vec3 a) {
  return a * s;
}
inline double dot(Vec3 a, Vec3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(Vec3 a) {
  return std::sqrt(dot(a, a));
}
inline Vec3 normalize(Vec3 a) {
  double l = length(a);
  return l > 0 ? a * (1.0 / l) : a;
}

struct Vec3i {
  int64_t x = 0, y = 0, z = 0;
  int64_t& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  int64_t operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  int64_t product() const { return x * y * z; }
  friend bool operator==(const Vec3i&, const Vec3i&) = default;
};

// Half-open integer box [lo, hi) in index space.
struct Box3i {
  Vec3i lo, hi;
  Vec3i size() const { return {hi.x - lo.x, hi.y - lo.y, hi.z - lo.z}; }
  int64_t count() const { return empty() ? 0 : size().product(); }
  bool empty() const { return hi.x <= lo.x || hi.y <= lo.y || hi.z <= lo.z; }
  bool contains(const Box3i& b) const {
    for (int a = 0; a < 3; ++a)
      if (b.lo[a] < lo[a] || b.hi[a] > hi[a]) return false;
    return true;
  }
  friend bool operator==(const Box3i&, const Box3i&) = default;
};

// Axis-aligned box in world coordinates.
struct Box3d {
  Vec3 lo, hi;
};

}  // namespace br

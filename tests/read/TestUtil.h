// Helpers for the read-stage tests: a temporary folder, files written byte by byte, whole and
// sub-box reads, and the check that an error is of the right type with a one-line message.
#pragma once
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/Error.h"
#include "read/VolumeSource.h"

namespace br::test {

// A fresh folder under the system temp dir, removed with everything in it at the end.
class TempDir {
 public:
  TempDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "brickray-read-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline void writeBytes(const std::string& path, const void* data, size_t bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(static_cast<const char*>(data), std::streamsize(bytes));
  if (!out) throw std::runtime_error("cannot write " + path);
}
inline void writeText(const std::string& path, const std::string& text) {
  writeBytes(path, text.data(), text.size());
}
template <typename T>
void writeValues(const std::string& path, const std::vector<T>& v) {
  writeBytes(path, v.data(), v.size() * sizeof(T));
}

// Test data whose every value differs from its neighbours: value(i,j,k) = a + i + 7j + 53k.
template <typename T>
std::vector<T> ramp(const Vec3i& d, double a = 1.0) {
  std::vector<T> v;
  for (int64_t k = 0; k < d.z; ++k)
    for (int64_t j = 0; j < d.y; ++j)
      for (int64_t i = 0; i < d.x; ++i)
        v.push_back(T(a + double(i) + 7.0 * double(j) + 53.0 * double(k)));
  return v;
}

template <typename T>
std::vector<T> readAll(VolumeSource& s) {
  std::vector<T> v(size_t(s.info().dims.product()));
  s.read(Box3i{{0, 0, 0}, s.info().dims}, v.data());
  return v;
}
template <typename T>
std::vector<T> readPart(VolumeSource& s, const Box3i& b) {
  std::vector<T> v(size_t(b.count()));
  s.read(b, v.data());
  return v;
}
// The values of box b cut from a whole x-fastest volume of dims d.
template <typename T>
std::vector<T> cut(const std::vector<T>& whole, const Vec3i& d, const Box3i& b) {
  std::vector<T> v;
  for (int64_t k = b.lo.z; k < b.hi.z; ++k)
    for (int64_t j = b.lo.y; j < b.hi.y; ++j)
      for (int64_t i = b.lo.x; i < b.hi.x; ++i) v.push_back(whole[size_t((k * d.y + j) * d.x + i)]);
  return v;
}

// Boxes that cover the awkward cases: single values, single rows, interior, partial x with
// full y, full x with partial y, whole slices, and the far corner.
inline std::vector<Box3i> awkwardBoxes(const Vec3i& d) {
  return {
      {{0, 0, 0}, {1, 1, 1}},
      {{d.x - 1, d.y - 1, d.z - 1}, d},
      {{1, 1, 1}, {d.x - 1, d.y - 1, d.z - 1}},
      {{0, 2, 1}, {d.x, d.y - 1, d.z}},
      {{1, 0, 0}, {d.x - 2, d.y, 2}},
      {{0, 0, 1}, {d.x, d.y, d.z - 1}},
      {{2, 1, 0}, {3, d.y, d.z}},
  };
}

// Passes when f throws exactly an E (or subclass) whose message is one line, ends with a
// full stop and contains every needle.
template <typename E, typename F>
::testing::AssertionResult throwsWith(F&& f, const std::vector<std::string>& needles) {
  try {
    f();
  } catch (const E& e) {
    std::string m = e.what();
    if (m.find('\n') != std::string::npos)
      return ::testing::AssertionFailure() << "message has several lines: " << m;
    if (m.empty() || m.back() != '.')
      return ::testing::AssertionFailure() << "message is not one sentence: " << m;
    for (const auto& n : needles)
      if (m.find(n) == std::string::npos)
        return ::testing::AssertionFailure() << "message lacks '" << n << "': " << m;
    return ::testing::AssertionSuccess() << m;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw the wrong type: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

}  // namespace br::test

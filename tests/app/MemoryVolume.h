// A volume made in memory by a function of the value index, for analytic tests.
#pragma once
#include <cstring>
#include <functional>
#include <vector>

#include "read/VolumeSource.h"

namespace br::test {

class MemoryVolume : public VolumeSource {
 public:
  MemoryVolume(VolumeInfo info, std::function<double(int64_t, int64_t, int64_t)> f)
      : info_(std::move(info)), f_(std::move(f)) {}
  const VolumeInfo& info() const override { return info_; }
  void read(const Box3i& box, void* dst) override {
    size_t sz = scalarSize(info_.type);
    auto* out = static_cast<unsigned char*>(dst);
    for (int64_t z = box.lo.z; z < box.hi.z; ++z)
      for (int64_t y = box.lo.y; y < box.hi.y; ++y)
        for (int64_t x = box.lo.x; x < box.hi.x; ++x, out += sz) store(f_(x, y, z), out);
  }

 private:
  void store(double v, unsigned char* p) const {
    switch (info_.type) {
      case ScalarType::UInt8: {
        uint8_t t = uint8_t(v);
        std::memcpy(p, &t, 1);
        break;
      }
      case ScalarType::Int8: {
        int8_t t = int8_t(v);
        std::memcpy(p, &t, 1);
        break;
      }
      case ScalarType::UInt16: {
        uint16_t t = uint16_t(v);
        std::memcpy(p, &t, 2);
        break;
      }
      case ScalarType::Int16: {
        int16_t t = int16_t(v);
        std::memcpy(p, &t, 2);
        break;
      }
      case ScalarType::UInt32: {
        uint32_t t = uint32_t(v);
        std::memcpy(p, &t, 4);
        break;
      }
      case ScalarType::Int32: {
        int32_t t = int32_t(v);
        std::memcpy(p, &t, 4);
        break;
      }
      case ScalarType::Float32: {
        float t = float(v);
        std::memcpy(p, &t, 4);
        break;
      }
      case ScalarType::Float64:
        std::memcpy(p, &v, 8);
        break;
    }
  }
  VolumeInfo info_;
  std::function<double(int64_t, int64_t, int64_t)> f_;
};

}  // namespace br::test

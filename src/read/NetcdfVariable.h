// One variable of a netCDF file as brickray reads it: where its values are empty (Mask), how
// each axis maps onto the lattice (Axis: reversed, pointing down, resampled), the Plan that
// holds them, and the source that reads boxes of it. NetcdfReader.cpp makes the Plan from the
// file's header; NetcdfVariable.cpp reads values by it.
#pragma once
#include <netcdf.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "read/VolumeSource.h"

namespace br {

// netCDF-C and the HDF5 library under it are not thread-safe, so every call into them holds
// this lock: sources of different files may be opened and read from different threads.
std::mutex& netcdfMutex();

bool isNumeric(nc_type t);

// The numeric values of attribute `name` of variable `var`; nullopt when it is absent, empty or
// not numeric (a text missing_value cannot be compared with numbers).
struct Attribute {
  nc_type type = NC_NAT;
  std::vector<double> values;
};
std::optional<Attribute> numericAttribute(int ncid, int var, const char* name);

// Values equal to a fill value, or outside [lo, hi], are empty: they become NaN.
struct Mask {
  std::vector<double> fills;  // in the domain of the stored values, so comparisons are exact
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool on() const { return !fills.empty() || lo > -HUGE_VAL || hi < HUGE_VAL; }
  bool empty(double v) const {
    for (double f : fills)
      if (v == f) return true;
    return v < lo || v > hi;
  }
};

// _FillValue and missing_value (compared with the stored values, before scaling) and
// valid_min / valid_max / valid_range of variable `var`, as the netCDF Users Guide defines them.
Mask readMask(int ncid, int var, nc_type varType, ScalarType stored, bool unsignedInts);

// One spatial axis of the variable in brickray order (x is the file's last dimension).
struct Axis {
  int64_t n = 1;          // source points (the dimension's length)
  int64_t points = 1;     // lattice points: n, or more where the axis is resampled
  bool reversed = false;  // the world coordinates decrease: brickray index i is file index n-1-i
  bool down = false;      // CF positive = "down": world coordinate = -(file coordinate)
  // Non-uniform coordinates: lattice point j lies between source points below[j] and
  // below[j] + 1 (brickray order) with weight[j] on the upper one.
  bool resampled = false;
  std::vector<int64_t> below;
  std::vector<double> weight;
  double origin = 0, spacing = 1;
  std::string note;  // what was done to the axis, for stderr and `info` ("" for nothing)
};

// Closes the file when open fails part-way, and when the source goes.
class NcFile {
 public:
  explicit NcFile(int id) : id_(id) {}
  ~NcFile() {
    if (id_ >= 0) nc_close(id_);
  }
  NcFile(const NcFile&) = delete;
  NcFile& operator=(const NcFile&) = delete;
  int id() const { return id_; }

 private:
  int id_;
};

struct Plan {
  std::string path, format;
  int var = -1;
  std::string varName;
  bool hasTime = false;  // 4-D: the first dimension is time
  ScalarType stored = ScalarType::Float32;
  Axis axes[3];
  Mask mask;
  std::vector<double> time;
  std::array<std::string, 3> units;  // of each axis' coordinate variable, "" for none
};

// The source that reads boxes of plan's variable from the open file.
std::unique_ptr<VolumeSource> makeNetcdfSource(std::unique_ptr<NcFile> file, Plan plan,
                                               const VolumeInfo& info);

// Why a classic-format file (CDF-1/2/5) is too short for its variables, or "" when it holds them
// all: netCDF reads values past the end of a cut file as zeros.
std::string classicShortfall(const std::string& path, int64_t numrecs);

}  // namespace br

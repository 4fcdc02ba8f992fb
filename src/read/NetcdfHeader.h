// A netCDF file's header as the reader sees it: its dimensions, variables, attributes and
// filters (NetcdfHeader.cpp), and the lattice each axis maps onto from its coordinate variable
// (NetcdfAxes.cpp). Every refusal is one sentence naming the file.
#pragma once
#include <netcdf.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "read/NetcdfVariable.h"

namespace br {

// One variable of the root group, as the --var choice sees it.
struct Variable {
  int id = -1;
  std::string name;
  nc_type type = NC_NAT;
  std::vector<int> dims;  // slowest first
};

// The lattice a non-uniform axis is resampled onto: first..last at its finest step (or a little
// finer, so that the span is a whole number of steps), so that no two input levels fall on one
// point; and where a step of 1/2, 1/3 ... 1/8 of that puts every level exactly on a lattice
// point (depths 0, 10, 20, 30, 50, 75, ... m: 5 m), that step, so each level keeps its value.
struct Lattice {
  int64_t points;
  double spacing;
  bool exact;  // every input coordinate is a lattice point
};
std::optional<Lattice> finestLattice(const std::vector<double>& c, int64_t maxPoints);

class NetcdfHeader {
 public:
  NetcdfHeader(const std::string& path, int ncid) : path_(path), ncid_(ncid) {}

  [[noreturn]] void fail(const std::string& why) const;
  void check(int status, const std::string& what) const;
  std::string dimName(int dim) const;
  int64_t dimLength(int dim) const;
  std::string dimsText(const Variable& v) const;
  std::vector<Variable> variables() const;
  bool isTime(int dim) const;
  bool hasVolumeShape(const Variable& v) const;
  // The values of the coordinate variable of dimension `dim` (a 1-D numeric variable of the
  // same name along it), unpacked with its scale_factor / add_offset; empty when there is none.
  // isFloat: they are stored as float, so they are only as uniform as float rounding allows.
  std::vector<double> coordinates(int dim, bool* isFloat = nullptr, int* varId = nullptr) const;
  // The units of dimension `dim`'s coordinate variable, "" when it has none.
  std::string coordinateUnits(int dim) const;
  // The text of attribute `name` of variable `var`, "" when it is absent or not text.
  std::string text(int var, const char* name) const;
  // Origin and spacing of one axis from its coordinates: negated where CF says positive is
  // down (so depth points down and the surface is on top), reversed when they decrease, and
  // resampled onto the finest step when they are not uniform.
  Axis axis(int dim) const;
  // Fills the lattice of a non-uniform axis (c: its increasing world coordinates).
  void resample(Axis& ax, const std::vector<double>& c, const std::string& name,
                const std::string& units) const;
  // A scalar attribute that must be one finite number when present.
  std::optional<double> number(int var, const char* name) const;
  bool isUnsigned(int var) const;
  int groupCount() const;
  // Refuses filters this library cannot undo, so the verdict comes at open, not at a read.
  bool compressed(const Variable& v) const;

 private:
  std::string path_;
  int ncid_;
};

}  // namespace br

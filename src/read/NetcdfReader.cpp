// NetCDF classic (CDF-1, CDF-2, CDF-5) and netCDF-4 files through the netCDF C library: one 3-D
// variable, or one time step of a 4-D variable whose first dimension is time, read box by box
// with nc_get_vara (a hyperslab of the box, one layer more where values are resampled). NetCDF
// dimensions are C order, so brickray's x is the last one. Fill values become NaN, decreasing
// coordinates are reversed and non-uniform ones resampled onto a uniform lattice, because bricks
// are uniform axis-aligned grids (see docs/formats.md).
#include <netcdf.h>
#include <netcdf_filter.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <type_traits>
#include <vector>

#include "core/Error.h"
#include "read/ByteFile.h"
#include "read/Parse.h"
#include "read/Readers.h"

namespace br {

namespace {

// netCDF-C and the HDF5 library under it are not thread-safe, so every call into them holds
// this lock: sources of different files may be opened and read from different threads.
std::mutex& netcdfMutex() {
  static std::mutex m;
  return m;
}

constexpr const char* kTypeList = "byte, ubyte, short, ushort, int, uint, float or double";

std::string ncTypeName(nc_type t) {
  static const char* names[] = {"",      "byte",   "char", "short", "int",    "float", "double",
                                "ubyte", "ushort", "uint", "int64", "uint64", "string"};
  return t >= 1 && t <= NC_STRING ? names[t] : "a user-defined type";
}

bool isNumeric(nc_type t) {
  return t != NC_CHAR && t >= NC_BYTE && t <= NC_UINT64;
}

// The scalar type values of netCDF type t are stored as (_Unsigned = "true" marks the integer
// types of the classic formats as unsigned).
std::optional<ScalarType> storageType(nc_type t, bool isUnsigned) {
  using S = ScalarType;
  if (t == NC_BYTE) return isUnsigned ? S::UInt8 : S::Int8;
  if (t == NC_SHORT) return isUnsigned ? S::UInt16 : S::Int16;
  if (t == NC_INT) return isUnsigned ? S::UInt32 : S::Int32;
  if (t == NC_UBYTE) return S::UInt8;
  if (t == NC_USHORT) return S::UInt16;
  if (t == NC_UINT) return S::UInt32;
  if (t == NC_FLOAT) return S::Float32;
  if (t == NC_DOUBLE) return S::Float64;
  return std::nullopt;
}

// One variable of the root group, as the --var choice sees it.
struct Variable {
  int id = -1;
  std::string name;
  nc_type type = NC_NAT;
  std::vector<int> dims;  // slowest first
};

// The numeric values of attribute `name` of variable `var`; nullopt when it is absent, empty or
// not numeric (a text missing_value cannot be compared with numbers).
struct Attribute {
  nc_type type = NC_NAT;
  std::vector<double> values;
};
std::optional<Attribute> numericAttribute(int ncid, int var, const char* name) {
  nc_type t = NC_NAT;
  size_t n = 0;
  if (nc_inq_att(ncid, var, name, &t, &n) != NC_NOERR || n == 0 || !isNumeric(t))
    return std::nullopt;
  Attribute a{t, std::vector<double>(n)};
  const int s = nc_get_att_double(ncid, var, name, a.values.data());
  if (s != NC_NOERR && s != NC_ERANGE) return std::nullopt;
  return a;
}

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

// The lattice a non-uniform axis is resampled onto: first..last at its finest step (or a little
// finer, so that the span is a whole number of steps), so that no two input levels fall on one
// point; and where a step of 1/2, 1/3 ... 1/8 of that puts every level exactly on a lattice
// point (depths 0, 10, 20, 30, 50, 75, ... m: 5 m), that step, so each level keeps its value.
struct Lattice {
  int64_t points;
  double spacing;
  bool exact;  // every input coordinate is a lattice point
};
std::optional<Lattice> finestLattice(const std::vector<double>& c, int64_t maxPoints) {
  const double first = c.front(), span = c.back() - first;
  double finest = span;
  for (size_t i = 1; i < c.size(); ++i) finest = std::min(finest, c[i] - c[i - 1]);
  const double steps = std::ceil(span / finest * (1 - 1e-9));
  std::optional<Lattice> coarse;
  for (int k = 1; k <= 8; ++k) {
    if (!(steps * k < double(maxPoints))) break;
    Lattice l{int64_t(steps) * k + 1, span / (steps * k), true};
    for (double v : c) {
      const double at = (v - first) / l.spacing;
      l.exact = l.exact && std::fabs(at - std::round(at)) < 1e-6;
    }
    if (l.exact) return l;
    if (!coarse) coarse = Lattice{l.points, l.spacing, false};
  }
  return coarse;
}

// The classic formats record no length of their own, and netCDF reads values past the end of a
// cut file as zeros, so the variables' offsets in the header are checked against the file size.
// netCDF has parsed the header already; this walks the same bytes (CDF-1/2/5 specification).
class ClassicHeader {
 public:
  explicit ClassicHeader(const std::string& path) : file_(path) {}

  // Why the file is too short for its variables, or "" when it holds them all.
  std::string shortfall(int64_t numrecs) {
    unsigned char magic[4] = {};
    file_.readUpTo(0, magic, 4);
    version_ = magic[3];
    if (std::memcmp(magic, "CDF", 3) != 0 || (version_ != 1 && version_ != 2 && version_ != 5))
      return "";  // netCDF read it, so it is a variant this walk does not know
    pos_ = 4;
    nonNeg();  // numrecs: netCDF's count is used, which also resolves streaming files
    std::vector<int64_t> dimLength(count(0x0A));
    for (int64_t& d : dimLength) {
      name();
      d = nonNeg();
    }
    attributes();
    struct Extent {
      std::string name;
      int64_t begin, bytes;  // bytes of one record (record variables) or of all values
      bool record;
    };
    std::vector<Extent> vars(count(0x0B));
    int64_t recSize = 0, recVars = 0;
    for (Extent& v : vars) {
      v.name = name();
      std::vector<int64_t> dims(count(0));
      for (int64_t& d : dims) d = nonNeg();
      attributes();
      std::optional<int64_t> bytes = typeSize(int(be(4)));
      nonNeg();  // vsize: recomputed below, as it saturates for variables over 4 GiB
      v.begin = int64_t(version_ == 1 ? be(4) : be(8));
      v.record = false;
      for (size_t i = 0; i < dims.size() && bytes; ++i) {
        if (dims[i] < 0 || dims[i] >= int64_t(dimLength.size())) return "";  // netCDF's business
        if (i == 0 && dimLength[size_t(dims[i])] == 0)
          v.record = true;
        else
          bytes = checkedMul(*bytes, dimLength[size_t(dims[i])]);
      }
      if (!bytes) return "the size of its variable '" + printableText(v.name) + "' overflows";
      v.bytes = *bytes;
      if (v.record) {
        recSize += (v.bytes + 3) / 4 * 4;
        ++recVars;
      }
    }
    // One record variable is stored unpadded (netCDF's NC_begins).
    for (const Extent& v : vars)
      if (v.record && recVars == 1) recSize = v.bytes;
    for (const Extent& v : vars) {
      if (v.record && numrecs == 0) continue;  // its offset lies past the (empty) records
      const auto records = checkedMul(recSize, v.record ? numrecs - 1 : 0);
      if (!records || v.begin > INT64_MAX - *records - v.bytes)
        return "the size of its variable '" + printableText(v.name) + "' overflows";
      const int64_t end = v.begin + *records + v.bytes;
      if (end > file_.size())
        return "it has " + std::to_string(file_.size()) + " bytes, but its variable '" +
               printableText(v.name) + "' ends at byte " + std::to_string(end) +
               ", so the file is cut short";
    }
    return "";
  }

 private:
  uint64_t be(int bytes) {
    unsigned char b[8];
    if (bytes > file_.size() - pos_) damaged();
    file_.readAt(pos_, b, bytes);
    pos_ += bytes;
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = v << 8 | b[i];
    return v;
  }
  int64_t nonNeg() {
    const uint64_t v = be(version_ == 5 ? 8 : 4);
    return v > uint64_t(INT64_MAX) ? INT64_MAX : int64_t(v);
  }
  [[noreturn]] void damaged() const {
    throw InputError("The netCDF file '" + printableText(file_.path()) +
                     "' cannot be used: its header is damaged or cut short.");
  }
  void skip(int64_t bytes) {
    if (bytes < 0 || bytes > file_.size() - pos_) damaged();
    pos_ += bytes;
  }
  // A list's tag and length (ABSENT: zero and zero); tag 0 means any (the dimension ids).
  int64_t count(uint32_t tag) {
    const uint64_t t = tag ? be(4) : tag;
    const int64_t n = nonNeg();
    if (n > file_.size() || (t != tag && n != 0)) damaged();
    return n;
  }
  std::string name() {
    const int64_t n = nonNeg();
    if (n > file_.size() - pos_) damaged();
    std::string s(size_t(n), '\0');
    file_.readAt(pos_, s.data(), n);
    skip((n + 3) / 4 * 4);
    return s;
  }
  void attributes() {
    for (int64_t i = 0, n = count(0x0C); i < n; ++i) {
      name();
      const auto size = typeSize(int(be(4)));
      const int64_t values = nonNeg();
      const auto bytes = size ? checkedMul(*size, values) : std::nullopt;
      skip(bytes ? (*bytes + 3) / 4 * 4 : -1);
    }
  }
  static std::optional<int64_t> typeSize(int t) {
    constexpr int64_t bytes[] = {0, 1, 1, 2, 4, 4, 8, 1, 2, 4, 8, 8};  // NC_BYTE = 1 .. NC_UINT64
    if (t < NC_BYTE || t > NC_UINT64) return std::nullopt;
    return bytes[t];
  }

  PlainFile file_;
  int64_t pos_ = 0;
  int version_ = 1;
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

class NetcdfSource final : public VolumeSource {
 public:
  NetcdfSource(std::unique_ptr<NcFile> file, Plan plan, const VolumeInfo& info)
      : file_(std::move(file)), plan_(std::move(plan)), info_(info) {}
  ~NetcdfSource() override {
    std::lock_guard lock(netcdfMutex());
    file_.reset();
  }
  const VolumeInfo& info() const override { return info_; }
  std::string formatName() const override { return plan_.format; }
  std::vector<double> timeValues() const override { return plan_.time; }
  std::vector<std::string> notes() const override {
    std::vector<std::string> n;
    for (const Axis& ax : plan_.axes)
      if (!ax.note.empty()) n.push_back(ax.note);
    return n;
  }
  std::array<std::string, 3> axisUnits() const override { return plan_.units; }

  void read(const Box3i& box, void* dst) override {
    checkBoxInside(box, info_.dims, plan_.path);
    if (box.empty()) return;
    std::lock_guard lock(netcdfMutex());
    visitScalarType(plan_.stored, [&](auto zero) { readAs<decltype(zero)>(box, dst); });
  }

 private:
  // Stored type T, delivered as info_.type: T itself, or float / double with NaN where empty.
  template <typename T>
  void readAs(const Box3i& box, void* dst) {
    const int nd = plan_.hasTime ? 4 : 3;
    size_t start[4] = {size_t(info_.timeStep), 0, 0, 0}, count[4] = {1, 1, 1, 1};
    Box3i src;               // source points the box needs, brickray order
    bool noGeometry = true;  // neither reversed nor resampled
    for (int a = 0; a < 3; ++a) {
      const Axis& ax = plan_.axes[a];
      src.lo[a] = ax.resampled ? ax.below[size_t(box.lo[a])] : box.lo[a];
      src.hi[a] = ax.resampled ? std::min(ax.n, ax.below[size_t(box.hi[a] - 1)] + 2) : box.hi[a];
      start[nd - 1 - a] = size_t(ax.reversed ? ax.n - src.hi[a] : src.lo[a]);
      count[nd - 1 - a] = size_t(src.hi[a] - src.lo[a]);
      noGeometry = noGeometry && !ax.reversed && !ax.resampled;
    }
    const bool direct = noGeometry && !plan_.mask.on();
    if (direct) return get(start, count, dst);
    if (noGeometry && info_.type == plan_.stored) {  // a float variable with empty values
      get(start, count, dst);
      if constexpr (std::is_floating_point_v<T>) {
        T* v = static_cast<T*>(dst);
        for (int64_t i = 0, n = box.count(); i < n; ++i)
          if (plan_.mask.empty(double(v[i]))) v[i] = std::numeric_limits<T>::quiet_NaN();
      }
      return;
    }
    std::vector<T> raw(size_t(src.count()));
    get(start, count, raw.data());
    switch (info_.type) {
      case ScalarType::Float32:
        return deliver<T, float>(raw, src, box, dst);
      case ScalarType::Float64:
        return deliver<T, double>(raw, src, box, dst);
      default:
        return deliver<T, T>(raw, src, box, dst);
    }
  }

  // Copies the box out of raw (the source block src in file order), reversing axes, resampling
  // (linear along each resampled axis, so trilinear at most) and masking as the plan says.
  template <typename T, typename O>
  void deliver(const std::vector<T>& raw, const Box3i& src, const Box3i& box, void* dst) const {
    // Per axis and box index: block index of the lower and upper source point, upper weight.
    struct Taps {
      std::vector<int64_t> q0, q1;
      std::vector<double> w;
    } taps[3];
    for (int a = 0; a < 3; ++a) {
      const Axis& ax = plan_.axes[a];
      auto blockIndex = [&](int64_t s) { return ax.reversed ? src.hi[a] - 1 - s : s - src.lo[a]; };
      for (int64_t b = box.lo[a]; b < box.hi[a]; ++b) {
        const int64_t s = ax.resampled ? ax.below[size_t(b)] : b;
        const double w = ax.resampled ? ax.weight[size_t(b)] : 0.0;
        taps[a].q0.push_back(blockIndex(s));
        taps[a].q1.push_back(w > 0 ? blockIndex(s + 1) : blockIndex(s));
        taps[a].w.push_back(w);
      }
    }
    const Vec3i size = src.size();
    auto value = [&](int64_t x, int64_t y, int64_t z) {
      const double v = double(raw[size_t((z * size.y + y) * size.x + x)]);
      return plan_.mask.empty(v) ? std::numeric_limits<double>::quiet_NaN() : v;
    };
    O* out = static_cast<O*>(dst);
    const Vec3i n = box.size();
    for (int64_t k = 0; k < n.z; ++k)
      for (int64_t j = 0; j < n.y; ++j)
        for (int64_t i = 0; i < n.x; ++i) {
          const double wx = taps[0].w[size_t(i)], wy = taps[1].w[size_t(j)],
                       wz = taps[2].w[size_t(k)];
          double v = 0;
          // Taps of weight 0 are skipped, so an empty neighbour that does not contribute
          // leaves the value alone, and values that are not resampled are copied exactly.
          for (int dz = 0; dz < (wz > 0 ? 2 : 1); ++dz)
            for (int dy = 0; dy < (wy > 0 ? 2 : 1); ++dy)
              for (int dx = 0; dx < (wx > 0 ? 2 : 1); ++dx)
                v += (dz ? wz : 1 - wz) * (dy ? wy : 1 - wy) * (dx ? wx : 1 - wx) *
                     value(dx ? taps[0].q1[size_t(i)] : taps[0].q0[size_t(i)],
                           dy ? taps[1].q1[size_t(j)] : taps[1].q0[size_t(j)],
                           dz ? taps[2].q1[size_t(k)] : taps[2].q0[size_t(k)]);
          *out++ = O(v);
        }
  }

  void get(const size_t* start, const size_t* count, void* dst) {
    const int s = nc_get_vara(file_->id(), plan_.var, start, count, dst);
    if (s != NC_NOERR)
      throw InputError("The netCDF file '" + printableText(plan_.path) +
                       "' cannot be read: netCDF " + "fails on the values of its variable '" +
                       printableText(plan_.varName) + "' (" + nc_strerror(s) +
                       "), so it is damaged or cut short.");
  }

  std::unique_ptr<NcFile> file_;
  Plan plan_;
  VolumeInfo info_;
};

class Opener {
 public:
  Opener(const std::string& path, int ncid) : path_(path), ncid_(ncid) {}

  [[noreturn]] void fail(const std::string& why) const {
    throw InputError("The netCDF file '" + printableText(path_) + "' cannot be used: " + why + ".");
  }
  void check(int status, const std::string& what) const {
    if (status != NC_NOERR) fail(what + " cannot be read (" + nc_strerror(status) + ")");
  }

  std::string dimName(int dim) const {
    char name[NC_MAX_NAME + 1] = {};
    check(nc_inq_dimname(ncid_, dim, name), "a dimension's name");
    return name;
  }
  int64_t dimLength(int dim) const {
    size_t n = 0;
    check(nc_inq_dimlen(ncid_, dim, &n), "the length of dimension '" + dimName(dim) + "'");
    return n > size_t(INT64_MAX) ? INT64_MAX : int64_t(n);
  }
  std::string dimsText(const Variable& v) const {
    std::string s;
    for (int d : v.dims) s += (s.empty() ? "" : ", ") + printableText(dimName(d));
    return std::to_string(v.dims.size()) + (v.dims.size() == 1 ? " dimension" : " dimensions") +
           (s.empty() ? "" : " (" + s + ")");
  }

  std::vector<Variable> variables() const {
    int n = 0;
    check(nc_inq_nvars(ncid_, &n), "the list of variables");
    std::vector<Variable> vars;
    for (int id = 0; id < n; ++id) {
      char name[NC_MAX_NAME + 1] = {};
      int nd = 0;
      Variable v;
      v.id = id;
      check(nc_inq_varndims(ncid_, id, &nd), "a variable");
      v.dims.resize(size_t(nd));
      check(nc_inq_var(ncid_, id, name, &v.type, nullptr, v.dims.data(), nullptr), "a variable");
      v.name = name;
      vars.push_back(v);
    }
    return vars;
  }

  bool isTime(int dim) const {
    int n = 0;
    check(nc_inq_unlimdims(ncid_, &n, nullptr), "the unlimited dimensions");
    std::vector<int> unlimited(static_cast<size_t>(n));
    check(nc_inq_unlimdims(ncid_, &n, unlimited.data()), "the unlimited dimensions");
    const std::string name = dimName(dim);
    return name == "time" || name == "t" || name == "Time" ||
           std::find(unlimited.begin(), unlimited.end(), dim) != unlimited.end();
  }
  bool hasVolumeShape(const Variable& v) const {
    return v.dims.size() == 3 || (v.dims.size() == 4 && isTime(v.dims[0]));
  }

  // The values of the coordinate variable of dimension `dim` (a 1-D numeric variable of the
  // same name along it), unpacked with its scale_factor / add_offset; empty when there is none.
  // isFloat: they are stored as float, so they are only as uniform as float rounding allows.
  std::vector<double> coordinates(int dim, bool* isFloat = nullptr, int* varId = nullptr) const {
    const std::string name = dimName(dim);
    int id = -1, nd = 0, along = -1;
    nc_type type = NC_NAT;
    if (nc_inq_varid(ncid_, name.c_str(), &id) != NC_NOERR) return {};
    if (varId) *varId = id;
    check(nc_inq_varndims(ncid_, id, &nd), "the coordinate variable '" + printableText(name) + "'");
    if (nd != 1) return {};
    check(nc_inq_var(ncid_, id, nullptr, &type, nullptr, &along, nullptr),
          "the coordinate variable '" + printableText(name) + "'");
    if (along != dim || !isNumeric(type)) return {};
    if (isFloat) *isFloat = type == NC_FLOAT;
    std::vector<double> c(size_t(dimLength(dim)));
    const int s = nc_get_var_double(ncid_, id, c.data());
    if (s != NC_ERANGE) check(s, "the coordinate variable '" + printableText(name) + "'");
    const auto scale = numericAttribute(ncid_, id, "scale_factor");
    const auto offset = numericAttribute(ncid_, id, "add_offset");
    for (double& v : c) v = v * (scale ? scale->values[0] : 1.0) + (offset ? offset->values[0] : 0);
    return c;
  }

  // The units of dimension `dim`'s coordinate variable, "" when it has none.
  std::string coordinateUnits(int dim) const {
    int var = -1;
    return coordinates(dim, nullptr, &var).empty() ? "" : text(var, "units");
  }

  // The text of attribute `name` of variable `var`, "" when it is absent or not text.
  std::string text(int var, const char* name) const {
    nc_type t = NC_NAT;
    size_t n = 0;
    if (nc_inq_att(ncid_, var, name, &t, &n) != NC_NOERR || t != NC_CHAR || n > 4096) return "";
    std::string s(n, '\0');
    check(nc_get_att_text(ncid_, var, name, s.data()), std::string("the attribute ") + name);
    return trim(s.c_str());
  }

  // Origin and spacing of one axis from its coordinates: negated where CF says positive is
  // down (so depth points down and the surface is on top), reversed when they decrease, and
  // resampled onto the finest step when they are not uniform.
  Axis axis(int dim) const {
    Axis ax;
    ax.n = ax.points = dimLength(dim);
    if (ax.n < 1) fail("its dimension '" + printableText(dimName(dim)) + "' has length 0");
    bool isFloat = false;
    int var = -1;
    std::vector<double> c = coordinates(dim, &isFloat, &var);
    if (c.empty()) return ax;
    const std::string name = printableText(dimName(dim));
    for (double v : c)
      if (!std::isfinite(v))
        fail("its coordinate variable '" + name + "' holds a value that is not finite");
    if (upperCase(text(var, "positive")) == "DOWN") {
      ax.down = true;
      for (double& v : c) v = -v;
      ax.note = "'" + name + "' has positive = \"down\": world coordinate = -" + name +
                ", so it points down";
    }
    ax.origin = c[0];
    if (ax.n == 1) return ax;
    ax.reversed = c[1] < c[0];
    for (size_t i = 1; i < c.size(); ++i)
      if (ax.reversed ? !(c[i] < c[i - 1]) : !(c[i] > c[i - 1]))
        fail("its coordinate variable '" + name + "' is not monotonic (" + name + "[" +
             std::to_string(i - 1) + "] = " + numberText(c[i - 1]) + ", " + name + "[" +
             std::to_string(i) + "] = " + numberText(c[i]) +
             "), but brickray reads grids whose coordinates increase or decrease along each axis");
    if (ax.reversed) std::reverse(c.begin(), c.end());
    const double first = c.front(), last = c.back();
    ax.origin = first;
    ax.spacing = (last - first) / double(ax.n - 1);
    // Uniform within 1e-5 of a step, plus the rounding of coordinates stored as float.
    const double tolerance =
        1e-5 * ax.spacing +
        (isFloat ? 4 * 0x1p-24 * std::max(std::fabs(first), std::fabs(last)) : 0.0);
    bool uniform = true;
    for (size_t i = 1; i < c.size(); ++i)
      uniform = uniform && std::fabs(c[i] - c[i - 1] - ax.spacing) <= tolerance;
    if (uniform) return ax;
    resample(ax, c, name, text(var, "units"));
    return ax;
  }

  // Fills the lattice of a non-uniform axis (c: its increasing world coordinates).
  void resample(Axis& ax, const std::vector<double>& c, const std::string& name,
                const std::string& units) const {
    constexpr int64_t kMaxPoints = int64_t(1) << 24;
    const auto lattice = finestLattice(c, kMaxPoints);
    if (!lattice)
      fail("its coordinate variable '" + name + "' is so unevenly spaced that a uniform lattice " +
           "at its finest step would need more than " + std::to_string(kMaxPoints) + " points");
    ax.resampled = true;
    ax.points = lattice->points;
    ax.spacing = lattice->spacing;
    int64_t i = 0;
    for (int64_t j = 0; j < ax.points; ++j) {
      const double u = j == ax.points - 1 ? c.back() : c.front() + double(j) * ax.spacing;
      while (i + 2 < ax.n && c[size_t(i + 1)] <= u + 1e-9 * ax.spacing) ++i;
      double w = (u - c[size_t(i)]) / (c[size_t(i + 1)] - c[size_t(i)]);
      // A level on the lattice keeps its value exactly (no rounding towards its neighbour).
      if (lattice->exact) w = std::fabs(w) < 1e-6 ? 0 : std::fabs(1 - w) < 1e-6 ? 1 : w;
      ax.below.push_back(i);
      ax.weight.push_back(std::clamp(w, 0.0, 1.0));
    }
    const std::string unit = units.empty() ? "" : " " + printableText(units);
    ax.note = (ax.note.empty() ? "" : ax.note + "; ") + "'" + name + "': non-uniform axis (" +
              std::to_string(ax.n) + " levels) resampled to " + std::to_string(ax.points) +
              " uniform points at " + numberText(ax.spacing) + unit +
              (lattice->exact ? ", each level on a lattice point" : ", no two levels on one point");
  }

  // A scalar attribute that must be one finite number when present.
  std::optional<double> number(int var, const char* name) const {
    const auto a = numericAttribute(ncid_, var, name);
    if (!a) return std::nullopt;
    if (a->values.size() != 1 || !std::isfinite(a->values[0]))
      fail(std::string("its attribute ") + name + " must be one finite number");
    return a->values[0];
  }

  bool isUnsigned(int var) const {
    nc_type t = NC_NAT;
    size_t n = 0;
    if (nc_inq_att(ncid_, var, "_Unsigned", &t, &n) != NC_NOERR || t != NC_CHAR || n > 16)
      return false;
    char text[17] = {};
    check(nc_get_att_text(ncid_, var, "_Unsigned", text), "the attribute _Unsigned");
    return upperCase(trim(text)) == "TRUE";
  }

  // _FillValue and missing_value (compared with the stored values, before scaling) and
  // valid_min / valid_max / valid_range, as the netCDF Users Guide defines them.
  Mask mask(const Variable& v, ScalarType stored, bool unsignedInts) const {
    Mask m;
    // An attribute value in the variable's stored domain: a negative one of a signed type on an
    // _Unsigned variable means the same bits unsigned; a float variable's rounded to float.
    auto inStoredDomain = [&](double x, nc_type attType) {
      const int bits = attType == NC_BYTE    ? 8
                       : attType == NC_SHORT ? 16
                       : attType == NC_INT   ? 32
                                             : 0;
      if (unsignedInts && bits && x < 0) x += std::ldexp(1.0, bits);
      if (stored == ScalarType::Float32 && std::fabs(x) <= std::numeric_limits<float>::max())
        x = double(float(x));
      return x;
    };
    const auto fill = numericAttribute(ncid_, v.id, "_FillValue");
    for (const char* name : {"_FillValue", "missing_value"})
      if (const auto a = numericAttribute(ncid_, v.id, name))
        for (double x : a->values) m.fills.push_back(inStoredDomain(x, a->type));
    // Values never written hold netCDF's default fill; for floats it is no plausible value.
    if (!fill && stored == ScalarType::Float32) m.fills.push_back(double(NC_FILL_FLOAT));
    if (!fill && stored == ScalarType::Float64) m.fills.push_back(NC_FILL_DOUBLE);

    // A valid range of the type of scale_factor (when that differs from the variable's) is in
    // unpacked units (CF conventions): it is packed here to compare with stored values.
    const auto scale = numericAttribute(ncid_, v.id, "scale_factor");
    const auto offset = numericAttribute(ncid_, v.id, "add_offset");
    const nc_type packType = scale ? scale->type : offset ? offset->type : v.type;
    bool unpacked = false;
    auto bound = [&](double x, nc_type attType) {
      if (attType != v.type && attType == packType) {
        unpacked = true;
        x -= offset ? offset->values[0] : 0.0;
        return x / (scale && scale->values[0] != 0 ? scale->values[0] : 1.0);
      }
      return inStoredDomain(x, attType);
    };
    const auto range = numericAttribute(ncid_, v.id, "valid_range");
    const auto lo = numericAttribute(ncid_, v.id, "valid_min");
    const auto hi = numericAttribute(ncid_, v.id, "valid_max");
    if (range && range->values.size() == 2) {
      m.lo = bound(range->values[0], range->type);
      m.hi = bound(range->values[1], range->type);
    } else {
      if (lo) m.lo = bound(lo->values[0], lo->type);
      if (hi) m.hi = bound(hi->values[0], hi->type);
    }
    if (unpacked && scale && scale->values[0] < 0) std::swap(m.lo, m.hi);
    return m;
  }

  // Refuses filters this library cannot undo, so the verdict comes at open, not at a read.
  bool compressed(const Variable& v) const {
    const int var = v.id;
    size_t n = 0;
    if (nc_inq_var_filter_ids(ncid_, var, &n, nullptr) != NC_NOERR || n == 0) return false;
    std::vector<unsigned> ids(n);
    check(nc_inq_var_filter_ids(ncid_, var, &n, ids.data()), "the filters of a variable");
    for (unsigned id : ids)
      if (nc_inq_filter_avail(ncid_, id) != NC_NOERR)
        fail("the values of its variable '" + printableText(v.name) +
             "' pass through HDF5 filter " + std::to_string(id) +
             ", which this netCDF library cannot decode (no plugin for it)");
    int shuffle = 0, deflate = 0, level = 0;
    return nc_inq_var_deflate(ncid_, var, &shuffle, &deflate, &level) == NC_NOERR && deflate;
  }

 private:
  std::string path_;
  int ncid_;
};

std::string formatText(int format) {
  if (format == NC_FORMAT_CLASSIC) return "netcdf classic";
  if (format == NC_FORMAT_64BIT_OFFSET) return "netcdf 64-bit offset";
  if (format == NC_FORMAT_CDF5) return "netcdf cdf5";
  if (format == NC_FORMAT_NETCDF4) return "netcdf-4";
  if (format == NC_FORMAT_NETCDF4_CLASSIC) return "netcdf-4 classic model";
  return "netcdf";
}

}  // namespace

std::unique_ptr<VolumeSource> openNetcdf(const std::string& path, const OpenOptions& options) {
  { PlainFile exists(path); }  // a clear message for a missing file or a folder
  std::lock_guard lock(netcdfMutex());
  int ncid = -1;
  if (int s = nc_open(path.c_str(), NC_NOWRITE, &ncid); s != NC_NOERR) {
    const std::string why = s == NC_ENOTNC
                                ? "it is not a netCDF file (" + std::string(nc_strerror(s)) + ")"
                                : "netCDF cannot open it (" + std::string(nc_strerror(s)) +
                                      "), so it is damaged or cut short";
    throw InputError("The netCDF file '" + printableText(path) + "' cannot be used: " + why + ".");
  }
  auto file = std::make_unique<NcFile>(ncid);
  const Opener nc(path, ncid);
  int format = 0;
  nc.check(nc_inq_format(ncid, &format), "the format");
  const bool isNetcdf4 = format == NC_FORMAT_NETCDF4 || format == NC_FORMAT_NETCDF4_CLASSIC;
  if (!isNetcdf4) {  // netCDF reads a cut classic header or cut values without complaint
    int unlimited = -1;
    nc.check(nc_inq_unlimdim(ncid, &unlimited), "the unlimited dimension");
    const std::string why =
        ClassicHeader(path).shortfall(unlimited >= 0 ? nc.dimLength(unlimited) : 0);
    if (!why.empty()) nc.fail(why);
  }

  // The --var choices: 3-D variables, and 4-D ones with time first, of the types brickray reads.
  const std::vector<Variable> all = nc.variables();
  std::vector<const Variable*> choices;
  std::string choiceList, allList;
  for (const Variable& v : all) {
    allList += (allList.empty() ? "'" : ", '") + printableText(v.name) + "' (" +
               ncTypeName(v.type) + ", " + nc.dimsText(v) + ")";
    if (!nc.hasVolumeShape(v) || !storageType(v.type, false)) continue;
    choices.push_back(&v);
    choiceList += (choiceList.empty() ? "" : ", ") + printableText(v.name);
  }
  const std::string shape =
      "3 dimensions (z, y, x) or 4 whose first is time (the unlimited dimension, or one named "
      "time, t or Time)";
  const Variable* chosen = choices.empty() ? nullptr : choices.front();
  if (!options.variable.empty()) {
    auto it = std::find_if(all.begin(), all.end(),
                           [&](const Variable& v) { return v.name == options.variable; });
    if (it == all.end() && !choices.empty())
      throw UsageError("'" + printableText(path) + "' has no variable '" +
                       printableText(options.variable) + "'; it has " + choiceList + ".");
    if (it != all.end() && !nc.hasVolumeShape(*it))
      throw UsageError("The netCDF variable '" + printableText(it->name) + "' of '" +
                       printableText(path) + "' has " + nc.dimsText(*it) +
                       ", but brickray reads variables of " + shape +
                       (choices.empty() ? "" : "; choose one of " + choiceList) + ".");
    if (it != all.end() && !storageType(it->type, false))
      nc.fail("its variable '" + printableText(it->name) + "' holds " + ncTypeName(it->type) +
              " values, but brickray reads " + kTypeList +
              (choices.empty() ? "" : "; choose one of " + choiceList));
    chosen = it == all.end() ? nullptr : &*it;
  }
  if (!chosen) {
    int groups = 0;
    nc.check(nc_inq_grps(ncid, &groups, nullptr), "the list of groups");
    nc.fail((all.empty() ? "it has no variables"
                         : "it has no variable of " + shape + " of type " + kTypeList +
                               "; its variables are " + allList) +
            (groups > 0 ? " (brickray reads the variables of the root group, not those in its " +
                              std::to_string(groups) + (groups == 1 ? " group)" : " groups)")
                        : ""));
  }

  Plan plan;
  plan.path = path;
  plan.var = chosen->id;
  plan.varName = chosen->name;
  plan.hasTime = chosen->dims.size() == 4;
  const bool unsignedInts = nc.isUnsigned(chosen->id);
  plan.stored = *storageType(chosen->type, unsignedInts);
  VolumeInfo info;
  info.variable = chosen->name;
  for (const Variable* v : choices) info.variables.push_back(v->name);
  if (plan.hasTime) {
    const int timeDim = chosen->dims[0];
    const int64_t steps = nc.dimLength(timeDim);
    if (steps < 1 || steps > INT32_MAX)
      nc.fail("its time dimension '" + printableText(nc.dimName(timeDim)) + "' has " +
              std::to_string(steps) + " steps");
    info.timeSteps = int(steps);
    plan.time = nc.coordinates(timeDim);
  }
  checkOptions(info, options, path);
  info.timeStep = options.timeStep;

  const size_t nd = chosen->dims.size();
  for (int a = 0; a < 3; ++a) info.dims[a] = nc.dimLength(chosen->dims[nd - 1 - size_t(a)]);
  if (info.dims.x > 0 && info.dims.y > 0 && info.dims.z > 0 && !checkedBytes(info.dims, 8))
    nc.fail("its dimensions are too large for a 64-bit byte count");
  for (int a = 0; a < 3; ++a) {
    const int dim = chosen->dims[nd - 1 - size_t(a)];
    plan.axes[a] = nc.axis(dim);
    info.dims[a] = plan.axes[a].points;
    info.origin[a] = plan.axes[a].origin;
    info.spacing[a] = plan.axes[a].spacing;
    plan.units[size_t(a)] = nc.coordinateUnits(dim);
  }
  if (!checkedBytes(info.dims, 8))
    nc.fail("its resampled dimensions " + dimsText(info.dims) +
            " are too large for a 64-bit byte count");
  info.centering = Centering::Nodal;
  info.valueScale = nc.number(chosen->id, "scale_factor").value_or(1.0);
  info.valueOffset = nc.number(chosen->id, "add_offset").value_or(0.0);
  plan.mask = nc.mask(*chosen, plan.stored, unsignedInts);
  bool resampled = false;
  for (const Axis& ax : plan.axes) resampled = resampled || ax.resampled;
  // Empty values need NaN and resampled ones fractions, so both are delivered as floats.
  info.type = plan.stored;
  if ((plan.mask.on() || resampled) && plan.stored != ScalarType::Float64)
    info.type = ScalarType::Float32;

  plan.format = formatText(format);
  if (isNetcdf4 && nc.compressed(*chosen)) plan.format += " (deflate)";
  return std::make_unique<NetcdfSource>(std::move(file), std::move(plan), info);
}

}  // namespace br

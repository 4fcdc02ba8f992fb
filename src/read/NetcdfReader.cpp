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
#include "read/NetcdfVariable.h"
#include "read/Readers.h"

namespace br {

namespace {

constexpr const char* kTypeList = "byte, ubyte, short, ushort, int, uint, float or double";

std::string ncTypeName(nc_type t) {
  static const char* names[] = {"",      "byte",   "char", "short", "int",    "float", "double",
                                "ubyte", "ushort", "uint", "int64", "uint64", "string"};
  return t >= 1 && t <= NC_STRING ? names[t] : "a user-defined type";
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
    std::string note = "'" + name + "': non-uniform axis (" + std::to_string(ax.n) +
                       " levels) resampled to " + std::to_string(ax.points) +
                       " uniform points at " + numberText(ax.spacing);
    if (!units.empty()) note += " " + printableText(units);
    note += lattice->exact ? ", each level on a lattice point" : ", no two levels on one point";
    ax.note += (ax.note.empty() ? "" : "; ") + note;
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

  int groupCount() const {
    int groups = 0;
    check(nc_inq_grps(ncid_, &groups, nullptr), "the list of groups");
    return groups;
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

// Opens the file, or says in one sentence why it cannot be.
int openFile(const std::string& path) {
  { PlainFile exists(path); }  // a clear message for a missing file or a folder
  int ncid = -1;
  if (int s = nc_open(path.c_str(), NC_NOWRITE, &ncid); s != NC_NOERR) {
    const std::string why = s == NC_ENOTNC
                                ? "it is not a netCDF file (" + std::string(nc_strerror(s)) + ")"
                                : "netCDF cannot open it (" + std::string(nc_strerror(s)) +
                                      "), so it is damaged or cut short";
    throw InputError("The netCDF file '" + printableText(path) + "' cannot be used: " + why + ".");
  }
  return ncid;
}

// The variable to read: --var, else the first of the choices (3-D variables, and 4-D ones with
// time first, of the types brickray reads), whose names go to `choiceNames`.
const Variable& chooseVariable(const Opener& nc, const std::vector<Variable>& all,
                               const std::string& wanted, const std::string& path,
                               std::vector<std::string>& choiceNames) {
  std::vector<const Variable*> choices;
  std::string choiceList, allList;
  for (const Variable& v : all) {
    allList += (allList.empty() ? "'" : ", '") + printableText(v.name) + "' (" +
               ncTypeName(v.type) + ", " + nc.dimsText(v) + ")";
    if (!nc.hasVolumeShape(v) || !storageType(v.type, false)) continue;
    choices.push_back(&v);
    choiceNames.push_back(v.name);
    choiceList += (choiceList.empty() ? "" : ", ") + printableText(v.name);
  }
  const std::string shape =
      "3 dimensions (z, y, x) or 4 whose first is time (the unlimited dimension, or one named "
      "time, t or Time)";
  const Variable* chosen = choices.empty() ? nullptr : choices.front();
  if (!wanted.empty()) {
    auto it =
        std::find_if(all.begin(), all.end(), [&](const Variable& v) { return v.name == wanted; });
    if (it == all.end() && !choices.empty())
      throw UsageError("'" + printableText(path) + "' has no variable '" + printableText(wanted) +
                       "'; it has " + choiceList + ".");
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
  if (chosen) return *chosen;
  const int groups = nc.groupCount();
  nc.fail((all.empty() ? "it has no variables"
                       : "it has no variable of " + shape + " of type " + kTypeList +
                             "; its variables are " + allList) +
          (groups > 0 ? " (brickray reads the variables of the root group, not those in its " +
                            std::to_string(groups) + (groups == 1 ? " group)" : " groups)")
                      : ""));
}

// The grid of variable v: its time steps, and per axis the lattice, origin, spacing and units.
void describeGrid(const Opener& nc, const Variable& v, const OpenOptions& options,
                  const std::string& path, Plan& plan, VolumeInfo& info) {
  if (plan.hasTime) {
    const int timeDim = v.dims[0];
    const int64_t steps = nc.dimLength(timeDim);
    if (steps < 1 || steps > INT32_MAX)
      nc.fail("its time dimension '" + printableText(nc.dimName(timeDim)) + "' has " +
              std::to_string(steps) + " steps");
    info.timeSteps = int(steps);
    plan.time = nc.coordinates(timeDim);
  }
  checkOptions(info, options, path);
  info.timeStep = options.timeStep;

  const size_t nd = v.dims.size();
  for (int a = 0; a < 3; ++a) info.dims[a] = nc.dimLength(v.dims[nd - 1 - size_t(a)]);
  if (info.dims.x > 0 && info.dims.y > 0 && info.dims.z > 0 && !checkedBytes(info.dims, 8))
    nc.fail("its dimensions are too large for a 64-bit byte count");
  for (int a = 0; a < 3; ++a) {
    const int dim = v.dims[nd - 1 - size_t(a)];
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
}

}  // namespace

std::unique_ptr<VolumeSource> openNetcdf(const std::string& path, const OpenOptions& options) {
  std::lock_guard lock(netcdfMutex());
  const int ncid = openFile(path);
  auto file = std::make_unique<NcFile>(ncid);
  const Opener nc(path, ncid);
  int format = 0;
  nc.check(nc_inq_format(ncid, &format), "the format");
  const bool isNetcdf4 = format == NC_FORMAT_NETCDF4 || format == NC_FORMAT_NETCDF4_CLASSIC;
  if (!isNetcdf4) {  // netCDF reads a cut classic header or cut values without complaint
    int unlimited = -1;
    nc.check(nc_inq_unlimdim(ncid, &unlimited), "the unlimited dimension");
    const std::string why = classicShortfall(path, unlimited >= 0 ? nc.dimLength(unlimited) : 0);
    if (!why.empty()) nc.fail(why);
  }

  const std::vector<Variable> all = nc.variables();
  VolumeInfo info;
  const Variable& chosen = chooseVariable(nc, all, options.variable, path, info.variables);
  Plan plan;
  plan.path = path;
  plan.var = chosen.id;
  plan.varName = chosen.name;
  plan.hasTime = chosen.dims.size() == 4;
  const bool unsignedInts = nc.isUnsigned(chosen.id);
  plan.stored = *storageType(chosen.type, unsignedInts);
  info.variable = chosen.name;
  describeGrid(nc, chosen, options, path, plan, info);

  // The values: packing, empty values, and the type they are delivered in (empty values need
  // NaN and resampled ones fractions, so both are delivered as floats).
  info.valueScale = nc.number(chosen.id, "scale_factor").value_or(1.0);
  info.valueOffset = nc.number(chosen.id, "add_offset").value_or(0.0);
  plan.mask = readMask(ncid, chosen.id, chosen.type, plan.stored, unsignedInts);
  bool resampled = false;
  for (const Axis& ax : plan.axes) resampled = resampled || ax.resampled;
  info.type = plan.stored;
  if ((plan.mask.on() || resampled) && plan.stored != ScalarType::Float64)
    info.type = ScalarType::Float32;

  plan.format = formatText(format);
  if (isNetcdf4 && nc.compressed(chosen)) plan.format += " (deflate)";
  return makeNetcdfSource(std::move(file), std::move(plan), info);
}

}  // namespace br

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
#include "read/NetcdfHeader.h"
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
const Variable& chooseVariable(const NetcdfHeader& nc, const std::vector<Variable>& all,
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
void describeGrid(const NetcdfHeader& nc, const Variable& v, const OpenOptions& options,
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
  const NetcdfHeader nc(path, ncid);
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

#include "read/NetcdfHeader.h"

#include <netcdf.h>
#include <netcdf_filter.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/Error.h"
#include "read/Parse.h"

namespace br {

void NetcdfHeader::fail(const std::string& why) const {
  throw InputError("The netCDF file '" + printableText(path_) + "' cannot be used: " + why + ".");
}

void NetcdfHeader::check(int status, const std::string& what) const {
  if (status != NC_NOERR) fail(what + " cannot be read (" + nc_strerror(status) + ")");
}

std::string NetcdfHeader::dimName(int dim) const {
  char name[NC_MAX_NAME + 1] = {};
  check(nc_inq_dimname(ncid_, dim, name), "a dimension's name");
  return name;
}

int64_t NetcdfHeader::dimLength(int dim) const {
  size_t n = 0;
  check(nc_inq_dimlen(ncid_, dim, &n), "the length of dimension '" + dimName(dim) + "'");
  return n > size_t(INT64_MAX) ? INT64_MAX : int64_t(n);
}

std::string NetcdfHeader::dimsText(const Variable& v) const {
  std::string s;
  for (int d : v.dims) s += (s.empty() ? "" : ", ") + printableText(dimName(d));
  return std::to_string(v.dims.size()) + (v.dims.size() == 1 ? " dimension" : " dimensions") +
         (s.empty() ? "" : " (" + s + ")");
}

std::vector<Variable> NetcdfHeader::variables() const {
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

bool NetcdfHeader::isTime(int dim) const {
  int n = 0;
  check(nc_inq_unlimdims(ncid_, &n, nullptr), "the unlimited dimensions");
  std::vector<int> unlimited(static_cast<size_t>(n));
  check(nc_inq_unlimdims(ncid_, &n, unlimited.data()), "the unlimited dimensions");
  const std::string name = dimName(dim);
  return name == "time" || name == "t" || name == "Time" ||
         std::find(unlimited.begin(), unlimited.end(), dim) != unlimited.end();
}

bool NetcdfHeader::hasVolumeShape(const Variable& v) const {
  return v.dims.size() == 3 || (v.dims.size() == 4 && isTime(v.dims[0]));
}

std::string NetcdfHeader::text(int var, const char* name) const {
  nc_type t = NC_NAT;
  size_t n = 0;
  if (nc_inq_att(ncid_, var, name, &t, &n) != NC_NOERR || t != NC_CHAR || n > 4096) return "";
  std::string s(n, '\0');
  check(nc_get_att_text(ncid_, var, name, s.data()), std::string("the attribute ") + name);
  return trim(s.c_str());
}

std::optional<double> NetcdfHeader::number(int var, const char* name) const {
  const auto a = numericAttribute(ncid_, var, name);
  if (!a) return std::nullopt;
  if (a->values.size() != 1 || !std::isfinite(a->values[0]))
    fail(std::string("its attribute ") + name + " must be one finite number");
  return a->values[0];
}

bool NetcdfHeader::isUnsigned(int var) const {
  nc_type t = NC_NAT;
  size_t n = 0;
  if (nc_inq_att(ncid_, var, "_Unsigned", &t, &n) != NC_NOERR || t != NC_CHAR || n > 16)
    return false;
  char text[17] = {};
  check(nc_get_att_text(ncid_, var, "_Unsigned", text), "the attribute _Unsigned");
  return upperCase(trim(text)) == "TRUE";
}

int NetcdfHeader::groupCount() const {
  int groups = 0;
  check(nc_inq_grps(ncid_, &groups, nullptr), "the list of groups");
  return groups;
}

bool NetcdfHeader::compressed(const Variable& v) const {
  const int var = v.id;
  size_t n = 0;
  if (nc_inq_var_filter_ids(ncid_, var, &n, nullptr) != NC_NOERR || n == 0) return false;
  std::vector<unsigned> ids(n);
  check(nc_inq_var_filter_ids(ncid_, var, &n, ids.data()), "the filters of a variable");
  for (unsigned id : ids)
    if (nc_inq_filter_avail(ncid_, id) != NC_NOERR)
      fail("the values of its variable '" + printableText(v.name) + "' pass through HDF5 filter " +
           std::to_string(id) + ", which this netCDF library cannot decode (no plugin for it)");
  int shuffle = 0, deflate = 0, level = 0;
  return nc_inq_var_deflate(ncid_, var, &shuffle, &deflate, &level) == NC_NOERR && deflate;
}

}  // namespace br

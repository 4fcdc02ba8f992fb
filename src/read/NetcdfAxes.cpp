// Axes from coordinate variables: CF positive = "down", decreasing coordinates reversed,
// non-uniform ones resampled onto a lattice at their finest step (docs/formats.md).
#include <netcdf.h>
#include <netcdf_filter.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/Error.h"
#include "read/NetcdfHeader.h"
#include "read/Parse.h"

namespace br {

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

std::vector<double> NetcdfHeader::coordinates(int dim, bool* isFloat, int* varId) const {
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

std::string NetcdfHeader::coordinateUnits(int dim) const {
  int var = -1;
  return coordinates(dim, nullptr, &var).empty() ? "" : text(var, "units");
}

Axis NetcdfHeader::axis(int dim) const {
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

void NetcdfHeader::resample(Axis& ax, const std::vector<double>& c, const std::string& name,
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
                     " levels) resampled to " + std::to_string(ax.points) + " uniform points at " +
                     numberText(ax.spacing);
  if (!units.empty()) note += ' ' + printableText(units);
  note += lattice->exact ? ", each level on a lattice point" : ", no two levels on one point";
  if (!ax.note.empty()) ax.note += "; ";
  ax.note += note;
}

}  // namespace br

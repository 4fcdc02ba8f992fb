#include "read/Info.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>
#include <vector>

#include "core/Error.h"
#include "read/Parse.h"

namespace br {

namespace {

std::string numbers(const Vec3& v) {
  std::ostringstream os;
  os.precision(10);
  os << v.x << " " << v.y << " " << v.z;
  return os.str();
}

// The nearest of 1, 2, 5 x 10^k to v (in log scale).
double niceNumber(double v) {
  const double decade = std::pow(10.0, std::floor(std::log10(v)));
  double best = decade;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (std::fabs(std::log(m * decade / v)) < std::fabs(std::log(best / v))) best = m * decade;
  return best;
}

// Units that measure angles (CF's degrees_east, degrees_north, ...) against lengths.
bool isAngle(const std::string& units) {
  const std::string u = upperCase(units);
  return u.rfind("DEGREE", 0) == 0 || u == "RADIANS";
}

}  // namespace

std::optional<Vec3> suggestedScale(const Box3d& domain, bool mixedUnits) {
  Vec3 e = domain.hi - domain.lo;
  double sorted[3] = {e.x, e.y, e.z};
  std::sort(sorted, sorted + 3);
  if (!(sorted[0] > 0)) return std::nullopt;  // flat: a slice, not a volume to rescale
  const double aspect = sorted[2] / sorted[0], median = sorted[1];
  if (!(aspect > (mixedUnits ? 10 : 50))) return std::nullopt;
  Vec3 s{1, 1, 1};
  bool any = false;
  for (int a = 0; a < 3; ++a) {
    if (e[a] > 4 * median)
      s[a] = niceNumber(median / (4 * e[a])), any = true;
    else if (e[a] < median / 10)
      s[a] = niceNumber(median / (10 * e[a])), any = true;
  }
  if (!any) return std::nullopt;
  return s;
}

std::pair<double, double> valueRange(VolumeSource& source, int64_t slabBytes) {
  const VolumeInfo& info = source.info();
  const int64_t sliceValues = info.dims.x * info.dims.y;
  const int64_t sliceBytes = sliceValues * int64_t(scalarSize(info.type));
  const int64_t slabSlices =
      std::clamp<int64_t>(slabBytes / std::max<int64_t>(sliceBytes, 1), 1, info.dims.z);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  bool any = false;
  visitScalarType(info.type, [&](auto zero) {
    using T = decltype(zero);
    std::vector<T> slab(size_t(slabSlices * sliceValues));
    for (int64_t z = 0; z < info.dims.z; z += slabSlices) {
      const Box3i box{{0, 0, z}, {info.dims.x, info.dims.y, std::min(z + slabSlices, info.dims.z)}};
      source.read(box, slab.data());
      const int64_t n = box.count();
      for (int64_t i = 0; i < n; ++i) {
        const T v = slab[size_t(i)];
        if constexpr (std::is_floating_point_v<T>)
          if (std::isnan(v)) continue;
        lo = std::min(lo, double(v));
        hi = std::max(hi, double(v));
        any = true;
      }
    }
  });
  if (!any) return {std::nan(""), std::nan("")};
  // A negative scale swaps the ends.
  double a = lo * info.valueScale + info.valueOffset, b = hi * info.valueScale + info.valueOffset;
  return {std::min(a, b), std::max(a, b)};
}

void printInfo(const std::string& input, const OpenOptions& opts, std::ostream& out) {
  auto source = openVolume(input, opts);
  const VolumeInfo& info = source->info();
  const Box3d domain = info.domain();
  std::string variables;
  for (const auto& v : info.variables) variables += (variables.empty() ? "" : " ") + v;

  std::ostringstream os;
  os.precision(10);
  os << "input: " << input << "\n";
  os << "format: " << source->formatName() << "\n";
  os << "dims: " << dimsText(info.dims) << "\n";
  os << "values: " << info.dims.product() << "\n";
  os << "type: " << scalarName(info.type) << "\n";
  os << "centering: " << centeringName(info.centering) << "\n";
  os << "origin: " << numbers(info.origin) << "\n";
  os << "spacing: " << numbers(info.spacing) << "\n";
  os << "domain: " << numbers(domain.lo) << " to " << numbers(domain.hi) << "\n";
  os << "variable: " << info.variable << "\n";
  os << "variables: " << variables << "\n";
  os << "time steps: " << info.timeSteps << "\n";
  os << "time step: " << info.timeStep << "\n";
  const auto times = source->timeValues();
  if (size_t(info.timeStep) < times.size()) os << "time: " << times[size_t(info.timeStep)] << "\n";
  if (times.size() > 1) {
    os << "times:";
    for (double t : times) os << " " << t;
    os << "\n";
  }
  if (info.valueScale != 1.0 || info.valueOffset != 0.0) {
    os << "value scale: " << info.valueScale << "\n";
    os << "value offset: " << info.valueOffset << "\n";
  }
  for (const std::string& note : source->notes()) os << "note: " << note << "\n";
  const auto units = source->axisUnits();
  int angles = 0, lengths = 0;
  for (const std::string& u : units) (isAngle(u) ? angles : lengths) += u.empty() ? 0 : 1;
  if (const auto s = suggestedScale(domain, angles > 0 && lengths > 0)) {
    const Box3d d = domain;
    os << "suggested scale: --scale " << s->x << "," << s->y << "," << s->z << " (the domain is "
       << (d.hi.x - d.lo.x) << " x " << (d.hi.y - d.lo.y) << " x " << (d.hi.z - d.lo.z)
       << (angles > 0 && lengths > 0 ? ", its axes in degrees and lengths" : "")
       << "; the default view frames the scaled domain)\n";
  }
  const auto [lo, hi] = valueRange(*source);
  if (std::isnan(lo))
    os << "range: none (all values are NaN)\n";
  else
    os << "range: " << lo << " " << hi << "\n";
  // Every other variable's range at the same time step (each read once, slab by slab).
  if (info.variables.size() > 1) {
    for (const auto& v : info.variables) {
      if (v == info.variable) {
        os << "range of " << v << ": " << lo << " " << hi << "\n";
        continue;
      }
      OpenOptions other = opts;
      other.variable = v;
      std::unique_ptr<VolumeSource> src;
      try {
        src = openVolume(input, other);
      } catch (const UsageError& e) {  // fewer time steps, or an input that names its variable
        os << "range of " << v << ": not read: " << e.what() << "\n";
        continue;
      }
      const auto [vlo, vhi] = valueRange(*src);
      os << "range of " << v << ": ";
      if (std::isnan(vlo))
        os << "none (all values are NaN)\n";
      else
        os << vlo << " " << vhi << "\n";
    }
  }
  out << os.str();
}

}  // namespace br

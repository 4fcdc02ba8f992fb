// The grid a NRRD header describes: which file axes are x, y, z (and time), their centering,
// spacing and origin, from per-axis fields or axis-aligned space directions.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>

#include "read/NrrdHeader.h"
#include "read/Parse.h"

namespace br {

namespace {

const double kNaN = std::nan("");

// Dimension of a NRRD space name (teem's names, with or without separators), or 0.
int spaceDimension(const std::string& name) {
  std::string c;
  for (char ch : lowerCase(name))
    if (std::isalnum(static_cast<unsigned char>(ch))) c += ch;
  for (std::string base : {"rightanteriorsuperior", "leftanteriorsuperior", "leftposteriorsuperior",
                           "ras", "las", "lps", "scannerxyz", "3drighthanded", "3dlefthanded"}) {
    if (c == base) return 3;
    const bool shortName = base.size() == 3 || base == "scannerxyz";
    if (c == base + (shortName ? "t" : "time") || c == base + "time") return 4;
  }
  return 0;
}

// "space directions" / "space origin": `count` vectors "(a,b,...)" of `dims` numbers, or "none"
// (nullopt; a vector of nan is none too, as teem reads it).
std::vector<std::optional<std::vector<double>>> vectors(const NrrdHeader& h,
                                                        const std::string& field, size_t count,
                                                        int dims) {
  const std::string& text = h.require(field);
  auto bad = [&](const std::string& why) {
    h.fail("its " + field + " '" + excerpt(text) + "' " + why);
  };
  std::vector<std::optional<std::vector<double>>> r;
  size_t i = 0;
  auto skipSpace = [&] {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  };
  for (skipSpace(); i < text.size(); skipSpace()) {
    if (lowerCase(text.substr(i, 4)) == "none") {
      r.emplace_back();
      i += 4;
      continue;
    }
    const size_t close = text.find(')', i);
    if (text[i] != '(' || close == std::string::npos) bad("is not a list of (x,y,z) vectors");
    std::vector<double> v;
    bool anyNaN = false, allNaN = true;
    std::string inner = text.substr(i + 1, close - i - 1) + ",";
    for (size_t b = 0, e; (e = inner.find(',', b)) != std::string::npos; b = e + 1) {
      const std::string w = lowerCase(trim(inner.substr(b, e - b)));
      auto d = parseDouble(w);
      if (!d && w != "nan") bad("holds '" + excerpt(w) + "', which is not a number");
      v.push_back(d ? *d : kNaN);
      anyNaN = anyNaN || !d;
      allNaN = allNaN && !d;
    }
    if (int(v.size()) != dims)
      bad("has a vector of " + std::to_string(v.size()) + " numbers in a space of dimension " +
          std::to_string(dims));
    if (anyNaN && !allNaN) bad("mixes nan and numbers in one vector");
    r.push_back(allNaN ? std::nullopt : std::optional(v));
    i = close + 1;
  }
  if (r.size() != count)
    bad("has " + std::to_string(r.size()) + " vectors, but " + std::to_string(count) +
        " are needed");
  return r;
}

// The orientation fields, one entry per file axis (vectors: per axis and world axis).
struct Orientation {
  std::vector<std::string> kinds, centers;
  std::vector<double> spacings, mins, maxs;
  int spaceDim = 0;  // 0: no space
  std::vector<std::optional<std::vector<double>>> dirs;
  std::optional<std::vector<double>> origin;
};

Orientation readOrientation(const NrrdHeader& h, int n) {
  Orientation o;
  o.kinds = h.words("kinds", n, "???");
  o.centers = h.words("centers", n, "???");
  o.spacings = h.numbers("spacings", n);
  o.mins = h.numbers("axis mins", n), o.maxs = h.numbers("axis maxs", n);
  if (const std::string* s = h.find("space")) {
    o.spaceDim = spaceDimension(*s);
    if (!o.spaceDim) h.fail("its space '" + excerpt(*s) + "' is not a NRRD space");
    if (h.find("space dimension")) h.fail("it gives both 'space' and 'space dimension'");
  } else if (const std::string* s = h.find("space dimension")) {
    auto d = parseInt64(*s);
    if (!d || *d < 1 || *d > 8) h.fail("its space dimension '" + excerpt(*s) + "' is not 1 to 8");
    o.spaceDim = int(*d);
  }
  o.dirs.resize(size_t(n));
  if ((h.find("space directions") || h.find("space origin")) && !o.spaceDim)
    h.fail("it gives space directions or a space origin but no 'space' or 'space dimension'");
  if (h.find("space directions")) o.dirs = vectors(h, "space directions", size_t(n), o.spaceDim);
  if (h.find("space origin")) o.origin = vectors(h, "space origin", 1, o.spaceDim)[0];
  for (const std::string& c : o.centers)
    if (c != "cell" && c != "node" && c != "???" && c != "none")
      h.fail("its centers '" + excerpt(h.require("centers")) + "' are not cell, node or ???");
  return o;
}

// The file axis that is brickray's x: axis 0 holds the components of each value when its kind
// says so, or when the other axes have space directions and it has none; a 4-D file's single
// component is dropped. Every other axis must be a space or time axis.
int firstSpaceAxis(const NrrdHeader& h, const Orientation& o, const std::vector<int64_t>& size) {
  const int n = int(size.size());
  auto rangeKind = [&](int a, bool stub) {  // stub: a one-sample stub or scalar axis counts
    const std::string& k = o.kinds[size_t(a)];
    return !(k == "domain" || k == "space" || k == "time" || k == "???" || k == "none" ||
             (!stub && (k == "stub" || k == "scalar") && size[size_t(a)] == 1));
  };
  const bool noDirection0 = !o.dirs[0] && std::any_of(o.dirs.begin() + 1, o.dirs.end(),
                                                      [](auto& d) { return d.has_value(); });
  int x = 0;
  if (rangeKind(0, true) || noDirection0) {
    if (size[0] > 1)
      h.fail("its axis 0 holds " + std::to_string(size[0]) + " components per value (kind " +
             o.kinds[0] +
             "), but brickray reads one scalar per value; take one with 'unu slice -a 0 -p 0'");
    if (n == 4) x = 1;
  }
  for (int a = 1; a < n; ++a)  // axis 0 passed above
    if (rangeKind(a, false) && !(a == n - 1 && o.kinds[size_t(a)] == "list"))
      h.fail("its axis " + std::to_string(a) + " has kind " + o.kinds[size_t(a)] +
             ", which is not a space or time axis of scalar values");
  return x;
}

// One centering for the space axes x..x+2: the one their centers name; nodal when they name
// none, as ITK and Slicer read "unknown".
Centering gridCentering(const NrrdHeader& h, const Orientation& o, int x) {
  std::optional<Centering> centering;
  for (int a = x; a < x + 3; ++a) {
    const std::string& c = o.centers[size_t(a)];
    if (c != "cell" && c != "node") continue;
    const Centering here = c == "cell" ? Centering::Zonal : Centering::Nodal;
    if (centering && *centering != here)
      h.fail("its centers '" + h.require("centers") +
             "' mix cell and node on its space axes, but a brickray grid has one centering");
    centering = here;
  }
  return centering.value_or(Centering::Nodal);
}

// Position of sample 0 and the step between samples of one file axis along one world axis.
struct Placement {
  double first = 0;  // 0 when the header does not place the axis
  bool known = false;
  std::optional<double> step;
};

// File axis a along world axis w: from its space direction and the space origin, which must be
// along w (a grid is axis-aligned).
Placement placeByDirection(const NrrdHeader& h, const Orientation& o, int a, int w) {
  const size_t i = size_t(a);
  const std::vector<double>& v = *o.dirs[i];
  if (!std::isnan(o.spacings[i]) || !std::isnan(o.mins[i]) || !std::isnan(o.maxs[i]))
    h.fail("its axis " + std::to_string(a) +
           " has a space direction and also a spacing, axis min or axis max");
  double big = 0;
  for (double c : v) big = std::max(big, std::fabs(c));
  bool aligned = w < o.spaceDim && v[size_t(w)] != 0;
  for (int c = 0; c < o.spaceDim; ++c)
    aligned = aligned && (c == w || std::fabs(v[size_t(c)]) <= 1e-6 * big);
  if (!aligned) {
    std::string text;
    for (double c : v) text.append(text.empty() ? "(" : ",").append(numberText(c));
    h.fail("its space direction " + text + ") of axis " + std::to_string(a) +
           " is not along world axis " + std::to_string(w) +
           ", and brickray reads only axis-aligned grids, not rotated or oblique ones");
  }
  Placement p;
  p.known = o.origin && !std::isnan((*o.origin)[size_t(w)]);
  p.first = p.known ? (*o.origin)[size_t(w)] : 0.0;
  p.step = v[size_t(w)];
  return p;
}

// File axis a (of `samples` samples): from its space direction when it has one, else from its
// spacing and axis min (the edge of the first cell when cell-centred) or its axis min and max.
// The step is defaultStep when the header gives none.
Placement place(const NrrdHeader& h, const Orientation& o, int64_t samples, int a, int w, bool cell,
                std::optional<double> defaultStep) {
  const size_t i = size_t(a);
  if (o.dirs[i]) return placeByDirection(h, o, a, w);
  Placement p;
  const int64_t cells = cell ? samples : samples - 1;
  if (std::isfinite(o.spacings[i]))
    p.step = o.spacings[i];
  else if (!std::isnan(o.mins[i]) && !std::isnan(o.maxs[i]) && cells > 0)
    p.step = (o.maxs[i] - o.mins[i]) / double(cells);
  else
    p.step = defaultStep;
  p.known = !std::isnan(o.mins[i]);
  if (p.known) p.first = o.mins[i] + (cell && p.step ? *p.step / 2 : 0.0);
  return p;
}

}  // namespace

std::vector<int64_t> nrrdSizes(const NrrdHeader& h) {
  const std::string& dimText = h.require("dimension");
  const auto dim = parseInt64(dimText);
  if (!dim || *dim < 1)
    h.fail("its dimension '" + excerpt(dimText) + "' is not a positive integer");
  if (*dim != 3 && *dim != 4)
    h.fail("it has dimension " + dimText +
           ", but brickray reads 3-D volumes and 4-D ones whose slowest axis is time");
  std::vector<int64_t> size;
  const std::string& sizeText = h.require("sizes");
  for (const std::string& w : h.words("sizes", int(*dim), "")) {
    auto v = parseInt64(w);
    if (!v || *v < 1) h.fail("its sizes '" + excerpt(sizeText) + "' are not positive integers");
    size.push_back(*v);
  }
  return size;
}

std::vector<double> placeNrrdGrid(const NrrdHeader& h, const std::vector<int64_t>& size,
                                  VolumeInfo& info) {
  const int n = int(size.size());
  const Orientation o = readOrientation(h, n);
  const int x = firstSpaceAxis(h, o, size);
  const int t = x + 3 < n ? x + 3 : -1;  // the time axis
  info.centering = gridCentering(h, o, x);
  const bool zonal = info.centering == Centering::Zonal;
  bool flipped = false;
  for (int a = 0; a < 3; ++a) {
    const Placement p = place(h, o, size[size_t(x + a)], x + a, a, zonal, 1.0);
    if (*p.step == 0) h.fail("its axis " + std::to_string(x + a) + " has spacing 0");
    info.dims[a] = size[size_t(x + a)];
    info.spacing[a] = std::fabs(*p.step);
    info.origin[a] = p.known ? p.first - (zonal ? *p.step / 2 : 0.0) : 0.0;  // zonal: corner
    flipped = flipped || *p.step < 0;
  }
  // A flipped axis is shown in index order with origin 0, as the NIfTI reader shows it.
  if (flipped) info.origin = {0, 0, 0};
  if (t >= 0 && size[size_t(t)] > INT32_MAX) h.fail("it has more than 2^31 time steps");
  info.timeSteps = t >= 0 ? int(size[size_t(t)]) : 1;
  std::vector<double> time;
  if (t >= 0) {
    const Placement p =
        place(h, o, size[size_t(t)], t, 3, o.centers[size_t(t)] == "cell", std::nullopt);
    if (p.step)
      for (int s = 0; s < info.timeSteps; ++s) time.push_back(p.first + s * *p.step);
  }
  return time;
}

}  // namespace br

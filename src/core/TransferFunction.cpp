// Builds the 1024-entry RGBA table from a colour map (built-in name or ParaView JSON), an
// opacity SPEC (docs/transfer-function.md) and an optional value range.
#include "core/TransferFunction.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/ColorMaps.h"
#include "core/Error.h"
#include "core/FileCheck.h"

namespace br {
namespace {

using nlohmann::json;

// A vtkPiecewiseFunction node: midpoint and sharpness shape the segment that starts here.
struct OpacityPoint {
  double x = 0, a = 0, midpoint = 0.5, sharpness = 0;
};
// VisIt's GaussianControlPoint.
struct Gaussian {
  double x = 0, height = 0, width = 0, xBias = 0, yBias = 0;
};
// One '+'-separated term of an opacity SPEC; the opacity is the maximum over terms.
struct OpacityTerm {
  std::vector<OpacityPoint> points;  // used when !isGaussian
  Gaussian gauss;
  bool isGaussian = false;
};

// Chosen by looking at the real CT, MRI and simulation volumes: a low, slow start keeps skin
// and soft tissue translucent so bone and dense structure show through.
constexpr const char* kDefaultOpacity = "points:0.1,0;0.4,0.02;1,0.5";

std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

// A finite number filling the whole (trimmed) token.
bool parseNumber(const std::string& token, double& out) {
  std::string t = trim(token);
  if (t.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size() && errno != ERANGE && std::isfinite(out);
}

// ---------------------------------------------------------------- opacity SPEC

[[noreturn]] void badTerm(const std::string& term, const std::string& why) {
  throw UsageError("--opacity term \"" + term + "\" " + why + ".");
}

std::vector<double> numbers(const std::string& term, const std::string& list, char sep) {
  std::vector<double> v;
  for (const auto& t : split(list, sep)) {
    double x;
    if (!parseNumber(t, x)) badTerm(term, "has \"" + trim(t) + "\" where a finite number belongs");
    v.push_back(x);
  }
  return v;
}

void checkUnit(const std::string& term, const char* what, double v) {
  if (v < 0 || v > 1) badTerm(term, std::string("has ") + what + " outside 0..1");
}

OpacityTerm parseTerm(const std::string& raw) {
  std::string term = trim(raw);
  size_t colon = term.find(':');
  std::string kind = term.substr(0, colon),
              args = colon == std::string::npos ? "" : term.substr(colon + 1);
  for (char& c : kind) c = char(std::tolower(static_cast<unsigned char>(c)));
  kind = trim(kind);
  OpacityTerm t;
  if (kind == "default" && colon == std::string::npos) return parseTerm(kDefaultOpacity);
  if (kind == "ramp") {
    // ramp[:U0,U1[,A]]: 0 up to U0, rising linearly to A (default 1) at U1, A beyond.
    std::vector<double> v =
        colon == std::string::npos ? std::vector<double>{0, 1} : numbers(term, args, ',');
    if (v.size() != 2 && v.size() != 3) badTerm(term, "needs U0,U1 or U0,U1,A after \"ramp:\"");
    double a = v.size() == 3 ? v[2] : 1.0;
    checkUnit(term, "a position", v[0]);
    checkUnit(term, "a position", v[1]);
    checkUnit(term, "an opacity", a);
    if (v[0] > v[1]) badTerm(term, "has U0 greater than U1");
    t.points = {{v[0], 0}, {v[1], a}};
  } else if (kind == "flat") {
    std::vector<double> v = numbers(term, args, ',');
    if (v.size() != 1) badTerm(term, "needs exactly one opacity after \"flat:\"");
    checkUnit(term, "an opacity", v[0]);
    t.points = {{0, v[0]}, {1, v[0]}};
  } else if (kind == "points") {
    for (const auto& pair : split(args, ';')) {
      std::vector<double> v = numbers(term, pair, ',');
      if (v.size() != 2) badTerm(term, "needs U,A pairs separated by ';'");
      checkUnit(term, "a position", v[0]);
      checkUnit(term, "an opacity", v[1]);
      if (!t.points.empty() && v[0] < t.points.back().x)
        badTerm(term, "has positions that decrease");
      t.points.push_back({v[0], v[1]});
    }
    if (t.points.empty()) badTerm(term, "needs at least one U,A pair after \"points:\"");
  } else if (kind == "gauss") {
    std::vector<double> v = numbers(term, args, ',');
    if (v.size() != 3 && v.size() != 5)
      badTerm(term, "needs x,height,width or x,height,width,xBias,yBias after \"gauss:\"");
    Gaussian& g = t.gauss;
    g = {v[0], v[1], v[2], v.size() == 5 ? v[3] : 0, v.size() == 5 ? v[4] : 0};
    checkUnit(term, "a height", g.height);
    if (!(g.width > 0)) badTerm(term, "has a width that is not positive");
    if (std::abs(g.xBias) > g.width) badTerm(term, "has an xBias larger than its width");
    if (g.yBias < 0 || g.yBias > 2) badTerm(term, "has a yBias outside 0..2");
    t.isGaussian = true;
  } else {
    badTerm(term,
            "is not one of default, ramp[:U0,U1[,A]], flat:A, points:U,A;..., "
            "gauss:x,height,width[,xBias,yBias]");
  }
  return t;
}

std::vector<OpacityTerm> parseOpacity(const std::string& spec) {
  std::string s = trim(spec);
  if (s.empty()) s = kDefaultOpacity;
  // Terms are joined by '+'; a '+' inside a number ("1e+2", "+0.5") is not followed by a letter.
  std::vector<OpacityTerm> terms;
  size_t start = 0;
  for (size_t i = 0; i <= s.size(); ++i) {
    bool cut = i == s.size();
    if (!cut && s[i] == '+') {
      size_t j = s.find_first_not_of(" \t", i + 1);
      cut = j != std::string::npos && std::isalpha(static_cast<unsigned char>(s[j]));
    }
    if (!cut) continue;
    if (trim(s.substr(start, i - start)).empty())
      throw UsageError("--opacity \"" + spec + "\" has an empty term.");
    terms.push_back(parseTerm(s.substr(start, i - start)));
    start = i + 1;
  }
  return terms;
}

// vtkPiecewiseFunction::GetTable's evaluation with clamping on: the end values outside the
// points, a Hermite segment shaped by the left node's midpoint and sharpness inside.
double evalPiecewise(const std::vector<OpacityPoint>& p, double x) {
  if (p.empty()) return 0;
  if (!(x > p.front().x)) return p.front().a;
  if (x > p.back().x) return p.back().a;
  size_t i = 1;
  while (x > p[i].x) ++i;  // p[i-1].x < x <= p[i].x
  const OpacityPoint &n1 = p[i - 1], &n2 = p[i];
  double mid = std::clamp(n1.midpoint, 0.00001, 0.99999), sharp = n1.sharpness;
  double s = (x - n1.x) / (n2.x - n1.x);
  s = s < mid ? 0.5 * s / mid : 0.5 + 0.5 * (s - mid) / (1 - mid);
  if (sharp > 0.99) return s < 0.5 ? n1.a : n2.a;
  if (sharp < 0.01) return (1 - s) * n1.a + s * n2.a;
  // Sharper curves compress s towards the ends, then a Hermite blend with shared slope.
  if (s < 0.5)
    s = 0.5 * std::pow(2 * s, 1 + 10 * sharp);
  else if (s > 0.5)
    s = 1 - 0.5 * std::pow(2 * (1 - s), 1 + 10 * sharp);
  double ss = s * s, sss = ss * s, slope = (1 - sharp) * (n2.a - n1.a);
  double v = (2 * sss - 3 * ss + 1) * n1.a + (-2 * sss + 3 * ss) * n2.a +
             (sss - 2 * ss + s) * slope + (sss - ss) * slope;
  return std::clamp(v, std::min(n1.a, n2.a), std::max(n1.a, n2.a));
}

// VisIt's VolumeAttributes::GetGaussianOpacities for one control point: xBias moves the peak
// to x + xBias (stretching each side to keep the support x +- width), yBias blends the shape
// from a Gaussian (0) through a parabola (1) to a flat top (2).
double evalGaussian(const Gaussian& g, double u) {
  if (u > g.x + g.width || u < g.x - g.width) return 0;
  double peak = g.x + g.xBias, x1;
  if (u >= peak)
    x1 = g.width == g.xBias ? 0 : (u - peak) / (g.width - g.xBias);
  else
    x1 = -g.width == g.xBias ? 0 : (peak - u) / (g.width + g.xBias);
  double gauss = std::exp(-4 * x1 * x1), parabola = 1 - x1 * x1;
  double h = g.yBias < 1 ? g.yBias * parabola + (1 - g.yBias) * gauss
                         : (2 - g.yBias) * parabola + (g.yBias - 1);
  return g.height * h;
}

// ---------------------------------------------------------------- ParaView colour-map JSON

// `subject` names the map in messages: 'colour map file "x.json"', "the state's colour map".
[[noreturn]] void badMap(const std::string& subject, const std::string& why) {
  throw InputError(subject + " " + why + ".");
}
std::string fileSubject(const std::string& path) {
  return "colour map file \"" + path + "\"";
}
[[noreturn]] void badFile(const std::string& path, const std::string& why) {
  badMap(fileSubject(path), why);
}

json readJsonFile(const std::string& path) {
  requireRegularFile(path, "colour map file");
  std::ifstream in(path, std::ios::binary);
  if (!in) badFile(path, std::string("cannot be read: ") + std::strerror(errno));
  std::stringstream text;
  text << in.rdbuf();
  try {
    return json::parse(text.str());
  } catch (const json::exception& e) {
    std::string msg = e.what();
    if (size_t p = msg.find("] "); p != std::string::npos) msg = msg.substr(p + 2);
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    badFile(path, "is not valid JSON (" + msg + ")");
  }
}

std::vector<double> numberList(const std::string& subject, const json& j, const char* key) {
  if (!j.is_array()) badMap(subject, std::string("has a \"") + key + "\" that is not a list");
  std::vector<double> v;
  for (const auto& e : j) {
    if (!e.is_number() || !std::isfinite(e.get<double>()))
      badMap(subject, std::string("has a \"") + key + "\" entry that is not a finite number");
    v.push_back(e.get<double>());
  }
  if (v.empty() || v.size() % 4 != 0)
    badMap(subject,
           std::string("has a \"") + key + "\" whose length is not a positive multiple of 4");
  for (size_t i = 4; i < v.size(); i += 4)
    if (v[i] < v[i - 4])
      badMap(subject, std::string("has \"") + key + "\" positions that decrease");
  return v;
}

// Reads `map` (and, when the preset has "Points", `opacity`) from a ParaView preset's JSON.
void readParaViewMap(const std::string& subject, json root, ColorMap& map,
                     std::vector<OpacityPoint>& opacity, bool& hasOpacity) {
  if (root.is_array()) {
    if (root.size() != 1)
      badMap(subject, "holds " + std::to_string(root.size()) + " colour maps, not exactly one");
    root = root[0];
  }
  if (!root.is_object())
    badMap(subject, "is not a ParaView colour map (an object or a list of one)");
  if (!root.contains("RGBPoints")) badMap(subject, "has no \"RGBPoints\" list");
  std::vector<double> rgb = numberList(subject, root["RGBPoints"], "RGBPoints");
  map.points.clear();
  for (size_t i = 0; i < rgb.size(); i += 4) {
    for (int c = 1; c <= 3; ++c)
      if (rgb[i + c] < 0 || rgb[i + c] > 1) badMap(subject, "has an RGBPoints colour outside 0..1");
    map.points.push_back({rgb[i], {rgb[i + 1], rgb[i + 2], rgb[i + 3]}});
  }
  map.space = ColorSpace::RGB;
  if (root.contains("ColorSpace")) {
    const json& cs = root["ColorSpace"];
    std::string s = cs.is_string() ? cs.get<std::string>() : "";
    if (s == "RGB")
      map.space = ColorSpace::RGB;
    else if (s == "HSV")
      map.space = ColorSpace::HSV;
    else if (s == "Lab")
      map.space = ColorSpace::Lab;
    else if (s == "Diverging")
      map.space = ColorSpace::Diverging;
    else
      badMap(subject, "has a ColorSpace other than RGB, HSV, Lab or Diverging");
  }
  hasOpacity = root.contains("Points");
  if (hasOpacity) {
    std::vector<double> pts = numberList(subject, root["Points"], "Points");
    opacity.clear();
    for (size_t i = 0; i < pts.size(); i += 4) {
      if (pts[i + 1] < 0 || pts[i + 1] > 1 || pts[i + 2] < 0 || pts[i + 2] > 1 || pts[i + 3] < 0 ||
          pts[i + 3] > 1)
        badMap(subject, "has a Points opacity, midpoint or sharpness outside 0..1");
      opacity.push_back({pts[i], pts[i + 1], pts[i + 2], pts[i + 3]});
    }
  }
}

// ParaView applies a preset by mapping the points' own span onto the range in use; here that
// range is u in [0, 1]. A single point (or a zero span) stays a constant.
template <typename P>
void rescaleToUnit(std::vector<P>& pts, const std::string& subject) {
  double lo = pts.front().x, hi = pts.back().x;
  if (pts.size() > 1 && !(hi > lo))
    badMap(subject, "has several points that all sit at the same position");
  for (auto& p : pts) p.x = pts.size() > 1 ? (p.x - lo) / (hi - lo) : 0.0;
}

bool endsWithJson(const std::string& s) {
  if (s.size() < 5) return false;
  std::string e = s.substr(s.size() - 5);
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e == ".json";
}

void parseRange(const std::string& range, TransferFunction& tf) {
  size_t colon = range.find(':');
  double lo, hi;
  if (colon == std::string::npos || range.find(':', colon + 1) != std::string::npos ||
      !parseNumber(range.substr(0, colon), lo) || !parseNumber(range.substr(colon + 1), hi) ||
      !(lo < hi))
    throw UsageError("--range must be LO:HI with finite numbers and LO < HI, not \"" + range +
                     "\".");
  tf.lo = lo;
  tf.hi = hi;
  tf.hasRange = true;
}

}  // namespace

TransferFunction buildTransferFunction(const TransferFunctionSpec& spec) {
  TransferFunction tf;
  if (!trim(spec.range).empty()) parseRange(trim(spec.range), tf);

  ColorMap map;
  std::vector<OpacityPoint> fileOpacity;
  bool hasFileOpacity = false;
  std::string cm = trim(spec.colormap);
  if (cm.empty()) cm = "cool-to-warm";
  if (!spec.colormapJson.empty()) {
    const std::string subject = "the state's colour map";
    json root;
    try {
      root = json::parse(spec.colormapJson);
    } catch (const json::exception&) {
      badMap(subject, "is not valid JSON");
    }
    readParaViewMap(subject, std::move(root), map, fileOpacity, hasFileOpacity);
    rescaleToUnit(map.points, subject);
    if (hasFileOpacity) rescaleToUnit(fileOpacity, subject);
  } else if (auto named = namedColorMap(cm)) {
    map = *named;
  } else if (endsWithJson(cm)) {
    readParaViewMap(fileSubject(cm), readJsonFile(cm), map, fileOpacity, hasFileOpacity);
    rescaleToUnit(map.points, fileSubject(cm));
    if (hasFileOpacity) rescaleToUnit(fileOpacity, fileSubject(cm));
  } else {
    std::string names;
    for (const auto& n : colorMapNames()) names += (names.empty() ? "" : ", ") + n;
    throw UsageError("--colormap \"" + cm + "\" is neither a colour map name (" + names +
                     ") nor a ParaView colour map .json file.");
  }

  // An explicit --opacity wins over the file's Points; with neither, the default ramp.
  std::vector<OpacityTerm> terms;
  if (!trim(spec.opacity).empty() || !hasFileOpacity)
    terms = parseOpacity(spec.opacity);
  else
    terms.push_back({fileOpacity, {}, false});

  for (int i = 0; i < TransferFunction::kSize; ++i) {
    double u = double(i) / (TransferFunction::kSize - 1);
    Rgb c = evaluate(map, u);
    double a = 0;
    for (const auto& t : terms)
      a = std::max(a, t.isGaussian ? evalGaussian(t.gauss, u) : evalPiecewise(t.points, u));
    auto& e = tf.table[size_t(i)];
    for (int k = 0; k < 3; ++k) e[size_t(k)] = float(std::clamp(c[size_t(k)], 0.0, 1.0));
    e[3] = float(std::clamp(a, 0.0, 1.0));
  }
  return tf;
}

}  // namespace br

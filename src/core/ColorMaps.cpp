// Built-in colour maps and ParaView's colour-space blends. The sampled tables are matplotlib's
// perceptual maps (viridis, inferno, magma, plasma: every 8th of their 256 entries, 8-bit as
// d3-scale-chromatic ships them; linear blending between samples stays within 3/255 of the full
// table); jet and hot are matplotlib's segment data merged into RGB points; cool-to-warm,
// black-body and rainbow are ParaView's "Cool to Warm", "Black-Body Radiation" and "Blue to Red
// Rainbow" presets, blended in their own colour spaces.
#include "core/ColorMaps.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iterator>

#include "core/TransferFunction.h"
#include "core/Vec.h"

namespace br {
namespace {

struct Rgb8Point {
  int index;  // entry of the 256-entry table: x = index / 255
  int r, g, b;
};

// viridis: matplotlib's 256-entry table at every 8th entry (x = index / 255), 8-bit.
constexpr Rgb8Point kViridis[] = {
    {0, 68, 1, 84},      {8, 71, 13, 96},     {16, 72, 24, 106},   {24, 72, 35, 116},
    {32, 71, 45, 123},   {40, 69, 55, 129},   {48, 66, 64, 134},   {56, 62, 73, 137},
    {64, 59, 82, 139},   {72, 55, 91, 141},   {80, 51, 99, 141},   {88, 47, 107, 142},
    {96, 44, 114, 142},  {104, 41, 122, 142}, {112, 38, 130, 142}, {120, 35, 137, 142},
    {128, 33, 145, 140}, {135, 31, 151, 139}, {143, 31, 159, 136}, {151, 33, 166, 133},
    {159, 39, 173, 129}, {167, 49, 181, 123}, {175, 61, 188, 116}, {183, 76, 194, 108},
    {191, 92, 200, 99},  {199, 110, 206, 88}, {207, 129, 211, 77}, {215, 149, 216, 64},
    {223, 170, 220, 50}, {231, 192, 223, 37}, {239, 213, 226, 26}, {247, 234, 229, 26},
    {255, 253, 231, 37},
};
// inferno: matplotlib's 256-entry table at every 8th entry (x = index / 255), 8-bit.
constexpr Rgb8Point kInferno[] = {
    {0, 0, 0, 4},         {8, 4, 3, 18},       {16, 11, 7, 36},      {24, 21, 11, 55},
    {32, 33, 12, 74},     {40, 47, 10, 91},    {48, 61, 9, 101},     {56, 74, 12, 107},
    {64, 87, 16, 110},    {72, 100, 21, 110},  {80, 113, 25, 110},   {88, 125, 30, 109},
    {96, 138, 34, 106},   {104, 151, 39, 102}, {112, 163, 44, 97},   {120, 176, 49, 91},
    {128, 188, 55, 84},   {135, 198, 61, 77},  {143, 208, 69, 69},   {151, 218, 78, 60},
    {159, 227, 89, 51},   {167, 235, 100, 41}, {175, 241, 113, 31},  {183, 246, 126, 20},
    {191, 249, 140, 10},  {199, 251, 155, 6},  {207, 252, 170, 15},  {215, 251, 186, 31},
    {223, 249, 201, 50},  {231, 245, 217, 73}, {239, 242, 232, 101}, {247, 243, 245, 134},
    {255, 252, 255, 164},
};
// magma: matplotlib's 256-entry table at every 8th entry (x = index / 255), 8-bit.
constexpr Rgb8Point kMagma[] = {
    {0, 0, 0, 4},         {8, 3, 3, 18},        {16, 10, 8, 34},      {24, 19, 13, 52},
    {32, 29, 17, 71},     {40, 41, 17, 90},     {48, 54, 16, 107},    {56, 68, 15, 118},
    {64, 81, 18, 124},    {72, 93, 23, 127},    {80, 106, 28, 129},   {88, 118, 33, 129},
    {96, 131, 38, 129},   {104, 144, 42, 129},  {112, 156, 46, 127},  {120, 170, 51, 125},
    {128, 183, 55, 121},  {135, 194, 59, 117},  {143, 207, 64, 112},  {151, 219, 71, 106},
    {159, 229, 80, 100},  {167, 238, 91, 94},   {175, 244, 105, 92},  {183, 249, 120, 93},
    {191, 251, 135, 97},  {199, 253, 150, 104}, {207, 254, 165, 113}, {215, 254, 180, 123},
    {223, 254, 194, 135}, {231, 254, 209, 148}, {239, 253, 224, 161}, {247, 252, 238, 176},
    {255, 252, 253, 191},
};
// plasma: matplotlib's 256-entry table at every 8th entry (x = index / 255), 8-bit.
constexpr Rgb8Point kPlasma[] = {
    {0, 13, 8, 135},     {8, 34, 6, 144},     {16, 49, 5, 151},    {24, 63, 4, 156},
    {32, 76, 2, 161},    {40, 89, 1, 165},    {48, 102, 0, 167},   {56, 114, 1, 168},
    {64, 126, 3, 168},   {72, 138, 9, 165},   {80, 149, 17, 161},  {88, 160, 26, 156},
    {96, 170, 35, 149},  {104, 179, 44, 142}, {112, 188, 53, 135}, {120, 196, 62, 127},
    {128, 204, 71, 120}, {135, 210, 79, 113}, {143, 217, 88, 106}, {151, 223, 98, 99},
    {159, 229, 107, 93}, {167, 235, 117, 86}, {175, 240, 127, 79}, {183, 244, 137, 72},
    {191, 248, 148, 65}, {199, 251, 159, 58}, {207, 253, 171, 51}, {215, 254, 183, 45},
    {223, 253, 195, 40}, {231, 252, 208, 37}, {239, 249, 221, 37}, {247, 245, 235, 39},
    {255, 240, 249, 33},
};

template <size_t N>
ColorMap sampled(const Rgb8Point (&pts)[N]) {
  ColorMap m;
  for (const auto& p : pts)
    m.points.push_back({p.index / 255.0, {p.r / 255.0, p.g / 255.0, p.b / 255.0}});
  return m;
}

ColorMap points(std::initializer_list<ColorPoint> pts, ColorSpace space = ColorSpace::RGB) {
  return {std::vector<ColorPoint>(pts), space};
}

struct Named {
  const char* name;
  ColorMap (*make)();
};

// The order is the one colorMapNames() reports; the first is the default.
const Named kNamed[] = {
    {"cool-to-warm",
     [] {
       return points({{0.0, {0.23137254902, 0.298039215686, 0.752941176471}},
                      {0.5, {0.865, 0.865, 0.865}},
                      {1.0, {0.705882352941, 0.0156862745098, 0.149019607843}}},
                     ColorSpace::Diverging);
     }},
    {"grayscale",
     [] {
       return points({{0, {0, 0, 0}}, {1, {1, 1, 1}}});
     }},
    {"viridis", [] { return sampled(kViridis); }},
    {"inferno", [] { return sampled(kInferno); }},
    {"magma", [] { return sampled(kMagma); }},
    {"plasma", [] { return sampled(kPlasma); }},
    {"jet",
     [] {
       return points({{0, {0, 0, 0.5}},
                      {0.11, {0, 0, 1}},
                      {0.125, {0, 0, 1}},
                      {0.34, {0, 0.86, 1}},
                      {0.35, {0, 0.9, 0.967742}},
                      {0.375, {0.0806452, 1, 0.887097}},
                      {0.64, {0.935484, 1, 0.0322581}},
                      {0.65, {0.967742, 0.962963, 0}},
                      {0.66, {1, 0.925926, 0}},
                      {0.89, {1, 0.0740741, 0}},
                      {0.91, {0.909091, 0, 0}},
                      {1, {0.5, 0, 0}}});
     }},
    {"hot",
     [] {
       return points(
           {{0, {0.0416, 0, 0}}, {0.365079, {1, 0, 0}}, {0.746032, {1, 1, 0}}, {1, {1, 1, 1}}});
     }},
    {"black-body",
     [] {
       return points({{0.0, {0, 0, 0}},
                      {0.4, {0.901960784314, 0, 0}},
                      {0.8, {0.901960784314, 0.901960784314, 0}},
                      {1.0, {1, 1, 1}}});
     }},
    // HSV from blue to red without hue wrap: blue, cyan, green, yellow, red.
    {"rainbow",
     [] {
       return points({{0, {0, 0, 1}}, {1, {1, 0, 0}}}, ColorSpace::HSV);
     }},
};

// --- Colour-space conversions, with vtkMath's constants (sRGB primaries, D65 white). ---

double toLinear(double c) {
  return c > 0.04045 ? std::pow((c + 0.055) / 1.055, 2.4) : c / 12.92;
}
double toGamma(double c) {
  return c > 0.0031308 ? 1.055 * std::pow(c, 1 / 2.4) - 0.055 : 12.92 * c;
}

constexpr double kWhite[3] = {0.9505, 1.0, 1.089};

Rgb rgbToLab(const Rgb& c) {
  double r = toLinear(c[0]), g = toLinear(c[1]), b = toLinear(c[2]);
  double xyz[3] = {r * 0.4124 + g * 0.3576 + b * 0.1805, r * 0.2126 + g * 0.7152 + b * 0.0722,
                   r * 0.0193 + g * 0.1192 + b * 0.9505};
  double f[3];
  for (int i = 0; i < 3; ++i) {
    double v = xyz[i] / kWhite[i];
    f[i] = v > 0.008856 ? std::cbrt(v) : 7.787 * v + 16.0 / 116.0;
  }
  return {116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])};
}

Rgb labToRgb(const Rgb& lab) {
  double fy = (lab[0] + 16) / 116, f[3] = {fy + lab[1] / 500, fy, fy - lab[2] / 200}, xyz[3];
  for (int i = 0; i < 3; ++i) {
    double c = f[i] * f[i] * f[i];
    xyz[i] = kWhite[i] * (c > 0.008856 ? c : (f[i] - 16.0 / 116.0) / 7.787);
  }
  Rgb c{toGamma(xyz[0] * 3.2406 - xyz[1] * 1.5372 - xyz[2] * 0.4986),
        toGamma(-xyz[0] * 0.9689 + xyz[1] * 1.8758 + xyz[2] * 0.0415),
        toGamma(xyz[0] * 0.0557 - xyz[1] * 0.2040 + xyz[2] * 1.0570)};
  // Out-of-gamut colours: scale down the brightest channel, clip negatives (as vtkMath does).
  double m = std::max({c[0], c[1], c[2]});
  for (double& v : c) v = std::max(0.0, m > 1 ? v / m : v);
  return c;
}

Rgb rgbToHsv(const Rgb& c) {
  double mx = std::max({c[0], c[1], c[2]}), mn = std::min({c[0], c[1], c[2]}), d = mx - mn;
  double h = 0;
  if (d > 0) {
    if (mx == c[0])
      h = (c[1] - c[2]) / d / 6;
    else if (mx == c[1])
      h = (2 + (c[2] - c[0]) / d) / 6;
    else
      h = (4 + (c[0] - c[1]) / d) / 6;
    if (h < 0) h += 1;
  }
  return {h, mx > 0 ? d / mx : 0, mx};
}

Rgb hsvToRgb(const Rgb& hsv) {
  double h = std::fmod(hsv[0], 1.0) * 6, s = hsv[1], v = hsv[2];
  int i = int(std::floor(h)) % 6;
  double f = h - std::floor(h), p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (i) {
    case 0:
      return {v, t, p};
    case 1:
      return {q, v, p};
    case 2:
      return {p, v, t};
    case 3:
      return {p, q, v};
    case 4:
      return {t, p, v};
    default:
      return {v, p, q};
  }
}

// Moreland's Msh space: polar Lab (magnitude, saturation angle, hue angle).
Rgb labToMsh(const Rgb& lab) {
  double m = std::sqrt(lab[0] * lab[0] + lab[1] * lab[1] + lab[2] * lab[2]);
  return {m, m > 0 ? std::acos(lab[0] / m) : 0, std::atan2(lab[2], lab[1])};
}
Rgb mshToLab(const Rgb& msh) {
  return {msh[0] * std::cos(msh[1]), msh[0] * std::sin(msh[1]) * std::cos(msh[2]),
          msh[0] * std::sin(msh[1]) * std::sin(msh[2])};
}
double angleDiff(double a, double b) {
  double d = std::fmod(std::abs(a - b), 2 * kPi);
  return d > kPi ? 2 * kPi - d : d;
}
// Hue to give an unsaturated colour of magnitude m so that the blend towards the saturated
// colour `sat` spins hue smoothly instead of passing through an arbitrary hue.
double adjustHue(const Rgb& sat, double m) {
  if (sat[0] >= m - 0.1) return sat[2];
  double spin = sat[1] * std::sqrt(m * m - sat[0] * sat[0]) / (sat[0] * std::sin(sat[1]));
  return sat[2] > -kPi / 3 ? sat[2] + spin : sat[2] - spin;
}

Rgb diverging(const Rgb& a, const Rgb& b, double t) {
  Rgb m1 = labToMsh(rgbToLab(a)), m2 = labToMsh(rgbToLab(b));
  // Two distinct saturated end colours get white (magnitude >= 88) put between them.
  if (m1[1] > 0.05 && m2[1] > 0.05 && angleDiff(m1[2], m2[2]) > 0.33 * kPi) {
    double mid = std::max({m1[0], m2[0], 88.0});
    if (t < 0.5)
      m2 = {mid, 0, 0}, t = 2 * t;
    else
      m1 = {mid, 0, 0}, t = 2 * t - 1;
  }
  if (m1[1] < 0.05 && m2[1] > 0.05)
    m1[2] = adjustHue(m2, m1[0]);
  else if (m2[1] < 0.05 && m1[1] > 0.05)
    m2[2] = adjustHue(m1, m2[0]);
  Rgb m;
  for (int i = 0; i < 3; ++i) m[i] = (1 - t) * m1[i] + t * m2[i];
  return labToRgb(mshToLab(m));
}

Rgb lerp(const Rgb& a, const Rgb& b, double t) {
  return {a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t};
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

std::optional<ColorMap> namedColorMap(const std::string& name) {
  std::string n = lower(name);
  for (const auto& m : kNamed)
    if (n == m.name) return m.make();
  return std::nullopt;
}

std::vector<std::string> colorMapNames() {
  std::vector<std::string> names;
  for (const auto& m : kNamed) names.emplace_back(m.name);
  return names;
}

Rgb interpolateColor(ColorSpace space, const Rgb& a, const Rgb& b, double t) {
  switch (space) {
    case ColorSpace::RGB:
      return lerp(a, b, t);
    case ColorSpace::HSV:
      return hsvToRgb(lerp(rgbToHsv(a), rgbToHsv(b), t));
    case ColorSpace::Lab:
      return labToRgb(lerp(rgbToLab(a), rgbToLab(b), t));
    case ColorSpace::Diverging:
      return diverging(a, b, t);
  }
  return a;
}

Rgb evaluate(const ColorMap& map, double x) {
  const auto& p = map.points;
  if (p.empty()) return {0, 0, 0};
  if (!(x > p.front().x)) return p.front().rgb;
  if (x >= p.back().x) return p.back().rgb;
  // First point at or past x; the segment ending there holds x (VTK's choice at duplicates).
  auto it = std::lower_bound(p.begin(), p.end(), x,
                             [](const ColorPoint& q, double v) { return q.x < v; });
  const ColorPoint& hi = *it;
  const ColorPoint& lo = *std::prev(it);
  double t = hi.x > lo.x ? (x - lo.x) / (hi.x - lo.x) : 1.0;
  return interpolateColor(map.space, lo.rgb, hi.rgb, t);
}

}  // namespace br

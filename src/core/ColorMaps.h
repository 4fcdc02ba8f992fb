// Built-in colour maps as control points, and the colour spaces that ParaView blends control
// points in (vtkColorTransferFunction's ColorSpace), so ParaView presets look as they do there.
#pragma once
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace br {

using Rgb = std::array<double, 3>;

enum class ColorSpace { RGB, HSV, Lab, Diverging };

struct ColorPoint {
  double x = 0;  // position; the table builder rescales the points' span onto u in [0, 1]
  Rgb rgb{};     // sRGB in [0, 1]
};

struct ColorMap {
  std::vector<ColorPoint> points;  // x non-decreasing, at least one point
  ColorSpace space = ColorSpace::RGB;
};

// The built-in map called `name` (case-insensitive; see colorMapNames()), or nullopt.
std::optional<ColorMap> namedColorMap(const std::string& name);

// Blends a and b at t in [0, 1] the way vtkColorTransferFunction does for `space`
// (HSV without hue wrap, as ParaView sets it; Diverging is Moreland's Msh blend).
Rgb interpolateColor(ColorSpace space, const Rgb& a, const Rgb& b, double t);

// Colour of `map` at x; outside the points' span, the end colours (VTK's clamping).
Rgb evaluate(const ColorMap& map, double x);

}  // namespace br

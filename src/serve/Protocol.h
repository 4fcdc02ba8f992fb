// brickray serve's protocol file: the shared state as JSON (docs/serve.md, The state) merged from
// clients' partial states, checked whole, and turned into the same render state the command line
// builds (a view, a transfer-function spec, render settings, a size).
#pragma once
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/Camera.h"
#include "core/TransferFunction.h"
#include "render/RenderSettings.h"

namespace br {

using Json = nlohmann::ordered_json;

// What checking a state needs to know of the input and the start, fixed for the session.
struct StateRules {
  int timeSteps = 1;
  std::vector<std::string> variables;  // every variable; may be empty (then only `variable`)
  std::string variable;
  Vec3 axis3DScales{1, 1, 1};  // --scale: the bricks' world coordinates are built with them
  int maxImage = 8192;
  std::vector<std::string> compositors;
};

// One frame's state as `brickray render` would hold it after parsing its options.
struct FrameState {
  View3D view;
  TransferFunctionSpec transfer;  // colormap (a name) or colormapJson; opacity; range or ""
  double samplingRate = 1, ert = 0.99;
  bool shade = false, skipEmpty = true;
  std::array<double, 3> background{0, 0, 0};
  std::string compositor = "auto";
  int width = 1024, height = 933;
  int timeStep = 0;
  std::string variable;
};

// `partial` merged into `current` key by key, "view", "transfer" and "options" one level deeper.
// InputError when partial is not an object or one of those is not an object.
Json mergeState(const Json& current, const Json& partial);

// Checks a whole state: unknown keys, wrong types, out-of-range values, a bad opacity SPEC or
// colour map are refused with InputError (one sentence naming the key).
FrameState parseState(const Json& state, const StateRules& rules);

// The state of `f` as JSON (the transfer function's colour map as a name, or the object that
// colormapJson holds).
Json stateJson(const FrameState& f);

// "LO:HI" with both numbers written to round-trip exactly (the --range of the command line).
std::string rangeText(double lo, double hi);

}  // namespace br

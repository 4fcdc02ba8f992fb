// State merge and checks. Every refusal names the key as the viewer sends it ("the state's
// options.samplingRate ...") so the error message tells the user what to change.
#include "serve/Protocol.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/ColorMaps.h"
#include "core/Error.h"
#include "core/ViewFile.h"

namespace br {
namespace {

[[noreturn]] void refuse(const std::string& key, const std::string& why) {
  throw InputError("the state's " + key + " " + why + ".");
}

void onlyKeys(const Json& obj, const std::string& where, const std::vector<std::string>& known) {
  for (const auto& [key, _] : obj.items())
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InputError("the state" + (where.empty() ? std::string() : "'s " + where) +
                       " has the unknown key \"" + key + "\" (known: " + list + ").");
    }
  for (const auto& k : known)
    if (!obj.contains(k))
      throw InputError("the state" + (where.empty() ? std::string() : "'s " + where) +
                       " lacks the key \"" + k + "\".");
}

const Json& object(const Json& j, const std::string& key) {
  if (!j.is_object()) refuse(key, "is not an object");
  return j;
}

double number(const Json& j, const std::string& key, double lo, double hi, bool openLo) {
  if (!j.is_number() || !std::isfinite(j.get<double>())) refuse(key, "is not a finite number");
  const double v = j.get<double>();
  if ((openLo ? !(v > lo) : !(v >= lo)) || !(v <= hi)) {
    char range[96];
    std::snprintf(range, sizeof range, "is outside %s%g, %g]", openLo ? "(" : "[", lo, hi);
    refuse(key, range);
  }
  return v;
}

bool boolean(const Json& j, const std::string& key) {
  if (!j.is_boolean()) refuse(key, "is not true or false");
  return j.get<bool>();
}

int integer(const Json& j, const std::string& key, int lo, int hi) {
  if (!j.is_number_integer()) refuse(key, "is not an integer");
  const auto v = j.get<int64_t>();
  if (v < lo || v > hi)
    refuse(key, "is outside " + std::to_string(lo) + " ... " + std::to_string(hi));
  return int(v);
}

void parseTransfer(const Json& t, FrameState& f) {
  object(t, "transfer");
  onlyKeys(t, "transfer", {"colormap", "opacity", "range"});
  const Json& cm = t["colormap"];
  if (cm.is_string()) {
    // A name only: the engine opens no file a client names.
    if (!namedColorMap(cm.get<std::string>())) {
      std::string names;
      for (const auto& n : colorMapNames()) names += (names.empty() ? "" : ", ") + n;
      std::string why = "\"";  // appended: GCC 12's false -Wrestrict on literal + string chains
      why += cm.get<std::string>();
      why += "\" is not a colour-map name (";
      why += names;
      why += ") nor a ParaView colour-map object";
      refuse("transfer.colormap", why);
    }
    f.transfer.colormap = cm.get<std::string>();
  } else if (cm.is_object() || cm.is_array()) {
    f.transfer.colormapJson = cm.dump();
  } else {
    refuse("transfer.colormap", "is neither a name nor a ParaView colour-map object");
  }
  if (!t["opacity"].is_string()) refuse("transfer.opacity", "is not an opacity SPEC string");
  f.transfer.opacity = t["opacity"].get<std::string>();
  const Json& r = t["range"];
  if (!r.is_null()) {
    if (!r.is_array() || r.size() != 2) refuse("transfer.range", "is neither null nor [lo, hi]");
    const double lo = number(r[0], "transfer.range", -1e300, 1e300, false);
    const double hi = number(r[1], "transfer.range", -1e300, 1e300, false);
    if (!(lo < hi)) refuse("transfer.range", "has lo not below hi");
    f.transfer.range = rangeText(lo, hi);
  }
  try {
    buildTransferFunction(f.transfer);
  } catch (const Error& e) {
    throw InputError(std::string("the state's transfer function is refused: ") + e.what());
  }
}

void parseOptions(const Json& o, const StateRules& rules, FrameState& f) {
  object(o, "options");
  onlyKeys(o, "options", {"samplingRate", "shade", "ert", "skipEmpty", "background", "compositor"});
  f.samplingRate = number(o["samplingRate"], "options.samplingRate", 0, 64, true);
  f.shade = boolean(o["shade"], "options.shade");
  f.ert = number(o["ert"], "options.ert", 0, 1, true);
  f.skipEmpty = boolean(o["skipEmpty"], "options.skipEmpty");
  const Json& bg = o["background"];
  if (!bg.is_array() || bg.size() != 3) refuse("options.background", "is not [r, g, b]");
  for (size_t k = 0; k < 3; ++k) f.background[k] = number(bg[k], "options.background", 0, 1, false);
  const Json& c = o["compositor"];
  if (!c.is_string() || std::find(rules.compositors.begin(), rules.compositors.end(),
                                  c.get<std::string>()) == rules.compositors.end()) {
    std::string names;
    for (const auto& n : rules.compositors) names += (names.empty() ? "" : ", ") + n;
    refuse("options.compositor", "is not one of " + names);
  }
  f.compositor = c.get<std::string>();
}

}  // namespace

std::string rangeText(double lo, double hi) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g:%.17g", lo, hi);
  return b;
}

Json mergeState(const Json& current, const Json& partial) {
  if (!partial.is_object()) throw InputError("the message's state is not an object.");
  Json merged = current;
  for (const auto& [key, val] : partial.items()) {
    if ((key == "view" || key == "transfer" || key == "options") && current.contains(key)) {
      if (!val.is_object()) refuse(key, "is not an object");
      for (const auto& [k, v] : val.items()) merged[key][k] = v;
    } else {
      merged[key] = val;
    }
  }
  return merged;
}

FrameState parseState(const Json& s, const StateRules& rules) {
  if (!s.is_object()) throw InputError("the state is not an object.");
  onlyKeys(s, "", {"view", "transfer", "options", "size", "timeStep", "variable"});
  FrameState f;
  object(s["view"], "view");
  f.view = viewFromJson(s["view"].dump(), View3D{}, "the state's view");
  const Vec3& a = f.view.axis3DScales;
  const Vec3& b = rules.axis3DScales;
  if (a.x != b.x || a.y != b.y || a.z != b.z)
    refuse("view.axis3DScales", "differ from the scales fixed at start (--scale)");
  parseTransfer(s["transfer"], f);
  parseOptions(s["options"], rules, f);
  const Json& size = s["size"];
  if (!size.is_array() || size.size() != 2) refuse("size", "is not [width, height]");
  f.width = integer(size[0], "size", 1, rules.maxImage);
  f.height = integer(size[1], "size", 1, rules.maxImage);
  f.timeStep = integer(s["timeStep"], "timeStep", 0, rules.timeSteps - 1);
  const Json& v = s["variable"];
  if (!v.is_string()) refuse("variable", "is not a string");
  f.variable = v.get<std::string>();
  const bool known = rules.variables.empty()
                         ? f.variable == rules.variable
                         : std::find(rules.variables.begin(), rules.variables.end(), f.variable) !=
                               rules.variables.end();
  if (!known) refuse("variable", "\"" + f.variable + "\" is not a variable of the input");
  return f;
}

Json stateJson(const FrameState& f) {
  Json s;
  s["view"] = Json::parse(viewToJson(f.view));
  Json t;
  if (!f.transfer.colormapJson.empty())
    t["colormap"] = Json::parse(f.transfer.colormapJson);
  else
    t["colormap"] = f.transfer.colormap;
  t["opacity"] = f.transfer.opacity;
  if (f.transfer.range.empty()) {
    t["range"] = nullptr;
  } else {
    const size_t colon = f.transfer.range.find(':');
    t["range"] = Json::array({std::stod(f.transfer.range.substr(0, colon)),
                              std::stod(f.transfer.range.substr(colon + 1))});
  }
  s["transfer"] = t;
  s["options"] = {{"samplingRate", f.samplingRate},
                  {"shade", f.shade},
                  {"ert", f.ert},
                  {"skipEmpty", f.skipEmpty},
                  {"background", {f.background[0], f.background[1], f.background[2]}},
                  {"compositor", f.compositor}};
  s["size"] = {f.width, f.height};
  s["timeStep"] = f.timeStep;
  s["variable"] = f.variable;
  return s;
}

}  // namespace br

// Reads and writes View3D JSON. Strict on purpose: a misspelt key silently ignored would give a
// different picture with no hint why, so every key must be one of VisIt's and of the right type.
#include "core/ViewFile.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/Error.h"
#include "core/FileCheck.h"

namespace br {
namespace {

using nlohmann::json;

// VisIt View3DAttributes fields brickray does not model; named so the refusal can say why.
constexpr const char* kVisItOnly[] = {
    "eyeAngle", "centerOfRotationSet", "centerOfRotation", "axis3DScaleFlag",
    "shear",    "windowValid"};

class Reader {
 public:
  // `subject` names the view in messages: 'view file "v.json"', 'the state\'s view'.
  Reader(std::string subject, json root) : subject_(std::move(subject)), root_(std::move(root)) {}

  [[noreturn]] void fail(const std::string& why) const {
    throw InputError(subject_ + " " + why + ".");
  }

  double number(const json& j, const std::string& key) const {
    if (!j.is_number()) fail("has a \"" + key + "\" that is not a number");
    double v = j.get<double>();
    if (!std::isfinite(v)) fail("has a \"" + key + "\" that is not finite");
    return v;
  }

  template <int N>
  void numbers(const json& j, const std::string& key, double* out) const {
    if (!j.is_array() || j.size() != N)
      fail("has a \"" + key + "\" that is not a list of " + std::to_string(N) + " numbers");
    for (int i = 0; i < N; ++i) out[i] = number(j[size_t(i)], key);
  }

  Vec3 vec3(const json& j, const std::string& key) const {
    double v[3];
    numbers<3>(j, key, v);
    return {v[0], v[1], v[2]};
  }

  View3D read(View3D v) const {
    if (!root_.is_object()) fail("does not hold a JSON object");
    for (const auto& [key, val] : root_.items()) {
      if (key == "focus")
        v.focus = vec3(val, key);
      else if (key == "viewNormal")
        v.viewNormal = vec3(val, key);
      else if (key == "viewUp")
        v.viewUp = vec3(val, key);
      else if (key == "viewAngle")
        v.viewAngle = number(val, key);
      else if (key == "parallelScale")
        v.parallelScale = number(val, key);
      else if (key == "nearPlane")
        v.nearPlane = number(val, key);
      else if (key == "farPlane")
        v.farPlane = number(val, key);
      else if (key == "imagePan")
        numbers<2>(val, key, v.imagePan);
      else if (key == "imageZoom")
        v.imageZoom = number(val, key);
      else if (key == "axis3DScales")
        v.axis3DScales = vec3(val, key);
      else if (key == "perspective") {
        if (!val.is_boolean()) fail("has a \"perspective\" that is not true or false");
        v.perspective = val.get<bool>();
      } else if (std::find_if(std::begin(kVisItOnly), std::end(kVisItOnly),
                              [&](const char* k) { return key == k; }) != std::end(kVisItOnly)) {
        fail("has the VisIt attribute \"" + key + "\", which brickray does not support");
      } else {
        fail("has the unknown key \"" + key +
             "\" (known: focus, viewNormal, viewUp, viewAngle, parallelScale, nearPlane, "
             "farPlane, imagePan, imageZoom, perspective, axis3DScales)");
      }
    }
    check(v);
    return v;
  }

  void check(const View3D& v) const {
    if (!(length(v.viewNormal) > 0)) fail("has a zero viewNormal");
    if (!(length(v.viewUp) > 0)) fail("has a zero viewUp");
    if (!(length(cross(normalize(v.viewUp), normalize(v.viewNormal))) > 1e-6))
      fail("has a viewUp parallel to its viewNormal");
    if (!(v.viewAngle > 0 && v.viewAngle < 180)) fail("has a viewAngle outside (0, 180) degrees");
    if (!(v.parallelScale > 0)) fail("has a parallelScale that is not positive");
    if (!(v.imageZoom > 0)) fail("has an imageZoom that is not positive");
    if (!(v.nearPlane < v.farPlane)) fail("has a nearPlane that is not below its farPlane");
    if (!(v.axis3DScales.x > 0 && v.axis3DScales.y > 0 && v.axis3DScales.z > 0))
      fail("has axis3DScales that are not all positive");
  }

 private:
  std::string subject_;
  json root_;
};

}  // namespace

View3D readViewFile(const std::string& path, const View3D& defaults) {
  requireRegularFile(path, "view file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError("view file \"" + path + "\" cannot be read: " + std::strerror(errno) + ".");
  std::stringstream text;
  text << in.rdbuf();
  json root;
  try {
    root = json::parse(text.str());
  } catch (const json::exception& e) {
    // nlohmann's message is "[json.exception.parse_error.101] parse error at line L, ...".
    std::string msg = e.what();
    if (size_t p = msg.find("] "); p != std::string::npos) msg = msg.substr(p + 2);
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    throw InputError("view file \"" + path + "\" is not valid JSON (" + msg + ").");
  }
  return Reader("view file \"" + path + "\"", std::move(root)).read(defaults);
}

View3D viewFromJson(const std::string& text, const View3D& defaults, const std::string& subject) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception&) {
    throw InputError(subject + " is not valid JSON.");
  }
  return Reader(subject, std::move(root)).read(defaults);
}

View3D readViewFile(const std::string& path) {
  return readViewFile(path, View3D{});
}

std::string viewToJson(const View3D& v) {
  using ordered = nlohmann::ordered_json;  // keeps VisIt's key order in the file
  auto vec = [](const Vec3& a) { return ordered::array({a.x, a.y, a.z}); };
  ordered j;
  j["focus"] = vec(v.focus);
  j["viewNormal"] = vec(v.viewNormal);
  j["viewUp"] = vec(v.viewUp);
  j["viewAngle"] = v.viewAngle;
  j["parallelScale"] = v.parallelScale;
  j["nearPlane"] = v.nearPlane;
  j["farPlane"] = v.farPlane;
  j["imagePan"] = ordered::array({v.imagePan[0], v.imagePan[1]});
  j["imageZoom"] = v.imageZoom;
  j["perspective"] = v.perspective;
  j["axis3DScales"] = vec(v.axis3DScales);
  return j.dump(2) + "\n";
}

}  // namespace br

// View files: a View3D as JSON with exactly VisIt's View3D attribute names (docs/design.md §3).
#pragma once
#include <string>

#include "core/Camera.h"

namespace br {

// Reads a view file. Keys it lacks keep their value in `defaults` (the app passes the default
// view that fits the volume); unknown keys, wrong types and impossible values (zero normal,
// viewUp parallel to viewNormal, viewAngle outside (0, 180), parallelScale or imageZoom not
// positive, nearPlane not below farPlane, axis3DScales not positive) throw InputError.
View3D readViewFile(const std::string& path, const View3D& defaults);
// The same from JSON text held in memory (brickray serve's state); `subject` names it in the
// messages ("the state's view").
View3D viewFromJson(const std::string& text, const View3D& defaults, const std::string& subject);
// The same with View3D{}'s defaults for missing keys.
View3D readViewFile(const std::string& path);

// The view as a JSON object with all eleven keys, numbers written to round-trip exactly.
std::string viewToJson(const View3D& v);

}  // namespace br

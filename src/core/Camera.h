// VisIt's View3D attributes and the Camera the ray caster uses (docs/design.md §3).
#pragma once
#include <string>

#include "core/Vec.h"

namespace br {

// Exactly VisIt's View3DAttributes (the subset that defines the projection).
struct View3D {
  Vec3 focus{0, 0, 0};
  Vec3 viewNormal{0, 0, 1};  // from the focus towards the eye
  Vec3 viewUp{0, 1, 0};
  double viewAngle = 30.0;  // degrees, full vertical angle
  double parallelScale = 1.0;
  double nearPlane = -1.0, farPlane = 1.0;  // offsets from the focus distance
  double imagePan[2] = {0.0, 0.0};          // fraction of the viewport
  double imageZoom = 1.0;
  bool perspective = true;
  Vec3 axis3DScales{1, 1, 1};
};

// VisIt's reset view for a bounding box: focus at the centre, parallelScale the half diagonal,
// looking down -z with y up, near/far planes enclosing the whole box.
View3D defaultView(const Box3d& bounds);
// Rotates the view normal and up about the focus: azimuth about viewUp, elevation about the
// screen's horizontal axis (degrees), as VisIt's Azimuth/Elevation do; zoom multiplies imageZoom.
View3D orbit(const View3D& v, double azimuthDeg, double elevationDeg);
// Rotation about a world axis (0 = X, 1 = Y, 2 = Z) through the focus; the bench rotates this way.
View3D rotateAboutAxis(const View3D& v, int axis, double degrees);

struct Ray {
  Vec3 o, d;  // |d| = 1; t is measured in world units from o
  double tmin = 0, tmax = 0;
};

// The projection derived from a View3D and an image size. Pixel (px, py) has its centre at
// (px + 0.5, py + 0.5); py = 0 is the top row.
class Camera {
 public:
  Camera() = default;
  Camera(const View3D& v, int width, int height);

  // The ray through continuous pixel position (x, y). Perspective rays start at the eye,
  // orthographic rays on the near plane; [tmin, tmax] is the near/far clip range.
  Ray ray(double x, double y) const;
  // Continuous pixel position of a world point; false when the point is not in front of
  // the eye (perspective).
  bool project(const Vec3& p, double& x, double& y) const;

  int width = 0, height = 0;
  bool perspective = true;
  Vec3 eye, forward, right, up;  // orthonormal: forward = -viewNormal
  double distance = 1;           // eye to focus
  double halfHeight = 1;         // half the view height at the focus plane
  double halfWidth = 1;
  double zNear = 0, zFar = 1;  // clip depths along forward, from the eye
  double panX = 0, panY = 0;   // in pixels: the focus projects to (W/2 + panX, H/2 - panY)
};

}  // namespace br

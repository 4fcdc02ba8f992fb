#include "core/Camera.h"

#include <algorithm>
#include <cmath>

#include "core/Error.h"

namespace br {
namespace {

// Rodrigues rotation of v about unit axis k.
Vec3 rotate(Vec3 v, Vec3 k, double rad) {
  double c = std::cos(rad), s = std::sin(rad);
  return v * c + cross(k, v) * s + k * (dot(k, v) * (1 - c));
}
}  // namespace

View3D defaultView(const Box3d& b) {
  View3D v;
  v.focus = (b.lo + b.hi) * 0.5;
  Vec3 ext = b.hi - b.lo;
  double r = 0.5 * length(ext);
  if (!(r > 0)) r = 1;
  v.parallelScale = r;
  v.nearPlane = -2 * r;
  v.farPlane = 2 * r;
  return v;
}

View3D orbit(const View3D& v, double azimuthDeg, double elevationDeg) {
  View3D o = v;
  Vec3 n = normalize(v.viewNormal), up = normalize(v.viewUp);
  // As vtkCamera: Azimuth turns the eye about viewUp; Elevation turns it about -(screen right),
  // so a positive elevation raises the eye and looks down on the focus.
  n = rotate(n, up, azimuthDeg * kPi / 180);
  Vec3 right = normalize(cross(up, n));
  n = rotate(n, right, -elevationDeg * kPi / 180);
  up = normalize(cross(n, right));
  o.viewNormal = n;
  o.viewUp = up;
  return o;
}

View3D rotateAboutAxis(const View3D& v, int axis, double degrees) {
  View3D o = v;
  Vec3 k;
  k[axis] = 1;
  o.viewNormal = rotate(v.viewNormal, k, degrees * kPi / 180);
  o.viewUp = rotate(v.viewUp, k, degrees * kPi / 180);
  return o;
}

Camera::Camera(const View3D& v, int w, int h) : width(w), height(h), perspective(v.perspective) {
  BR_CHECK(w > 0 && h > 0);
  Vec3 n = normalize(v.viewNormal);
  if (!(length(n) > 0)) n = {0, 0, 1};
  Vec3 upHint = v.viewUp;
  right = normalize(cross(upHint, n));
  if (!(length(right) > 0.5)) {  // viewUp parallel to viewNormal: pick any perpendicular
    upHint = std::abs(n.y) < 0.9 ? Vec3{0, 1, 0} : Vec3{1, 0, 0};
    right = normalize(cross(upHint, n));
  }
  up = cross(n, right);
  forward = n * -1.0;
  double angle = std::clamp(v.viewAngle, 1e-3, 179.0);
  distance = v.parallelScale / std::tan(angle * kPi / 360.0);
  eye = v.focus + n * distance;
  double zoom = v.imageZoom > 0 ? v.imageZoom : 1.0;
  halfHeight = v.parallelScale / zoom;
  halfWidth = halfHeight * double(w) / double(h);
  zNear = distance + v.nearPlane;
  zFar = distance + v.farPlane;
  if (perspective) zNear = std::max(zNear, 1e-6 * distance);
  // VisIt's image-space transform is x' = zoom * x_ndc + 2 * pan * zoom: the pan is a fraction
  // of the unzoomed view, so on screen it moves by pan * zoom of the viewport.
  panX = v.imagePan[0] * zoom * w;
  panY = v.imagePan[1] * zoom * h;
}

Ray Camera::ray(double x, double y) const {
  // Screen offsets of the pixel from the focus in world units at the focus plane.
  double sx = ((x - panX) / width * 2.0 - 1.0) * halfWidth;
  double sy = (1.0 - (y + panY) / height * 2.0) * halfHeight;
  Ray r;
  if (perspective) {
    Vec3 p = eye + forward * distance + right * sx + up * sy;
    r.o = eye;
    r.d = normalize(p - eye);
    double c = dot(r.d, forward);
    r.tmin = zNear / c;
    r.tmax = zFar / c;
  } else {
    r.o = eye + forward * zNear + right * sx + up * sy;
    r.d = forward;
    r.tmin = 0;
    r.tmax = zFar - zNear;
  }
  return r;
}

bool Camera::project(const Vec3& p, double& x, double& y) const {
  Vec3 q = p - eye;
  double z = dot(q, forward);
  double sx = dot(q, right), sy = dot(q, up);
  if (perspective) {
    if (!(z > 0)) return false;
    sx *= distance / z;
    sy *= distance / z;
  }
  x = (sx / halfWidth + 1.0) * 0.5 * width + panX;
  y = (1.0 - sy / halfHeight) * 0.5 * height - panY;
  return true;
}

}  // namespace br

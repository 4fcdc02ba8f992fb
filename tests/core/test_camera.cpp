// The camera against VisIt's definition (docs/design.md §3), with every expected number worked
// out by hand in the comments. Sources read for the definition:
//  - visit-dav/visit src/avt/View/avtView3D.C, SetViewInfoFromView: eye = focus +
//    normalize(viewNormal) * parallelScale / tan(viewAngle / 2); VTK clipping range
//    (nearPlane + d, farPlane + d) from the eye.
//  - src/avt/View/avtViewInfo.C, SetCameraFromView: parallel scale = parallelScale, vertical view
//    angle = viewAngle (VTK's default, so width = height * aspect), imageZoom scales x and y.
//  - src/avt/Filters/avtWorldSpaceToImageSpaceTransform.C, CalculateTransform (VisIt's own ray
//    caster): image x' = imageZoom * x_ndc + 2 * imagePan[0] * imageZoom, likewise y. So the
//    focus lands at W/2 + imagePan[0]*imageZoom*W, and imagePan[1] > 0 moves it up. The X-ray
//    filter (avtXRayFilter::CalculateLines) and the rubber-band zoom (Zoom3D::ZoomCamera,
//    imagePan -= boxCentre / imageZoom) agree with that sign and with the zoom factor.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/Camera.h"

namespace br {
namespace {

constexpr double kEps = 1e-9;

void expectVec(const Vec3& a, const Vec3& b, double eps = kEps) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

Vec3 projectOrDie(const Camera& c, const Vec3& p) {
  double x = 0, y = 0;
  EXPECT_TRUE(c.project(p, x, y));
  return {x, y, 0};
}

// focus 0, looking down -z with y up, viewAngle 90 so that d = parallelScale / tan(45) = 1.
View3D squareView(bool perspective) {
  View3D v;
  v.viewAngle = 90;
  v.parallelScale = 1;
  v.nearPlane = -0.5;
  v.farPlane = 0.5;
  v.perspective = perspective;
  return v;
}

TEST(Camera, EyeFollowsVisItFormula) {
  // 1 / tan(15 deg) = 2 + sqrt(3); viewNormal (0,0,2) normalises to z.
  View3D v;
  v.focus = {1, 2, 3};
  v.viewNormal = {0, 0, 2};
  v.parallelScale = 1;
  Camera c(v, 64, 64);
  expectVec(c.eye, {1, 2, 3 + 2 + std::sqrt(3.0)});
  EXPECT_NEAR(c.distance, 2 + std::sqrt(3.0), kEps);
  // viewNormal (1,1,0) -> (1,1,0)/sqrt2; viewAngle 60: d = 2 / tan(30) = 2 sqrt3;
  // eye offset = 2 sqrt3 / sqrt2 * (1,1,0) = sqrt6 * (1,1,0).
  v.viewNormal = {1, 1, 0};
  v.viewAngle = 60;
  v.parallelScale = 2;
  Camera c2(v, 64, 64);
  expectVec(c2.eye, {1 + std::sqrt(6.0), 2 + std::sqrt(6.0), 3});
  expectVec(c2.forward, {-1 / std::sqrt(2.0), -1 / std::sqrt(2.0), 0});
}

TEST(Camera, FrameIsOrthonormalAndUpIsOrthogonalised) {
  // viewUp (0,1,1) is not perpendicular to z: right = up x n = (1,0,0), up = n x right = y,
  // which is what vtkCamera::OrthogonalizeViewUp gives.
  View3D v;
  v.viewUp = {0, 1, 1};
  Camera c(v, 10, 10);
  expectVec(c.right, {1, 0, 0});
  expectVec(c.up, {0, 1, 0});
  expectVec(c.forward, {0, 0, -1});
}

TEST(Camera, PerspectiveProjectionOfBoxCorners) {
  // 200x100 image: halfHeight = parallelScale = 1 at the focus plane, halfWidth = 2 (aspect 2).
  // Eye (0,0,1). A point at depth z from the eye scales by d / z = 1 / z onto the focus plane;
  // then x = (sx / 2 + 1) * 100, y = (1 - sy) * 50.
  Camera c(squareView(true), 200, 100);
  expectVec(projectOrDie(c, {0, 0, 0}), {100, 50, 0});
  expectVec(projectOrDie(c, {0.5, 0.25, 0}), {125, 37.5, 0});
  // Corners of [-0.5, 0.5]^3. Front face z = 0.5: depth 0.5, scale 2 -> (+-1, +-1).
  expectVec(projectOrDie(c, {0.5, 0.5, 0.5}), {150, 0, 0});
  expectVec(projectOrDie(c, {-0.5, -0.5, 0.5}), {50, 100, 0});
  // Back face z = -0.5: depth 1.5, scale 2/3 -> (+-1/3, +-1/3): x = 100 +- 100/6, y = 50 -+ 50/3.
  expectVec(projectOrDie(c, {0.5, 0.5, -0.5}), {100 + 100.0 / 6, 50 - 50.0 / 3, 0});
  expectVec(projectOrDie(c, {-0.5, -0.5, -0.5}), {100 - 100.0 / 6, 50 + 50.0 / 3, 0});
  // On or behind the eye plane: not projectable.
  double x, y;
  EXPECT_FALSE(c.project(c.eye + c.right * 0.5, x, y));
  EXPECT_FALSE(c.project({0.3, 0, 2}, x, y));
}

TEST(Camera, OrthographicProjectionIgnoresDepth) {
  // Same view, orthographic: screen offset = world offset; x = (sx/2+1)*100, y = (1-sy)*50.
  Camera c(squareView(false), 200, 100);
  for (double z : {-0.5, 0.5, 3.0}) {
    expectVec(projectOrDie(c, {0.5, 0.5, z}), {125, 25, 0});
    expectVec(projectOrDie(c, {-0.5, -0.5, z}), {75, 75, 0});
  }
}

TEST(Camera, PerspectiveRaysAtImageCorners) {
  // Pixel position (0,0) is the top-left corner: focus-plane point (-halfWidth, +halfHeight, 0)
  // = (-2, 1, 0); from the eye (0,0,1) the direction is (-2, 1, -1) / sqrt6. cos to forward is
  // 1/sqrt6, so the planar clip depths 0.5 and 1.5 (d + nearPlane, d + farPlane) are reached at
  // t = 0.5 sqrt6 and 1.5 sqrt6.
  Camera c(squareView(true), 200, 100);
  const double s6 = std::sqrt(6.0);
  Ray r = c.ray(0, 0);
  expectVec(r.o, {0, 0, 1});
  expectVec(r.d, {-2 / s6, 1 / s6, -1 / s6});
  EXPECT_NEAR(r.tmin, 0.5 * s6, kEps);
  EXPECT_NEAR(r.tmax, 1.5 * s6, kEps);
  Ray r2 = c.ray(200, 100);  // bottom-right corner
  expectVec(r2.d, {2 / s6, -1 / s6, -1 / s6});
  Ray rc = c.ray(100, 50);  // centre: straight through the focus
  expectVec(rc.d, {0, 0, -1});
  EXPECT_NEAR(rc.tmin, 0.5, kEps);
  EXPECT_NEAR(rc.tmax, 1.5, kEps);
}

TEST(Camera, OrthographicRaysAtImageCorners) {
  // Rays parallel to -viewNormal starting on the near plane (depth 0.5, z = 0.5), covering
  // depths 0.5..1.5: top-left corner starts at (-2, 1, 0.5) and runs t in [0, 1].
  Camera c(squareView(false), 200, 100);
  Ray r = c.ray(0, 0);
  expectVec(r.o, {-2, 1, 0.5});
  expectVec(r.d, {0, 0, -1});
  EXPECT_NEAR(r.tmin, 0, kEps);
  EXPECT_NEAR(r.tmax, 1, kEps);
  expectVec(c.ray(200, 100).o, {2, -1, 0.5});
}

TEST(Camera, ZoomDividesTheViewHeight) {
  // imageZoom 2: view height at the focus is 2 * 1 / 2 = 1, halfHeight 0.5, halfWidth 1.
  View3D v = squareView(false);
  v.imageZoom = 2;
  Camera c(v, 200, 100);
  EXPECT_NEAR(c.halfHeight, 0.5, kEps);
  expectVec(projectOrDie(c, {0, 0.5, 0}), {100, 0, 0});
  expectVec(projectOrDie(c, {0.25, 0, 0}), {125, 50, 0});
  // Perspective: same at the focus plane.
  v.perspective = true;
  Camera cp(v, 200, 100);
  expectVec(projectOrDie(cp, {0, 0.5, 0}), {100, 0, 0});
}

TEST(Camera, PanMovesTheFocusByPanTimesZoomOfTheViewport) {
  // VisIt's ray caster: x' = zoom * x_ndc + 2 * pan * zoom, column = (x' + 1) / 2 * W.
  // The focus (x_ndc = 0) lands at W/2 + pan[0] * zoom * W, and at H/2 - pan[1] * zoom * H rows.
  for (bool persp : {true, false}) {
    View3D v = squareView(persp);
    v.imagePan[0] = 0.1;
    v.imagePan[1] = 0.2;
    Camera c1(v, 200, 100);  // zoom 1: (100 + 20, 50 - 20)
    expectVec(projectOrDie(c1, {0, 0, 0}), {120, 30, 0});
    v.imageZoom = 2;
    Camera c2(v, 200, 100);  // zoom 2: (100 + 40, 50 - 40)
    expectVec(projectOrDie(c2, {0, 0, 0}), {140, 10, 0});
    // (0.5, 0, 0): x_ndc = 0.5 / halfWidth(unzoomed 2) = 0.25; x' = 0.5 + 0.4 = 0.9 -> 190.
    expectVec(projectOrDie(c2, {0.5, 0, 0}), {190, 10, 0});
    // And the ray through that pixel goes through the focus.
    Ray r = c2.ray(140, 10);
    Vec3 q = r.o + r.d * dot(Vec3{0, 0, 0} - r.o, r.d);
    expectVec(q, {0, 0, 0});
  }
}

TEST(Camera, VerticalViewAngleIsKeptForAnyAspect) {
  // Tall image 100x200: halfHeight stays parallelScale (VTK's vertical view angle),
  // halfWidth = 1 * 100 / 200 = 0.5.
  Camera c(squareView(false), 100, 200);
  expectVec(projectOrDie(c, {0, 1, 0}), {50, 0, 0});
  expectVec(projectOrDie(c, {0.5, 0, 0}), {100, 100, 0});
  Camera cp(squareView(true), 100, 200);
  expectVec(projectOrDie(cp, {0, 1, 0}), {50, 0, 0});
  expectVec(projectOrDie(cp, {0.5, 0, 0}), {100, 100, 0});
}

TEST(Camera, NearPlaneBehindTheEyeIsClampedForPerspective) {
  // d = 1, nearPlane = -3: d + nearPlane = -2 is behind the eye; rays start just past it.
  View3D v = squareView(true);
  v.nearPlane = -3;
  Camera c(v, 10, 10);
  EXPECT_GT(c.zNear, 0);
  EXPECT_LT(c.zNear, 1e-3);
  EXPECT_NEAR(c.zFar, 1.5, kEps);
}

TEST(Camera, RayAndProjectAreInverse) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 200; ++i) {
    View3D v;
    v.focus = {u(rng), u(rng), u(rng)};
    v.viewNormal = {u(rng), u(rng), u(rng) + 2};
    v.viewUp = {u(rng), 1, u(rng)};
    v.viewAngle = 20 + 40 * (u(rng) + 1);
    v.parallelScale = 1 + u(rng) * 0.5;
    v.imageZoom = 1.5 + u(rng);
    v.imagePan[0] = 0.2 * u(rng);
    v.imagePan[1] = 0.2 * u(rng);
    v.perspective = i % 2 == 0;
    Camera c(v, 64 + i, 48 + 2 * i);
    double px = (u(rng) + 1) / 2 * c.width, py = (u(rng) + 1) / 2 * c.height;
    Ray r = c.ray(px, py);
    EXPECT_NEAR(length(r.d), 1, 1e-12);
    Vec3 p = r.o + r.d * (0.5 * (r.tmin + r.tmax));
    double x, y;
    ASSERT_TRUE(c.project(p, x, y));
    EXPECT_NEAR(x, px, 1e-7);
    EXPECT_NEAR(y, py, 1e-7);
  }
}

TEST(Camera, DefaultViewMatchesVisItReset) {
  // Box [0,2]x[0,4]x[0,4]: centre (1,2,2), half diagonal 0.5 * sqrt(4 + 16 + 16) = 3;
  // VisIt's reset view has parallelScale = 3, near/far = -+2 * 3, normal z, up y, 30 degrees.
  View3D v = defaultView({{0, 0, 0}, {2, 4, 4}});
  expectVec(v.focus, {1, 2, 2});
  EXPECT_NEAR(v.parallelScale, 3, kEps);
  EXPECT_NEAR(v.nearPlane, -6, kEps);
  EXPECT_NEAR(v.farPlane, 6, kEps);
  expectVec(v.viewNormal, {0, 0, 1});
  expectVec(v.viewUp, {0, 1, 0});
  EXPECT_EQ(v.viewAngle, 30);
  // A degenerate (point) box still gives a usable view.
  EXPECT_GT(defaultView({{1, 1, 1}, {1, 1, 1}}).parallelScale, 0);
}

TEST(Camera, DefaultViewShowsTheWholeBox) {
  // Near-cubic boxes in both projections, square and wide images: all 8 corners on screen and
  // between the clip planes.
  const Box3d boxes[] = {{{0, 0, 0}, {1, 1, 1}}, {{-3, 0, 1}, {3, 4, 5}}, {{0, 0, 0}, {2, 1, 1}}};
  for (const auto& b : boxes)
    for (bool persp : {true, false})
      for (int w : {100, 200}) {
        View3D v = defaultView(b);
        v.perspective = persp;
        Camera c(v, w, 100);
        for (int k = 0; k < 8; ++k) {
          Vec3 p{k & 1 ? b.hi.x : b.lo.x, k & 2 ? b.hi.y : b.lo.y, k & 4 ? b.hi.z : b.lo.z};
          double x, y;
          ASSERT_TRUE(c.project(p, x, y));
          EXPECT_GE(x, 0);
          EXPECT_LE(x, w);
          EXPECT_GE(y, 0);
          EXPECT_LE(y, 100);
          double depth = dot(p - c.eye, c.forward);
          EXPECT_GT(depth, c.zNear);
          EXPECT_LT(depth, c.zFar);
        }
      }
}

TEST(Camera, OrbitAzimuthAndElevationFollowVtkCamera) {
  // vtkCamera::Azimuth(a) turns the eye about viewUp: from +z, azimuth 90 puts it on +x.
  View3D v;
  v.focus = {1, 1, 1};
  View3D a = orbit(v, 90, 0);
  expectVec(a.viewNormal, {1, 0, 0});
  expectVec(a.viewUp, {0, 1, 0});
  expectVec(a.focus, {1, 1, 1});
  // vtkCamera::Elevation(e) turns the eye about -(view right) = -x: positive elevation raises
  // the eye. From +z, elevation 30 gives normal (0, sin30, cos30) and the up vector tilts back
  // to (0, cos30, -sin30); elevation 90 looks straight down with up = -z.
  View3D e = orbit(v, 0, 30);
  expectVec(e.viewNormal, {0, 0.5, std::sqrt(3.0) / 2});
  expectVec(e.viewUp, {0, std::sqrt(3.0) / 2, -0.5});
  View3D e90 = orbit(v, 0, 90);
  expectVec(e90.viewNormal, {0, 1, 0});
  expectVec(e90.viewUp, {0, 0, -1});
  // Azimuth then elevation: normal (1,0,0) then raised by 45 degrees: (cos45, sin45, 0).
  View3D ae = orbit(v, 90, 45);
  expectVec(ae.viewNormal, {std::sqrt(0.5), std::sqrt(0.5), 0});
  // Undoing an azimuth restores the view.
  View3D back = orbit(orbit(v, 37, 0), -37, 0);
  expectVec(back.viewNormal, v.viewNormal);
  expectVec(back.viewUp, v.viewUp);
}

TEST(Camera, OrbitKeepsAnOrthonormalFrame) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-180, 180);
  View3D v;
  for (int i = 0; i < 50; ++i) {
    v = orbit(v, u(rng), u(rng) / 2.1);
    EXPECT_NEAR(length(v.viewNormal), 1, 1e-9);
    EXPECT_NEAR(length(v.viewUp), 1, 1e-9);
    EXPECT_NEAR(dot(v.viewNormal, v.viewUp), 0, 1e-9);
  }
}

TEST(Camera, RotateAboutWorldAxes) {
  // Right-hand rotations of normal z and up y by 90 degrees:
  //  about X: z -> x cross z = -y, y -> x cross y = z;
  //  about Y: z -> y cross z = x, y stays;
  //  about Z: z stays, y -> z cross y = -x.
  View3D v;
  View3D rx = rotateAboutAxis(v, 0, 90);
  expectVec(rx.viewNormal, {0, -1, 0});
  expectVec(rx.viewUp, {0, 0, 1});
  View3D ry = rotateAboutAxis(v, 1, 90);
  expectVec(ry.viewNormal, {1, 0, 0});
  expectVec(ry.viewUp, {0, 1, 0});
  View3D rz = rotateAboutAxis(v, 2, 90);
  expectVec(rz.viewNormal, {0, 0, 1});
  expectVec(rz.viewUp, {-1, 0, 0});
  // A full turn in 36 steps (the bench's orbit) comes back to the start.
  View3D w = v;
  for (int i = 0; i < 36; ++i) w = rotateAboutAxis(w, 0, 10);
  expectVec(w.viewNormal, v.viewNormal, 1e-12);
  expectVec(w.viewUp, v.viewUp, 1e-12);
}

}  // namespace
}  // namespace br

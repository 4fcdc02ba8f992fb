// VisIt View3D arithmetic for the viewer's camera controls: trackball orbit, pan, zoom and the
// six axis views, each a pure function from one View3D (docs/serve.md, design.md §3) to the next.

export const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
export const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
export const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                                a[0] * b[1] - a[1] * b[0]];
export function normalize(a) {
  const l = Math.hypot(a[0], a[1], a[2]);
  return l > 0 ? scale(a, 1 / l) : [0, 0, 0];
}

// The camera's screen axes as brickray's Camera builds them: right = up x normal, up = normal x right.
export function frame(view) {
  const n = normalize(view.viewNormal);
  let right = normalize(cross(view.viewUp, n));
  if (Math.hypot(...right) < 0.5) right = normalize(cross(Math.abs(n[1]) < 0.9 ? [0, 1, 0] : [1, 0, 0], n));
  return { n, right, up: cross(n, right) };
}

// Rodrigues' rotation of v about the unit axis k by angle (radians).
export function rotate(v, k, angle) {
  const c = Math.cos(angle), s = Math.sin(angle);
  return add(add(scale(v, c), scale(cross(k, v), s)), scale(k, dot(k, v) * (1 - c)));
}

// A point of the virtual trackball (Bell's: a sphere that becomes a hyperbola towards the rim, so
// a drag that leaves the ball still turns smoothly) for screen coordinates in [-1, 1], y up.
function ballPoint(x, y) {
  const d2 = x * x + y * y, r2 = 0.64;  // ball radius 0.8 of the half viewport
  const z = d2 <= r2 / 2 ? Math.sqrt(r2 - d2) : r2 / 2 / Math.sqrt(d2);
  return normalize([x, y, z]);
}

// Orbit: the drag from (x0, y0) to (x1, y1) (screen coordinates in [-1, 1], y up) turns the volume
// with the trackball, i.e. the camera turns the other way about the focus.
export function orbit(view, x0, y0, x1, y1) {
  const p0 = ballPoint(x0, y0), p1 = ballPoint(x1, y1);
  const axisCam = cross(p0, p1);
  const s = Math.hypot(...axisCam);
  if (!(s > 1e-9)) return view;
  const angle = Math.atan2(s, dot(p0, p1));
  const f = frame(view);
  const axis = normalize(add(add(scale(f.right, axisCam[0]), scale(f.up, axisCam[1])), scale(f.n, axisCam[2])));
  return { ...view, viewNormal: tidy(rotate(f.n, axis, -angle)), viewUp: tidy(rotate(f.up, axis, -angle)) };
}

// Pan by a drag of (dx, dy) pixels on a w x h picture: VisIt's imagePan, a fraction of the unzoomed
// viewport (brickray's Camera moves the picture by imagePan * imageZoom * size pixels).
export function pan(view, dx, dy, w, h) {
  const z = view.imageZoom > 0 ? view.imageZoom : 1;
  return { ...view, imagePan: [round(view.imagePan[0] + dx / (z * w)), round(view.imagePan[1] - dy / (z * h))] };
}

// Zoom by a factor (> 1 brings the volume closer), VisIt's imageZoom, kept in a sane range.
export function zoom(view, factor) {
  return { ...view, imageZoom: round(Math.min(1e4, Math.max(1e-3, view.imageZoom * factor))) };
}

// The six axis views: the eye on the +/- side of an axis, looking at the focus; z is up for the
// x and y views, y for the z views (ParaView's buttons). Focus, zoom and pan stay.
export const AXES = {
  '+x': { viewNormal: [1, 0, 0], viewUp: [0, 0, 1] },
  '-x': { viewNormal: [-1, 0, 0], viewUp: [0, 0, 1] },
  '+y': { viewNormal: [0, 1, 0], viewUp: [0, 0, 1] },
  '-y': { viewNormal: [0, -1, 0], viewUp: [0, 0, 1] },
  '+z': { viewNormal: [0, 0, 1], viewUp: [0, 1, 0] },
  '-z': { viewNormal: [0, 0, -1], viewUp: [0, 1, 0] },
};
export function axisView(view, name) {
  const a = AXES[name];
  if (!a) throw new Error(`unknown axis view ${name}`);
  return { ...view, viewNormal: [...a.viewNormal], viewUp: [...a.viewUp] };
}

// Numbers short enough to read in a view file, still exact as written (JSON keeps every digit).
function round(x) { return Math.abs(x) < 1e-12 ? 0 : Number(x.toPrecision(12)); }
function tidy(v) { return v.map(round); }

// Turn the camera about the focus: azimuth degrees about the view up, elevation about the screen's
// horizontal axis (the keyboard's arrows; the CLI's --azimuth and --elevation act alike).
export function turn(view, azimuth, elevation) {
  const f = frame(view), a = azimuth * Math.PI / 180, e = elevation * Math.PI / 180;
  let n = rotate(f.n, f.up, a), up = f.up;
  const right = rotate(f.right, f.up, a);
  n = rotate(n, right, -e);
  up = rotate(up, right, -e);
  return { ...view, viewNormal: tidy(n), viewUp: tidy(up) };
}

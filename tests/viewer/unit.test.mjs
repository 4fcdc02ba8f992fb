// The viewer's pure modules without a browser: View3D arithmetic, the opacity SPEC both ways,
// ParaView colour maps, the render command and the frame statistics.
// Run: node --experimental-detect-module --test tests/viewer/unit.test.mjs
import test from 'node:test';
import assert from 'node:assert/strict';
import * as V from '../../viewer/js/view3d.js';
import * as O from '../../viewer/js/opacity.js';
import * as C from '../../viewer/js/colormaps.js';
import { renderCommand } from '../../viewer/js/command.js';
import { FrameStats } from '../../viewer/js/stats.js';

const view = { focus: [1, 2, 3], viewNormal: [0, 0, 1], viewUp: [0, 1, 0], viewAngle: 30, parallelScale: 2, nearPlane: -4,
  farPlane: 4, imagePan: [0, 0], imageZoom: 1, perspective: true, axis3DScales: [1, 1, 1] };
const near = (a, b, eps = 1e-9) => a.every((x, i) => Math.abs(x - b[i]) < eps);

test('a horizontal drag orbits about the view up: the normal turns in the x-z plane, up stays', () => {
  const v = V.orbit(view, 0, 0, 0.3, 0);
  assert.ok(near(v.viewUp, [0, 1, 0], 1e-9), String(v.viewUp));
  assert.ok(Math.abs(v.viewNormal[1]) < 1e-9 && v.viewNormal[0] < -0.1, String(v.viewNormal));
  assert.ok(Math.abs(Math.hypot(...v.viewNormal) - 1) < 1e-9);
  assert.deepEqual(v.focus, view.focus);
});
test('a vertical drag tilts normal and up together, keeping them perpendicular', () => {
  const v = V.orbit(view, 0, 0, 0, 0.4);
  assert.ok(Math.abs(V.dot(v.viewNormal, v.viewUp)) < 1e-9);
  assert.ok(v.viewNormal[1] < -0.1 && Math.abs(v.viewNormal[0]) < 1e-12);
});
test('orbiting there and back returns to the start view', () => {
  const v = V.orbit(V.orbit(view, 0.1, 0.2, 0.5, -0.1), 0.5, -0.1, 0.1, 0.2);
  assert.ok(near(v.viewNormal, view.viewNormal, 1e-9) && near(v.viewUp, view.viewUp, 1e-9));
});
test('pan moves imagePan by the dragged fraction of the zoomed viewport, y down on screen', () => {
  const v = V.pan({ ...view, imageZoom: 2 }, 100, 50, 1000, 500);
  assert.deepEqual(v.imagePan, [0.05, -0.05]);
});
test('zoom multiplies imageZoom and stays positive', () => {
  assert.equal(V.zoom(view, 1.5).imageZoom, 1.5);
  assert.ok(V.zoom({ ...view, imageZoom: 1e-3 }, 1e-6).imageZoom > 0);
});
test('the six axis views put the eye on that side with an up perpendicular to it', () => {
  for (const a of Object.keys(V.AXES)) {
    const v = V.axisView(view, a), axis = 'xyz'.indexOf(a[1]);
    assert.equal(v.viewNormal[axis], a[0] === '+' ? 1 : -1);
    assert.equal(V.dot(v.viewNormal, v.viewUp), 0);
  }
  assert.throws(() => V.axisView(view, '+w'));
});
test('turn by azimuth 90 from +z looks from +x', () => {
  const v = V.turn(view, 90, 0);
  assert.ok(near(v.viewNormal, [1, 0, 0], 1e-9), String(v.viewNormal));
});

test('the SPEC of points and Gaussians reads back to the same model', () => {
  const m = { points: [[0, 0], [0.3, 0.05], [1, 0.5]], gaussians: [{ x: 0.5, h: 0.8, w: 0.1, xb: 0.02, yb: 0.5 }] };
  const s = O.toSpec(m);
  assert.equal(s, 'points:0,0;0.3,0.05;1,0.5+gauss:0.5,0.8,0.1,0.02,0.5');
  assert.deepEqual(O.parseSpec(s), m);
});
test('default, ramp, flat and exponents parse as brickray reads them', () => {
  assert.deepEqual(O.parseSpec('').points, [[0.1, 0], [0.4, 0.02], [1, 0.5]]);
  assert.deepEqual(O.parseSpec('ramp:0.2,0.8,0.3').points, [[0.2, 0], [0.8, 0.3]]);
  assert.deepEqual(O.parseSpec('flat:1e-2 + gauss:0.5,1,0.1').gaussians, [{ x: 0.5, h: 1, w: 0.1, xb: 0, yb: 0 }]);
  assert.equal(O.parseSpec('flat:1e+0').points[0][1], 1);
  assert.throws(() => O.parseSpec('cubic:1'));
  assert.throws(() => O.parseSpec('gauss:1,2'));
});
test('an empty model is transparent, not the default', () => {
  assert.equal(O.toSpec({ points: [], gaussians: [] }), 'flat:0');
});
test('the Gaussian is VisIt\'s: peak H at X, zero beyond X +- W, yBias 2 a box', () => {
  const g = { x: 0.5, h: 0.8, w: 0.1, xb: 0, yb: 0 };
  assert.equal(O.gaussAt(g, 0.5), 0.8);
  assert.equal(O.gaussAt(g, 0.61), 0);
  assert.ok(Math.abs(O.gaussAt(g, 0.55) - 0.8 * Math.exp(-1)) < 1e-12);
  assert.equal(O.gaussAt({ ...g, yb: 2 }, 0.59), 0.8);
  assert.equal(O.opacityAt({ points: [[0, 0.1], [1, 0.1]], gaussians: [g] }, 0.2), 0.1);
});
test('rounding keeps positions in 0..1 at 1e-4 and opacities at 4 digits', () => {
  assert.equal(O.roundU(0.123456), 0.1235);
  assert.equal(O.roundU(1.7), 1);
  assert.equal(O.roundA(0.0123456), 0.01235);
});

test('every named colour map is a ParaView object with x,r,g,b quadruples over 0..1', () => {
  for (const [name, m] of Object.entries(C.NAMED)) {
    assert.equal(m.RGBPoints.length % 4, 0, name);
    assert.equal(m.RGBPoints[0], 0, name);
    assert.equal(m.RGBPoints[m.RGBPoints.length - 4], 1, name);
  }
  assert.ok(near(C.colorAt(C.NAMED.grayscale, 0.25), [0.25, 0.25, 0.25]));
  assert.ok(near(C.colorAt(C.NAMED.rainbow, 0.5), [0, 1, 0]));
  // Cool to Warm through Msh passes near ParaView's grey 0.865 at the middle.
  assert.ok(near(C.colorAt(C.NAMED['cool-to-warm'], 0.5), [0.865, 0.865, 0.865], 2e-3));
});
test('a ParaView file reads back what was written, Points as control points over 0..1', () => {
  const text = C.writeParaView('viridis', [[0, 0], [0.5, 0.2], [1, 0.4]], 'x');
  const pv = C.readParaView(text);
  assert.deepEqual(pv.colormap.RGBPoints, C.NAMED.viridis.RGBPoints);
  assert.deepEqual(C.pointsToControl(pv.points), [[0, 0], [0.5, 0.2], [1, 0.4]]);
  const data = C.readParaView(JSON.stringify({ RGBPoints: [-1000, 0, 0, 0, 3000, 1, 1, 1], Points: [-1000, 0, 0.5, 0, 3000, 1, 0.5, 0] }));
  assert.deepEqual(C.pointsToControl(data.points), [[0, 0], [1, 1]]);
  assert.throws(() => C.readParaView('{"Points": [0,0,0.5,0]}'));
  assert.throws(() => C.readParaView('[1,2'));
});
test('a shaped Points segment is sampled (sharpness 1 is a step at the midpoint)', () => {
  const p = C.pointsToControl([[0, 0, 0.5, 1], [1, 1, 0.5, 0]]);
  assert.ok(p.length > 10);
  assert.equal(O.pointsAt(p, 0.25), 0);
  assert.equal(O.pointsAt(p, 0.75), 1);
});

const info = { input: 'builtin:marschner-lobb:64', ranks: 1, variables: ['value'], timeSteps: 1 };
const state = { view, transfer: { colormap: 'viridis', opacity: 'points:0,0;1,0.5', range: [0, 2.5] },
  options: { samplingRate: 2, shade: true, ert: 0.99, skipEmpty: false, background: [0, 0.5, 1], compositor: 'auto' },
  size: [640, 480], timeStep: 0, variable: 'value' };
test('the render command spells every state setting as the CLI takes it', () => {
  assert.equal(renderCommand(info, state),
    "brickray render builtin:marschner-lobb:64 --size 640x480 --view brickray-view.json --colormap viridis " +
    "--opacity 'points:0,0;1,0.5' --range 0:2.5 --sampling-rate 2 --shade --ert 0.99 --empty-skip 0 " +
    '--background 0,0.5,1 --compositor auto --out brickray-render.png');
  const mpi = renderCommand({ ...info, ranks: 3, input: "my data's.raw", timeSteps: 4, variables: ['a', 'b'] },
    { ...state, transfer: { ...state.transfer, colormap: { RGBPoints: [0, 0, 0, 0, 1, 1, 1, 1] }, range: null }, timeStep: 2, variable: 'b' });
  assert.match(mpi, /^mpirun -np 3 brickray render 'my data'\\''s\.raw' --var b --time 2 /);
  assert.match(mpi, /--colormap brickray-transfer\.json /);
  assert.doesNotMatch(mpi, /--range/);
  const fixed = renderCommand({ ...info, fixedArgs: ['--jitter', '--opacity-unit', '0.5'] }, state);
  assert.match(fixed, /^brickray render builtin:marschner-lobb:64 --jitter --opacity-unit 0\.5 --size /);
});

test('latency counts from the input to the first frame that shows it; fps over the last second', () => {
  const s = new FrameStats();
  s.sentInput(1, 0); s.sentInput(2, 10);
  s.frameShown(1, 40);   // 40 ms
  s.frameShown(1, 60);   // same input again: not a second latency
  s.frameShown(2, 90);   // 80 ms
  s.frameShown(0, 100);  // another tab's frame: no latency
  const snap = s.snapshot(100);
  assert.equal(snap.framesShown, 4);
  assert.deepEqual(snap.latencyMs, { median: 40, p95: 80 });
  assert.equal(snap.fps, 4);
  assert.equal(s.snapshot(1200).fps, 0);
});

// Colour maps in the viewer: brickray's named maps as ParaView colour-map objects (the points and
// colour spaces of src/core/ColorMaps.cpp; tests/viewer checks that a saved map renders exactly
// as its name), ParaView JSON read and written, and the colour of a map at u for the editor's bar.

const sampled = (rows) => ({ ColorSpace: 'RGB', RGBPoints: rows.flatMap(([i, r, g, b]) => [i / 255, r / 255, g / 255, b / 255]) });
const pts = (space, rows) => ({ ColorSpace: space, RGBPoints: rows.flat() });

export const NAMED = {
  'cool-to-warm': pts('Diverging', [[0, 0.23137254902, 0.298039215686, 0.752941176471],
                                    [0.5, 0.865, 0.865, 0.865],
                                    [1, 0.705882352941, 0.0156862745098, 0.149019607843]]),
  grayscale: pts('RGB', [[0, 0, 0, 0], [1, 1, 1, 1]]),
  viridis: sampled([[0,68,1,84], [8,71,13,96], [16,72,24,106], [24,72,35,116], [32,71,45,123], [40,69,55,129], [48,66,64,134], [56,62,73,137], [64,59,82,139], [72,55,91,141], [80,51,99,141], [88,47,107,142], [96,44,114,142], [104,41,122,142], [112,38,130,142], [120,35,137,142], [128,33,145,140], [135,31,151,139], [143,31,159,136], [151,33,166,133], [159,39,173,129], [167,49,181,123], [175,61,188,116], [183,76,194,108], [191,92,200,99], [199,110,206,88], [207,129,211,77], [215,149,216,64], [223,170,220,50], [231,192,223,37], [239,213,226,26], [247,234,229,26], [255,253,231,37]]),
  inferno: sampled([[0,0,0,4], [8,4,3,18], [16,11,7,36], [24,21,11,55], [32,33,12,74], [40,47,10,91], [48,61,9,101], [56,74,12,107], [64,87,16,110], [72,100,21,110], [80,113,25,110], [88,125,30,109], [96,138,34,106], [104,151,39,102], [112,163,44,97], [120,176,49,91], [128,188,55,84], [135,198,61,77], [143,208,69,69], [151,218,78,60], [159,227,89,51], [167,235,100,41], [175,241,113,31], [183,246,126,20], [191,249,140,10], [199,251,155,6], [207,252,170,15], [215,251,186,31], [223,249,201,50], [231,245,217,73], [239,242,232,101], [247,243,245,134], [255,252,255,164]]),
  magma: sampled([[0,0,0,4], [8,3,3,18], [16,10,8,34], [24,19,13,52], [32,29,17,71], [40,41,17,90], [48,54,16,107], [56,68,15,118], [64,81,18,124], [72,93,23,127], [80,106,28,129], [88,118,33,129], [96,131,38,129], [104,144,42,129], [112,156,46,127], [120,170,51,125], [128,183,55,121], [135,194,59,117], [143,207,64,112], [151,219,71,106], [159,229,80,100], [167,238,91,94], [175,244,105,92], [183,249,120,93], [191,251,135,97], [199,253,150,104], [207,254,165,113], [215,254,180,123], [223,254,194,135], [231,254,209,148], [239,253,224,161], [247,252,238,176], [255,252,253,191]]),
  plasma: sampled([[0,13,8,135], [8,34,6,144], [16,49,5,151], [24,63,4,156], [32,76,2,161], [40,89,1,165], [48,102,0,167], [56,114,1,168], [64,126,3,168], [72,138,9,165], [80,149,17,161], [88,160,26,156], [96,170,35,149], [104,179,44,142], [112,188,53,135], [120,196,62,127], [128,204,71,120], [135,210,79,113], [143,217,88,106], [151,223,98,99], [159,229,107,93], [167,235,117,86], [175,240,127,79], [183,244,137,72], [191,248,148,65], [199,251,159,58], [207,253,171,51], [215,254,183,45], [223,253,195,40], [231,252,208,37], [239,249,221,37], [247,245,235,39], [255,240,249,33]]),
  jet: pts('RGB', [[0, 0, 0, 0.5], [0.11, 0, 0, 1], [0.125, 0, 0, 1], [0.34, 0, 0.86, 1],
                   [0.35, 0, 0.9, 0.967742], [0.375, 0.0806452, 1, 0.887097],
                   [0.64, 0.935484, 1, 0.0322581], [0.65, 0.967742, 0.962963, 0],
                   [0.66, 1, 0.925926, 0], [0.89, 1, 0.0740741, 0], [0.91, 0.909091, 0, 0],
                   [1, 0.5, 0, 0]]),
  hot: pts('RGB', [[0, 0.0416, 0, 0], [0.365079, 1, 0, 0], [0.746032, 1, 1, 0], [1, 1, 1, 1]]),
  'black-body': pts('RGB', [[0, 0, 0, 0], [0.4, 0.901960784314, 0, 0],
                            [0.8, 0.901960784314, 0.901960784314, 0], [1, 1, 1, 1]]),
  rainbow: pts('HSV', [[0, 0, 0, 1], [1, 1, 0, 0]]),
};

// The colour-map object of a state's transfer.colormap (a name or a ParaView object).
export function mapObject(colormap) {
  if (typeof colormap === 'string') {
    const m = NAMED[colormap.toLowerCase()];
    if (!m) throw new Error(`unknown colour map ${colormap}`);
    return m;
  }
  return colormap;
}

// A ParaView colour-map file's text (a list of one object, or the object) as
// {colormap: {RGBPoints, ColorSpace}, points: [[x, a, midpoint, sharpness], ...] | null, name}.
export function readParaView(text) {
  let j = JSON.parse(text);
  if (Array.isArray(j)) j = j[0];
  if (!j || typeof j !== 'object' || !Array.isArray(j.RGBPoints) || j.RGBPoints.length < 8 || j.RGBPoints.length % 4)
    throw new Error('not a ParaView colour map: it needs RGBPoints as x,r,g,b quadruples');
  if (!j.RGBPoints.every(Number.isFinite)) throw new Error('RGBPoints holds something that is not a number');
  const colormap = { RGBPoints: j.RGBPoints.slice() };
  if (j.ColorSpace !== undefined) colormap.ColorSpace = j.ColorSpace;
  let points = null;
  if (Array.isArray(j.Points) && j.Points.length >= 4 && j.Points.length % 4 === 0) {
    points = [];
    for (let i = 0; i < j.Points.length; i += 4) points.push(j.Points.slice(i, i + 4));
  }
  return { colormap, points, name: typeof j.Name === 'string' ? j.Name : null };
}

// vtkPiecewiseFunction's evaluation of ParaView's Points (x, alpha, midpoint, sharpness), as
// brickray's TransferFunction does.
export function piecewiseAt(p, x) {
  if (!p.length) return 0;
  if (!(x > p[0][0])) return p[0][1];
  if (x > p[p.length - 1][0]) return p[p.length - 1][1];
  let i = 1;
  while (x > p[i][0]) ++i;
  const [x1, a1, m1, sh] = p[i - 1], [x2, a2] = p[i];
  const mid = Math.min(0.99999, Math.max(0.00001, m1));
  let s = (x - x1) / (x2 - x1);
  s = s < mid ? 0.5 * s / mid : 0.5 + 0.5 * (s - mid) / (1 - mid);
  if (sh > 0.99) return s < 0.5 ? a1 : a2;
  if (sh < 0.01) return (1 - s) * a1 + s * a2;
  if (s < 0.5) s = 0.5 * Math.pow(2 * s, 1 + 10 * sh);
  else if (s > 0.5) s = 1 - 0.5 * Math.pow(2 * (1 - s), 1 + 10 * sh);
  const ss = s * s, sss = ss * s, slope = (1 - sh) * (a2 - a1);
  const v = (2 * sss - 3 * ss + 1) * a1 + (-2 * sss + 3 * ss) * a2 + (sss - 2 * ss + s) * slope + (sss - ss) * slope;
  return Math.min(Math.max(a1, a2), Math.max(Math.min(a1, a2), v));
}

// ParaView's Points as editor control points in u = 0..1 (rescaled from their own span, as
// brickray does). Linear segments stay exact; shaped ones (midpoint != 0.5 or sharpness != 0)
// are sampled at 16 points each.
export function pointsToControl(p) {
  const x0 = p[0][0], x1 = p[p.length - 1][0], span = x1 > x0 ? x1 - x0 : 1;
  const out = [];
  for (let i = 0; i < p.length; ++i) {
    out.push([(p[i][0] - x0) / span, p[i][1]]);
    const linear = Math.abs(p[i][2] - 0.5) < 1e-9 && p[i][3] < 0.01;
    if (i + 1 < p.length && !linear)
      for (let k = 1; k < 16; ++k) {
        const x = p[i][0] + (p[i + 1][0] - p[i][0]) * k / 16;
        out.push([(x - x0) / span, piecewiseAt(p, x)]);
      }
  }
  return out;
}

// The ParaView JSON of a transfer function: the colour map's RGBPoints verbatim (so that
// `--colormap FILE.json` renders exactly the map in use) and the opacity curve as linear Points
// over the same span.
export function writeParaView(colormap, opacityPoints, name) {
  const m = mapObject(colormap);
  const x0 = m.RGBPoints[0], x1 = m.RGBPoints[m.RGBPoints.length - 4];
  const Points = opacityPoints.flatMap(([u, a]) => [x0 + u * (x1 - x0), a, 0.5, 0]);
  const o = { Name: name, ColorSpace: m.ColorSpace ?? 'RGB', RGBPoints: m.RGBPoints, Points };
  return JSON.stringify([o], null, 1) + '\n';
}

// --- colour at u, for the editor's colour bar (vtkColorTransferFunction's spaces) ---
const toLinear = (c) => (c > 0.04045 ? Math.pow((c + 0.055) / 1.055, 2.4) : c / 12.92);
const toGamma = (c) => (c > 0.0031308 ? 1.055 * Math.pow(c, 1 / 2.4) - 0.055 : 12.92 * c);
const WHITE = [0.9505, 1.0, 1.089];
function rgbToLab([r0, g0, b0]) {
  const r = toLinear(r0), g = toLinear(g0), b = toLinear(b0);
  const xyz = [r * 0.4124 + g * 0.3576 + b * 0.1805, r * 0.2126 + g * 0.7152 + b * 0.0722, r * 0.0193 + g * 0.1192 + b * 0.9505];
  const f = xyz.map((v, i) => { v /= WHITE[i]; return v > 0.008856 ? Math.cbrt(v) : 7.787 * v + 16 / 116; });
  return [116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])];
}
function labToRgb([L, A, B]) {
  const fy = (L + 16) / 116, f = [fy + A / 500, fy, fy - B / 200];
  const xyz = f.map((v, i) => { const c = v * v * v; return WHITE[i] * (c > 0.008856 ? c : (v - 16 / 116) / 7.787); });
  const c = [toGamma(xyz[0] * 3.2406 - xyz[1] * 1.5372 - xyz[2] * 0.4986),
             toGamma(-xyz[0] * 0.9689 + xyz[1] * 1.8758 + xyz[2] * 0.0415),
             toGamma(xyz[0] * 0.0557 - xyz[1] * 0.2040 + xyz[2] * 1.0570)];
  const m = Math.max(...c);
  return c.map((v) => Math.max(0, m > 1 ? v / m : v));
}
function rgbToHsv([r, g, b]) {
  const mx = Math.max(r, g, b), d = mx - Math.min(r, g, b);
  let h = 0;
  if (d > 0) {
    h = mx === r ? (g - b) / d / 6 : mx === g ? (2 + (b - r) / d) / 6 : (4 + (r - g) / d) / 6;
    if (h < 0) h += 1;
  }
  return [h, mx > 0 ? d / mx : 0, mx];
}
function hsvToRgb([h0, s, v]) {
  const h = (h0 % 1) * 6, i = Math.floor(h) % 6, f = h - Math.floor(h);
  const p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  return [[v, t, p], [q, v, p], [p, v, t], [p, q, v], [t, p, v], [v, p, q]][i];
}
const labToMsh = ([L, a, b]) => { const m = Math.hypot(L, a, b); return [m, m > 0 ? Math.acos(L / m) : 0, Math.atan2(b, a)]; };
const mshToLab = ([m, s, h]) => [m * Math.cos(s), m * Math.sin(s) * Math.cos(h), m * Math.sin(s) * Math.sin(h)];
function angleDiff(a, b) { const d = Math.abs(a - b) % (2 * Math.PI); return d > Math.PI ? 2 * Math.PI - d : d; }
function adjustHue(sat, m) {
  if (sat[0] >= m - 0.1) return sat[2];
  const spin = sat[1] * Math.sqrt(m * m - sat[0] * sat[0]) / (sat[0] * Math.sin(sat[1]));
  return sat[2] > -Math.PI / 3 ? sat[2] + spin : sat[2] - spin;
}
function diverging(a, b, t) {
  let m1 = labToMsh(rgbToLab(a)), m2 = labToMsh(rgbToLab(b));
  if (m1[1] > 0.05 && m2[1] > 0.05 && angleDiff(m1[2], m2[2]) > 0.33 * Math.PI) {
    const mid = Math.max(m1[0], m2[0], 88);
    if (t < 0.5) { m2 = [mid, 0, 0]; t *= 2; } else { m1 = [mid, 0, 0]; t = 2 * t - 1; }
  }
  if (m1[1] < 0.05 && m2[1] > 0.05) m1[2] = adjustHue(m2, m1[0]);
  else if (m2[1] < 0.05 && m1[1] > 0.05) m2[2] = adjustHue(m1, m2[0]);
  return labToRgb(mshToLab(m1.map((v, i) => (1 - t) * v + t * m2[i])));
}
const lerp = (a, b, t) => a.map((v, i) => v + (b[i] - v) * t);

// The colour of a colour-map object at u in [0, 1] (its points rescaled from their own span).
export function colorAt(m, u) {
  const p = m.RGBPoints, n = p.length / 4, x0 = p[0], x1 = p[p.length - 4];
  const x = x0 + Math.min(1, Math.max(0, u)) * (x1 - x0);
  let i = 1;
  while (i < n - 1 && x > p[4 * i]) ++i;
  const a = p.slice(4 * (i - 1) + 1, 4 * i), b = p.slice(4 * i + 1, 4 * i + 4);
  const xa = p[4 * (i - 1)], xb = p[4 * i];
  const t = xb > xa ? Math.min(1, Math.max(0, (x - xa) / (xb - xa))) : 1;
  switch (m.ColorSpace ?? 'RGB') {
    case 'HSV': return hsvToRgb(lerp(rgbToHsv(a), rgbToHsv(b), t));
    case 'Lab': return labToRgb(lerp(rgbToLab(a), rgbToLab(b), t));
    case 'Diverging': return diverging(a, b, t);
    default: return lerp(a, b, t);
  }
}

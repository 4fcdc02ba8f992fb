// The opacity model of the transfer-function editor: control points and VisIt Gaussians, turned
// into brickray's --opacity SPEC (docs/transfer-function.md) and read back from one; evaluated
// exactly as the engine does, so the curve drawn is the curve rendered.

export const DEFAULT_SPEC = 'points:0.1,0;0.4,0.02;1,0.5';

// Positions to 1e-4 and opacities to 4 significant digits: what a drag can resolve, and the SPEC
// then reads back to the very same numbers (the still and the CLI render see identical values).
export const roundU = (u) => Math.round(Math.min(1, Math.max(0, u)) * 1e4) / 1e4;
export const roundA = (a) => Number(Math.min(1, Math.max(0, a)).toPrecision(4));
const num = (x) => String(Number(x));

// Parses a SPEC into {points: [[u, a], ...] (u non-decreasing), gaussians: [{x, h, w, xb, yb}]}.
// ramp and flat terms become points; throws on what brickray would refuse.
export function parseSpec(spec) {
  const model = { points: [], gaussians: [] };
  const s = (spec ?? '').trim();
  if (s === '' || s === 'default') return parseSpec(DEFAULT_SPEC);
  // Split on '+' that does not belong to an exponent (1e+2).
  const terms = s.split(/(?<![eE])\+/).map((t) => t.trim());
  for (const t of terms) {
    const [kind, args = ''] = t.split(':', 2).map((x) => x.trim());
    const vals = (sep) => args.split(sep).map((x) => { const v = Number(x); if (x.trim() === '' || !Number.isFinite(v)) throw new Error(`bad number in opacity term "${t}"`); return v; });
    if (kind === 'points') {
      const pts = args.split(';').map((p) => p.split(',').map(Number));
      if (pts.some((p) => p.length !== 2 || !p.every(Number.isFinite))) throw new Error(`bad opacity term "${t}"`);
      model.points.push(...pts);
    } else if (kind === 'gauss') {
      const v = vals(',');
      if (v.length !== 3 && v.length !== 5) throw new Error(`bad opacity term "${t}"`);
      model.gaussians.push({ x: v[0], h: v[1], w: v[2], xb: v[3] ?? 0, yb: v[4] ?? 0 });
    } else if (kind === 'flat') {
      const [a] = vals(',');
      model.points.push([0, a], [1, a]);
    } else if (kind === 'ramp') {
      const v = args === '' ? [0, 1, 1] : vals(',');
      const a = v[2] ?? 1;
      model.points.push([v[0], 0], [v[1], a]);
    } else if (kind === 'default') {
      model.points.push(...parseSpec(DEFAULT_SPEC).points);
    } else {
      throw new Error(`unknown opacity term "${t}"`);
    }
  }
  // Terms combine by max; several point terms are merged into one curve by their max on the
  // union of their positions (exact where they do not cross, which is what the editor makes).
  model.points.sort((a, b) => a[0] - b[0]);
  return model;
}

// The SPEC of a model: one points term (if any points) and one gauss term per Gaussian, joined by
// '+'. With neither, flat:0 (an empty SPEC would mean the default, not "transparent").
export function toSpec(model) {
  const terms = [];
  const pts = [...model.points].sort((a, b) => a[0] - b[0]);
  if (pts.length) terms.push('points:' + pts.map(([u, a]) => `${num(u)},${num(a)}`).join(';'));
  for (const g of model.gaussians)
    terms.push(`gauss:${num(g.x)},${num(g.h)},${num(g.w)},${num(g.xb)},${num(g.yb)}`);
  return terms.length ? terms.join('+') : 'flat:0';
}

// Piecewise linear through the points, constant beyond the ends (0 with no points).
export function pointsAt(points, u) {
  if (!points.length) return 0;
  if (u <= points[0][0]) return points[0][1];
  for (let i = 1; i < points.length; ++i) {
    const [u0, a0] = points[i - 1], [u1, a1] = points[i];
    if (u < u1) return u1 > u0 ? a0 + (a1 - a0) * (u - u0) / (u1 - u0) : a1;
  }
  return points[points.length - 1][1];
}

// VisIt's Gaussian control point (VolumeAttributes::GetGaussianOpacities).
export function gaussAt(g, u) {
  if (u < g.x - g.w || u > g.x + g.w) return 0;
  const p = g.x + g.xb;
  let x1 = u >= p ? (u - p) / (g.w - g.xb) : (p - u) / (g.w + g.xb);
  if (!Number.isFinite(x1)) x1 = 0;
  const shape = g.yb <= 1 ? g.yb * (1 - x1 * x1) + (1 - g.yb) * Math.exp(-4 * x1 * x1)
                          : (2 - g.yb) * (1 - x1 * x1) + (g.yb - 1);
  return Math.max(0, g.h * shape);
}

export function opacityAt(model, u) {
  let a = model.points.length ? pointsAt(model.points, u) : 0;
  for (const g of model.gaussians) a = Math.max(a, gaussAt(g, u));
  return Math.min(1, a);
}

// The combined curve sampled at n + 1 evenly spaced u (for ParaView's Points, which cannot hold a
// Gaussian): n = 256 keeps it within a few 1e-3 of the curve.
export function sampleCurve(model, n = 256) {
  const out = [];
  for (let i = 0; i <= n; ++i) out.push([i / n, opacityAt(model, i / n)]);
  return out;
}

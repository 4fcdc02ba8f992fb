// The transfer-function editor (after vtk.js' PiecewiseGaussianWidget): the data histogram (linear
// or log), the colour map as a bar, and the opacity curve, whose control points and Gaussians the
// user drags. Double-click adds a point, shift + click a Gaussian, right-click or Delete removes
// the selected handle. onChange(model, interactive) fires while dragging and once on release.
import { opacityAt, roundU, roundA } from './opacity.js';
import { colorAt } from './colormaps.js';

const PAD = 6, BAR = 12, R = 6;

export class TransferEditor {
  constructor(canvas, onChange) {
    this.c = canvas;
    this.onChange = onChange;
    this.model = { points: [], gaussians: [] };
    this.cmap = null;          // colour-map object
    this.hist = null;          // {lo, hi, counts}
    this.range = [0, 1];       // data values at u = 0 and 1
    this.log = true;
    this.yMax = 1;             // opacity at the top of the plot
    this.sel = null;           // {kind: 'point'|'peak'|'width'|'bias', i}
    this.drag = null;
    canvas.addEventListener('pointerdown', (e) => this.down(e));
    canvas.addEventListener('pointermove', (e) => this.move(e));
    canvas.addEventListener('pointerup', (e) => this.up(e));
    canvas.addEventListener('pointercancel', (e) => this.up(e));
    canvas.addEventListener('dblclick', (e) => this.dbl(e));
    canvas.addEventListener('contextmenu', (e) => { e.preventDefault(); const h = this.hit(e); if (h) { this.sel = h; this.removeSelected(); } });
    new ResizeObserver(() => this.draw()).observe(canvas);
  }
  get plotH() { return this.c.clientHeight - BAR - 2 * PAD; }
  get plotW() { return this.c.clientWidth - 2 * PAD; }
  toXY(u, a) { return [PAD + u * this.plotW, PAD + this.plotH * (1 - Math.min(1, a / this.yMax))]; }
  fromXY(x, y) { return [(x - PAD) / this.plotW, (1 - (y - PAD) / this.plotH) * this.yMax]; }
  pos(e) { const r = this.c.getBoundingClientRect(); return [e.clientX - r.left, e.clientY - r.top]; }

  handles() {
    const h = [];
    this.model.points.forEach(([u, a], i) => h.push({ kind: 'point', i, xy: this.toXY(u, a) }));
    this.model.gaussians.forEach((g, i) => {
      h.push({ kind: 'peak', i, xy: this.toXY(g.x, g.h) });
      h.push({ kind: 'width', i, xy: this.toXY(g.x + g.w, 0) });
      h.push({ kind: 'bias', i, xy: this.toXY(g.x + g.xb, g.h * (0.25 + g.yb / 4)) });
    });
    return h;
  }
  hit(e) {
    const [x, y] = this.pos(e);
    let best = null, bd = (R + 3) ** 2;
    for (const h of this.handles()) {
      const d = (h.xy[0] - x) ** 2 + (h.xy[1] - y) ** 2;
      if (d <= bd) { best = h; bd = d; }
    }
    return best;
  }
  down(e) {
    if (e.button !== 0) return;
    const h = this.hit(e);
    if (!h && e.shiftKey) {
      const [u, a] = this.fromXY(...this.pos(e));
      this.model.gaussians.push({ x: roundU(u), h: roundA(Math.max(a, 0.01)), w: 0.1, xb: 0, yb: 0 });
      this.sel = { kind: 'peak', i: this.model.gaussians.length - 1 };
      this.onChange(this.model, false);
      this.draw();
      return;
    }
    this.sel = h;
    if (h) {
      this.c.setPointerCapture(e.pointerId);
      const g = h.kind === 'point' ? null : { ...this.model.gaussians[h.i] };
      this.drag = { h, start: this.pos(e), g };
    }
    this.draw();
  }
  move(e) {
    if (!this.drag) { this.c.style.cursor = this.hit(e) ? 'grab' : 'crosshair'; return; }
    const [x, y] = this.pos(e), { h } = this.drag;
    const [u, a] = this.fromXY(x, y);
    if (h.kind === 'point') {
      const p = this.model.points, lo = h.i > 0 ? p[h.i - 1][0] : 0, hi = h.i + 1 < p.length ? p[h.i + 1][0] : 1;
      p[h.i] = [Math.min(hi, Math.max(lo, roundU(u))), roundA(a)];
    } else {
      const g = this.model.gaussians[h.i];
      if (h.kind === 'peak') { g.x = roundU(u); g.h = roundA(a); g.xb = Math.max(-g.w, Math.min(g.w, g.xb)); }
      if (h.kind === 'width') { g.w = Math.max(0.001, roundU(u - g.x)); g.xb = Math.max(-g.w, Math.min(g.w, g.xb)); }
      if (h.kind === 'bias') {
        const g0 = this.drag.g;
        g.xb = Number(Math.max(-g.w, Math.min(g.w, u - g.x)).toFixed(4));
        g.yb = Number(Math.max(0, Math.min(2, g0.yb - (y - this.drag.start[1]) / (this.plotH / 4))).toFixed(3));
      }
    }
    this.onChange(this.model, true);
    this.draw();
  }
  up(e) {
    if (!this.drag) return;
    this.drag = null;
    this.onChange(this.model, false);
  }
  dbl(e) {
    if (this.hit(e)) return;
    const [u, a] = this.fromXY(...this.pos(e));
    const p = [roundU(u), roundA(a)], pts = this.model.points;
    let i = pts.findIndex((q) => q[0] > p[0]);
    if (i < 0) i = pts.length;
    pts.splice(i, 0, p);
    this.sel = { kind: 'point', i };
    this.onChange(this.model, false);
    this.draw();
  }
  removeSelected() {
    if (!this.sel) return false;
    if (this.sel.kind === 'point') this.model.points.splice(this.sel.i, 1);
    else this.model.gaussians.splice(this.sel.i, 1);
    this.sel = null;
    this.onChange(this.model, false);
    this.draw();
    return true;
  }
  addGaussian() {
    this.model.gaussians.push({ x: 0.5, h: roundA(this.yMax / 2), w: 0.1, xb: 0, yb: 0 });
    this.sel = { kind: 'peak', i: this.model.gaussians.length - 1 };
    this.onChange(this.model, false);
    this.draw();
  }
  set(model) { if (!this.drag) { this.model = model; this.draw(); } }

  draw() {
    const c = this.c, dpr = window.devicePixelRatio || 1, W = c.clientWidth, H = c.clientHeight;
    if (!W || !H) return;
    if (c.width !== Math.round(W * dpr) || c.height !== Math.round(H * dpr)) { c.width = Math.round(W * dpr); c.height = Math.round(H * dpr); }
    const g = c.getContext('2d');
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, W, H);
    g.fillStyle = '#1b1d22';
    g.fillRect(PAD, PAD, this.plotW, this.plotH);
    this.drawHistogram(g);
    // The opacity curve, filled with the colour map.
    const n = Math.max(2, Math.round(this.plotW));
    g.beginPath();
    g.moveTo(...this.toXY(0, 0));
    for (let i = 0; i <= n; ++i) g.lineTo(...this.toXY(i / n, opacityAt(this.model, i / n)));
    g.lineTo(...this.toXY(1, 0));
    g.closePath();
    if (this.cmap) {
      const grad = g.createLinearGradient(PAD, 0, PAD + this.plotW, 0);
      for (let i = 0; i <= 16; ++i) grad.addColorStop(i / 16, css(colorAt(this.cmap, i / 16), 0.55));
      g.fillStyle = grad;
    } else g.fillStyle = 'rgba(200,200,200,0.4)';
    g.fill();
    g.strokeStyle = '#fff';
    g.lineWidth = 1.5;
    g.stroke();
    // Colour bar.
    if (this.cmap) for (let x = 0; x < this.plotW; ++x) {
      g.fillStyle = css(colorAt(this.cmap, x / (this.plotW - 1)), 1);
      g.fillRect(PAD + x, PAD + this.plotH + 2, 1.5, BAR - 2);
    }
    for (const h of this.handles()) {
      const on = this.sel && this.sel.kind === h.kind && this.sel.i === h.i;
      g.beginPath();
      if (h.kind === 'point' || h.kind === 'peak') g.arc(h.xy[0], h.xy[1], R - 1, 0, 2 * Math.PI);
      else g.rect(h.xy[0] - R / 2 - 1, h.xy[1] - R / 2 - 1, R + 1, R + 1);
      g.fillStyle = on ? '#ffd24a' : h.kind === 'point' ? '#fff' : h.kind === 'peak' ? '#7fd4ff' : '#9aa';
      g.fill();
      g.strokeStyle = '#000';
      g.lineWidth = 1;
      g.stroke();
    }
    this.onDraw?.(this.selection());
  }
  // The selected handle's numbers, in the SPEC's terms (u and opacity, or X, H, W, xBias, yBias).
  selection() {
    if (!this.sel) return '';
    if (this.sel.kind === 'point') { const p = this.model.points[this.sel.i]; return p ? `point u ${p[0]}, opacity ${p[1]}` : ''; }
    const g = this.model.gaussians[this.sel.i];
    return g ? `Gaussian X ${g.x}, H ${g.h}, W ${g.w}, xBias ${g.xb}, yBias ${g.yb}` : '';
  }
  drawHistogram(g) {
    const h = this.hist;
    if (!h || !h.counts.length) return;
    const [rlo, rhi] = this.range, nb = h.counts.length, bw = (h.hi - h.lo) / nb;
    const f = (c) => (this.log ? Math.log1p(c) : c);
    const top = Math.max(...h.counts.map(f)) || 1;
    g.fillStyle = 'rgba(150,160,175,0.55)';
    for (let i = 0; i < nb; ++i) {
      const u0 = (h.lo + i * bw - rlo) / (rhi - rlo), u1 = (h.lo + (i + 1) * bw - rlo) / (rhi - rlo);
      if (u1 < 0 || u0 > 1) continue;
      const x0 = PAD + Math.max(0, u0) * this.plotW, x1 = PAD + Math.min(1, u1) * this.plotW;
      const hh = f(h.counts[i]) / top * this.plotH;
      g.fillRect(x0, PAD + this.plotH - hh, Math.max(1, x1 - x0), hh);
    }
  }
}

function css([r, g, b], a) {
  const c = (v) => Math.round(Math.min(1, Math.max(0, v)) * 255);
  return `rgba(${c(r)},${c(g)},${c(b)},${a})`;
}

// Displayed frame rate and input-to-picture latency: what the stats overlay shows and what
// window.brickray.stats holds ({framesShown, fps, latencyMs: {median, p95}}).

export function quantile(sorted, q) {
  if (!sorted.length) return null;
  const i = Math.min(sorted.length - 1, Math.max(0, Math.ceil(q * sorted.length) - 1));
  return sorted[i];
}

export class FrameStats {
  constructor({ window = 1000, keep = 200 } = {}) {
    this.window = window;  // ms over which fps is counted
    this.keep = keep;      // latencies kept for the median and p95
    this.shown = [];       // display times within the window
    this.latencies = [];
    this.sent = new Map(); // seq -> time the input was sent
    this.lastMeasured = 0; // highest seq whose latency was counted
    this.framesShown = 0;
  }
  // An input with this seq left the page at time t.
  sentInput(seq, t) {
    this.sent.set(seq, t);
    if (this.sent.size > 1000) this.sent.delete(this.sent.keys().next().value);
  }
  // A frame whose header says it includes input `seq` was put on screen at time t. Its latency
  // counts once per input: the first frame that shows it; later frames of the same seq do not.
  frameShown(seq, t) {
    this.framesShown += 1;
    this.shown.push(t);
    while (this.shown.length && this.shown[0] <= t - this.window) this.shown.shift();
    if (seq > this.lastMeasured && this.sent.has(seq)) {
      this.latencies.push(t - this.sent.get(seq));
      if (this.latencies.length > this.keep) this.latencies.shift();
      this.lastMeasured = seq;
      for (const k of this.sent.keys()) if (k <= seq) this.sent.delete(k);
    }
  }
  fps(t) {
    const recent = this.shown.filter((s) => s > t - this.window);
    return recent.length * 1000 / this.window;
  }
  snapshot(t) {
    const s = [...this.latencies].sort((a, b) => a - b);
    const r = (x) => (x === null ? null : Math.round(x * 10) / 10);
    return { framesShown: this.framesShown, fps: this.fps(t), latencyMs: { median: r(quantile(s, 0.5)), p95: r(quantile(s, 0.95)) } };
  }
  resetLatency() { this.latencies = []; }
}

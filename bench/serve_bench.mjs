// The interaction benchmark of `brickray serve` (issue 9; not a timed test): Debian's headless
// Chromium opens the viewer at WxH, drags the volume in circles for SECONDS with a mouse event
// every 16 ms (a 60 Hz mouse), and reports what the page saw: displayed frames/s, input-to-picture
// latency (median, p95; from the frame header's seq), the interactive frames' size, bytes and
// encode time, then the still latency (a non-interactive change until its full-size PNG is on
// screen, median of 5) beside `brickray bench`'s mean frame at the same size and rank count.
// Usage: node --experimental-detect-module bench/serve_bench.mjs BRICKRAY [INPUT] [WxH] [SECONDS] [P...]
//   (BRICKRAY_NODE_MODULES: the viewer tests' node_modules; bench/serve_bench.sh sets it)
import * as L from '../tests/viewer/lib.mjs';
import { readFileSync } from 'node:fs';
import { loadavg } from 'node:os';
import { resolve } from 'node:path';

const [brArg, input = 'builtin:marschner-lobb:256', size = '1024x933', secArg = '10', ...pArgs] = process.argv.slice(2);
const br = resolve(brArg), seconds = Number(secArg), ranksList = pArgs.length ? pArgs.map(Number) : [1, 2];
const [W, H] = size.split('x').map(Number);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const med = (a) => { const s = [...a].sort((x, y) => x - y); return s.length ? s[Math.floor((s.length - 1) / 2)] : NaN; };
// A fresh frame log, and a promise in the page that resolves when a lossless still is drawn:
// the wait costs the page nothing (polling it from here every few ms had the page's main thread
// and the DevTools connection busy on the same 2 cores while the still was decoded).
const STILL_WAIT = () => {
  const log = (window.brickray.frameLog = []);
  window.stillDrawn = new Promise((resolve) => {
    log.push = function (x) {
      Array.prototype.push.call(this, x);
      if (x.header.still && x.header.lossless) resolve();
      return this.length;
    };
  });
};
const waitLossless = (page) => page.evaluate(() => Promise.race([window.stillDrawn, new Promise((_, no) => setTimeout(() => no(new Error('no lossless still in 120 s')), 120000))]));
const pct = (a, q) => { const s = [...a].sort((x, y) => x - y); return s[Math.min(s.length - 1, Math.ceil(q * s.length) - 1)]; };
const results = [];
// src/core/Camera.cpp's rotate: v about the unit axis e_axis by deg degrees (Rodrigues).
function rotateAbout(v, axis, deg) {
  const k = [0, 0, 0]; k[axis] = 1;
  const a = deg * Math.PI / 180, c = Math.cos(a), s = Math.sin(a);
  const kv = [k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]];
  const d = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
  return v.map((x, j) => x * c + kv[j] * s + k[j] * d * (1 - c));
}

await L.main(async () => {
  const browser = await L.launch();
  for (const P of ranksList) {
    const load0 = loadavg()[0];
    // brickray bench's mean frame for the same input, size and P (the still's yardstick).
    const statsFile = L.join(L.tmp, `bench-${P}.json`);
    const benchArgs = ['bench', input, '--size', size, '--stats', statsFile, '-q'];
    const b = P > 1 ? L.spawnSync('mpirun', ['--oversubscribe', '--allow-run-as-root', '-np', String(P), br, ...benchArgs], { encoding: 'utf8' })
                    : L.spawnSync(br, benchArgs, { encoding: 'utf8' });
    if (b.status !== 0) throw new Error(`brickray bench: ${b.stderr}`);
    const bench = JSON.parse(readFileSync(statsFile, 'utf8'));

    const engine = await L.startEngine(br, input, [], { ranks: P });
    const page = await L.openViewer(browser, engine, { width: W, height: H });
    await page.evaluate(() => document.getElementById('panel').classList.add('hidden'));
    await L.waitStill(page, 1, 300);
    await sleep(500);
    const view0 = await page.evaluate(() => structuredClone(window.brickray.state.view));
    // Warm-up drag (the engine's resolution control settles), then the measured drag.
    const cx = W / 2, cy = H / 2, r = Math.min(W, H) / 5;
    async function dragFor(ms) {
      await page.mouse.move(cx + r, cy);
      await page.mouse.down();
      const t0 = Date.now();
      for (let i = 0; Date.now() - t0 < ms; ++i) {
        const a = (Date.now() - t0) / 1000 * Math.PI;  // half a turn a second
        await page.mouse.move(cx + r * Math.cos(a), cy + r * Math.sin(a));
        await sleep(Math.max(0, t0 + (i + 1) * 16 - Date.now()));
      }
      await page.mouse.up();
    }
    await dragFor(2000);
    await L.waitStill(page, (await L.framesShown(page)) + 1, 120);
    await page.evaluate(() => { window.brickray.resetStats(); window.brickray.frameLog = []; });
    const t0 = await page.evaluate(() => performance.now());
    await dragFor(seconds * 1000);
    const t1 = await page.evaluate(() => performance.now());
    const drag = await page.evaluate(() => ({ stats: window.brickray.stats, log: window.brickray.frameLog }));
    await L.waitStill(page, drag.stats.framesShown + 1, 120);
    const inter = drag.log.filter((f) => !f.header.still && f.t <= t1);
    const dragFps = inter.length / ((t1 - t0) / 1000);
    // Still latency: an arrow key (a 10-degree turn, sent as a non-interactive state) until the
    // full-size still is drawn, five times.
    const stillMs = [], losslessMs = [];
    for (let i = 0; i < 5; ++i) {
      await page.evaluate(STILL_WAIT);
      const k0 = await page.evaluate(() => performance.now());
      await page.keyboard.press('ArrowRight');
      await waitLossless(page);
      stillMs.push(await page.evaluate((k) => window.brickray.frameLog.find((f) => f.header.still).t - k, k0));
      losslessMs.push(await page.evaluate((k) => window.brickray.frameLog.find((f) => f.header.still && f.header.lossless).t - k, k0));
      await sleep(300);
    }
    const stillHeader = await page.evaluate(() => window.brickray.lastFrame);
    // Stills at brickray bench's own views (every 4th of its 36: the start view turned about X,
    // then about Y, as src/app/Run.cpp does), each against the bench's frame time at that view:
    // a view's cost is its own (the arrow-key views above cost more samples than the bench's
    // mean), so latency minus that view's bench frame is what the engine and the page add.
    const atViews = [];
    for (let i = 0; i < bench.frame_s.length; i += 4) {
      const nx = Math.floor(bench.frame_s.length / 2), ny = bench.frame_s.length - nx;
      const [axis, deg] = i < nx ? [0, 360 * (i + 1) / nx] : [1, 360 * (i - nx + 1) / ny];
      const view = { ...view0, viewNormal: rotateAbout(view0.viewNormal, axis, deg), viewUp: rotateAbout(view0.viewUp, axis, deg) };
      await page.evaluate(STILL_WAIT);
      const k0 = await page.evaluate((v) => { const t = performance.now(); window.brickray.change({ view: v }, false); return t; }, view);
      await waitLossless(page);
      const [f, g] = await page.evaluate(() => [window.brickray.frameLog.find((x) => x.header.still), window.brickray.frameLog.find((x) => x.header.still && x.header.lossless)]);
      atViews.push({ view: i, latency_ms: f.t - k0, lossless_ms: g.t - k0, bench_frame_ms: bench.frame_s[i] * 1000, frame_ms: f.header.stats.frame_s * 1000,
                     jpeg_encode_ms: f.header.stats.encode_s * 1000, png_encode_ms: g.header.stats.encode_s * 1000,
                     // after the engine's frame and encode, until the page has the message; then until drawn
                     to_arrival_ms: f.arrived - k0 - (f.header.stats.frame_s + f.header.stats.encode_s) * 1000, page_ms: f.t - f.arrived });
      await sleep(300);
    }
    const excess = atViews.map((x) => x.latency_ms - x.bench_frame_ms);
    await page.close();
    await engine.proc.kill('SIGTERM');
    await sleep(2000);
    const h = inter.map((f) => f.header);
    const res = {
      P, threads: h[0]?.stats?.threads, input, size, load1_before: load0, load1_after: loadavg()[0],
      drag_seconds: (t1 - t0) / 1000, frames_shown: inter.length, displayed_fps: dragFps,
      latency_ms: { median: drag.stats.latencyMs.median, p95: drag.stats.latencyMs.p95 },
      interactive_size_median: h.length ? `${med(h.map((x) => x.width))}x${med(h.map((x) => x.height))}` : null,
      interactive_bytes_median: med(h.map((x) => x.stats.bytes)), interactive_encode_ms_median: med(h.map((x) => x.stats.encode_s * 1000)),
      interactive_frame_ms_median: med(h.map((x) => x.stats.frame_s * 1000)),
      still_latency_ms: { median: med(stillMs), p95: pct(stillMs, 0.95), all: stillMs.map((x) => Math.round(x)) },
      lossless_still_latency_ms: { median: med(losslessMs), p95: pct(losslessMs, 0.95) },
      still_bytes: stillHeader.stats.bytes, still_encode_ms: stillHeader.stats.encode_s * 1000, still_frame_ms: stillHeader.stats.frame_s * 1000,
      bench_mean_frame_ms: bench.mean_frame_s * 1000,
      still_at_bench_views: {
        latency_ms_median: med(atViews.map((x) => x.latency_ms)), bench_frame_ms_median: med(atViews.map((x) => x.bench_frame_ms)),
        excess_ms_median: med(excess), excess_ms_max: Math.max(...excess),
        lossless_excess_ms_median: med(atViews.map((x) => x.lossless_ms - x.bench_frame_ms)),
        engine_frame_minus_bench_ms_median: med(atViews.map((x) => x.frame_ms - x.bench_frame_ms)),
        jpeg_encode_ms_median: med(atViews.map((x) => x.jpeg_encode_ms)),
        to_arrival_ms_median: med(atViews.map((x) => x.to_arrival_ms)), page_ms_median: med(atViews.map((x) => x.page_ms)),
        views: atViews.map((x) => Object.fromEntries(Object.entries(x).map(([k, v]) => [k, Math.round(v * 10) / 10]))),
      },
    };
    res.targets = {
      fps_ge_20: res.displayed_fps >= 20, latency_median_le_80: res.latency_ms.median <= 80,
      still_le_bench_plus_30: res.still_latency_ms.median <= res.bench_mean_frame_ms + 30,
      still_at_bench_views_le_bench_plus_30: res.still_at_bench_views.excess_ms_median <= 30,
    };
    results.push(res);
    console.log(JSON.stringify(res, null, 1));
    L.check(`P=${P} measured`, inter.length > 0);
  }
}, 1800);

// Shared pieces of the viewer's end-to-end tests: Debian's headless Chromium driven over the
// DevTools protocol (puppeteer-core, never a downloaded browser), the engine started as a real
// `brickray serve` (alone or under mpirun), and small checks on what the page shows.
import { spawn, spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { createRequire } from 'node:module';

// puppeteer-core lives in the build tree (the CTest fixture's `npm ci`): BRICKRAY_NODE_MODULES.
const require = createRequire(join(resolve(process.env.BRICKRAY_NODE_MODULES ?? '.'), 'x.js'));
const puppeteer = require('puppeteer-core');

export const CHROMIUM = process.env.BRICKRAY_CHROMIUM ?? '/usr/bin/chromium';
export const tmp = mkdtempSync(join(process.env.TMPDIR ?? tmpdir(), 'brickray-viewer.'));
const cleanups = [];
export function atExit(f) { cleanups.push(f); }

let fails = 0, passes = 0;
export function check(name, ok, detail = '') {
  if (ok) { passes += 1; console.log(`ok    ${name}`); } else { fails += 1; console.log(`FAIL  ${name}${detail ? ': ' + detail : ''}`); }
  return ok;
}
export async function finish() {
  for (const f of cleanups.reverse()) { try { await f(); } catch { /* best effort */ } }
  rmSync(tmp, { recursive: true, force: true });
  console.log(`${passes} passed, ${fails} failed`);
  process.exit(fails || !passes ? 1 : 0);
}
// Every test runs inside main(); an exception is a failure with its message, never a hang.
export async function main(body, seconds = 240) {
  const timer = setTimeout(() => { check('finishes in time', false, `${seconds} s`); finish(); }, seconds * 1000);
  try { await body(); } catch (e) { check('no exception', false, e.stack ?? String(e)); }
  clearTimeout(timer);
  await finish();
}

export async function launch() {
  const browser = await puppeteer.launch({
    executablePath: CHROMIUM,
    headless: true,
    userDataDir: mkdtempSync(join(tmp, 'profile.')),
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  atExit(() => browser.close());
  return browser;
}

// Starts `[mpirun -np P] brickray serve INPUT ARGS --port 0` and resolves with {url, origin, token, proc}
// once it prints its URL line.
export function startEngine(brickray, input, args = [], { ranks = 1 } = {}) {
  const cmd = ranks > 1 ? 'mpirun' : brickray;
  const argv = [...(ranks > 1 ? ['--oversubscribe', '--allow-run-as-root', '-np', String(ranks), brickray] : []), 'serve', input, '--port', '0', ...args];
  const proc = spawn(cmd, argv, { stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '';
  atExit(() => new Promise((res) => {
    if (proc.exitCode !== null) return res();
    proc.once('exit', res);
    proc.kill('SIGTERM');
    setTimeout(() => { proc.kill('SIGKILL'); res(); }, 8000);
  }));
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`no URL line from brickray serve within 120 s: ${out}`)), 120000);
    const look = (d) => {
      out += d;
      const m = out.match(/(http:\/\/[^\s/]+)\/\?token=([0-9a-f]+)/);
      if (m) { clearTimeout(timer); resolve({ url: `${m[1]}/?token=${m[2]}`, origin: m[1], token: m[2], proc, log: () => out }); }
    };
    proc.stdout.on('data', look);
    proc.stderr.on('data', look);
    proc.on('exit', (code) => { clearTimeout(timer); reject(new Error(`brickray serve exited ${code}: ${out}`)); });
  });
}

export async function openViewer(browser, engine, { width = 1280, height = 720 } = {}) {
  const page = await browser.newPage();
  await page.setViewport({ width, height, deviceScaleFactor: 1 });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(engine.url, { waitUntil: 'load' });
  page.errors = errors;
  return page;
}

// Waits until the page has shown at least `minFrames` frames, the last a lossless still (full resolution;
// given `width`, that wide), and returns the page's stats and that frame's header.
export async function waitStill(page, minFrames = 1, seconds = 90, width = 0) {
  await page.waitForFunction((n, w) => {
    const b = window.brickray;
    return b && b.lastFrame && b.lastFrame.still && b.lastFrame.lossless && b.stats.framesShown >= n && (!w || b.lastFrame.width === w);
  }, { timeout: seconds * 1000, polling: 100 }, minFrames, width);
  return page.evaluate(() => ({ stats: window.brickray.stats, frame: window.brickray.lastFrame }));
}
export const framesShown = (page) => page.evaluate(() => window.brickray.stats.framesShown);

// The displayed picture: the share of its pixels that differ from the background colour, and a
// digest of its pixels (to tell two pictures apart).
export function picture(page) {
  return page.evaluate(() => {
    const c = document.getElementById('picture'), g = c.getContext('2d');
    const d = g.getImageData(0, 0, c.width, c.height).data, bg = window.brickray.state.options.background.map((v) => Math.round(v * 255));
    let fg = 0, h = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - bg[0]) > 8 || Math.abs(d[i + 1] - bg[1]) > 8 || Math.abs(d[i + 2] - bg[2]) > 8) fg += 1;
      h = (h * 31 + d[i] + 7 * d[i + 1] + 13 * d[i + 2]) >>> 0;
    }
    return { foreground: fg / (d.length / 4), digest: h, width: c.width, height: c.height };
  });
}

// A left-button drag across the picture in `steps` moves.
export async function drag(page, from, to, steps = 10, button = 'left') {
  await page.mouse.move(...from);
  await page.mouse.down({ button });
  for (let i = 1; i <= steps; ++i)
    await page.mouse.move(from[0] + (to[0] - from[0]) * i / steps, from[1] + (to[1] - from[1]) * i / steps);
  await page.mouse.up({ button });
}

export async function getJson(engine, path) {
  const r = await fetch(`${engine.origin}${path}${path.includes('?') ? '&' : '?'}token=${engine.token}`);
  if (!r.ok) throw new Error(`${path}: ${r.status}`);
  return r.json();
}
export async function getBytes(engine, path) {
  const r = await fetch(`${engine.origin}${path}?token=${engine.token}`);
  if (!r.ok) throw new Error(`${path}: ${r.status}`);
  return Buffer.from(await r.arrayBuffer());
}

// Runs `brickray compare A B --tolerance T`; true when within it.
export function compare(brickray, a, b, tolerance = 1) {
  const r = spawnSync(brickray, ['compare', a, b, '--tolerance', String(tolerance), '--diff', `${b}.diff.png`], { encoding: 'utf8' });
  return { ok: r.status === 0, text: (r.stdout + r.stderr).trim() };
}
export { writeFileSync, join, spawnSync };

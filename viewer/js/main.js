// The viewer page: holds the shared state, sends the user's changes (coalesced to one message an
// animation frame while dragging), shows the engine's frames, and wires the panel, the editor,
// the stats overlay and the shortcuts. window.brickray exposes the state and stats to scripts.
import { Connection } from './connection.js';
import { attachControls } from './controls.js';
import { attachKeys } from './keys.js';
import { FrameStats } from './stats.js';
import { TransferEditor } from './tfeditor.js';
import { axisView, zoom, pan, turn } from './view3d.js';
import { parseSpec, toSpec, sampleCurve, DEFAULT_SPEC } from './opacity.js';
import { mapObject, readParaView, pointsToControl, writeParaView } from './colormaps.js';
import { renderCommand } from './command.js';
import { download, downloadUrl, viewJson } from './save.js';

const $ = (id) => document.getElementById(id);
const token = new URLSearchParams(location.search).get('token') ?? '';
const withToken = (path) => (token ? `${path}${path.includes('?') ? '&' : '?'}token=${encodeURIComponent(token)}` : path);
let stats = new FrameStats({ keep: 2000 });
const canvas = $('picture'), ctx = canvas.getContext('2d');

let info = null, state = null, clientId = null, seq = 0;
let pending = null, pendingSince = 0, pendingInteractive = false, flushScheduled = false;
let editing = null;          // the top-level key the user is dragging ('view' | 'transfer'), null at rest
let awaitingReset = false, bytesIn = 0;  // bytesIn: image bytes received since the page loaded
let lastHeader = null, decoding = 0, drawnFrame = 0, arrived = 0;

const api = (window.brickray = {
  stats: stats.snapshot(performance.now()),
  get state() { return state; }, get info() { return info; }, get clientId() { return clientId; },
  get lastFrame() { return lastHeader; },
  command: () => renderCommand(info, state),
  viewJson: () => viewJson(state.view),
  transferJson: () => transferJson(),
  change: (partial, interactive = false) => change(partial, interactive),
  // For benchmarks: start the counts afresh; with frameLog an array, every shown frame's
  // {t, arrived, decoded, header} is appended to it (performance.now() when drawn, when its
  // message arrived, when its image was decoded).
  resetStats: () => { stats = new FrameStats({ keep: 2000 }); api.stats = stats.snapshot(performance.now()); },
  frameLog: null,
  lastHistogram: null,
});

// ---- state: local copy, changes sent to the engine ----
function merge(into, partial) {
  for (const [k, v] of Object.entries(partial))
    into[k] = (k === 'view' || k === 'options') && into[k] && v && typeof v === 'object' ? { ...into[k], ...v } : v;
  return into;
}
function change(partial, interactive) {
  if (!state) return;
  merge(state, partial);
  if (!pending) pendingSince = performance.now();  // latency counts from the first input it holds
  pending = merge(pending ?? {}, partial);
  pendingInteractive = interactive;
  editing = interactive ? Object.keys(partial)[0] : null;
  if (!interactive) flush();
  else if (!flushScheduled) { flushScheduled = true; requestAnimationFrame(flush); }
  syncUi();
}
function flush() {
  flushScheduled = false;
  if (!pending) return;
  seq += 1;
  if (conn.send({ type: 'state', state: pending, interactive: pendingInteractive, seq })) stats.sentInput(seq, pendingSince);
  pending = null;
}
function applyRemote(remote) {
  const mine = { ...(pending ?? {}) };
  if (editing && state) mine[editing] = state[editing];  // the user's drag wins over echoes
  state = merge(structuredClone(remote), mine);
  syncUi();
}
async function resync() {
  try { const r = await fetch(withToken('/state.json')); if (r.ok) applyRemote(await r.json()); } catch { /* reconnect retries */ }
}

// ---- engine messages ----
const conn = new Connection(token, {
  open: () => { $('conn').textContent = ''; },
  close: async () => {
    $('conn').textContent = 'reconnecting…';
    // A refused token looks like a lost connection to a WebSocket; HTTP tells them apart.
    try {
      const r = await fetch(withToken('/info.json'));
      if (r.status === 401 || r.status === 403) $('conn').textContent = 'the token is missing or wrong: open the URL brickray serve printed';
    } catch { $('conn').textContent = 'the engine is gone: reconnecting…'; }
  },
  message(m) {
    if (m.type === 'hello') {
      info = m.info; clientId = m.clientId;
      applyRemote(m.state);
      buildUi();
      fitSize();
      conn.send({ type: 'histogram', bins: 256 });
    } else if (m.type === 'state') {
      // Our own changes are already in the local state, and an echo of an older message of ours
      // (the engine may skip queued states) would step a drag back: only a reset's is applied.
      if (m.by === clientId && !awaitingReset) return;
      awaitingReset = false;
      const old = state;
      applyRemote(m.state);
      if (old && (old.timeStep !== state.timeStep || old.variable !== state.variable)) conn.send({ type: 'histogram', bins: 256 });
    } else if (m.type === 'histogram') {
      editor.hist = m;
      api.lastHistogram = m;
      syncUi();
    } else if (m.type === 'error') {
      toast(m.message);
      resync();
    }
  },
  frame(header, bytes) {
    const n = ++arrived, arrivedAt = performance.now();
    decoding += 1;
    decodeFrame(header, bytes).then((parts) => {
      decoding -= 1;
      const decodedAt = performance.now();
      if (n < drawnFrame) { parts.forEach((p) => p.image.close()); return; }  // a later frame is already on screen
      drawnFrame = n;
      const W = header.still ? header.width : state?.size?.[0] ?? header.width;
      const H = header.still ? header.height : state?.size?.[1] ?? header.height;
      if (canvas.width !== W || canvas.height !== H) { canvas.width = W; canvas.height = H; }
      ctx.imageSmoothingEnabled = true;
      drawParts(ctx, parts, header.width, header.height, W, H);
      lastHeader = header;
      bytesIn += header.stats?.bytes ?? 0;
      const t = performance.now();
      stats.frameShown(header.seq ?? 0, t);
      api.frameLog?.push({ t, arrived: arrivedAt, decoded: decodedAt, header });
      // The engine makes the lossless PNG once the preview is drawn (docs/serve.md).
      if (header.still && !header.lossless && header.id) conn.send({ type: 'drawn', id: header.id });
      showStats();
    }).catch(() => { decoding -= 1; });
  },
});

// An encoded frame as [{image, y, rows}]: one image, or, when the header lists `parts` (JPEGs of
// consecutive rows, docs/serve.md), each part decoded at the same time (the browser's decoding
// threads: a 1024x933 JPEG in 4 parts 5 ms against 13 ms whole, measured in headless Chromium).
// JPEGs through createImageBitmap (decoded to RGB off the main thread; WebCodecs' ImageDecoder
// gives a YUV frame that drawImage converts on the main thread: 24 ms against 13 ms), PNGs
// through ImageDecoder where there is one (no Blob round trip through Chromium's browser
// process: a 1024x933 PNG in 28-47 ms against 32-64 ms).
function decodeFrame(header, bytes) {
  const type = header.format === 'png' ? 'image/png' : 'image/jpeg';
  const parts = header.parts?.length > 1 ? header.parts : [{ rows: header.height, bytes: bytes.length }];
  let at = 0, y = 0;
  return Promise.all(parts.map(async (p) => {
    const data = bytes.subarray(at, at + p.bytes), top = y;
    at += p.bytes, y += p.rows;
    return { image: await decodeImage(type, data), y: top, rows: p.rows };
  }));
}
async function decodeImage(type, bytes) {
  if (type === 'image/png' && window.ImageDecoder) {
    const d = new ImageDecoder({ data: bytes, type });
    try { return (await d.decode()).image; } finally { d.close(); }
  }
  return createImageBitmap(new Blob([bytes], { type }));
}
// Draws the decoded parts of a w x h frame to fill W x H. Parts scaled one by one would smooth
// each up to its own edge (a seam at every joint): a scaled frame in parts is put together at
// its own size first.
let joined = null;
function drawParts(c, parts, w, h, W, H) {
  if (parts.length > 1 && (w !== W || h !== H)) {
    if (!joined || joined.width !== w || joined.height !== h) joined = new OffscreenCanvas(w, h);
    drawParts(joined.getContext('2d'), parts, w, h, w, h);
    c.drawImage(joined, 0, 0, W, H);
    return;
  }
  for (const p of parts) {
    c.drawImage(p.image, 0, p.y * H / h, W, p.rows * H / h);
    p.image.close();
  }
}

// ---- size: the picture fills the window ----
function fitSize() {
  if (!state || !info) return;
  // CSS pixels, not device pixels: a HiDPI screen would quadruple every frame's cost.
  const max = info.maxImage ?? 8192, side = (x) => Math.min(max, Math.max(1, Math.round(x)));
  const size = [side(innerWidth), side(innerHeight)];
  if (size[0] !== state.size[0] || size[1] !== state.size[1]) change({ size }, false);
}
let resizeTimer = 0;
window.addEventListener('resize', () => { clearTimeout(resizeTimer); resizeTimer = setTimeout(fitSize, 200); });

// ---- the picture's mouse controls, the editor ----
const controls = attachControls(canvas, () => state.view, (view, interactive) => change({ view }, interactive));
const editor = new TransferEditor($('tf'), (model, interactive) => change({ transfer: { ...state.transfer, opacity: toSpec(model) } }, interactive));
editor.onDraw = (text) => { $('tfsel').textContent = text; };

// ---- the panel ----
function buildUi() {
  $('input').textContent = info.input;
  $('input').title = `${info.dims.join('×')} ${info.scalarType} ${info.centering}, range ${info.range[0]} … ${info.range[1]}`;
  fill($('colormap'), info.colormaps);
  fill($('compositor'), info.compositors);
  fill($('variable'), info.variables);
  $('varrow').hidden = !(info.variables?.length > 1);
  $('timerow').hidden = !(info.timeSteps > 1);
  $('time').max = String(Math.max(0, info.timeSteps - 1));
  syncUi();
}
function fill(sel, names = []) {
  sel.replaceChildren(...names.map((n) => new Option(n, n)));
}
const hex = (c) => '#' + c.map((v) => Math.round(Math.min(1, Math.max(0, v)) * 255).toString(16).padStart(2, '0')).join('');
function syncUi() {
  if (!state || !info) return;
  const o = state.options, t = state.transfer;
  $('perspective').checked = state.view.perspective;
  const cm = $('colormap');
  [...cm.options].filter((x) => x.dataset.loaded).forEach((x) => x.remove());
  if (typeof t.colormap === 'string') cm.value = t.colormap;
  else { const x = new Option(`loaded: ${loadedName}`, '__loaded'); x.dataset.loaded = '1'; cm.add(x); cm.value = '__loaded'; }
  try { editor.cmap = mapObject(t.colormap); } catch { editor.cmap = null; }
  // The data range of the current variable and step: the histogram's (hello's info is the first's).
  const data = api.lastHistogram ? [api.lastHistogram.lo, api.lastHistogram.hi] : info.range;
  editor.range = t.range ?? data;
  if (editing !== 'transfer') { try { editor.set(parseSpec(t.opacity)); } catch { /* the engine refuses it */ } }
  editor.draw();
  const focused = document.activeElement;
  const put = (id, v) => { if ($(id) !== focused) $(id).value = v; };
  // The data range shown short (the state keeps null: the exact data range); a set range as is.
  const short = (x) => (x !== 0 && Math.abs(x) < 1e-3 ? x.toExponential(2) : String(Number(x.toPrecision(6))));
  const shown = t.range ? t.range.map(String) : data.map(short);
  put('rlo', shown[0]);
  put('rhi', shown[1]);
  $('spec').textContent = t.opacity.trim() === '' ? `default (${DEFAULT_SPEC})` : t.opacity;
  put('rate', String(o.samplingRate));
  $('rateval').textContent = String(o.samplingRate);
  $('shade').checked = o.shade;
  $('skip').checked = o.skipEmpty;
  put('ert', String(o.ert));
  put('bg', hex(o.background));
  put('compositor', o.compositor);
  if (state.variable !== undefined) put('variable', state.variable);
  put('time', String(state.timeStep ?? 0));
  $('timeval').textContent = `${state.timeStep ?? 0}` + (lastHeader?.stats?.read_s !== undefined ? ` · read ${lastHeader.stats.read_s.toFixed(2)} s` : '');
}
let loadedName = 'ParaView map';  // another tab's loaded map: the state carries no name
const opt = (partial) => change({ options: partial }, false);
$('perspective').onchange = (e) => change({ view: { ...state.view, perspective: e.target.checked } }, false);
$('colormap').onchange = (e) => { if (e.target.value !== '__loaded') change({ transfer: { ...state.transfer, colormap: e.target.value } }, false); };
$('tfload').onchange = async (e) => {
  const f = e.target.files[0];
  e.target.value = '';
  if (!f) return;
  try {
    const pv = readParaView(await f.text());
    loadedName = pv.name ?? f.name;
    const transfer = { ...state.transfer, colormap: pv.colormap };
    if (pv.points) transfer.opacity = toSpec({ points: pointsToControl(pv.points), gaussians: [] });
    change({ transfer }, false);
  } catch (err) { toast(`${f.name}: ${err.message}`); }
};
$('addgauss').onclick = () => editor.addGaussian();
$('delsel').onclick = () => editor.removeSelected();
$('tfdefault').onclick = () => change({ transfer: { ...state.transfer, opacity: DEFAULT_SPEC } }, false);
$('histlog').onchange = (e) => { editor.log = e.target.checked; editor.draw(); };
$('ymax').onchange = (e) => { editor.yMax = Number(e.target.value); editor.draw(); };
const setRange = () => {
  const lo = Number($('rlo').value), hi = Number($('rhi').value);
  if (Number.isFinite(lo) && Number.isFinite(hi) && lo < hi) change({ transfer: { ...state.transfer, range: [lo, hi] } }, false);
  else toast('The range needs two numbers, low below high.');
};
$('rlo').onchange = setRange;
$('rhi').onchange = setRange;
$('rdata').onclick = () => change({ transfer: { ...state.transfer, range: null } }, false);
$('rate').oninput = (e) => { $('rateval').textContent = e.target.value; };
$('rate').onchange = (e) => opt({ samplingRate: Number(e.target.value) });
$('shade').onchange = (e) => opt({ shade: e.target.checked });
$('skip').onchange = (e) => opt({ skipEmpty: e.target.checked });
$('ert').onchange = (e) => opt({ ert: Number(e.target.value) });
$('bg').oninput = (e) => {
  const h = e.target.value;
  opt({ background: [1, 3, 5].map((i) => Number((parseInt(h.slice(i, i + 2), 16) / 255).toFixed(4))) });
};
$('compositor').onchange = (e) => opt({ compositor: e.target.value });
// A new variable or step has its own histogram (the socket keeps the order: state, then request).
const histogramAfter = (partial) => { change(partial, false); conn.send({ type: 'histogram', bins: 256 }); };
$('variable').onchange = (e) => histogramAfter({ variable: e.target.value });
$('time').onchange = (e) => histogramAfter({ timeStep: Number(e.target.value) });
for (const b of $('axes').querySelectorAll('[data-axis]')) b.onclick = () => change({ view: axisView(state.view, b.dataset.axis) }, false);
const resetView = () => { if (conn.send({ type: 'resetView' })) awaitingReset = true; };
$('reset').onclick = resetView;

// ---- saving ----
function transferJson() {
  const m = parseSpec(state.transfer.opacity);
  const name = typeof state.transfer.colormap === 'string' ? state.transfer.colormap : loadedName;
  return writeParaView(state.transfer.colormap, m.gaussians.length ? sampleCurve(m) : m.points, `brickray ${name}`);
}
const guard = (f) => async () => { try { await f(); } catch (e) { toast(e.message); } };
const save = {
  png: guard(() => downloadUrl('brickray-still.png', withToken('/still.png'))),
  view: guard(() => download('brickray-view.json', viewJson(state.view))),
  tf: guard(() => download('brickray-transfer.json', transferJson())),
  cmd: () => { $('cmdtext').value = renderCommand(info, state); $('cmddlg').showModal(); },
};
$('savepng').onclick = save.png;
$('saveview').onclick = save.view;
$('savetf').onclick = save.tf;
$('savecmd').onclick = save.cmd;
$('cmdcopy').onclick = () => navigator.clipboard?.writeText($('cmdtext').value).catch(() => $('cmdtext').select());
$('cmdsave').onclick = () => download('brickray-render.sh', `#!/bin/sh\n${$('cmdtext').value}\n`, 'text/x-shellscript');

// ---- keyboard ----
attachKeys({
  reset: resetView,
  axis: (a) => change({ view: axisView(state.view, a) }, false),
  projection: () => change({ view: { ...state.view, perspective: !state.view.perspective } }, false),
  shade: () => opt({ shade: !state.options.shade }),
  gauss: () => editor.addGaussian(),
  remove: () => editor.removeSelected(),
  log: () => { $('histlog').click(); },
  time: (d) => { if (info.timeSteps > 1) histogramAfter({ timeStep: Math.min(info.timeSteps - 1, Math.max(0, (state.timeStep ?? 0) + d)) }); },
  zoom: (f) => change({ view: zoom(state.view, f) }, false),
  arrow: (dx, dy, mode) => change({ view: mode === 'pan' ? pan(state.view, dx * 20, -dy * 20, canvas.clientWidth, canvas.clientHeight)
                                                       : turn(state.view, dx * 10, dy * 10) }, false),
  savePng: save.png, saveView: save.view, saveTf: save.tf, saveCmd: save.cmd,
  panel: () => $('panel').classList.toggle('hidden'),
  stats: () => $('stats').classList.toggle('hidden'),
  help: () => $('help').showModal(),
});

// ---- stats overlay and toasts ----
function showStats() {
  const now = performance.now();
  api.stats = stats.snapshot(now);
  const s = api.stats, h = lastHeader, st = h?.stats ?? {};
  const ms = (x) => (x === undefined ? '–' : (x * 1000).toFixed(1));
  const lines = [`${s.fps.toFixed(1)} fps   latency ${s.latencyMs.median ?? '–'} / ${s.latencyMs.p95 ?? '–'} ms (median / p95)`];
  if (h) {
    lines.push(`${h.still ? (h.lossless ? 'still' : 'still (JPEG preview)') : 'interactive'} ${h.width}×${h.height} ${h.format}   ${(st.bytes / 1024).toFixed(1)} KiB (${(bytesIn / 2 ** 20).toFixed(1)} MiB in all)`);
    lines.push(`render ${ms(st.render_s)}  composite ${ms(st.composite_s)}  wait ${ms(st.wait_s)} ms`);
    lines.push(`encode ${ms(st.encode_s)}  frame ${ms(st.frame_s)} ms`);
    lines.push(`${st.ranks ?? '?'} ranks × ${st.threads ?? '?'} threads   ${st.rss_bytes ? (st.rss_bytes / 2 ** 20).toFixed(0) + ' MiB' : ''}`);
    if (st.read_s !== undefined) lines.push(`read ${st.read_s.toFixed(2)} s`);
  }
  $('stats').textContent = lines.join('\n');
  if (h?.stats?.read_s !== undefined && info?.timeSteps > 1) syncUi();
}
setInterval(showStats, 500);
let toastTimer = 0;
function toast(msg) {
  const t = $('toast');
  t.textContent = msg;
  t.classList.add('show');
  clearTimeout(toastTimer);
  toastTimer = setTimeout(() => t.classList.remove('show'), 6000);
}
api.controls = controls;

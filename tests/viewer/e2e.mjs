// The viewer end to end: a real `brickray serve` (alone, or under mpirun with RANKS ranks) and
// Debian's headless Chromium at 1280x720. The page loads with the token and shows the volume; a
// drag changes the picture and /state.json's view; transfer-function edits change it; the PNG,
// view, transfer function and command the page saves (browser downloads) reproduce /still.png
// with `brickray render` (compare --tolerance 1: the still is lossless PNG, so only float
// rounding between a run and a rerun may differ); two tabs share one state and both see frames.
// Usage: node --experimental-detect-module e2e.mjs BRICKRAY [RANKS] [SHOTS_DIR]
import * as L from './lib.mjs';
import { readFileSync, existsSync, mkdirSync, readdirSync } from 'node:fs';
import { dirname, resolve } from 'node:path';
import { parseSpec } from '../../viewer/js/opacity.js';

const br = resolve(process.argv[2]);
const ranks = Number(process.argv[3] ?? 1);
const shots = process.argv[4] ? resolve(process.argv[4]) : null;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const tag = ranks > 1 ? ` (mpirun -np ${ranks})` : '';

async function shot(page, name) {
  if (!shots) return;
  mkdirSync(shots, { recursive: true });
  await page.screenshot({ path: `${shots}/${name}${ranks > 1 ? '-np' + ranks : ''}.png` });
}
// Waits for a still that follows the frames shown so far (the engine sends one ~150 ms after the
// last input).
async function nextStill(page) {
  const n = await L.framesShown(page);
  return L.waitStill(page, n + 1);
}
// Polls until the displayed picture differs from `digest` (an older state's still may arrive
// first), up to 60 s; true when it did.
async function pictureChanges(page, digest) {
  for (let i = 0; i < 120; ++i) { if ((await L.picture(page)).digest !== digest) return true; await sleep(500); }
  return false;
}
// Waits for the engine to go quiet (a still on screen and no frame for 1.5 s) and returns the
// picture: the still of the latest state, not of one before it.
async function settled(page) {
  for (let i = 0; i < 60; ++i) {
    const n = await L.framesShown(page);
    await sleep(1500);
    if ((await L.framesShown(page)) === n && (await page.evaluate(() => window.brickray.lastFrame.still && window.brickray.lastFrame.lossless))) return L.picture(page);
  }
  throw new Error('the engine never went quiet');
}
async function downloadDir(page) {
  const dir = L.join(L.tmp, `downloads-${Date.now()}`);
  mkdirSync(dir);
  const cdp = await page.createCDPSession();
  await cdp.send('Browser.setDownloadBehavior', { behavior: 'allow', downloadPath: dir, eventsEnabled: true });
  return dir;
}
async function waitFile(dir, name, seconds = 60) {
  for (let i = 0; i < seconds * 10; ++i) {
    if (existsSync(L.join(dir, name)) && !readdirSync(dir).some((f) => f.endsWith('.crdownload'))) return L.join(dir, name);
    await sleep(100);
  }
  throw new Error(`the page did not download ${name}`);
}

await L.main(async () => {
  const engine = await L.startEngine(br, 'builtin:marschner-lobb:64', [], { ranks });
  const browser = await L.launch();
  const a = await L.openViewer(browser, engine);

  // 1. The page loads with the token and shows the volume.
  await L.waitStill(a, 1, 90, 1280);  // the page's own size, not the engine's first one
  let pic = await L.picture(a);
  await shot(a, 'loaded');
  L.check(`the page shows the volume${tag}: ${(pic.foreground * 100).toFixed(1)}% of the picture is not background`, pic.foreground > 0.02);
  let st = await L.getJson(engine, '/state.json');
  L.check('the page sized the picture to its window (1280x720)', st.size[0] === 1280 && st.size[1] === 720, JSON.stringify(st.size));
  const info = await a.evaluate(() => window.brickray.info);
  L.check(`hello's info says ${ranks} rank(s)`, info.ranks === ranks, JSON.stringify(info.ranks));
  const known = await a.evaluate(async () => Object.keys((await import('./js/colormaps.js')).NAMED));
  L.check('the page knows every colour map the engine names', info.colormaps.every((c) => known.includes(c)), `${info.colormaps} vs ${known}`);

  // 2. A drag changes the picture and /state.json's view; interactive frames come while dragging.
  const before = pic.digest, normal0 = st.view.viewNormal;
  await a.evaluate(() => { window.__frames = []; const f = Object.getOwnPropertyDescriptor(window.brickray, 'lastFrame');
    setInterval(() => { const h = f.get(); if (h && window.__frames.at(-1) !== h) window.__frames.push(h); }, 5); });
  await L.drag(a, [700, 360], [900, 420], 20);
  await nextStill(a);
  pic = await L.picture(a);
  st = await L.getJson(engine, '/state.json');
  await shot(a, 'dragged');
  L.check('a drag changes the picture', await pictureChanges(a, before));
  L.check('a drag changes /state.json\'s viewNormal', JSON.stringify(st.view.viewNormal) !== JSON.stringify(normal0), JSON.stringify(st.view.viewNormal));
  const pageView = await a.evaluate(() => window.brickray.state.view);
  L.check('/state.json\'s view is the page\'s', JSON.stringify(pageView) === JSON.stringify(st.view), `${JSON.stringify(pageView)} vs ${JSON.stringify(st.view)}`);
  const frames = await a.evaluate(() => window.__frames);
  L.check('interactive JPEG frames at reduced size came while dragging, then a full-size PNG still',
    frames.some((f) => !f.still && f.format === 'jpeg') && frames.at(-1).still && frames.at(-1).format === 'png' && frames.at(-1).width === 1280,
    JSON.stringify(frames.map((f) => [f.still, f.format, f.width])));
  const stats = await a.evaluate(() => window.brickray.stats);
  L.check('window.brickray.stats counts frames and the input-to-picture latency', stats.framesShown >= 2 && stats.latencyMs.median > 0 && stats.latencyMs.p95 >= stats.latencyMs.median, JSON.stringify(stats));

  // The wheel zooms (imageZoom), a right-button drag pans (imagePan).
  await a.mouse.move(700, 360);
  await a.mouse.wheel({ deltaY: -300 });
  await nextStill(a);
  st = await L.getJson(engine, '/state.json');
  L.check('the wheel zooms in: imageZoom > 1', st.view.imageZoom > 1.2, String(st.view.imageZoom));
  await L.drag(a, [700, 360], [800, 300], 6, 'right');
  await nextStill(a);
  st = await L.getJson(engine, '/state.json');
  L.check('a right drag pans: imagePan right and up', st.view.imagePan[0] > 0 && st.view.imagePan[1] > 0, JSON.stringify(st.view.imagePan));

  // Reset (the R key) brings back the view the engine started with; an axis view button its axis.
  await a.focus('#picture');
  await a.keyboard.press('r');
  await nextStill(a);
  let reset = await L.getJson(engine, '/state.json');
  L.check('R resets /state.json\'s view to the starting view', JSON.stringify(reset.view.viewNormal) === JSON.stringify(normal0), JSON.stringify(reset.view.viewNormal));
  // A still of the dragged view may still be on its way when R is pressed: wait for the reset's.
  let again = false;
  for (let i = 0; i < 60 && !again; ++i) { again = (await L.picture(a)).digest === before; if (!again) await sleep(500); }
  L.check('…and the page shows the starting picture again (within 30 s)', again);
  await a.click('#axes [data-axis="-x"]');
  await nextStill(a);
  reset = await L.getJson(engine, '/state.json');
  L.check('the -X button puts the eye on -x', reset.view.viewNormal.join() === '-1,0,0', reset.view.viewNormal.join());
  await a.keyboard.press('o');
  await nextStill(a);
  L.check('O switches to orthographic', (await L.getJson(engine, '/state.json')).view.perspective === false);
  pic = await settled(a);

  // 3. Transfer-function edits change it: a point added by double-click, a Gaussian by shift+click,
  //    another colour map.
  const tf = await (await a.$('#tf')).boundingBox();
  const spec0 = st.transfer.opacity, digest1 = pic.digest;
  await a.mouse.click(tf.x + tf.width * 0.5, tf.y + tf.height * 0.2, { clickCount: 2 });
  await nextStill(a);
  st = await L.getJson(engine, '/state.json');
  pic = await L.picture(a);
  L.check('a double-click in the editor adds an opacity point to the state', parseSpec(st.transfer.opacity).points.length === parseSpec(spec0).points.length + 1, `${JSON.stringify(spec0)} -> ${st.transfer.opacity}`);
  L.check('the added point changes the picture', await pictureChanges(a, digest1));
  await a.keyboard.down('Shift');
  await a.mouse.click(tf.x + tf.width * 0.3, tf.y + tf.height * 0.4);
  await a.keyboard.up('Shift');
  await nextStill(a);
  st = await L.getJson(engine, '/state.json');
  L.check('shift+click adds a Gaussian term', /\+gauss:0\.\d+,/.test(st.transfer.opacity), st.transfer.opacity);
  const digest2 = (await settled(a)).digest;
  await a.select('#colormap', 'viridis');
  await nextStill(a);
  st = await L.getJson(engine, '/state.json');
  L.check('choosing viridis changes the state and the picture', st.transfer.colormap === 'viridis' && await pictureChanges(a, digest2));
  // Drag the Gaussian's peak: interactive TF frames, the state follows.
  const g0 = st.transfer.opacity;
  await L.drag(a, [tf.x + tf.width * 0.3, tf.y + tf.height * 0.4], [tf.x + tf.width * 0.45, tf.y + tf.height * 0.3], 8);
  await nextStill(a);
  st = await L.getJson(engine, '/state.json');
  L.check('dragging a Gaussian moves it in the state', st.transfer.opacity !== g0, st.transfer.opacity);
  await shot(a, 'transfer');

  // A ParaView colour map (data units) loaded through the file input becomes the state's map.
  const pvFile = L.join(L.tmp, 'ocean.json');
  L.writeFileSync(pvFile, JSON.stringify([{ Name: 'ocean', ColorSpace: 'Lab', RGBPoints: [-0.2, 0.05, 0.1, 0.4, 0.4, 0.1, 0.7, 0.8, 1.2, 1, 0.95, 0.7] }]));
  await (await a.$('#tfload')).uploadFile(pvFile);
  await nextStill(a);
  st = await L.getJson(engine, '/state.json');
  L.check('a loaded ParaView colour map is the state\'s colormap object', Array.isArray(st.transfer.colormap?.RGBPoints) && st.transfer.colormap.RGBPoints[0] === -0.2, JSON.stringify(st.transfer.colormap));
  await a.evaluate(() => window.brickray.change({ options: { shade: true, samplingRate: 1.5, background: [0.1, 0.1, 0.15] }, transfer: { ...window.brickray.state.transfer, range: [0.05, 0.95] } }));
  await nextStill(a);

  // The help dialog lists the shortcuts; Escape closes it.
  await a.focus('#picture');
  await a.keyboard.press('?');
  const help = await a.$eval('#help', (d) => ({ open: d.open, rows: d.querySelectorAll('tr').length }));
  await a.keyboard.press('Escape');
  const closed = await a.$eval('#help', (d) => !d.open);
  L.check(`? opens the shortcut help (${help.rows} rows) and Escape closes it`, help.open && help.rows >= 15 && closed);

  // A state the engine refuses: its one-sentence error is shown, the page takes the engine's
  // state back, and the engine goes on.
  const rate = (await L.getJson(engine, '/state.json')).options.samplingRate;
  await a.evaluate(() => window.brickray.change({ options: { samplingRate: -1 } }));
  await a.waitForFunction(() => document.getElementById('toast').classList.contains('show'), { timeout: 30000 });
  const toastText = await a.$eval('#toast', (el) => el.textContent);
  L.check(`a refused state shows the engine's error ("${toastText}")`, /samplingRate/.test(toastText), toastText);
  await a.waitForFunction((r) => window.brickray.state.options.samplingRate === r, { timeout: 30000 }, rate);
  L.check('…and the page is back on the engine\'s state', (await L.getJson(engine, '/state.json')).options.samplingRate === rate);

  // 4. The saves (browser downloads) reproduce /still.png with brickray render.
  const dl = await downloadDir(a);
  await a.click('#savepng');
  await a.focus('#picture');
  await a.keyboard.down('Shift');
  await a.keyboard.press('V');  // the view through its shortcut, the rest through their buttons
  await a.keyboard.up('Shift');
  await a.click('#savetf');
  await a.click('#savecmd');
  await a.click('#cmdsave');
  await a.keyboard.press('Escape');
  const still = await waitFile(dl, 'brickray-still.png');
  await waitFile(dl, 'brickray-view.json');
  await waitFile(dl, 'brickray-transfer.json');
  const sh = await waitFile(dl, 'brickray-render.sh');
  const cmd = readFileSync(sh, 'utf8').split('\n').find((l) => l.includes('brickray render'));
  L.check('the command line names the loaded map\'s file, the view file and the options', /--colormap brickray-transfer\.json/.test(cmd) && /--view brickray-view\.json/.test(cmd) && /--shade/.test(cmd) && /--range 0\.05:0\.95/.test(cmd) && (ranks === 1 || cmd.startsWith(`mpirun -np ${ranks} `)), cmd);
  const env = { ...process.env, PATH: `${dirname(br)}:${process.env.PATH}`, OMPI_MCA_rmaps_base_oversubscribe: '1', OMPI_ALLOW_RUN_AS_ROOT: '1', OMPI_ALLOW_RUN_AS_ROOT_CONFIRM: '1' };
  const run = L.spawnSync('sh', [sh], { cwd: dl, env, encoding: 'utf8' });
  L.check(`the saved command runs${tag}`, run.status === 0, run.stderr);
  const same = L.compare(br, still, L.join(dl, 'brickray-render.png'), 1);
  L.check(`the downloaded still equals the saved command's render within 1/255${tag}: ${same.text}`, same.ok, same.text);
  const fetched = L.join(L.tmp, 'fetched.png');
  L.writeFileSync(fetched, await L.getBytes(engine, '/still.png'));
  const other = L.spawnSync(br, ['render', 'builtin:marschner-lobb:64', '--size', '1280x720', '--out', L.join(L.tmp, 'default.png'), '-q', '-f']);
  L.check('…and the comparison can fail: the default render differs from it', other.status === 0 && !L.compare(br, fetched, L.join(L.tmp, 'default.png'), 1).ok);

  // 5. Two tabs see the same state; either drives, both see the frames.
  const b = await L.openViewer(browser, engine);
  await L.waitStill(b, 1, 90, 1280);
  const [sa, sb] = await Promise.all([a.evaluate(() => window.brickray.state), b.evaluate(() => window.brickray.state)]);
  L.check('a second tab starts from the shared state', JSON.stringify(sa) === JSON.stringify(sb), `${JSON.stringify(sa)}\n vs ${JSON.stringify(sb)}`);
  const na = await L.framesShown(a);
  await b.bringToFront();
  await b.focus('#picture');
  await b.keyboard.press('3');  // the +Y axis view, driven from tab B
  await a.waitForFunction(() => window.brickray.state.view.viewNormal.join() === '0,1,0', { timeout: 30000 });
  await L.waitStill(a, na + 1);
  await shot(b, 'tab-b');
  st = await L.getJson(engine, '/state.json');
  L.check('tab B\'s axis view reaches the engine and tab A', st.view.viewNormal.join() === '0,1,0');
  L.check('tab A shows the frames tab B drives', (await L.framesShown(a)) > na);
  await b.close();
  await a.bringToFront();
  const nb = await L.framesShown(a);
  await L.drag(a, [700, 360], [760, 300], 6);
  await L.waitStill(a, nb + 1);
  L.check('tab A goes on after tab B closed', (await L.framesShown(a)) > nb);
  // After the first load the engine's cookie stands in for the token: a tab opened on the bare
  // origin gets the page, the socket and a still.
  const c = await browser.newPage();
  await c.setViewport({ width: 1280, height: 720 });
  await c.goto(`${engine.origin}/`, { waitUntil: 'load' });
  await L.waitStill(c, 1, 90, 1280);
  L.check('a tab without the token in its URL gets in with the cookie', (await L.picture(c)).foreground > 0.02);
  await c.close();
  L.check('no script errors in the page', a.errors.length === 0, a.errors.join('; '));
}, 420);

// The viewer's time-step slider and variable menu, end to end: a NetCDF file with two variables
// and three time steps (written with ncgen), a real `brickray serve`, headless Chromium. The
// controls appear only where the input has several; a step or a variable changes /state.json,
// the picture and the histogram, and the read time is shown; the saved command (with --var and
// --time, and the engine's --opacity-unit) reproduces the still (compare --tolerance 1).
// Usage: node --experimental-detect-module steps.mjs BRICKRAY [SHOTS_DIR]
import * as L from './lib.mjs';
import { resolve } from 'node:path';
import { renderCommand } from '../../viewer/js/command.js';

const br = resolve(process.argv[2]);
const shots = process.argv[3] ? resolve(process.argv[3]) : null;

// density: a Gaussian blob that widens with time; pressure: a ramp that grows with time.
function cdl() {
  const nx = 24, ny = 20, nz = 16, nt = 3, dens = [], pres = [];
  for (let t = 0; t < nt; ++t)
    for (let z = 0; z < nz; ++z) for (let y = 0; y < ny; ++y) for (let x = 0; x < nx; ++x) {
      const r = Math.hypot(x - 12, y - 10, z - 8);
      dens.push(Math.exp(-((r / (3 + 2 * t)) ** 2)).toFixed(5));
      pres.push(((x + y + z) / 57 * (t + 1)).toFixed(5));
    }
  return `netcdf steps {\ndimensions:\n time = UNLIMITED ; z = ${nz} ; y = ${ny} ; x = ${nx} ;\nvariables:\n` +
    ' float density(time, z, y, x) ;\n float pressure(time, z, y, x) ;\ndata:\n' +
    ` density = ${dens.join(', ')} ;\n pressure = ${pres.join(', ')} ;\n}\n`;
}

await L.main(async () => {
  const cdlFile = L.join(L.tmp, 'steps.cdl'), nc = L.join(L.tmp, 'steps.nc');
  L.writeFileSync(cdlFile, cdl());
  const g = L.spawnSync('ncgen', ['-o', nc, cdlFile], { encoding: 'utf8' });
  if (g.status !== 0) throw new Error(`ncgen: ${g.stderr}`);
  // --opacity-unit is a start option the state does not carry: the command must repeat it.
  const engine = await L.startEngine(br, nc, ['--opacity', 'ramp:0.1,1,0.3', '--opacity-unit', '0.5']);
  const browser = await L.launch();
  const page = await L.openViewer(browser, engine);
  await L.waitStill(page, 1, 90, 1280);
  const shown = await page.evaluate(() => ({
    time: !document.getElementById('timerow').hidden, vars: !document.getElementById('varrow').hidden,
    max: document.getElementById('time').max, names: [...document.getElementById('variable').options].map((o) => o.value) }));
  L.check('the time slider (0 … 2) and the variable menu (density, pressure) appear', shown.time && shown.vars && shown.max === '2' && shown.names.join() === 'density,pressure', JSON.stringify(shown));
  const hist0 = await page.evaluate(() => window.brickray.lastHistogram);
  let pic = await L.picture(page);

  const still = async () => L.waitStill(page, (await L.framesShown(page)) + 1, 90, 1280);
  await page.$eval('#time', (el) => { el.value = '2'; el.dispatchEvent(new Event('change')); });
  await still();
  let st = await L.getJson(engine, '/state.json');
  L.check('the slider sets /state.json\'s timeStep to 2', st.timeStep === 2, String(st.timeStep));
  const p2 = await L.picture(page);
  let changed = p2.digest !== pic.digest;
  for (let i = 0; i < 60 && !changed; ++i) { await new Promise((r) => setTimeout(r, 500)); changed = (await L.picture(page)).digest !== pic.digest; }
  L.check('step 2 shows another picture', changed);
  const label = await page.$eval('#timeval', (el) => el.textContent);
  L.check(`the read time is shown beside the step ("${label}")`, /^2 · read \d+\.\d\d s$/.test(label), label);
  await page.waitForFunction((h) => window.brickray.lastHistogram && window.brickray.lastHistogram !== h, { timeout: 30000 }, hist0);
  const hist2 = await page.evaluate(() => window.brickray.lastHistogram);
  L.check('a new step brings its own histogram', JSON.stringify(hist2.counts) !== JSON.stringify(hist0.counts));
  await page.focus('#picture');
  await page.keyboard.press('[');
  await still();
  st = await L.getJson(engine, '/state.json');
  L.check('[ steps back to 1', st.timeStep === 1, String(st.timeStep));
  await page.select('#variable', 'pressure');
  await still();
  st = await L.getJson(engine, '/state.json');
  pic = await L.picture(page);
  if (shots) await page.screenshot({ path: `${shots}/steps.png` });
  L.check('the menu sets /state.json\'s variable to pressure', st.variable === 'pressure', st.variable);
  const hi = await page.$eval('#rhi', (el) => Number(el.value));
  L.check(`the range shown is pressure's at step 1 (… ${hi}), not density's`, hi > 1.5, String(hi));

  // The still of this state is the CLI's render with --var pressure --time 1.
  const info = await page.evaluate(() => window.brickray.info);
  const cmd = renderCommand(info, st);
  L.check('the command carries --var pressure --time 1 and the engine\'s --opacity-unit 0.5', / --var pressure --time 1 /.test(cmd) && / --opacity-unit 0\.5 /.test(cmd), cmd);
  L.writeFileSync(L.join(L.tmp, 'brickray-view.json'), await page.evaluate(() => window.brickray.viewJson()));
  const run = L.spawnSync('sh', ['-c', cmd.replace(/^brickray /, `'${br}' `)], { cwd: L.tmp, encoding: 'utf8' });
  L.check('the command runs', run.status === 0, run.stderr);
  const fetched = L.join(L.tmp, 'still.png');
  L.writeFileSync(fetched, await L.getBytes(engine, '/still.png'));
  const same = L.compare(br, fetched, L.join(L.tmp, 'brickray-render.png'), 1);
  L.check(`the still equals the CLI render of pressure at step 1: ${same.text}`, same.ok, same.text);
  L.check('no script errors in the page', page.errors.length === 0, page.errors.join('; '));
}, 300);

// The viewer's copies of the named colour maps are brickray's: each, saved as the page saves a
// transfer function (ParaView JSON), renders through `--colormap FILE.json` to the very same
// pixels as `--colormap NAME` (tolerance 0: same points, same colour space, same table).
// Usage: node --experimental-detect-module colormaps_cli.mjs BRICKRAY
import { spawnSync } from 'node:child_process';
import { mkdtempSync, writeFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { NAMED, writeParaView } from '../../viewer/js/colormaps.js';

const br = process.argv[2];
const t = mkdtempSync(join(process.env.TMPDIR ?? tmpdir(), 'brickray-cmap.'));
let fails = 0;
const run = (args) => {
  const r = spawnSync(br, ['render', 'builtin:marschner-lobb:48', '--size', '160x120', '--opacity', 'ramp:0,1,0.3', '-q', '-f', ...args], { encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`brickray render ${args.join(' ')}: ${r.stderr.trim()}`);
};
for (const name of Object.keys(NAMED)) {
  const file = join(t, `${name}.json`);
  writeFileSync(file, writeParaView(name, [[0, 0], [1, 1]], name));
  run(['--colormap', name, '--out', join(t, `${name}-name.png`)]);
  run(['--colormap', file, '--out', join(t, `${name}-file.png`)]);
  const c = spawnSync(br, ['compare', join(t, `${name}-name.png`), join(t, `${name}-file.png`), '--tolerance', '0'], { encoding: 'utf8' });
  const ok = c.status === 0;
  if (!ok) fails += 1;
  console.log(`${ok ? 'ok  ' : 'FAIL'}  ${name}: the saved ParaView JSON renders as the name (${c.stdout.trim()})`);
}
// And the check can fail: a map saved with another map's points differs.
writeFileSync(join(t, 'wrong.json'), writeParaView('jet', [[0, 0], [1, 1]], 'jet'));
run(['--colormap', join(t, 'wrong.json'), '--out', join(t, 'wrong.png')]);
const w = spawnSync(br, ['compare', join(t, 'viridis-name.png'), join(t, 'wrong.png'), '--tolerance', '0']);
console.log(`${w.status !== 0 ? 'ok  ' : 'FAIL'}  jet's points do not pass for viridis (the comparison can fail)`);
if (w.status === 0) fails += 1;
rmSync(t, { recursive: true, force: true });
process.exit(fails ? 1 : 0);

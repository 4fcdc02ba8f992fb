// The `brickray render …` command line that reproduces the current still: the state's view (saved
// as a View3D file), transfer function and options, spelled as the CLI takes them.

const q = (s) => (/^[A-Za-z0-9_@%+=:,./-]+$/.test(s) ? s : `'${String(s).replace(/'/g, `'\\''`)}'`);
const n = (x) => String(Number(x));

// files: {view: name of the saved view file, colormap: name of the saved ParaView file (used
// only when the colour map is not a named one)}.
export function renderCommand(info, state, files = {}) {
  const viewFile = files.view ?? 'brickray-view.json';
  const cmFile = files.colormap ?? 'brickray-transfer.json';
  const a = [];
  if (info.ranks > 1) a.push('mpirun', '-np', String(info.ranks));
  a.push('brickray', 'render', q(info.input));
  // The engine's start options that shape the picture but are not in the state (--jitter, …).
  for (const x of info.fixedArgs ?? []) a.push(q(x));
  if (info.variables && info.variables.length > 1 && state.variable) a.push('--var', q(state.variable));
  if (info.timeSteps > 1) a.push('--time', String(state.timeStep ?? 0));
  a.push('--size', `${state.size[0]}x${state.size[1]}`, '--view', q(viewFile));
  const t = state.transfer;
  a.push('--colormap', q(typeof t.colormap === 'string' ? t.colormap : cmFile));
  a.push('--opacity', q(t.opacity));
  if (t.range) a.push('--range', `${n(t.range[0])}:${n(t.range[1])}`);
  const o = state.options;
  a.push('--sampling-rate', n(o.samplingRate));
  if (o.shade) a.push('--shade');
  a.push('--ert', n(o.ert), '--empty-skip', o.skipEmpty ? '1' : '0');
  a.push('--background', o.background.map(n).join(','));
  a.push('--compositor', q(o.compositor));
  a.push('--out', 'brickray-render.png');
  return a.join(' ');
}

// Keyboard shortcuts (the help dialog lists them): a table from key to action, ignored while the
// user types in a field.
export function attachKeys(actions) {
  const table = {
    r: 'reset', R: 'reset', 1: ['axis', '+x'], 2: ['axis', '-x'], 3: ['axis', '+y'], 4: ['axis', '-y'],
    5: ['axis', '+z'], 6: ['axis', '-z'], o: 'projection', s: 'shade', g: 'gauss', l: 'log',
    Delete: 'remove', Backspace: 'remove', '[': ['time', -1], ']': ['time', 1],
    '+': ['zoom', 1.25], '=': ['zoom', 1.25], '-': ['zoom', 0.8], P: 'savePng', V: 'saveView', T: 'saveTf',
    C: 'saveCmd', p: 'panel', i: 'stats', '?': 'help', h: 'help',
    ArrowLeft: ['arrow', -1, 0], ArrowRight: ['arrow', 1, 0], ArrowUp: ['arrow', 0, 1], ArrowDown: ['arrow', 0, -1],
  };
  window.addEventListener('keydown', (e) => {
    const t = e.target;
    if (t instanceof HTMLInputElement && t.type !== 'checkbox') return;  // fields and sliders keep their keys
    if (t instanceof HTMLTextAreaElement || t instanceof HTMLSelectElement || e.ctrlKey || e.metaKey || e.altKey) return;
    if (document.querySelector('dialog[open]')) return;
    const a = table[e.key];
    if (!a) return;
    const [name, ...args] = Array.isArray(a) ? a : [a];
    if (name === 'arrow' && e.shiftKey) args.push('pan');
    if (actions[name]) { e.preventDefault(); actions[name](...args); }
  });
}

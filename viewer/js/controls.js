// Mouse and wheel on the picture turn into View3D changes: left drag orbits (trackball), right or
// middle drag (or shift + left) pans, the wheel zooms. onView(view, interactive) gets the new view:
// interactive while a button is down, false once on release (and after a wheel pause).
import { orbit, pan, zoom } from './view3d.js';

export function attachControls(el, getView, onView) {
  let drag = null, wheelTimer = 0;
  const ndc = (ev) => {
    const r = el.getBoundingClientRect();
    return [(ev.clientX - r.left) / r.width * 2 - 1, 1 - (ev.clientY - r.top) / r.height * 2, r];
  };
  el.addEventListener('contextmenu', (ev) => ev.preventDefault());
  el.addEventListener('pointerdown', (ev) => {
    el.setPointerCapture(ev.pointerId);
    const [x, y] = ndc(ev);
    drag = { mode: ev.button === 0 && !ev.shiftKey ? 'orbit' : 'pan', x, y, px: ev.clientX, py: ev.clientY };
    ev.preventDefault();
  });
  el.addEventListener('pointermove', (ev) => {
    if (!drag) return;
    const [x, y, r] = ndc(ev);
    let v = getView();
    if (drag.mode === 'orbit') v = orbit(v, drag.x, drag.y, x, y);
    else v = pan(v, ev.clientX - drag.px, ev.clientY - drag.py, r.width, r.height);
    Object.assign(drag, { x, y, px: ev.clientX, py: ev.clientY });
    onView(v, true);
  });
  const end = (ev) => {
    if (!drag) return;
    drag = null;
    if (el.hasPointerCapture(ev.pointerId)) el.releasePointerCapture(ev.pointerId);
    onView(getView(), false);
  };
  el.addEventListener('pointerup', end);
  el.addEventListener('pointercancel', end);
  el.addEventListener('wheel', (ev) => {
    ev.preventDefault();
    const steps = ev.deltaMode === 1 ? ev.deltaY / 3 : ev.deltaY / 100;
    onView(zoom(getView(), Math.pow(1.1, -steps)), true);
    clearTimeout(wheelTimer);
    wheelTimer = setTimeout(() => onView(getView(), false), 150);
  }, { passive: false });
  return { dragging: () => drag !== null };
}

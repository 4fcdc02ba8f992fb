// Saving through the browser (the engine writes no file): a download of a Blob or of a fetched URL.

export function download(name, data, type = 'application/json') {
  const blob = data instanceof Blob ? data : new Blob([data], { type });
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

export async function downloadUrl(name, url) {
  const r = await fetch(url, { credentials: 'same-origin' });
  if (!r.ok) throw new Error(`${url.split('?')[0]}: ${r.status} ${(await r.text()).trim()}`);
  download(name, await r.blob());
}

// The view as a View3D file: exactly the eleven keys (docs/transfer-function.md, view files).
export const VIEW_KEYS = ['focus', 'viewNormal', 'viewUp', 'viewAngle', 'parallelScale', 'nearPlane', 'farPlane',
  'imagePan', 'imageZoom', 'perspective', 'axis3DScales'];
export function viewJson(view) {
  const o = {};
  for (const k of VIEW_KEYS) if (k in view) o[k] = view[k];
  return JSON.stringify(o, null, 1) + '\n';
}

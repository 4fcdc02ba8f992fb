// How fast Debian's headless Chromium turns a still into pixels on the page (issue 9; not a test):
// PICTURE (a PNG, e.g. `brickray render builtin:marschner-lobb:256 --size 1024x933 -o ml.png`)
// is encoded by the page as one JPEG at quality 95 and as 2, 4 and 8 JPEGs of consecutive rows,
// and each is decoded 9 times, 300 ms apart (a still after a pause, as in bench/serve_bench.mjs),
// through WebCodecs' ImageDecoder and through createImageBitmap, every part at once: the medians
// of decode (until every part is decoded), draw (drawImage of every part), their total, the first
// run's total and the main thread's time in the createImageBitmap calls.
// Usage: BRICKRAY_NODE_MODULES=BUILD/viewer-node/node_modules \
//          node --experimental-detect-module bench/decode_bench.mjs PICTURE.png
import * as L from '../tests/viewer/lib.mjs';
import { readFileSync } from 'node:fs';
import { createServer } from 'node:http';
const png = readFileSync(process.argv[2] ?? '').toString('base64');
await L.main(async () => {
  const browser = await L.launch();
  const page = await browser.newPage();
  await page.setViewport({ width: 1024, height: 933 });
  const srv = createServer((q, r) => { r.setHeader('content-type', 'text/html'); r.end('<canvas id=c width=1024 height=933></canvas>'); });
  await new Promise((r) => srv.listen(0, '127.0.0.1', r));
  L.atExit(() => srv.close());
  await page.goto(`http://127.0.0.1:${srv.address().port}/`);
  const out = await page.evaluate(async (b64) => {
    const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const src = await createImageBitmap(new Blob([bytes], { type: 'image/png' }));
    const W = src.width, H = src.height;
    async function jpegOf(y0, h) {
      const oc = new OffscreenCanvas(W, h); oc.getContext('2d').drawImage(src, 0, -y0);
      return new Uint8Array(await (await oc.convertToBlob({ type: 'image/jpeg', quality: 0.95 })).arrayBuffer());
    }
    const ctx = document.getElementById('c').getContext('2d');
    const med = (a) => { const s = [...a].sort((x, y) => x - y); return s[Math.floor((s.length - 1) / 2)]; };
    const res = {};
    for (const K of [1, 2, 4, 8]) {
      const strips = [];
      for (let k = 0; k < K; ++k) { const y0 = Math.floor(k * H / K), y1 = Math.floor((k + 1) * H / K); strips.push({ y0, h: y1 - y0, data: await jpegOf(y0, y1 - y0) }); }
      for (const how of ['decoder', 'bitmap']) {
        const ts = [];
        for (let rep = 0; rep < 9; ++rep) {
          const big = new Uint8Array(strips.reduce((a, s) => a + s.data.length, 100));
          let off = 100; const views = strips.map((s) => { big.set(s.data, off); const v = big.subarray(off, off + s.data.length); off += s.data.length; return v; });
          const t0 = performance.now(); let tsync = 0;
          const imgs = await Promise.all(views.map(async (data) => {
            const s = { data };
            if (how === 'decoder') { const d = new ImageDecoder({ data: s.data, type: 'image/jpeg' }); try { return (await d.decode()).image; } finally { d.close(); } }
            const a = performance.now(); const pr = createImageBitmap(new Blob([s.data], { type: 'image/jpeg' })); tsync += performance.now() - a; return pr;
          }));
          const t1 = performance.now();
          imgs.forEach((im, k) => { ctx.drawImage(im, 0, strips[k].y0); im.close(); });
          ctx.getImageData(0, 0, 1, 1);
          const t2 = performance.now();
          ts.push([t1 - t0, t2 - t1, t2 - t0, tsync]);
          await new Promise((r) => setTimeout(r, 300));
        }
        res[`K${K} ${how}`] = `decode ${med(ts.map((x) => x[0])).toFixed(1)} draw ${med(ts.map((x) => x[1])).toFixed(1)} total ${med(ts.map((x) => x[2])).toFixed(1)} first ${ts[0][2].toFixed(1)} sync ${med(ts.map((x) => x[3])).toFixed(1)} bytes ${strips.reduce((a, s) => a + s.data.length, 0)}`;
      }
    }
    return res;
  }, png);
  for (const [k, v] of Object.entries(out)) console.log(k.padEnd(12), v);
  L.check('measured', true);
}, 300);

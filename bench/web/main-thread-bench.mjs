// What the browser's main thread spends per tile and per frame, in headless Chromium (SwiftShader)
// against the real cfdtiles-serve. Prints tables; it is not a test.
//   1. Per uploaded tile: the renderer's uploadTile called on the main thread for every LoD 4 and
//      5 tile of p (scalar) and U (vector) of a generated case, each tile made ready for it as the
//      client makes it (this client: the decode worker's texture bytes, untimed; a client whose
//      renderer converts on the main thread: the float values), timed call by call.
//   2. Along a scripted fly-through (an orbit that closes in, one camera step per animation frame)
//      in the real app: frame intervals, and the main thread's task time per frame (Chromium's
//      own accounting, through the DevTools protocol).
//   cd web && node ../bench/web/main-thread-bench.mjs [--web DIR] [--label NAME] [--frames N]
// --web serves another checkout of the client (for example the one before a change: git worktree
// add /tmp/before <commit>, with its web/node_modules), so before and after run the same bench.
import fs from 'node:fs';
import path from 'node:path';

const argv = process.argv.slice(2);
const opt = (k, d) => {
  const i = argv.indexOf(k);
  return i >= 0 ? argv[i + 1] : d;
};
const {launchBrowser, makeDataset, missingPrerequisites, startServer, WEB_DIR} =
    await import('../../web/test/browser/launch.mjs');
const why = missingPrerequisites();
if (why) {
  console.log(`skipped: ${why}`);
  process.exit(0);
}
const webDir = path.resolve(opt('--web', WEB_DIR));
if (!fs.existsSync(path.join(webDir, 'src/render/renderer.js'))) throw new Error(`${webDir}: not a client checkout`);
const label = opt('--label', path.basename(path.dirname(webDir)));
const FRAMES = Number(opt('--frames', 120));

// 200 x 160 x 100 m, 4 buildings, 256k cells, regions of 25 m: 8 x 7 x 4 regions, LoDs 0-5.
const ds = await makeDataset(
    {name: 'bench', synth: ['--cells', '80,64,50', '--buildings', '4'], regionSize: 25, maxLod: 5});
const server = await startServer({datasetDirs: {bench: ds.dir}, webDir});
const browser = await launchBrowser();
const median = (a) => [...a].sort((x, y) => x - y)[Math.floor(a.length / 2)];
const pct = (a, p) => [...a].sort((x, y) => x - y)[Math.min(a.length - 1, Math.floor(p * a.length))];

// ---- 1. per uploaded tile ---------------------------------------------------------------------
const page = await browser.newPage({viewport: {width: 400, height: 300}});
await page.route('**/__upload-bench.html', (r) => r.fulfill({contentType: 'text/html', body: '<canvas id="c"></canvas>'}));
await page.goto(`${server.url}__upload-bench.html`);
const upload = await page.evaluate(async () => {
  const {createRenderer} = await import('/src/render/renderer.js');
  const manifest = await (await fetch('/api/datasets/bench')).json();
  const r = createRenderer(document.getElementById('c'), {manifest});
  const gpuReady = !!r.caps;  // this client: the worker hands over texture bytes
  let prepare;
  if (gpuReady) {
    const {decodeStored, parseTileHeaders} = await import('/src/core/decode.js');
    const {texturePlan, toGpuTile} = await import('/src/core/gpu-tile.js');
    const {decompress} = await import('/node_modules/fzstd/esm/index.mjs');
    prepare = async (q, region, lod) => {
      const res = await fetch(`/api/datasets/bench/tiles/${region}/${q.name}/${lod}`);
      const meta = parseTileHeaders((h) => res.headers.get(h)).meta;
      const st = decodeStored(new Uint8Array(await res.arrayBuffer()), meta, decompress).stored;
      const tile = toGpuTile(st, texturePlan(q, r.caps), manifest.halo).tile;
      return () => r.uploadTile(tile);
    };
  } else {
    prepare = async (q, region, lod) => {
      const res = await fetch(`/api/datasets/bench/tiles/${region}/${q.name}/${lod}?format=raw`);
      const shape = res.headers.get('X-Tile-Shape').split(',').map(Number);
      const data = new Float32Array(await res.arrayBuffer());
      const tile = {data, shape, halo: manifest.halo, min: Number(res.headers.get('X-Tile-Min')),
                    max: Number(res.headers.get('X-Tile-Max'))};
      return () => r.uploadTile({region, quantity: q.name, lod}, tile);
    };
  }
  const out = {};
  for (const name of ['p', 'U']) {
    const q = manifest.quantities.find((x) => x.name === name);
    for (const lod of [4, 5]) {
      const calls = [];
      for (const g of manifest.regions) calls.push(await prepare(q, g.id, lod));
      const ms = [];
      for (const call of calls) {
        const t0 = performance.now();
        call();
        ms.push(performance.now() - t0);
      }
      out[`${name} LoD ${lod}`] = ms;
    }
  }
  return {gpuReady, out};
});
await page.close();

// ---- 2. fly-through ---------------------------------------------------------------------------
const app = await browser.newPage({viewport: {width: 400, height: 300}});
const cdp = await app.context().newCDPSession(app);
await cdp.send('Performance.enable');
await app.goto(`${server.url}?dataset=bench&quantity=p&mode=iso`);
await app.waitForFunction(() => window.cfdtiles, null, {timeout: 60000});
await app.evaluate(() => window.cfdtiles.ready());
const metrics = async () => Object.fromEntries((await cdp.send('Performance.getMetrics')).metrics.map((m) => [m.name, m.value]));
const m0 = await metrics();
const before = await app.evaluate(() => window.cfdtiles.stats());
const fly = await app.evaluate(async (frames) => {
  const c = window.cfdtiles.getState().camera;
  const t = c.target;
  const off = c.position.map((p, a) => p - t[a]);
  const r0 = Math.hypot(off[0], off[1]);
  const a0 = Math.atan2(off[1], off[0]);
  const gaps = [];
  let last = performance.now();
  for (let k = 1; k <= frames; ++k) {
    const f = k / frames;
    const a = a0 + 1.5 * Math.PI * f;
    const rr = r0 * (1 - 0.75 * f);
    window.cfdtiles.setCamera({position: [t[0] + rr * Math.cos(a), t[1] + rr * Math.sin(a), t[2] + off[2] * (1 - 0.7 * f)]});
    await new Promise((res) => requestAnimationFrame(res));
    const now = performance.now();
    gaps.push(now - last);
    last = now;
  }
  return gaps;
}, FRAMES);
const m1 = await metrics();
const after = await app.evaluate(() => window.cfdtiles.stats());
await app.close();
await browser.close();
await server.close();
ds.cleanup();

console.log(`\nMain thread, client ${label} (${webDir}), headless Chromium, SwiftShader:\n`);
console.log(`1. renderer.uploadTile per tile (${upload.gpuReady ? 'texture bytes from the decode worker' : 'float values, converted on the main thread'}):\n`);
// The page's timer has a coarse resolution (0.1 ms here): the mean over all calls is the figure.
console.log('| tiles | count | mean ms per tile | p95 ms | total ms |');
console.log('|---|---|---|---|---|');
for (const [k, ms] of Object.entries(upload.out)) {
  const total = ms.reduce((a, b) => a + b, 0);
  console.log(`| ${k} | ${ms.length} | ${(total / ms.length).toFixed(3)} | ${pct(ms, 0.95).toFixed(1)} | ${total.toFixed(1)} |`);
}
const tasks = (m1.TaskDuration - m0.TaskDuration) * 1000;
const uploaded = after.uploaded - before.uploaded;
console.log(`\n2. fly-through, ${FRAMES} frames (orbit closing in, 400 x 300, iso of p):\n`);
console.log('| frame interval median ms | p95 ms | main-thread task ms per frame | tiles uploaded | requests | drawn at the end (by LoD) |');
console.log('|---|---|---|---|---|---|');
console.log(`| ${median(fly).toFixed(1)} | ${pct(fly, 0.95).toFixed(1)} | ${(tasks / FRAMES).toFixed(2)} | ${uploaded} | ${
    after.requests - before.requests} | ${after.drawn} (${after.drawnByLod.join('/')}) |`);

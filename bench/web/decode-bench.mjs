#!/usr/bin/env node
// Browser-worker decode times per LoD: the web client's decode worker's own work
// (web/src/core/decode-worker.js: fzstd + unshuffle + the texture bytes of gpu-tile.js, with the
// client's own functions, in a real module Worker of headless Chromium: decode-timing-worker.js)
// over every value tile of each LoD of one or more datasets, served by the real cfdtiles-serve.
// For each LoD all tiles are fetched first (on the page, through the server's tile API, headers
// parsed by the client's parseTileHeaders); then only the decode is timed, inside the worker,
// best of N samples, each sample long enough for the page's coarse timer.
// `_flags` tiles are left out, as in cfdtiles-tradeoff (they are the same for every encoding).
//
//   cd web && node ../bench/web/decode-bench.mjs [--repeat N] [--json FILE] [--bin DIR] DATASET_DIR...
//   (npm run bench:decode -- DATASET_DIR...)
//
// DATASET_DIR: directories written by `cfdtiles-preprocess build` (e.g. one per encoding).
// Binaries: --bin, else $CFDTILES_BIN_DIR, else ../build/bin (relative to web/); the browser:
// $CFDTILES_CHROMIUM or /usr/bin/chromium. Prints a Markdown table; --json writes
// {tool, browser, repeat, min_sample_ms, datasets: [{dir, name, encoding, lods: [{lod, tiles,
// stored_bytes, values, float_bytes, best_ms, median_ms, mb_per_s}]}]}, where mb_per_s is float32
// output (values * 4 bytes) per best time, in 10^6 bytes/s like cfdtiles-tradeoff.
import fs from 'node:fs';
import path from 'node:path';

const args = process.argv.slice(2);
let repeat = 5;
let jsonOut = null;
const dirs = [];
for (let i = 0; i < args.length; ++i) {
  const a = args[i];
  const value = () => {
    if (i + 1 >= args.length) fail(`${a} needs a value`);
    return args[++i];
  };
  if (a === '--repeat') {
    repeat = Number(value());
    if (!(Number.isInteger(repeat) && repeat >= 1)) fail('--repeat: expected a positive integer');
  } else if (a === '--json') {
    jsonOut = value();
  } else if (a === '--bin') {
    process.env.CFDTILES_BIN_DIR = path.resolve(value());
  } else if (a === '-h' || a === '--help') {
    console.log('usage: node ../bench/web/decode-bench.mjs [--repeat N] [--json FILE] [--bin DIR] DATASET_DIR...');
    process.exit(0);
  } else if (a.startsWith('-')) {
    fail(`unknown option ${a}`);
  } else {
    dirs.push(path.resolve(a));
  }
}
if (dirs.length === 0) fail('no dataset directory given (usage: decode-bench.mjs [--repeat N] [--json FILE] DIR...)');

function fail(msg) {
  console.error(`decode-bench: ${msg}`);
  process.exit(2);
}

// Imported after --bin is applied: launch.mjs reads CFDTILES_BIN_DIR when it loads.
const {launchBrowser, missingPrerequisites, startServer} = await import('../../web/test/browser/launch.mjs');
const why = missingPrerequisites(['cfdtiles-serve']);
if (why) fail(why);

// Each dataset: its manifest from disk (names the tiles to fetch), a server name ds0, ds1, ...
const datasets = dirs.map((dir, k) => {
  const file = path.join(dir, 'manifest.json');
  let manifest;
  try {
    manifest = JSON.parse(fs.readFileSync(file, 'utf8'));
  } catch (e) {
    fail(`${file}: ${e.message}`);
  }
  const values = manifest.quantities.filter((q) => q.kind !== 'flags');
  if (values.length === 0) fail(`${file}: no value quantity`);
  const encodings = [...new Set(values.map((q) => q.encoding))];
  return {dir, name: `ds${k}`, manifest, values, encoding: encodings.join('+')};
});

const MIN_SAMPLE_MS = 20;  // per timed sample: well above the page's 0.1 ms timer granularity
const BENCH_PAGE = '__decode-bench.html';

const server = await startServer({datasetDirs: Object.fromEntries(datasets.map((d) => [d.name, d.dir]))});
const browser = await launchBrowser();
const results = [];
try {
  const page = await browser.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  // An empty page on the server's origin, so the worker module and the tile API are same-origin
  // exactly as for the client (web/ is what cfdtiles-serve serves; nothing is added to it).
  await page.route(
      `${server.url}${BENCH_PAGE}`,
      (route) => route.fulfill({contentType: 'text/html', body: '<!doctype html><title>decode bench</title>'}));
  await page.goto(`${server.url}${BENCH_PAGE}`);
  const workerSource = fs.readFileSync(new URL('./decode-timing-worker.js', import.meta.url), 'utf8')
                           .replace(/from '\//g, `from '${server.url}`);
  await page.evaluate(async (source) => {
    const {parseTileHeaders} = await import('/src/core/decode.js');
    const {texturePlan} = await import('/src/core/gpu-tile.js');
    const worker = new Worker(URL.createObjectURL(new Blob([source], {type: 'text/javascript'})), {type: 'module'});
    let nextReq = 1;
    const waiting = new Map();
    worker.onmessage = (ev) => {
      const w = waiting.get(ev.data.req);
      if (w) {
        waiting.delete(ev.data.req);
        w(ev.data);
      }
    };
    const failed = new Promise((_, reject) => {
      worker.onerror = (e) => reject(new Error(`decode worker: ${e.message || 'failed to load'}`));
    });
    window.bench = {
      frames: null,
      // Fetches every listed tile (8 at a time) and keeps the stored frames with their metadata.
      async fetchAll(ds, tiles) {
        const frames = new Array(tiles.length);
        let next = 0;
        let bytes = 0;
        const one = async () => {
          for (let i = next++; i < tiles.length; i = next++) {
            const t = tiles[i];
            const url = `/api/datasets/${ds}/tiles/${t.region}/${encodeURIComponent(t.quantity)}/${t.lod}`;
            const res = await fetch(url);
            if (!res.ok) throw new Error(`${url}: HTTP ${res.status}`);
            const h = parseTileHeaders((n) => res.headers.get(n));
            if (!h.ok) throw new Error(`${url}: ${h.error}`);
            const body = new Uint8Array(await res.arrayBuffer());
            bytes += body.length;
            // The texture plan the client takes with EXT_texture_norm16 (as Chromium has it).
            const plan = texturePlan({kind: t.kind, encoding: t.encoding, components: t.shape[3]}, {norm16: true});
            frames[i] = {body, meta: h.meta, expected: {shape: t.shape, encoding: t.encoding}, plan, halo: t.halo};
          }
        };
        await Promise.all(Array.from({length: 8}, one));
        this.frames = frames;
        return bytes;
      },
      time(repeat, inner) {
        const req = nextReq++;
        const reply = new Promise((resolve) => waiting.set(req, resolve));
        worker.postMessage({req, frames: this.frames, repeat, inner});
        return Promise.race([reply, failed]);
      },
    };
  }, workerSource);
  const browserVersion = browser.version();
  for (const d of datasets) {
    const m = d.manifest;
    const lods = [];
    for (let lod = 0; lod <= m.max_lod; ++lod) {
      const n = 2 ** lod + 2 * m.halo;
      const tiles = [];
      for (const r of m.regions)
        for (const q of d.values)
          tiles.push({
            region: r.id,
            quantity: q.name,
            kind: q.kind,
            lod,
            shape: [n, n, n, q.components],
            encoding: q.encoding,
            halo: m.halo,
          });
      const stored = await page.evaluate(({ds, tiles}) => window.bench.fetchAll(ds, tiles), {ds: d.name, tiles});
      // One untimed pass warms the JIT and sizes the samples.
      const warm = await page.evaluate(() => window.bench.time(1, 1));
      if (warm.error) throw new Error(`${d.dir} LoD ${lod}: ${warm.error}`);
      const inner = Math.max(1, Math.ceil(MIN_SAMPLE_MS / Math.max(warm.ms[0], 1e-3)));
      const r = await page.evaluate(({repeat, inner}) => window.bench.time(repeat, inner), {repeat, inner});
      if (r.error) throw new Error(`${d.dir} LoD ${lod}: ${r.error}`);
      // Every value of every tile came out (the timed work is the whole decode, not a short cut).
      const expected = tiles.reduce((a, t) => a + t.shape.reduce((x, y) => x * y, 1), 0);
      if (r.values !== expected)
        throw new Error(`${d.dir} LoD ${lod}: ${r.values} values decoded, expected ${expected}`);
      const sorted = [...r.ms].sort((a, b) => a - b);
      const best = sorted[0];
      const floatBytes = r.values * 4;
      lods.push({
        lod,
        tiles: tiles.length,
        stored_bytes: stored,
        values: r.values,
        float_bytes: floatBytes,
        inner,
        best_ms: best,
        median_ms: sorted[Math.floor(sorted.length / 2)],
        mb_per_s: best > 0 ? floatBytes / (best / 1e3) / 1e6 : 0,
      });
      await page.evaluate(() => {
        window.bench.frames = null;
      });
    }
    results.push({dir: d.dir, name: path.basename(d.dir), encoding: d.encoding, lods});
  }
  if (errors.length) throw new Error(`page errors: ${errors.join('; ')}`);

  const fmtBytes = (v) => {
    const u = ['B', 'kB', 'MB', 'GB'];
    let k = 0;
    while (v >= 1000 && k < u.length - 1) v /= 1000, ++k;
    return `${v.toPrecision(3)} ${u[k]}`;
  };
  console.log(`Browser-worker decode (the work of web/src/core/decode-worker.js: zstd, unshuffle, texture bytes; ${
      browserVersion}, one worker; best of ${repeat} samples of >= ${MIN_SAMPLE_MS} ms; value tiles only)\n`);
  console.log(
      '| dataset | encoding | LoD | tiles | stored bytes | worker decode ms (best) | median ms | MB/s (float out) |');
  console.log('|---|---|---:|---:|---:|---:|---:|---:|');
  for (const d of results)
    for (const l of d.lods)
      console.log(`| ${d.name} | ${d.encoding} | ${l.lod} | ${l.tiles} | ${fmtBytes(l.stored_bytes)} | ${
          l.best_ms.toFixed(2)} | ${l.median_ms.toFixed(2)} | ${l.mb_per_s.toFixed(0)} |`);
  if (jsonOut) {
    fs.writeFileSync(
        jsonOut,
        JSON.stringify(
            {
              tool: 'bench/web/decode-bench.mjs',
              browser: browserVersion,
              worker: 'web/src/core/decode-worker.js',
              repeat,
              min_sample_ms: MIN_SAMPLE_MS,
              datasets: results
            },
            null, 1) +
            '\n');
    console.error(`decode-bench: wrote ${jsonOut}`);
  }
} finally {
  await browser.close();
  await server.close();
}

// Image quality against bytes, per LoD strategy: the real client in headless Chromium (SwiftShader)
// against the real cfdtiles-serve, one fresh page per picture. For each dataset, camera (the
// default one, and a low street-level one along +x) and mode (iso, volume), the `finest` picture
// is the reference; `sse` (the default) and `thesis` are compared with it (PSNR over the canvas
// RGB, infinite when identical), with the tile bytes each fetched for that view. Prints tables;
// it is not a test.
//   cd web && node ../bench/web/quality-bench.mjs [--quick] [--bin DIR] [--keep DIR] [--sweep 3,6]
// Datasets: windAroundBuildings (from $CFDTILES_TESTDATA, default ../shared/testdata beside the checkout; region 50,
// LoD 0-4), and a generated large domain: 4.8 x 7 km x 720 m at a UTM offset, region 200 m, LoD
// 0-5 (8 M cells; --quick: 194k cells). --keep DIR writes every picture there as PNG. --sweep
// adds `sse` pictures at those pixel errors (the trade-off of quality against bytes).
// --only NAME,... limits the datasets, --cameras default,street the cameras. --build "ARGS" adds
// options to both builds (e.g. --build --no-predict: every voxel stored, the version 1 tiles).
import {spawnSync} from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const argv = process.argv.slice(2);
const opt = (k, d) => {
  const i = argv.indexOf(k);
  return i >= 0 ? argv[i + 1] : d;
};
const quick = argv.includes('--quick');
if (opt('--bin')) process.env.CFDTILES_BIN_DIR = path.resolve(opt('--bin'));
const {launchBrowser, makeDataset, missingPrerequisites, startServer, BIN_DIR} =
    await import('../../web/test/browser/launch.mjs');
const {decodePng} = await import('../../web/test/browser/png.mjs');
const why = missingPrerequisites();
if (why) {
  console.log(`skipped: ${why}`);
  process.exit(0);
}
const keep = opt('--keep') ? path.resolve(opt('--keep')) : null;
const sweep = opt('--sweep') ? opt('--sweep').split(',').map(Number) : [];
const only = opt('--only') ? opt('--only').split(',') : null;
const cameras = opt('--cameras', 'default,street').split(',');
const buildArgs = opt('--build') ? opt('--build').split(' ').filter(Boolean) : [];
const variants = [
  {key: 'finest', strategy: 'finest'},
  {key: 'sse', strategy: 'sse'},
  {key: 'thesis', strategy: 'thesis'},
  ...sweep.map((px) => ({key: `sse@${px}px`, strategy: 'sse', pixelError: px})),
];
if (keep) fs.mkdirSync(keep, {recursive: true});
const W = 800;
const H = 600;
const MB = 1 << 20;

function windAroundBuildings() {
  const tarball = path.join(process.env.CFDTILES_TESTDATA || path.resolve(path.dirname(new URL(import.meta.url).pathname), '../../../shared/testdata'), 'windAroundBuildings.tar.zst');
  if (!fs.existsSync(tarball)) return null;
  const root = fs.mkdtempSync(path.join(os.tmpdir(), 'cfdtiles-quality-'));
  const r = spawnSync('tar', ['--zstd', '-xf', tarball, '-C', root]);
  if (r.status !== 0) throw new Error(`unpacking ${tarball}: ${r.stderr}`);
  const caseDir = path.join(root, 'windAroundBuildings');
  const dir = path.join(root, 'wab');
  const b = spawnSync(path.join(BIN_DIR, 'cfdtiles-preprocess'),
                      ['build', caseDir, dir, '--region-size', '50', '--max-lod', '4', '--quiet', ...buildArgs],
                      {encoding: 'utf8'});
  if (b.status !== 0) throw new Error(`cfdtiles-preprocess build: ${b.stderr}`);
  return {name: 'windAroundBuildings', dir, cleanup: () => fs.rmSync(root, {recursive: true, force: true})};
}

const t0 = Date.now();
const datasets = [];
const wanted = (name) => !only || only.includes(name);
const wab = wanted('windAroundBuildings') ? windAroundBuildings() : null;
if (wab) datasets.push(wab); else if (wanted('windAroundBuildings')) console.log('windAroundBuildings: testdata not found, skipped');
if (wanted('largeDomain')) datasets.push(await makeDataset({
  name: 'largeDomain',
  synth: [
    '--size', '4757.16,7048.26,720.02', '--offset', '500000,5700000,0', '--buildings', '30', '--grading', '1,1,4',
    ...(quick ? ['--cells', '96,140,16'] : ['--target-cells', '8000000']),
  ],
  regionSize: 200,
  maxLod: 5,
  build: buildArgs,
}));
console.log(`datasets ready in ${((Date.now() - t0) / 1000).toFixed(0)} s`);
const server = await startServer({datasetDirs: Object.fromEntries(datasets.map((d) => [d.name, d.dir]))});
const browser = await launchBrowser();

/** The street camera: 2 % into the study area from x min, mid y, just above the ground, along +x. */
function streetCamera(m) {
  const {min, max} = m.bounds;
  const h = Math.min(20, 0.1 * (max[2] - min[2]));
  const y = (min[1] + max[1]) / 2;
  const x = min[0] + 0.02 * (max[0] - min[0]);
  return {position: [x, y, min[2] + h], target: [max[0], y, min[2] + h], up: [0, 0, 1], fov: 60};
}

async function picture(ds, variant, mode, camera) {
  const {strategy, pixelError} = variant;
  const page = await browser.newPage({viewport: {width: W, height: H}});
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  const started = Date.now();
  // The camera is set the moment window.cfdtiles appears: the call waits for the dataset to open
  // and runs before the first frame, so no tile of the default view is fetched.
  if (camera) {
    await page.addInitScript((cam) => {
      let api;
      Object.defineProperty(window, 'cfdtiles', {
        configurable: true,
        get: () => api,
        set: (v) => {
          api = v;
          v.setCamera(cam);
        },
      });
    }, camera);
  }
  const px = pixelError ? `&pixelError=${pixelError}` : '';
  await page.goto(`${server.url}?dataset=${ds}&quantity=p&mode=${mode}&strategy=${strategy}${px}`);
  await page.waitForFunction(() => window.cfdtiles, null, {timeout: 60000});
  const s = await page.evaluate(() => window.cfdtiles.ready());
  await page.addStyleTag({content: '#overlay, #panel { display: none !important; }'});
  const png = await page.screenshot({timeout: 600000});
  await page.close();
  if (errors.length) throw new Error(`${ds} ${strategy} ${mode}: ${errors[0]}`);
  return {png, img: decodePng(png), stats: s, seconds: (Date.now() - started) / 1000};
}

function psnr(a, b) {
  let se = 0;
  let n = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    for (let c = 0; c < 3; ++c) {
      const d = a.data[i + c] - b.data[i + c];
      se += d * d;
    }
    n += 3;
  }
  return se === 0 ? Infinity : 10 * Math.log10((255 * 255) / (se / n));
}

const fmt = (x) => (x === Infinity ? '∞' : x.toFixed(1));
const rows = [];
for (const ds of datasets) {
  const manifest = await (await fetch(`${server.url}api/datasets/${ds.name}`)).json();
  const cams = {default: null, street: streetCamera(manifest)};
  for (const camName of cameras) {
    const cam = cams[camName];
    for (const mode of ['iso', 'volume']) {
      const shots = {};
      for (const v of variants) {
        shots[v.key] = await picture(ds.name, v, mode, cam);
        if (keep) fs.writeFileSync(path.join(keep, `${ds.name}-${camName}-${mode}-${v.key}.png`), shots[v.key].png);
      }
      const ref = shots.finest;
      const row = {dataset: ds.name, camera: camName, mode, regions: manifest.regions.length};
      for (const {key: strategy} of variants) {
        const s = shots[strategy].stats;
        row[strategy] = {
          psnr: strategy === 'finest' ? Infinity : psnr(shots[strategy].img, ref.img),
          bytes: s.bytesFetched,
          gpu: s.gpuBytes,
          requests: s.requests,
          drawn: s.drawn,
          byLod: s.drawnByLod.join('/'),
          seconds: shots[strategy].seconds,
        };
      }
      rows.push(row);
      const r = row;
      console.log(`${r.dataset} ${r.camera} ${r.mode}: sse ${fmt(r.sse.psnr)} dB ${(r.sse.bytes / MB).toFixed(3)} MB, thesis ${
          fmt(r.thesis.psnr)} dB ${(r.thesis.bytes / MB).toFixed(3)} MB, finest ${(r.finest.bytes / MB).toFixed(3)} MB`);
    }
  }
}
await browser.close();
await server.close();
for (const d of datasets) d.cleanup();

console.log(`\nImage quality against bytes (${W} x ${H}, headless Chromium${quick ? ', --quick' : ''}; PSNR against \`finest\`):\n`);
console.log('MB: tile bytes fetched (zstd frames); GPU: texture MB resident once ready.\n');
console.log('| dataset | regions | camera | mode | sse PSNR dB | sse MB | thesis PSNR dB | thesis MB | finest MB | sse / finest bytes | sse / finest GPU | drawn by LoD (sse; thesis; finest) |');
console.log('|---|---|---|---|---|---|---|---|---|---|---|---|');
for (const r of rows) {
  console.log(`| ${r.dataset} | ${r.regions} | ${r.camera} | ${r.mode} | ${fmt(r.sse.psnr)} | ${(r.sse.bytes / MB).toFixed(3)} | ${
      fmt(r.thesis.psnr)} | ${(r.thesis.bytes / MB).toFixed(3)} | ${(r.finest.bytes / MB).toFixed(3)} | ${
      (r.sse.bytes / r.finest.bytes).toFixed(3)} | ${(r.sse.gpu / r.finest.gpu).toFixed(3)} | ${r.sse.byLod}; ${r.thesis.byLod}; ${
      r.finest.byLod} |`);
}
if (sweep.length) {
  console.log('\n`sse` at other pixel errors (PSNR against `finest`; bytes as a share of `finest`\'s):\n');
  console.log(`| dataset | camera | mode | ${['sse', ...sweep.map((px) => `sse@${px}px`)].map((k) => `${k} dB | ${k} bytes`).join(' | ')} |`);
  console.log(`|---|---|---|${['sse', ...sweep].map(() => '---|---|').join('')}`);
  for (const r of rows) {
    const cells = ['sse', ...sweep.map((px) => `sse@${px}px`)].map(
        (k) => `${fmt(r[k].psnr)} | ${(r[k].bytes / r.finest.bytes).toFixed(3)} (GPU ${(r[k].gpu / r.finest.gpu).toFixed(3)})`);
    console.log(`| ${r.dataset} | ${r.camera} | ${r.mode} | ${cells.join(' | ')} |`);
  }
}

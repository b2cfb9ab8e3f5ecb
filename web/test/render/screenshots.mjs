#!/usr/bin/env node
// README screenshots of windAroundBuildings (iso-surface, volume rendering, barbs), made end to
// end as a newcomer meets them: the real testdata case is unpacked, preprocessed by
// cfdtiles-preprocess (regions of 50 m, LoDs 0-4), served by cfdtiles-serve, and shown by the
// real client (index.html) in headless Chromium (SwiftShader) with its defaults: the default
// camera, the default strategy (sse) and the default iso value, range and colours. Only the
// quantity and mode are chosen; the control panel and the stats overlay are hidden, the legend
// is kept.
//
//   node web/test/render/screenshots.mjs [--out docs/screenshots] [--width 960 --height 540]
//
// Needs the binaries (CFDTILES_BIN_DIR, else the newest in build*/bin)
// and the testdata (CFDTILES_TESTDATA, else ../shared/testdata beside the checkout). Exits 0
// with a "skipped:" line when either is missing, non-zero on any failure.

import {spawn, spawnSync} from 'node:child_process';
import {existsSync, mkdirSync, mkdtempSync, readdirSync, rmSync, statSync} from 'node:fs';
import {tmpdir} from 'node:os';
import path from 'node:path';
import {fileURLToPath} from 'node:url';

import {browserUnavailable, launch, WEB_ROOT} from './browser/harness.mjs';

const REPO = path.resolve(WEB_ROOT, '..');

/** Shots: the client's URL parameters, nothing else. */
export const SHOTS = [
  {name: 'windAroundBuildings-iso', query: {quantity: 'p', mode: 'iso'}},
  {name: 'windAroundBuildings-volume', query: {quantity: 'U', mode: 'volume'}},
  {name: 'windAroundBuildings-barbs', query: {quantity: 'U', mode: 'barbs'}},
];

/**
 * Path of a cfdtiles binary: in CFDTILES_BIN_DIR if set, else the most
 * recently built one in the bin folders of the repository's build directories; null if none.
 */
export function findBinary(name) {
  if (process.env.CFDTILES_BIN_DIR) {
    const p = path.join(process.env.CFDTILES_BIN_DIR, name);
    return existsSync(p) ? p : null;
  }
  const found = readdirSync(REPO)
                    .filter((d) => d.startsWith('build'))
                    .map((d) => path.join(REPO, d, 'bin', name))
                    .filter((p) => existsSync(p))
                    .sort((a, b) => statSync(b).mtimeMs - statSync(a).mtimeMs);
  return found[0] || null;
}

/** Runs a command synchronously; throws with its output when it fails. */
export function run(cmd, args, what) {
  const r = spawnSync(cmd, args, {encoding: 'utf8', maxBuffer: 64 << 20});
  if (r.status !== 0) throw new Error(`${what} failed (exit ${r.status}): ${r.stderr || r.stdout}`);
  return r.stdout;
}

/** Unpacks the case into `work` and preprocesses it; returns the dataset directory. */
export function buildDataset(bin, tarball, work, opts = {}) {
  run('tar', ['--zstd', '-xf', tarball, '-C', work], `unpacking ${tarball}`);
  const find = (dir, depth) => {
    if (existsSync(path.join(dir, 'constant', 'polyMesh'))) return dir;
    if (depth === 0) return null;
    for (const e of readdirSync(dir)) {
      const p = path.join(dir, e);
      if (statSync(p).isDirectory()) {
        const f = find(p, depth - 1);
        if (f) return f;
      }
    }
    return null;
  };
  const caseDir = find(work, 3);
  if (!caseDir) throw new Error(`${tarball}: no constant/polyMesh inside`);
  return preprocess(bin, caseDir, path.join(work, 'tiles'), opts);
}

/** cfdtiles-preprocess build CASE OUT; returns OUT. */
export function preprocess(bin, caseDir, out, {maxLod = 5, regionSize = 70} = {}) {
  run(bin.preprocess,
      ['build', caseDir, out, '--region-size', String(regionSize), '--max-lod', String(maxLod), '--force'],
      'cfdtiles-preprocess build');
  return out;
}

/** Starts cfdtiles-serve on a free port (with the client from webDir, if given); resolves {url, stop}. */
export function startServe(bin, name, dataset, webDir = null) {
  return new Promise((resolve, reject) => {
    const web = webDir ? ['--web', webDir] : [];
    const p = spawn(bin.serve, ['--data', `${name}=${dataset}`, '--port', '0', ...web], {stdio: ['ignore', 'pipe', 'pipe']});
    let log = '';
    const onData = (d) => {
      log += d;
      const m = log.match(/listening on (http:\/\/\S+)/);
      if (m) resolve({url: m[1], stop: () => p.kill('SIGTERM')});
    };
    p.stdout.on('data', onData);
    p.stderr.on('data', onData);
    p.on('exit', (code) => reject(new Error(`cfdtiles-serve exited (${code}): ${log}`)));
    setTimeout(() => reject(new Error(`cfdtiles-serve did not report listening: ${log}`)), 20000);
  });
}

/** Renders every shot to `outDir` through the client at baseUrl; returns [{name, file, stats}]. */
export async function renderShots(baseUrl, ds, outDir, {width = 960, height = 540, shots = SHOTS} = {}) {
  mkdirSync(outDir, {recursive: true});
  const chrome = await launch();
  const results = [];
  try {
    for (const s of shots) {
      const page = await chrome.browser.newPage({viewport: {width, height}});
      const errors = [];
      page.on('pageerror', (e) => errors.push(e.message));
      const qs = new URLSearchParams({dataset: ds, ...s.query});
      await page.goto(`${baseUrl}/?${qs}`);
      await page.waitForFunction(() => window.cfdtiles, null, {timeout: 60000});
      const stats = await page.evaluate(() => window.cfdtiles.ready());
      if (stats.error || errors.length) throw new Error(`${s.name}: ${stats.error || errors[0]}`);
      await page.addStyleTag({content: '#panel, .cfd-stats { display: none !important; }'});
      const file = path.join(outDir, `${s.name}.png`);
      await page.screenshot({path: file, timeout: 600000});
      results.push({
        name: s.name,
        file,
        stats: {strategy: stats.strategy, drawn: stats.drawn, drawnByLod: stats.drawnByLod, bytesFetched: stats.bytesFetched},
      });
      await page.close();
    }
  } finally {
    await chrome.close();
  }
  return results;
}

async function main() {
  const arg = (k, d) => {
    const i = process.argv.indexOf(k);
    return i > 0 ? process.argv[i + 1] : d;
  };
  const outDir = path.resolve(arg('--out', path.join(REPO, 'docs', 'screenshots')));
  const bin = {preprocess: findBinary('cfdtiles-preprocess'), serve: findBinary('cfdtiles-serve')};
  const tarball = path.join(process.env.CFDTILES_TESTDATA || path.resolve(path.dirname(new URL(import.meta.url).pathname), '../../../../shared/testdata'), 'windAroundBuildings.tar.zst');
  const missing = !bin.preprocess || !bin.serve ? 'cfdtiles-preprocess/cfdtiles-serve not built' :
      !existsSync(tarball)                      ? `${tarball} not found` :
                                                  await browserUnavailable();
  if (missing) {
    console.log(`skipped: ${missing}`);
    return;
  }
  const work = mkdtempSync(path.join(tmpdir(), 'cfdtiles-shots-'));
  let serve = null;
  try {
    const t0 = Date.now();
    const dataset = buildDataset(bin, tarball, work, {regionSize: 50, maxLod: 4});
    console.log(`preprocessed in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
    serve = await startServe(bin, 'windAroundBuildings', dataset, WEB_ROOT);
    const shots = await renderShots(
        serve.url.replace(/\/$/, ''), 'windAroundBuildings', outDir,
        {width: Number(arg('--width', 960)), height: Number(arg('--height', 540))});
    for (const s of shots) console.log(`${path.relative(REPO, s.file)}: ${JSON.stringify(s.stats)}`);
  } finally {
    if (serve) serve.stop();
    rmSync(work, {recursive: true, force: true});
  }
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  main().catch((e) => {
    console.error(`screenshots: ${e.message}`);
    process.exit(1);
  });
}

#!/usr/bin/env node
// README screenshots of windAroundBuildings (iso-surface, volume rendering,
// barbs), made end to end: the real testdata case is unpacked, preprocessed by
// cfdtiles-preprocess, served by cfdtiles-serve, and rendered in headless
// Chromium (SwiftShader) by the real renderer through pages/dataset.html.
//
//   node web/test/render/screenshots.mjs [--out docs/screenshots] [--width 960 --height 540]
//
// Needs the binaries (CFDTILES_BIN_DIR, else the newest in build*/bin)
// and the testdata (CFDTILES_TESTDATA, else /work/shared/testdata). Exits 0
// with a "skipped:" line when either is missing, non-zero on any failure.

import {spawn, spawnSync} from 'node:child_process';
import {existsSync, mkdirSync, mkdtempSync, readdirSync, rmSync, statSync} from 'node:fs';
import {tmpdir} from 'node:os';
import path from 'node:path';
import {fileURLToPath} from 'node:url';

import {browserUnavailable, launch, startStaticServer, WEB_ROOT} from './browser/harness.mjs';

const REPO = path.resolve(WEB_ROOT, '..');

/** Shots: query parameters of pages/dataset.html (camera in the case's coordinates, metres). */
export const SHOTS = [
  {
    name: 'windAroundBuildings-iso',
    quantity: 'p',
    mode: 'iso',
    lod: 4,
    iso: -25,
    range: '-60,60',
    colormap: 'coolwarm',
    label: 'iso-surface p = -25 m²/s²'
  },
  {
    name: 'windAroundBuildings-volume',
    quantity: 'U',
    mode: 'volume',
    lod: 4,
    range: '0,5',
    colormap: 'fast',
    opacity: 0.03,
    label: 'volume rendering, |U| in [0, 5] m/s'
  },
  {
    name: 'windAroundBuildings-barbs',
    quantity: 'U',
    mode: 'barbs',
    lod: 3,
    barbScale: 3,
    mag: '0,4',
    label: 'barbs of U, |U| <= 4 m/s, colour = normalised (x, y, z)'
  },
];
const CAMERA = [-70, -170, 170, 150, 90, 0];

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

/** Starts cfdtiles-serve on a free port; resolves {url, stop}. */
export function startServe(bin, name, dataset) {
  return new Promise((resolve, reject) => {
    const p = spawn(bin.serve, ['--data', `${name}=${dataset}`, '--port', '0'], {stdio: ['ignore', 'pipe', 'pipe']});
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

/** Renders every shot to `outDir`; returns [{name, file, stats}]. */
export async function renderShots(baseUrl, ds, outDir, {width = 960, height = 540, shots = SHOTS} = {}) {
  mkdirSync(outDir, {recursive: true});
  const chrome = await launch();
  const results = [];
  try {
    for (const s of shots) {
      const page = await chrome.browser.newPage({viewport: {width, height}});
      const {name, ...params} = s;
      const qs = new URLSearchParams({ds, w: width, h: height, cam: CAMERA.join(','), ...params});
      await page.goto(`${baseUrl}/test/render/pages/dataset.html?${qs}`);
      await page.waitForFunction(() => window.viewDone || window.viewError, null, {timeout: 240000});
      const err = await page.evaluate(() => window.viewError || null);
      if (err) throw new Error(`${name}: ${err}`);
      const file = path.join(outDir, `${name}.png`);
      await page.screenshot({path: file, timeout: 600000});
      results.push({name, file, stats: await page.evaluate(() => window.viewDone)});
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
  const tarball = path.join(process.env.CFDTILES_TESTDATA || '/work/shared/testdata', 'windAroundBuildings.tar.zst');
  const missing = !bin.preprocess || !bin.serve ? 'cfdtiles-preprocess/cfdtiles-serve not built' :
      !existsSync(tarball)                      ? `${tarball} not found` :
                                                  await browserUnavailable();
  if (missing) {
    console.log(`skipped: ${missing}`);
    return;
  }
  const work = mkdtempSync(path.join(tmpdir(), 'cfdtiles-shots-'));
  let serve = null, stat = null;
  try {
    const t0 = Date.now();
    const dataset = buildDataset(bin, tarball, work);
    console.log(`preprocessed in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
    serve = await startServe(bin, 'windAroundBuildings', dataset);
    stat = await startStaticServer(WEB_ROOT, {apiUpstream: serve.url});
    const shots = await renderShots(
        stat.url, 'windAroundBuildings', outDir,
        {width: Number(arg('--width', 960)), height: Number(arg('--height', 540))});
    for (const s of shots) console.log(`${path.relative(REPO, s.file)}: ${JSON.stringify(s.stats)}`);
  } finally {
    if (stat) await stat.close();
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

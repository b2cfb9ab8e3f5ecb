// Shared harness of the browser tests: headless Debian Chromium (SwiftShader WebGL2) through
// playwright-core, the real cfdtiles-serve on an ephemeral port, and datasets generated with the
// real cfdtiles-synth + cfdtiles-preprocess build. Binaries come from $CFDTILES_BIN_DIR
// (default ../build/bin relative to web/), the browser from $CFDTILES_CHROMIUM (/usr/bin/chromium).
//
//   const why = missingPrerequisites();            // null, or why the browser tests must skip
//   const ds = await makeDataset({name, synth: [...], regionSize, maxLod});   // {name, dir, cleanup}
//   const server = await startServer({datasetDirs: {[ds.name]: ds.dir}});  // {url, accessLog(), close}
//   const browser = await launchBrowser();          // playwright Browser; browser.close() when done
import {spawn, spawnSync} from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import {fileURLToPath} from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
export const WEB_DIR = path.resolve(here, '../..');
export const BIN_DIR = path.resolve(process.env.CFDTILES_BIN_DIR || path.join(WEB_DIR, '../build/bin'));
export const CHROMIUM = process.env.CFDTILES_CHROMIUM || '/usr/bin/chromium';

// WebGL2 without a GPU: ANGLE on SwiftShader. The rest keeps a test browser quiet and offline.
export const CHROMIUM_ARGS = [
  '--headless=new',
  '--no-sandbox',
  '--use-angle=swiftshader',
  '--enable-unsafe-swiftshader',
  '--ignore-gpu-blocklist',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
  '--disable-quic',
  '--disable-renderer-backgrounding',
  '--disable-background-timer-throttling',
  // Headless Chromium on SwiftShader otherwise runs animation frames at 1 Hz as soon as a page
  // draws WebGL every frame (measured: 1016 ms between frames; 10-50 ms with these two).
  '--disable-gpu-vsync',
  '--disable-frame-rate-limit',
];

const bin = (name) => path.join(BIN_DIR, name);

/** null when everything the browser tests need exists, else a message naming what is missing. */
export function missingPrerequisites(binaries = ['cfdtiles-serve', 'cfdtiles-preprocess', 'cfdtiles-synth']) {
  const missing = binaries.filter((b) => !fs.existsSync(bin(b)));
  if (missing.length) return `missing ${missing.join(', ')} in ${BIN_DIR} (build them, or set CFDTILES_BIN_DIR)`;
  if (!fs.existsSync(CHROMIUM)) return `no browser at ${CHROMIUM} (apt-get install chromium, or set CFDTILES_CHROMIUM)`;
  if (!fs.existsSync(path.join(WEB_DIR, 'node_modules/playwright-core')))
    return 'playwright-core not installed (npm ci in web/)';
  return null;
}

/** Headless Chromium with WebGL2. playwright gives it a fresh temporary profile. */
export async function launchBrowser({args = []} = {}) {
  const {chromium} = await import('playwright-core');
  return chromium.launch({executablePath: CHROMIUM, headless: true, args: [...CHROMIUM_ARGS, ...args]});
}

function run(cmd, args, what) {
  const r = spawnSync(cmd, args, {encoding: 'utf8', maxBuffer: 64 << 20});
  if (r.error) throw new Error(`${what}: ${r.error.message}`);
  if (r.status !== 0)
    throw new Error(`${what} failed (exit ${r.status}): ${(r.stderr || r.stdout).trim().slice(-2000)}`);
  return r.stdout;
}

/**
 * Generates an OpenFOAM case with cfdtiles-synth and preprocesses it into a dataset.
 * @param opts name (dataset directory name), synth (extra cfdtiles-synth args), regionSize, maxLod,
 *   build (extra `cfdtiles-preprocess build` args)
 * @returns {{name, dir, caseDir, root, cleanup()}}
 */
export async function makeDataset(
    {name = 'ds', synth = ['--cells', '20,16,10'], regionSize = 50, maxLod = 3, build = []} = {}) {
  const root = fs.mkdtempSync(path.join(os.tmpdir(), 'cfdtiles-web-'));
  const caseDir = path.join(root, 'case');
  const dir = path.join(root, name);
  run(bin('cfdtiles-synth'), [caseDir, '-q', ...synth], 'cfdtiles-synth');
  run(bin('cfdtiles-preprocess'),
      ['build', caseDir, dir, '--region-size', String(regionSize), '--max-lod', String(maxLod), '--quiet', ...build],
      'cfdtiles-preprocess build');
  return {name, dir, caseDir, root, cleanup: () => fs.rmSync(root, {recursive: true, force: true})};
}

/**
 * Starts cfdtiles-serve on 127.0.0.1 with an ephemeral port, the web client and an access log.
 * @param opts datasetDirs: {name: dir} (or an array of dirs), webDir (default web/), args (extra)
 * @returns {{url, accessLogPath, accessLog(): string[] (request targets), close(): Promise}}
 */
export async function startServer({datasetDirs, webDir = WEB_DIR, args = [], timeoutMs = 20000}) {
  const logDir = fs.mkdtempSync(path.join(os.tmpdir(), 'cfdtiles-serve-'));
  const accessLogPath = path.join(logDir, 'access.log');
  const data = Array.isArray(datasetDirs) ? datasetDirs.flatMap((d) => ['--data', d]) :
                                            Object.entries(datasetDirs).flatMap(([n, d]) => ['--data', `${n}=${d}`]);
  const child = spawn(
      bin('cfdtiles-serve'),
      [
        '--bind', '127.0.0.1', '--port', '0', '--threads', '2', '--web', webDir, '--access-log', accessLogPath, ...data,
        ...args
      ],
      {stdio: ['ignore', 'pipe', 'pipe']});
  let stderr = '';
  child.stderr.on('data', (d) => {
    stderr += d;
  });
  const exited = new Promise((resolve) => child.once('exit', (code, signal) => resolve({code, signal})));
  const url = await new Promise((resolve, reject) => {
    let out = '';
    const timer =
        setTimeout(() => reject(new Error(`cfdtiles-serve did not start in ${timeoutMs} ms: ${stderr}`)), timeoutMs);
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/listening on (http:\/\/[^\s/]+\/)/);
      if (m) {
        clearTimeout(timer);
        resolve(m[1]);
      }
    });
    exited.then(({code}) => {
      clearTimeout(timer);
      reject(new Error(`cfdtiles-serve exited (${code}) before listening: ${stderr.trim()}`));
    });
  });
  return {
    url,
    accessLogPath,
    /** Request targets (path + query) of the access log lines written so far. */
    accessLog() {
      if (!fs.existsSync(accessLogPath)) return [];
      return fs.readFileSync(accessLogPath, 'utf8').split('\n').filter(Boolean).map((line) => {
        const f = line.split(' ');
        const i = f.findIndex((x) => x === 'GET' || x === 'HEAD' || x === 'OPTIONS' || x === 'POST');
        return i >= 0 ? f[i + 1] : line;
      });
    },
    async close() {
      if (child.exitCode === null && child.signalCode === null) {
        child.kill('SIGTERM');
        const t = setTimeout(() => child.kill('SIGKILL'), 10000);
        await exited;
        clearTimeout(t);
      }
      fs.rmSync(logDir, {recursive: true, force: true});
    },
  };
}

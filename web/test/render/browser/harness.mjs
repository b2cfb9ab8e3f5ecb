// Shared set-up of the renderer's shader tests: a tiny static file server for
// web/ (ES modules do not load from file:// URLs) and a headless Chromium with
// SwiftShader WebGL2, driven by playwright-core. These tests exercise the
// renderer in isolation with synthetic tiles built in the page
// (pages/harness.html), no dataset or cfdtiles-serve needed.

import {mkdirSync, readFileSync, statSync} from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import {fileURLToPath} from 'node:url';

import {CHROMIUM_ARGS} from '../../browser/launch.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
export const WEB_ROOT = path.resolve(here, '../../..');
export const ARTIFACTS = path.resolve(WEB_ROOT, '../test-artifacts/render');
const TYPES = {
  '.html': 'text/html',
  '.js': 'text/javascript',
  '.mjs': 'text/javascript',
  '.json': 'application/json'
};

// One set of browser flags for every browser test (test/browser/launch.mjs).
export {CHROMIUM_ARGS};
/**
 * Serves WEB_ROOT on 127.0.0.1 (random port); with `apiUpstream` (a
 * cfdtiles-serve URL) requests under /api/ are forwarded there, so pages see
 * the real server on their own origin. Returns {url, close}.
 */
export async function startStaticServer(root = WEB_ROOT, {apiUpstream = null} = {}) {
  const server = http.createServer((req, res) => {
    const rel = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    if (apiUpstream && rel.startsWith('/api/')) {
      const up = http.request(new URL(req.url, apiUpstream), {method: req.method, headers: req.headers}, (r) => {
        res.writeHead(r.statusCode, r.headers);
        r.pipe(res);
      });
      up.on('error', (e) => res.writeHead(502).end(String(e)));
      return req.pipe(up);
    }
    const file = path.resolve(root, '.' + rel);
    if (!file.startsWith(root)) return res.writeHead(403).end();
    try {
      if (!statSync(file).isFile()) throw new Error('not a file');
      res.writeHead(200, {'Content-Type': TYPES[path.extname(file)] || 'application/octet-stream'});
      res.end(readFileSync(file));
    } catch {
      res.writeHead(404).end();
    }
  });
  await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
  return {url: `http://127.0.0.1:${server.address().port}`, close: () => new Promise((ok) => server.close(ok))};
}

/** Finds playwright-core and Chromium; returns a reason string when they are missing. */
export async function browserUnavailable() {
  try {
    await import('playwright-core');
  } catch {
    return 'playwright-core is not installed (npm ci in web/)';
  }
  const exe = process.env.CHROMIUM || '/usr/bin/chromium';
  try {
    statSync(exe);
  } catch {
    return `Chromium not found at ${exe} (set CHROMIUM)`;
  }
  return null;
}

/**
 * Launches headless Chromium; extraArgs e.g. ['--disable-webgl']. playwright
 * gives every launch a fresh temporary profile and removes it on close.
 */
export async function launch(extraArgs = []) {
  const {chromium} = await import('playwright-core');
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: [...CHROMIUM_ARGS, ...extraArgs],
  });
  return {browser, close: () => browser.close()};
}

/** Opens the shader harness page and waits until its module has loaded. */
export async function openHarness(browser, baseUrl, {width = 256, height = 256} = {}) {
  const page = await browser.newPage({viewport: {width, height}});
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => m.type() === 'error' && errors.push(m.text()));
  await page.goto(`${baseUrl}/test/render/pages/harness.html`);
  await page.waitForFunction(() => window.harnessReady === true || window.harnessError, null, {timeout: 60000});
  const err = await page.evaluate(() => window.harnessError || null);
  if (err) throw new Error(`harness page failed: ${err}`);
  return {page, errors};
}

/** Saves a PNG of the page's canvas under test-artifacts/render/. */
export async function saveArtifact(page, name) {
  mkdirSync(ARTIFACTS, {recursive: true});
  await page.screenshot({path: path.join(ARTIFACTS, `${name}.png`)});
}

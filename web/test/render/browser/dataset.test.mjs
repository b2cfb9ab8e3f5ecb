// The renderer against the real pipeline: cfdtiles-synth writes an OpenFOAM
// case with analytic fields, cfdtiles-preprocess builds the tiles,
// cfdtiles-serve serves them and pages/dataset.html draws them. Checks:
// the iso-surface matches a CPU ray cast of the analytic field, barbs drawn =
// voxels passing the filters (counted here from the served raw tiles), and no
// seam across region boundaries with the preprocessor's halo.
// Skips when the binaries have not been built.

import assert from 'node:assert/strict';
import {mkdtempSync, rmSync} from 'node:fs';
import {tmpdir} from 'node:os';
import path from 'node:path';
import {after, before, describe, it} from 'node:test';

import {cameraMatrices} from '../../../src/render/camera-math.js';
import {findBinary, preprocess, run, startServe} from '../screenshots.mjs';

import {browserUnavailable, launch, startStaticServer, WEB_ROOT} from './harness.mjs';

const bin = {
  synth: findBinary('cfdtiles-synth'),
  preprocess: findBinary('cfdtiles-preprocess'),
  serve: findBinary('cfdtiles-serve')
};
const skip = (!bin.synth || !bin.preprocess || !bin.serve) ? 'cfdtiles-synth/-preprocess/-serve not built' :
                                                             await browserUnavailable();
// The synth case: box 200 x 160 x 100 at the origin; regions of 100 -> 2 x 2 x 1.
const SIZE = [200, 160, 100];
const W = 200, H = 120;
// cfdtiles-synth's analytic pressure (tools/synth/analytic.hpp).
const pAt = (x, y, z) => Math.sin(2 * Math.PI * x / SIZE[0]) * Math.cos(2 * Math.PI * y / SIZE[1]) + z / SIZE[2];

describe('renderer on a served dataset', {skip: skip || false}, () => {
  let work, serve, stat, chrome, manifest;
  before(async () => {
    work = mkdtempSync(path.join(tmpdir(), 'cfdtiles-render-ds-'));
    const caseDir = path.join(work, 'case');
    run(bin.synth, [caseDir, '--cells', '40,32,20', '--size', SIZE.join(','), '--format', 'binary'], 'cfdtiles-synth');
    const ds = preprocess(bin, caseDir, path.join(work, 'tiles'), {regionSize: 100, maxLod: 3});
    serve = await startServe(bin, 'synth', ds);
    stat = await startStaticServer(WEB_ROOT, {apiUpstream: serve.url});
    manifest = await (await fetch(`${stat.url}/api/datasets/synth`)).json();
    chrome = await launch();
  });
  after(async () => {
    if (chrome) await chrome.close();
    if (stat) await stat.close();
    if (serve) serve.stop();
    if (work) rmSync(work, {recursive: true, force: true});
  });

  // Opens the dataset page; returns {page, stats}.
  async function view(params) {
    const page = await chrome.browser.newPage({viewport: {width: W, height: H}});
    const qs = new URLSearchParams({ds: 'synth', w: W, h: H, readback: 1, nogeometry: 1, nolegend: 1, ...params});
    await page.goto(`${stat.url}/test/render/pages/dataset.html?${qs}`);
    await page.waitForFunction(() => window.viewDone || window.viewError, null, {timeout: 120000});
    const err = await page.evaluate(() => window.viewError || null);
    assert.equal(err, null);
    return {page, stats: await page.evaluate(() => window.viewDone)};
  }
  // Pixels as rows top to bottom of [r, g, b].
  const pixels = (page) => page.evaluate(({W, H}) => {
    const px = window.cfdRenderer.readPixels();
    return Array.from({length: H}, (_, y) => Array.from({length: W}, (_, x) => {
      const o = ((H - 1 - y) * W + x) * 4;
      return [px[o], px[o + 1], px[o + 2]];
    }));
  }, {W, H});

  it('has the expected grid', () => {
    assert.deepEqual(manifest.grid.dims, [2, 2, 1]);
    assert.equal(manifest.regions.length, 4);
  });

  it('the iso-surface matches a CPU ray cast of the analytic field', async () => {
    const cam = [-60, -110, 150, 100, 80, 40], iso = 0.5, fov = 40;
    const {page, stats} =
        await view({quantity: 'p', mode: 'iso', lod: 3, iso, range: '-1,2', cam: cam.join(','), fov, jitter: 0});
    assert.equal(stats.regions, 4);
    await page.screenshot({path: path.join(WEB_ROOT, '../test-artifacts/render/dataset-iso.png')});
    const img = await pixels(page);
    // Reference: march each pixel's ray through the study area in small steps.
    const c = cameraMatrices(
        {position: cam.slice(0, 3), target: cam.slice(3), up: [0, 0, 1], fov, width: W, height: H}, manifest.origin,
        200);
    const m = c.invViewProj, o = manifest.origin;
    const unproject = (nx, ny, nz) => {
      const v = [0, 1, 2, 3].map((r) => m[r] * nx + m[4 + r] * ny + m[8 + r] * nz + m[12 + r]);
      return [v[0] / v[3] + o[0], v[1] / v[3] + o[1], v[2] / v[3] + o[2]];
    };
    const lo = manifest.bounds.min, hi = manifest.bounds.max;
    const half = manifest.grid.region_size.map((r) => r / 2 ** 3 / 2);
    const ref = [];
    let hits = 0, mismatched = 0;
    for (let y = 0; y < H; ++y) {
      for (let x = 0; x < W; ++x) {
        const nx = ((x + 0.5) / W) * 2 - 1, ny = 1 - ((y + 0.5) / H) * 2;
        const a = unproject(nx, ny, -1), b = unproject(nx, ny, 1);
        const d = [0, 1, 2].map((k) => b[k] - a[k]);
        let t0 = 0, t1 = 1;
        for (let k = 0; k < 3; ++k) {
          const u = (lo[k] - a[k]) / d[k], v = (hi[k] - a[k]) / d[k];
          t0 = Math.max(t0, Math.min(u, v));
          t1 = Math.min(t1, Math.max(u, v));
        }
        let hit = false;
        if (t1 > t0) {
          const len = Math.hypot(...d), step = 1 / len;
          // Beyond the outermost voxel centres the tiles hold the edge voxel (halo clamp), so clamp there too.
          const cl = (k, v) => Math.min(Math.max(v, lo[k] + half[k]), hi[k] - half[k]);
          const f = (t) => pAt(cl(0, a[0] + t * d[0]), cl(1, a[1] + t * d[1]), cl(2, a[2] + t * d[2])) - iso;
          let prev = f(t0);
          for (let t = t0 + step; t <= t1 && !hit; t += step) {
            const cur = f(t);
            hit = (prev < 0) !== (cur < 0);
            prev = cur;
          }
        }
        (ref[y] ||= [])[x] = hit;
      }
    }
    // Compare away from the reference silhouette: pixels whose 3x3 neighbourhood agrees in the reference.
    for (let y = 1; y < H - 1; ++y) {
      for (let x = 1; x < W - 1; ++x) {
        const hit = ref[y][x];
        if (hit) ++hits;
        let edge = false;
        for (let dy = -1; dy <= 1; ++dy)
          for (let dx = -1; dx <= 1; ++dx) edge ||= ref[y + dy][x + dx] !== hit;
        const p = img[y][x];
        const drawn = Math.abs(p[0] - 31) + Math.abs(p[1] - 33) + Math.abs(p[2] - 38) > 12;
        if (!edge && hit !== drawn) ++mismatched;
      }
    }
    console.log(`iso: ${hits} px hit, ${mismatched} differ off the silhouette`);
    assert.ok(hits > 0.1 * W * H, `iso-surface covers ${hits} px`);
    assert.ok(
        mismatched < 0.02 * hits,
        `${mismatched} of ${hits} pixels (off the silhouette) differ from the analytic ray cast`);
    await page.close();
  });

  it('draws one barb per voxel passing the filters (counted from the served tiles)', async () => {
    const lod = 2, mag = [7, 9];
    let want = 0;
    for (const reg of manifest.regions) {
      const get = async (q) => {
        const r = await fetch(`${stat.url}/api/datasets/synth/tiles/${reg.id}/${q}/${lod}?format=raw`);
        assert.equal(r.status, 200);
        return {shape: r.headers.get('X-Tile-Shape').split(',').map(Number), buf: await r.arrayBuffer()};
      };
      const u = await get('U'), fl = await get('_flags');
      const U = new Float32Array(u.buf), F = new Uint8Array(fl.buf);
      const N = u.shape[0], h = manifest.halo, n = N - 2 * h;
      for (let k = 0; k < n; ++k)
        for (let j = 0; j < n; ++j)
          for (let i = 0; i < n; ++i) {
            const v = ((k + h) * N + (j + h)) * N + (i + h);
            const s = Math.hypot(U[3 * v], U[3 * v + 1], U[3 * v + 2]);
            if (!(F[v] & 1) && s >= mag[0] && s <= mag[1]) ++want;
          }
    }
    const {page, stats} = await view({quantity: 'U', mode: 'barbs', lod, mag: mag.join(','), barbScale: 2});
    assert.ok(want > 0 && want < 4 * 64, `filter keeps ${want} of ${4 * 64}`);
    assert.equal(stats.stats.barbs, want);
    await page.close();
  });

  it('shows no seam across region boundaries', async () => {
    // Top-down, narrow field of view: image columns map to x, region boundary x = 100 at the centre column.
    const {page} = await view({
      quantity: 'p',
      mode: 'volume',
      lod: 3,
      range: '-1.2,2.2',
      opacity: 0.02,
      jitter: 0,
      colormap: 'coolwarm',
      cam: '100.001,40,3000,100,40,0',
      fov: 2.2
    });
    await page.screenshot({path: path.join(WEB_ROOT, '../test-artifacts/render/dataset-seam.png')});
    const row = (await pixels(page))[H / 2];
    const diffs = [];
    for (let x = 10; x < W - 11; ++x)
      diffs.push(Math.max(...[0, 1, 2].map((k) => Math.abs(row[x + 1][k] - row[x][k]))));
    const centre = Math.max(...diffs.slice(W / 2 - 10 - 3, W / 2 - 10 + 3));
    const elsewhere = diffs.slice(0, W / 2 - 20).concat(diffs.slice(W / 2));
    const typical = Math.max(...elsewhere);
    assert.ok(typical > 0, 'the field varies along the row');
    assert.ok(centre <= typical + 2, `step at the boundary ${centre}, elsewhere at most ${typical}`);
    await page.close();
  });
});

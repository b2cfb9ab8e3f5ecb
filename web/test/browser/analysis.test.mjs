// The analysis tools in the real client (headless Chromium, cfdtiles-serve, a cfdtiles-synth +
// cfdtiles-preprocess dataset), checked against values computed here, independently, from the
// server's raw tiles (?format=raw): sampleLine with nearest and linear sampling, the histogram of
// the drawn measured voxels, the probe under a pixel. Skips (with the reason) when the binaries or
// the browser are missing.
import assert from 'node:assert/strict';
import {after, before, describe, it} from 'node:test';

import {launchBrowser, makeDataset, missingPrerequisites, startServer} from './launch.mjs';

const why = missingPrerequisites();
if (why) console.log(`# browser tests skipped: ${why}`);

describe('probe, line probe and histogram (headless Chromium)', {skip: why || false, timeout: 300000}, () => {
  let ds;
  let server;
  let browser;
  let page;
  let manifest;
  const raw = new Map();  // `${region}/${quantity}/${lod}` -> {data, n}

  before(async () => {
    ds = await makeDataset({name: 'town', synth: ['--cells', '40,32,16', '--buildings', '3'], regionSize: 40, maxLod: 3});
    server = await startServer({datasetDirs: {town: ds.dir}});
    browser = await launchBrowser();
    manifest = await (await fetch(`${server.url}api/datasets/town`)).json();
    page = await browser.newPage({viewport: {width: 320, height: 240}});
    await page.goto(`${server.url}?dataset=town&quantity=p&mode=iso&strategy=finest`);
    await page.waitForFunction(() => window.cfdtiles, null, {timeout: 30000});
    await page.evaluate(() => window.cfdtiles.ready());
  });

  after(async () => {
    if (browser) await browser.close();
    if (server) await server.close();
    if (ds) ds.cleanup();
  });

  /** A raw tile (float32 values, uint8 flags) from the server, cached. */
  async function rawTile(region, quantity, lod) {
    const key = `${region}/${quantity}/${lod}`;
    if (!raw.has(key)) {
      const res = await fetch(`${server.url}api/datasets/town/tiles/${region}/${quantity}/${lod}?format=raw`);
      const buf = await res.arrayBuffer();
      const n = Number(res.headers.get('X-Tile-Shape').split(',')[0]);
      raw.set(key, {data: quantity === '_flags' ? new Uint8Array(buf) : new Float32Array(buf), n});
    }
    return raw.get(key);
  }

  const regionAt = (p) => manifest.regions.find((r) => [0, 1, 2].every((a) => p[a] >= r.bounds.min[a] && p[a] < r.bounds.max[a]));

  /** Voxel of p at LoD lod, as the format defines it (own voxel i covers [i, i+1) / 2^lod). */
  function voxelIndex(r, lod, p) {
    const m = 2 ** lod;
    return [0, 1, 2].map((a) => {
      const u = (p[a] - r.bounds.min[a]) / (r.bounds.max[a] - r.bounds.min[a]);
      return Math.min(m - 1, Math.max(0, Math.floor(u * m))) + manifest.halo;
    });
  }

  it('sampleLine with nearest at the finest LoD gives the raw voxel values exactly', async () => {
    await page.evaluate(() => window.cfdtiles.setParams({interpolation: 'nearest'}));
    const s = await page.evaluate(() => window.cfdtiles.ready());
    assert.ok(s.drawn > 0);
    const {min, max} = manifest.bounds;
    const a = [min[0] + 0.3, min[1] + 7.1, min[2] + 3.3];
    const b = [max[0] - 0.7, max[1] - 11.9, max[2] - 5.1];
    const line = await page.evaluate(({a, b}) => window.cfdtiles.sampleLine(a, b, 301), {a, b});
    assert.equal(line.values.length, 301);
    let compared = 0;
    for (let k = 0; k < 301; ++k) {
      const p = line.positions[k];
      const r = regionAt(p);
      if (!r || line.lods[k] === null) continue;
      assert.equal(line.lods[k], manifest.max_lod, 'finest strategy: the finest LoD');
      const t = await rawTile(r.id, 'p', line.lods[k]);
      const [i, j, l] = voxelIndex(r, line.lods[k], p);
      assert.equal(line.values[k], t.data[i + t.n * (j + t.n * l)], `point ${k} in region ${r.id}`);
      compared += 1;
    }
    assert.ok(compared > 200, `${compared} points compared`);
  });

  it('sampleLine with linear sampling is the trilinear interpolation of the raw voxels', async () => {
    await page.evaluate(() => window.cfdtiles.setParams({interpolation: 'linear'}));
    await page.evaluate(() => window.cfdtiles.ready());
    const {min, max} = manifest.bounds;
    const a = [min[0] + 1.1, (min[1] + max[1]) / 2 + 0.37, min[2] + 20.2];
    const b = [max[0] - 1.3, (min[1] + max[1]) / 2 - 3.1, min[2] + 41.7];
    const line = await page.evaluate(({a, b}) => window.cfdtiles.sampleLine(a, b, 157), {a, b});
    const span = manifest.quantities.find((q) => q.name === 'p');
    let compared = 0;
    for (let k = 0; k < line.values.length; ++k) {
      const p = line.positions[k];
      const r = regionAt(p);
      if (!r || line.lods[k] === null) continue;
      const t = await rawTile(r.id, 'p', line.lods[k]);
      // Voxel centres are at (i + 0.5) / 2^lod of the region; the halo voxels lie beyond.
      const m = 2 ** line.lods[k];
      const g = [0, 1, 2].map((ax) => {
        const u = ((p[ax] - r.bounds.min[ax]) / (r.bounds.max[ax] - r.bounds.min[ax])) * m - 0.5 + manifest.halo;
        return Math.min(Math.max(u, 0), t.n - 1);
      });
      const i0 = g.map((u) => Math.min(Math.floor(u), t.n - 2));
      let v = 0;
      for (let c = 0; c < 8; ++c) {
        let w = 1;
        const idx = [0, 1, 2].map((ax) => {
          const hi = (c >> ax) & 1;
          const f = g[ax] - i0[ax];
          w *= hi ? f : 1 - f;
          return i0[ax] + hi;
        });
        v += w * t.data[idx[0] + t.n * (idx[1] + t.n * idx[2])];
      }
      assert.ok(Math.abs(line.values[k] - v) <= 1e-6 * (span.max - span.min), `point ${k}: ${line.values[k]} vs ${v}`);
      compared += 1;
    }
    assert.ok(compared > 100, `${compared} points compared`);
  });

  it('histogram counts the drawn measured voxels', async () => {
    const s = await page.evaluate(() => window.cfdtiles.ready());
    const h = await page.evaluate(() => window.cfdtiles.histogram(32));
    const q = manifest.quantities.find((x) => x.name === 'p');
    assert.equal(h.edges.length, 33);
    assert.equal(h.edges[0], q.min);
    assert.equal(h.edges[32], q.max);
    const drawn = await page.evaluate(() => window.cfdtiles.getState().manifest.regions.length);
    assert.equal(s.drawn, drawn, 'every region drawn');
    const counts = new Array(32).fill(0);
    const L = manifest.max_lod;
    for (const r of manifest.regions) {
      const t = await rawTile(r.id, 'p', L);
      const f = await rawTile(r.id, '_flags', L);
      const h0 = manifest.halo;
      for (let z = h0; z < t.n - h0; ++z)
        for (let y = h0; y < t.n - h0; ++y)
          for (let x = h0; x < t.n - h0; ++x) {
            const i = x + t.n * (y + t.n * z);
            if (f.data[i] & 1) continue;
            // float32 voxel values of the extreme cells may round just outside [min, max]
            const v = Math.min(q.max, Math.max(q.min, t.data[i]));
            const w = (q.max - q.min) / 32;
            counts[Math.min(31, Math.floor((v - q.min) / w))] += 1;
          }
    }
    assert.deepEqual(h.counts, counts);
    const measured = manifest.regions.reduce((a, r) => a + 8 ** L - r.tiles._flags.inferred[L], 0);
    assert.equal(counts.reduce((a, b) => a + b, 0), measured);
  });

  it('probe: the iso-surface under the pixel, the value there, and null off the data', async () => {
    await page.evaluate(() => window.cfdtiles.setParams({interpolation: 'nearest'}));
    await page.evaluate(() => window.cfdtiles.ready());
    const state = await page.evaluate(() => window.cfdtiles.getState());
    const iso = state.params.iso;
    // Pixels across the middle row until one hits the surface.
    let hit = null;
    for (let x = 20; x < 300 && !hit; x += 10) {
      hit = await page.evaluate((x) => window.cfdtiles.probe(x, 120), x);
      if (hit) hit.px = x;
    }
    assert.ok(hit, 'the surface is under the middle row');
    assert.equal(hit.quantity, 'p');
    assert.equal(hit.lod, manifest.max_lod);
    const r = manifest.regions.find((g) => g.id === hit.region);
    assert.ok([0, 1, 2].every((a) => hit.position[a] >= r.bounds.min[a] - 1e-9 && hit.position[a] <= r.bounds.max[a] + 1e-9));
    const t = await rawTile(r.id, 'p', hit.lod);
    const f = await rawTile(r.id, '_flags', hit.lod);
    const [i, j, l] = voxelIndex(r, hit.lod, hit.position);
    const idx = i + t.n * (j + t.n * l);
    assert.equal(hit.value, t.data[idx], 'nearest: the voxel value at the point');
    assert.equal(hit.inferred, (f.data[idx] & 1) === 1);
    // The point lies on the ray through the pixel (computed here from the camera), and the field
    // crosses the iso value there: the voxel values just before and just after straddle it.
    const cam = state.camera;
    const norm = (v) => {
      const l = Math.hypot(...v);
      return v.map((x) => x / l);
    };
    const cross = (u, v) => [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    const fwd = norm([0, 1, 2].map((a) => cam.target[a] - cam.position[a]));
    const right = norm(cross(fwd, cam.up));
    const up = cross(right, fwd);
    const tv = Math.tan((cam.fov * Math.PI) / 360);
    const sx = ((2 * (hit.px + 0.5)) / 320 - 1) * tv * (320 / 240);
    const sy = (1 - (2 * (120 + 0.5)) / 240) * tv;
    const dir = norm([0, 1, 2].map((a) => fwd[a] + sx * right[a] + sy * up[a]));
    const along = [0, 1, 2].map((a) => hit.position[a] - cam.position[a]);
    const tHit = along[0] * dir[0] + along[1] * dir[1] + along[2] * dir[2];
    const off = Math.hypot(...[0, 1, 2].map((a) => along[a] - tHit * dir[a]));
    assert.ok(off < 1e-6 * tHit, `the point is ${off} m off the pixel's ray`);
    const voxel = (r.bounds.max[0] - r.bounds.min[0]) / 2 ** hit.lod;
    const valueAt = async (p) => {
      const g = regionAt(p);
      const tt = await rawTile(g.id, 'p', hit.lod);
      const [a2, b2, c2] = voxelIndex(g, hit.lod, p);
      return tt.data[a2 + tt.n * (b2 + tt.n * c2)];
    };
    const before = await valueAt([0, 1, 2].map((a) => cam.position[a] + (tHit - 0.05 * voxel) * dir[a]));
    const after = await valueAt([0, 1, 2].map((a) => cam.position[a] + (tHit + 0.05 * voxel) * dir[a]));
    assert.ok((before - iso) * (after - iso) <= 0, `${before} and ${after} straddle ${iso}`);
    // Looking away from the study area: nothing.
    await page.evaluate(({c}) => window.cfdtiles.setCamera({position: c, target: [c[0] - 100, c[1] - 100, c[2] + 100]}),
                        {c: [manifest.bounds.min[0] - 50, manifest.bounds.min[1] - 50, manifest.bounds.max[2] + 50]});
    await page.evaluate(() => window.cfdtiles.ready());
    assert.equal(await page.evaluate(() => window.cfdtiles.probe(160, 120)), null);
  });
});

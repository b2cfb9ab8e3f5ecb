// Shader-level tests of the renderer in headless Chromium (SwiftShader WebGL2):
// synthetic tiles with analytic fields, rendered by the real renderer, checked
// against closed-form expectations. Screenshots go to test-artifacts/render/.

import assert from 'node:assert/strict';
import {after, before, describe, it} from 'node:test';

import {browserUnavailable, launch, openHarness, saveArtifact, startStaticServer} from './harness.mjs';

const skip = await browserUnavailable();
const W = 256, H = 256;
const BG = [31, 33, 38];  // default background [0.12, 0.13, 0.15] in 8 bits
const cube = {
  min: [-1, -1, -1],
  max: [1, 1, 1]
};
const front = (dist, fov = 30) =>
    ({position: [0, 0, dist], target: [0, 0, 0], up: [0, 1, 0], fov, width: W, height: H});

describe('renderer shaders (headless Chromium)', {skip: skip || false}, () => {
  let server, chrome, page, errors;
  before(async () => {
    server = await startStaticServer();
    chrome = await launch();
    ({page, errors} = await openHarness(chrome.browser, server.url, {width: W, height: H}));
  });
  after(async () => {
    if (chrome) await chrome.close();
    if (server) await server.close();
  });
  const ev = (fn, arg) => page.evaluate(fn, arg);
  const setup = () => ev(() => harness.setup());

  it('iso-surface of a sphere field covers the expected disc', async () => {
    assert.deepEqual(await setup(), {ok: true});
    await ev(({b}) => harness.upload({region: 0, quantity: 'f', lod: 5}, 5, 1, b, 'Math.hypot(x, y, z)'), {b: cube});
    const r = 0.5, dist = 5, fov = 30;
    const stats = await ev(
        ({b, v}) => harness.render(
            v, [{region: 0, lod: 5, quantity: 'f', bounds: b}], {mode: 'iso', quantity: 'f', iso: 0.5, range: [0, 2]}),
        {b: cube, v: front(dist, fov)});
    const covered = await ev((bg) => harness.countNot(bg, 6), BG);
    await saveArtifact(page, 'iso-sphere');
    // Silhouette of a sphere of radius r seen from distance d: angular radius asin(r/d).
    const px = (Math.tan(Math.asin(r / dist)) / Math.tan((fov * Math.PI) / 360)) * (H / 2);
    const expected = Math.PI * px * px;
    assert.ok(Math.abs(covered - expected) / expected < 0.04, `covered ${covered} px, expected ${expected.toFixed(0)}`);
    assert.equal(stats.textures, 1);
    // Gradient shading: the centre (normal towards the camera) is brighter than the rim.
    const [c, rim] = await ev(({px}) => [harness.pixel(128, 128), harness.pixel(128 + Math.floor(px) - 2, 128)], {px});
    assert.ok(c[0] + c[1] + c[2] > rim[0] + rim[1] + rim[2] + 30, `centre ${c} rim ${rim}`);
    // Iso value outside the tile's range: the region is skipped, nothing drawn.
    await ev(
        ({b, v}) => harness.render(
            v, [{region: 0, lod: 5, quantity: 'f', bounds: b}], {mode: 'iso', quantity: 'f', iso: 5, range: [0, 2]}),
        {b: cube, v: front(dist, fov)});
    assert.equal(await ev((bg) => harness.countNot(bg, 6), BG), 0);
  });

  it('volume rendering of a constant field gives 1-(1-a)^n', async () => {
    await setup();
    await ev(({b}) => harness.upload({region: 0, quantity: 'c', lod: 3}, 3, 1, b, '0.25'), {b: cube});
    const alpha = 0.1, unit = 0.1;  // opacity per 0.1 of path; the centre ray crosses 2 -> n = 20
    for (const stepsPerVoxel of [1, 3]) {
      await ev(
          ({b, v, alpha, unit, s}) => harness.render(v, [{region: 0, lod: 3, quantity: 'c', bounds: b}], {
            mode: 'volume',
            quantity: 'c',
            range: [0, 1],
            opacity: alpha,
            opacityUnit: unit,
            stepsPerVoxel: s,
            colormap: 'viridis'
          }),
          {b: cube, v: front(6), alpha, unit, s: stepsPerVoxel});
      const got = await ev(() => harness.pixel(128, 128));
      const c = await ev(() => harness.colormap('viridis', 0.25));
      const A = 1 - (1 - alpha) ** (2 / unit);
      const want = [0, 1, 2].map((k) => 255 * (A * c[k]) + (1 - A) * BG[k]);
      for (let k = 0; k < 3; ++k) {
        assert.ok(
            Math.abs(got[k] - want[k]) <= 3,
            `steps/voxel ${stepsPerVoxel}: channel ${k} got ${got[k]} want ${want[k].toFixed(1)}`);
      }
    }
    await saveArtifact(page, 'volume-constant');
  });

  // Two regions side by side along x, linear field f = x, looked at from +z.
  async function seamProfile(halo) {
    await setup();
    const left = {min: [-1, -0.5, -0.5], max: [0, 0.5, 0.5]}, right = {min: [0, -0.5, -0.5], max: [1, 0.5, 0.5]};
    for (const [region, b] of [[0, left], [1, right]]) {
      await ev(
          ({region, b, halo}) => harness.upload({region, quantity: 'x', lod: 2}, 2, halo, b, 'x'), {region, b, halo});
    }
    await ev(
        ({left, right}) => harness.render(
            {position: [0, 0, 40], target: [0, 0, 0], up: [0, 1, 0], fov: 3.6, width: 256, height: 256},
            [{region: 0, lod: 2, quantity: 'x', bounds: left}, {region: 1, lod: 2, quantity: 'x', bounds: right}], {
              mode: 'volume',
              quantity: 'x',
              range: [-1.2, 1.2],
              opacity: 0.3,
              opacityUnit: 0.1,
              colormap: 'coolwarm',
              jitter: false
            }),
        {left, right});
    await saveArtifact(page, `seam-halo${halo}`);
    const row = await ev(() => harness.row(128));
    // Columns covering the boxes: x in [-1, 1] maps to about +-100 px around the centre.
    const diffs = [];
    for (let x = 40; x < 216; ++x) diffs.push(Math.max(...[0, 1, 2].map((k) => Math.abs(row[x + 1][k] - row[x][k]))));
    const centre = diffs.slice(88 - 6, 88 + 6);  // columns next to x = 0 (pixel 128)
    return {maxAtSeam: Math.max(...centre), typical: diffs.slice(10, 60).reduce((s, d) => s + d, 0) / 50};
  }

  it('no seam across a region boundary with a one-voxel halo (and a visible one without)', async () => {
    const withHalo = await seamProfile(1);
    assert.ok(withHalo.maxAtSeam <= withHalo.typical + 3, `halo 1: ${JSON.stringify(withHalo)}`);
    const noHalo = await seamProfile(0);
    assert.ok(noHalo.maxAtSeam > withHalo.maxAtSeam + 5, `halo 0 should show the seam: ${JSON.stringify(noHalo)}`);
  });

  it('draws one barb per voxel passing the filters, one draw call per region', async () => {
    await setup();
    const b = cube, lod = 3, n = 8;
    // U = (x, y, 0.5 z): magnitudes between ~0.1 and ~1.6.
    await ev(({b, lod}) => harness.upload({region: 0, quantity: 'U', lod}, lod, 1, b, '[x, y, 0.5 * z]', 3), {b, lod});
    const filter = {x: [-0.6, 1], mag: [0.3, 1.2]};
    // Flags: every 5th own voxel inferred.
    const N = n + 2, flags = new Array(N * N * N).fill(0);
    const isInferred = (i, j, k) => (i + 2 * j + 3 * k) % 5 === 0;
    for (let k = 0; k < n; ++k)
      for (let j = 0; j < n; ++j)
        for (let i = 0; i < n; ++i) {
          if (isInferred(i, j, k)) flags[((k + 1) * N + j + 1) * N + i + 1] = 1;
        }
    await ev(
        ({flags, N}) => harness.uploadRaw(
            {region: 0, quantity: '_flags', lod: 3}, {data: flags, dtype: 'u8', shape: [N, N, N, 1], halo: 1}),
        {flags, N});
    let passing = 0, passingAll = 0;
    for (let k = 0; k < n; ++k)
      for (let j = 0; j < n; ++j)
        for (let i = 0; i < n; ++i) {
          const [x, y, z] = [i, j, k].map((q) => -1 + (q + 0.5) * (2 / n));
          const u = [x, y, 0.5 * z], m = Math.hypot(...u);
          if (u[0] < filter.x[0] || u[0] > filter.x[1] || m < filter.mag[0] || m > filter.mag[1]) continue;
          ++passingAll;
          if (!isInferred(i, j, k)) ++passing;
        }
    const draw = [{region: 0, lod, quantity: 'U', bounds: b}];
    const params = {mode: 'barbs', quantity: 'U', barbScale: 0.2, barbColor: 'xyz', barbFilter: filter};
    let s = await ev(({v, draw, params}) => harness.render(v, draw, params), {v: front(5), draw, params});
    assert.equal(s.barbs, passing);
    assert.ok(await ev((bg) => harness.countNot(bg, 6), BG) > 500, 'barbs visible');
    await saveArtifact(page, 'barbs-filtered');
    s = await ev(
        ({v, draw, params}) => harness.render(v, draw, {...params, showInferred: true}), {v: front(5), draw, params});
    assert.equal(s.barbs, passingAll);
    assert.equal(s.drawCalls, 2);  // the instanced barbs + the copy to the canvas
    // The slice plane x <= 0 keeps only voxels with centre x <= 0.
    s = await ev(
        ({v, draw, params}) =>
            harness.render(v, draw, {...params, showInferred: true, barbFilter: {}, slice: {normal: [1, 0, 0], d: 0}}),
        {v: front(5), draw, params});
    assert.equal(s.barbs, n * n * n / 2);
  });

  it('compositing gives the same image for different step counts', async () => {
    await setup();
    await ev(
        ({b}) => harness.upload(
            {region: 0, quantity: 'g', lod: 3}, 3, 1, b,
            'Math.exp(-3 * (x * x + y * y + z * z)) + 0.3 * Math.sin(2 * x)'),
        {b: cube});
    for (const s of [1, 2, 5]) {
      await ev(
          ({b, v, s}) => harness.render(v, [{region: 0, lod: 3, quantity: 'g', bounds: b}], {
            mode: 'volume',
            quantity: 'g',
            range: [0.1, 1.3],
            opacity: 0.08,
            opacityUnit: 0.05,
            stepsPerVoxel: s,
            colormap: 'fast',
            jitter: true
          }),
          {b: cube, v: front(5.5, 30), s});
      await ev((s) => harness.keep(`s${s}`), s);
      if (s === 5) await saveArtifact(page, 'volume-steps5');
    }
    const covered = await ev((bg) => harness.countNot(bg, 6), BG);
    assert.ok(covered > 10000, `volume covers ${covered} px`);
    const d12 = await ev(() => harness.meanDiff('s1', 's5'));
    const d26 = await ev(() => harness.meanDiff('s2', 's5'));
    assert.ok(d12 < 1.5 && d26 < 1.0, `mean |diff| 1 vs 5 steps/voxel ${d12.toFixed(3)}, 2 vs 5 ${d26.toFixed(3)}`);
  });

  it('buildings occlude the volume and the ray stops at their depth', async () => {
    await setup();
    await ev(({b}) => harness.upload({region: 0, quantity: 'c', lod: 3}, 3, 1, b, '0.5'), {b: cube});
    // A wall at z = 0 covering x in [0, 2]: in front of half the box's depth.
    const res = await ev(
        () => harness.setGeometry({positions: [0, -2, 0, 2, -2, 0, 2, 2, 0, 0, 2, 0], indices: [0, 1, 2, 0, 2, 3]}));
    assert.deepEqual(res, {ok: true, triangles: 2});
    const params = {
      mode: 'volume',
      quantity: 'c',
      range: [0, 1],
      opacity: 0.1,
      opacityUnit: 0.1,
      colormap: 'viridis',
      jitter: false
    };
    await ev(
        ({b, v, params}) => harness.render(v, [{region: 0, lod: 3, quantity: 'c', bounds: b}], params),
        {b: cube, v: front(6), params});
    await saveArtifact(page, 'building-depth');
    const [left, right] = await ev(() => [harness.pixel(100, 128), harness.pixel(156, 128)]);
    // Left: 2 units of volume (n = 20). Right: the ray stops at the wall after 1 unit (n = 10), wall behind.
    const c = await ev(() => harness.colormap('viridis', 0.5));
    const a20 = 1 - 0.9 ** 20, a10 = 1 - 0.9 ** 10;
    const wantLeft = [0, 1, 2].map((k) => 255 * a20 * c[k] + (1 - a20) * BG[k]);
    for (let k = 0; k < 3; ++k) assert.ok(Math.abs(left[k] - wantLeft[k]) <= 4, `left ${left} want ${wantLeft}`);
    const lum = (p) => p[0] + p[1] + p[2];
    assert.ok(lum(right) > lum(left) + 40, `light wall seen through thinner volume: right ${right}, left ${left}`);
    const bad = await ev(() => harness.setGeometry({positions: [0, 0, 0]}).ok);
    assert.equal(bad, false);
  });

  it('no page errors were logged', () => {
    assert.deepEqual(errors, []);
  });
});

describe('renderer without WebGL2', {skip: skip || false}, () => {
  it('shows a clear message instead of a blank page', async () => {
    const server = await startStaticServer();
    const chrome = await launch(['--disable-webgl', '--disable-3d-apis']);
    try {
      const {page} = await openHarness(chrome.browser, server.url);
      const res = await page.evaluate(() => harness.setup());
      assert.deepEqual(res, {ok: false, error: 'WebGL2 not available'});
      const text = await page.textContent('.cfd-render-error');
      assert.match(text, /needs WebGL2/);
      await saveArtifact(page, 'no-webgl2');
    } finally {
      await chrome.close();
      await server.close();
    }
  });
});

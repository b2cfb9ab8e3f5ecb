// More renderer features in headless Chromium: the slice plane clipping the
// volume, the NaN colour, R32F textures, UTM-sized origins and the legend
// widget. Same harness as shaders.test.mjs.

import assert from 'node:assert/strict';
import {after, before, describe, it} from 'node:test';

import {browserUnavailable, launch, openHarness, saveArtifact, startStaticServer} from './harness.mjs';

const skip = await browserUnavailable();
const W = 256, H = 256;
const BG = [31, 33, 38];
const cube = {
  min: [-1, -1, -1],
  max: [1, 1, 1]
};
const front = (dist, fov = 30, o = [0, 0, 0]) =>
    ({position: [o[0], o[1], o[2] + dist], target: o, up: [0, 1, 0], fov, width: W, height: H});
const near = (got, want, tol, what) => {
  for (let k = 0; k < 3; ++k)
    assert.ok(Math.abs(got[k] - want[k]) <= tol, `${what}: got ${got} want ${want.map((v) => v.toFixed(1))}`);
};
const blend = (c, a) => [0, 1, 2].map((k) => 255 * a * c[k] + (1 - a) * BG[k]);

describe('renderer features (headless Chromium)', {skip: skip || false}, () => {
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
  const volume = {
    mode: 'volume',
    quantity: 'c',
    range: [0, 1],
    opacity: 0.1,
    opacityUnit: 0.1,
    colormap: 'viridis',
    jitter: false
  };

  it('the slice plane clips the volume', async () => {
    await ev(() => harness.setup());
    await ev(({b}) => harness.upload({region: 0, quantity: 'c', lod: 3}, 3, 1, b, '0.25'), {b: cube});
    const draw = [{region: 0, lod: 3, quantity: 'c', bounds: cube}];
    const c = await ev(() => harness.colormap('viridis', 0.25));
    // Keep x <= 0: the right half of the image is background.
    await ev(
        ({v, draw, p}) => harness.render(v, draw, {...p, slice: {normal: [1, 0, 0], d: 0}}),
        {v: front(6), draw, p: volume});
    await saveArtifact(page, 'slice-x');
    near(await ev(() => harness.pixel(100, 128)), blend(c, 1 - 0.9 ** 20), 3, 'kept side');
    near(await ev(() => harness.pixel(156, 128)), BG, 1, 'clipped side');
    // Keep z <= 0 (facing the camera): the centre ray crosses only half the box.
    await ev(
        ({v, draw, p}) => harness.render(v, draw, {...p, slice: {normal: [0, 0, 1], d: 0}}),
        {v: front(6), draw, p: volume});
    near(await ev(() => harness.pixel(128, 128)), blend(c, 1 - 0.9 ** 10), 3, 'half depth');
    // Ramp transfer function: opacity x (v - a) / (b - a) = 0.1 x 0.25 per unit.
    await ev(({v, draw, p}) => harness.render(v, draw, {...p, transfer: 'ramp'}), {v: front(6), draw, p: volume});
    near(await ev(() => harness.pixel(128, 128)), blend(c, 1 - 0.975 ** 20), 3, 'ramp');
  });

  it('rays start at the camera when it is inside a region box', async () => {
    await ev(() => harness.setup());
    await ev(({b}) => harness.upload({region: 0, quantity: 'c', lod: 3}, 3, 1, b, '0.25'), {b: cube});
    const draw = [{region: 0, lod: 3, quantity: 'c', bounds: cube}];
    await ev(({v, draw, p}) => harness.render(v, draw, p), {v: front(0.5, 30), draw, p: volume});
    const c = await ev(() => harness.colormap('viridis', 0.25));
    near(await ev(() => harness.pixel(128, 128)), blend(c, 1 - 0.9 ** 15), 3, 'inside, 1.5 to the back face');
  });

  it('NaN voxels take the NaN colour', async () => {
    await ev(() => harness.setup());
    await ev(({b}) => harness.upload({region: 0, quantity: 'c', lod: 3}, 3, 1, b, 'x > 0 ? NaN : 0.25'), {b: cube});
    const draw = [{region: 0, lod: 3, quantity: 'c', bounds: cube}];
    await ev(({v, draw, p}) => harness.render(v, draw, {...p, nanColor: [1, 0, 1, 1]}), {v: front(6), draw, p: volume});
    await saveArtifact(page, 'nan-colour');
    const c = await ev(() => harness.colormap('viridis', 0.25));
    const A = 1 - 0.9 ** 20;
    near(await ev(() => harness.pixel(80, 128)), blend(c, A), 3, 'finite side');
    near(await ev(() => harness.pixel(176, 128)), blend([1, 0, 1], A), 3, 'NaN side');
  });

  it('R32F textures render like R16F ones where float filtering exists', async () => {
    await ev(() => harness.setup({textureFormat: 'r32f'}));
    const s0 = await ev(() => harness.stats());
    if (!s0.caps.floatLinear) return;  // OES_texture_float_linear absent: R16F is used, nothing to compare
    assert.equal(s0.caps.float32, true);
    const bytes = await ev(
        ({b}) => harness.upload({region: 0, quantity: 'f', lod: 4}, 4, 1, b, 'Math.hypot(x, y, z)'), {b: cube});
    assert.equal(bytes, 18 ** 3 * 4);
    const params = {mode: 'iso', quantity: 'f', iso: 0.5, range: [0, 2]};
    await ev(
        ({v, b, p}) => harness.render(v, [{region: 0, lod: 4, quantity: 'f', bounds: b}], p),
        {v: front(5), b: cube, p: params});
    const n32 = await ev((bg) => harness.countNot(bg, 6), BG);
    await ev(() => harness.setup());
    assert.equal(
        await ev(
            ({b}) => harness.upload({region: 0, quantity: 'f', lod: 4}, 4, 1, b, 'Math.hypot(x, y, z)'), {b: cube}),
        18 ** 3 * 2);
    await ev(
        ({v, b, p}) => harness.render(v, [{region: 0, lod: 4, quantity: 'f', bounds: b}], p),
        {v: front(5), b: cube, p: params});
    const n16 = await ev((bg) => harness.countNot(bg, 6), BG);
    assert.ok(Math.abs(n32 - n16) < 0.01 * n16, `r32f ${n32} px, r16f ${n16} px`);
  });

  it('UTM-sized coordinates render the same as a local frame', async () => {
    const utm = [431234.56, 5801234.78, 12.5];
    const shots = [];
    for (const o of [[0, 0, 0], utm]) {
      await ev(({o}) => harness.setup({manifest: {origin: o}}), {o});
      const b = {min: cube.min.map((v, k) => v + o[k]), max: cube.max.map((v, k) => v + o[k])};
      await ev(
          ({b, o}) => harness.upload(
              {region: 0, quantity: 'f', lod: 4}, 4, 1, b, `Math.hypot(x - ${o[0]}, y - ${o[1]}, z - ${o[2]})`),
          {b, o});
      await ev(
          ({v, b}) => harness.render(
              v, [{region: 0, lod: 4, quantity: 'f', bounds: b}],
              {mode: 'iso', quantity: 'f', iso: 0.6, range: [0, 2]}),
          {v: front(5, 30, o), b});
      await ev((k) => harness.keep(k), `o${shots.length}`);
      shots.push(await ev((bg) => harness.countNot(bg, 6), BG));
    }
    assert.ok(shots[0] > 5000);
    assert.ok(await ev(() => harness.meanDiff('o0', 'o1')) < 0.5, `local ${shots[0]} px, UTM ${shots[1]} px`);
  });

  it('draws a legend with field name, units, nice ticks and the NaN swatch', async () => {
    const l =
        await ev(() => harness.legend({name: 'p', units: 'm^2 s^-2', min: -12.3, max: 45.6, colormap: 'coolwarm'}));
    assert.equal(l.title, 'p [m\u00b2 s\u207b\u00b2]');
    assert.deepEqual(l.ticks, ['-10', '0', '10', '20', '30', '40']);
    assert.match(l.nan, /NaN/);
  });

  it('the panel folder turns controls into renderer params', async () => {
    const manifest = {
      bounds: {min: [0, 0, 0], max: [100, 50, 20]},
      quantities: [{name: 'U', kind: 'vector', min: [-1, -2, -3, 0], max: [4, 5, 6, 7]}]
    };
    const out = await ev(
        ({m}) => harness.panel(
            m,
            [
              ['clip by plane', true], ['axis', 'x'], ['keep the other side', true], ['filter |U|', true],
              ['|U| to', 2.5], ['barb colour', 'xyz'], ['volume opacity', 'ramp'], ['clip by plane', false]
            ]),
        {m: manifest});
    assert.deepEqual(out[0].slice, {normal: [0, 0, 1], d: -10});
    assert.deepEqual(out[1].slice, {normal: [1, 0, 0], d: -50});
    assert.deepEqual(out[2].slice, {normal: [-1, 0, 0], d: 50});
    assert.deepEqual(out[3].barbFilter, {mag: [0, 7]});
    assert.deepEqual(out[4].barbFilter, {mag: [0, 2.5]});
    assert.equal(out[5].barbColor, 'xyz');
    assert.equal(out[6].transfer, 'ramp');
    assert.equal(out[7].slice, null);
  });

  it('a lost context makes render() a no-op and is reported', async () => {
    await ev(() => harness.setup());
    await ev(({b}) => harness.upload({region: 0, quantity: 'c', lod: 2}, 2, 1, b, '0.5'), {b: cube});
    if (!(await ev(() => harness.loseContext()))) return;  // no WEBGL_lose_context: nothing to test
    const s = await ev(
        ({v, b}) => harness.render(
            v, [{region: 0, lod: 2, quantity: 'c', bounds: b}], {mode: 'volume', quantity: 'c', range: [0, 1]}),
        {v: front(6), b: cube});
    assert.equal(s.contextLost, true);
    assert.equal(s.drawCalls, 0);
  });

  it('no page errors were logged', () => {
    assert.deepEqual(errors, []);
  });
});

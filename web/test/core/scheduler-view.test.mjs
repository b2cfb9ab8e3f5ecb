// Beyond the thesis, for every strategy: frustum and value-range culling, priorities, the
// concurrency cap and cancellation of requests no longer wanted.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {WANT_PREFETCH, WANT_VISIBLE} from '../../src/core/budget.js';
import {boxInFrustum, frustumPlanes, pointInFrustum} from '../../src/core/frustum.js';
import {prepareRegions, tilePasses} from '../../src/core/regions.js';

import {makeManifest} from './fixtures.mjs';
import {createSim, lookAt} from './sim-harness.mjs';

// 9 x 9 x 1 regions of 100 m; camera in the middle region, looking along +x.
const grid = () => makeManifest({dims: [9, 9, 1], maxLod: 3});
const mid = [450, 450, 50];
const lookX = (sign = 1, opts) => lookAt(mid, [mid[0] + sign * 1000, mid[1], mid[2]], opts);
const regionOf = (sim, id) => sim.regions.ids[sim.keys.regionIndex(id)];
const ixOf = (sim, id) => regionOf(sim, id) % 9;

test('frustum planes: points and boxes', () => {
  const cam = lookAt([0, 0, 0], [10, 0, 0], {fov: 60, aspect: 1});
  const p = frustumPlanes(cam);
  assert.ok(pointInFrustum(p, [10, 0, 0]));
  assert.ok(pointInFrustum(p, [10, 5.7, 0]));  // tan 30 = 0.577
  assert.ok(!pointInFrustum(p, [10, 5.8, 0]));
  assert.ok(!pointInFrustum(p, [-10, 0, 0]));
  assert.ok(boxInFrustum(p, [5, -1, -1], [6, 1, 1]));
  assert.ok(!boxInFrustum(p, [-6, -1, -1], [-5, 1, 1]), 'behind the camera');
  assert.ok(!boxInFrustum(p, [5, 20, -1], [6, 21, 1]), 'off to the side');
  assert.ok(boxInFrustum(p, [-1, -1, -1], [1, 1, 1]), 'a box around the camera');
  const wide = frustumPlanes(cam, 0.2);
  assert.ok(pointInFrustum(wide, [10, 6.5, 0]) && !pointInFrustum(p, [10, 6.5, 0]));
});

test('frustum culling: no strategy fetches or draws anything behind the camera', () => {
  for (const strategy of ['sse', 'finest', 'thesis']) {
    const sim = createSim({manifest: grid(), strategy, maxConcurrent: 1000});
    const out = sim.step(lookX(1));
    assert.ok(out.fetch.length > 0, strategy);
    for (const f of out.fetch) assert.ok(ixOf(sim, f.id) >= 4, `${strategy}: region ${regionOf(sim, f.id)} is behind`);
    assert.ok(out.counts.culledFrustum > 0);
    // Everything drawn is in the view.
    const planes = frustumPlanes(lookX(1));
    sim.settle(lookX(1));
    assert.ok(sim.last.draw.length > 0);
    for (const d of sim.last.draw) {
      const r = sim.regions;
      const i = d.regionIndex;
      assert.ok(boxInFrustum(planes, [r.minx[i], r.miny[i], r.minz[i]], [r.maxx[i], r.maxy[i], r.maxz[i]]));
    }
  }
});

test('prefetch: regions just outside the view come after the visible ones', () => {
  const sim = createSim({manifest: grid(), strategy: 'sse', maxConcurrent: 1000});
  const out = sim.step(lookX(1, {fov: 40, aspect: 1}));
  const cls = out.fetch.map((f) => f.cls);
  assert.ok(cls.includes(WANT_VISIBLE) && cls.includes(WANT_PREFETCH), 'both visible and prefetch requests');
  assert.deepEqual(cls, [...cls].sort((a, b) => a - b), 'visible before prefetch');
  // coarse before fine, then near before far inside each class
  for (let k = 1; k < out.fetch.length; ++k) {
    const a = out.fetch[k - 1];
    const b = out.fetch[k];
    if (a.cls !== b.cls) continue;
    assert.ok(a.lod <= b.lod, 'coarse before fine');
    if (a.lod === b.lod) assert.ok(a.distance <= b.distance, 'near before far');
  }
  // margin 0: no prefetch at all
  const strict = createSim({manifest: grid(), strategy: 'sse', maxConcurrent: 1000});
  strict.policy.prefetchMargin = 0;
  assert.ok(strict.step(lookX(1, {fov: 40, aspect: 1})).fetch.every((f) => f.cls === WANT_VISIBLE));
});

test('value-range culling: iso value and volume range against per-LoD min/max', () => {
  // Region ix has values [ix, ix + 1]. Halo 0: exact own ranges.
  const m = makeManifest({dims: [9, 9, 1], maxLod: 3, halo: 0});
  const sim = createSim({manifest: m, strategy: 'sse', maxConcurrent: 1000});
  const out = sim.step(lookX(1), {kind: 'iso', value: 6.5});
  assert.ok(out.fetch.length > 0);
  for (const f of out.fetch) assert.equal(ixOf(sim, f.id), 6);
  assert.ok(out.counts.culledRange > 0);
  const sim2 = createSim({manifest: m, strategy: 'sse', maxConcurrent: 1000});
  const out2 = sim2.step(lookX(1), {kind: 'range', min: 5.2, max: 6.1});
  assert.deepEqual([...new Set(out2.fetch.map((f) => ixOf(sim2, f.id)))].sort(), [5, 6]);
  // The thesis strategy culls the same way.
  const t = createSim({manifest: m, strategy: 'thesis', maxConcurrent: 1000});
  const outT = t.step(lookX(1), {kind: 'iso', value: 6.5});
  assert.ok(outT.fetch.length > 0 && outT.fetch.every((f) => ixOf(t, f.id) === 6));
});

test('with a halo, the culling range includes the 26 neighbours (interpolation reaches into the halo)', () => {
  const m = makeManifest({dims: [9, 9, 1], maxLod: 3, halo: 1});
  const R = prepareRegions(m);
  const L1 = 4;
  const idx = (ix, iy) => R.indexOfId.get(ix + iy * 9);
  // iso 6.5 lies in region ix=6 ([6,7]); ix=5 ([5,6]) and ix=7 ([7,8]) touch it through their halo.
  assert.ok(tilePasses(R.ranges[0], L1, idx(6, 4), 2, {kind: 'iso', value: 6.5}));
  assert.ok(tilePasses(R.ranges[0], L1, idx(5, 4), 2, {kind: 'iso', value: 6.5}));
  assert.ok(tilePasses(R.ranges[0], L1, idx(7, 4), 2, {kind: 'iso', value: 6.5}));
  assert.ok(!tilePasses(R.ranges[0], L1, idx(4, 4), 2, {kind: 'iso', value: 6.5}));
  assert.ok(!tilePasses(R.ranges[0], L1, idx(8, 4), 2, {kind: 'iso', value: 6.5}));
  // An empty neighbour adds nothing (its halo voxels are clamped copies of the region's own).
  const holes = makeManifest({dims: [9, 9, 1], maxLod: 3, halo: 1, skip: (id) => id % 9 === 5});
  const H = prepareRegions(holes);
  assert.ok(!tilePasses(H.ranges[0], L1, H.indexOfId.get(4 + 4 * 9), 2, {kind: 'iso', value: 5.5}));
});

test('vector filters: a tile must meet every component interval', () => {
  const m = makeManifest({dims: [9, 1, 1], maxLod: 2, kinds: ['vector'], halo: 0});
  const R = prepareRegions(m);
  // region ix: components in [ix, ix+1], magnitude in [0, 2(ix+1)]
  assert.ok(tilePasses(R.ranges[0], 3, 3, 1, {kind: 'vector', x: [3.5, 9]}));
  assert.ok(!tilePasses(R.ranges[0], 3, 3, 1, {kind: 'vector', x: [4.5, 9]}));
  assert.ok(!tilePasses(R.ranges[0], 3, 3, 1, {kind: 'vector', x: [0, 9], mag: [9, 20]}));
  assert.ok(tilePasses(R.ranges[0], 3, 3, 1, {kind: 'vector', mag: [7, 20]}));
});

test('concurrency cap: never more than maxConcurrent requests in flight', () => {
  const sim = createSim({manifest: grid(), strategy: 'sse', maxConcurrent: 3, minLatency: 2, maxLatency: 6});
  for (let k = 0; k < 40; ++k) {
    const out = sim.step(lookX(1));
    assert.ok(sim.cache.inFlight <= 3, `in flight ${sim.cache.inFlight}`);
    assert.ok(out.fetch.length <= 3);
  }
  assert.equal(sim.settle(lookX(1)).complete, true);
});

test('cancellation: turning away, switching quantity, or flying off aborts requests no longer wanted', () => {
  const slow = {strategy: 'sse', maxConcurrent: 50, minLatency: 50, maxLatency: 50};
  // Turn around.
  let sim = createSim({manifest: grid(), ...slow});
  const started = sim.step(lookX(1)).fetch.map((f) => f.id);
  assert.ok(started.length > 0);
  let out = sim.step(lookX(-1));
  assert.ok(out.cancel.length > 0);
  for (const id of out.cancel) assert.ok(started.includes(id));
  for (const id of out.cancel) assert.ok(ixOf(sim, id) > 4, 'only tiles now behind the camera');
  assert.equal(sim.cache.counters.cancelled, out.cancel.length);
  // A small turn inside the prefetch margin cancels nothing (no churn from camera jitter).
  sim = createSim({manifest: grid(), ...slow});
  sim.step(lookX(1));
  out = sim.step(lookAt(mid, [mid[0] + 1000, mid[1] + 30, mid[2]]));
  assert.deepEqual(out.cancel, []);
  // Another quantity.
  const two = makeManifest({dims: [9, 9, 1], maxLod: 3, kinds: ['scalar', 'scalar']});
  sim = createSim({manifest: two, ...slow});
  const first = sim.step(lookX(1)).fetch.length;
  assert.ok(first > 0);
  sim.quantity = 1;
  out = sim.step(lookX(1));
  assert.equal(out.cancel.length, first, 'all requests of the old quantity');
  assert.ok(out.fetch.every((f) => sim.keys.quantity(f.id) === 1));
  // Far away, looking away from the study area.
  sim = createSim({manifest: grid(), ...slow});
  sim.step(lookX(1));
  out = sim.step(lookAt([1e5, 450, 50], [2e5, 450, 50]));
  assert.ok(out.cancel.length > 0);
  assert.equal(sim.cache.inFlight, 0);
});

test('companion flags tiles are fetched at the drawn LoD and reported on the draw entry', () => {
  const m = makeManifest({dims: [3, 3, 1], maxLod: 2});
  const flagsQ = m.quantities.length - 1;
  const sim = createSim({manifest: m, strategy: 'sse', companion: flagsQ, maxConcurrent: 100});
  const cam = lookAt([150, -150, 50], [150, 150, 50]);
  const out = sim.settle(cam);
  assert.ok(out.draw.length > 0);
  for (const d of out.draw) {
    assert.equal(d.flagsId, sim.keys.id(d.regionIndex, flagsQ, d.lod));
    assert.equal(sim.cache.state(d.flagsId), 'gpu');
  }
});

test('exact pyramid test: agrees with sampling, and rejects boxes the plane test lets through', async () => {
  const {boxInPyramidExact, pyramidRays} = await import('../../src/core/frustum.js');
  const {rng} = await import('./sim-harness.mjs');
  const r = rng(7);
  let planeOnly = 0;
  for (let k = 0; k < 3000; ++k) {
    const cam = lookAt([0, 0, 0], [r() - 0.5, r() - 0.5, r() - 0.5], {fov: 20 + r() * 80, aspect: 0.5 + r() * 1.5});
    const planes = frustumPlanes(cam);
    const rays = pyramidRays(cam);
    const lo = [(r() - 0.5) * 6, (r() - 0.5) * 6, (r() - 0.5) * 6];
    const hi = [lo[0] + r() * 2, lo[1] + r() * 2, lo[2] + r() * 2];
    const exact = boxInPyramidExact(cam.position, rays, planes.normals.slice(0, 4), lo, hi);
    const loose = boxInFrustum(planes, lo, hi);
    if (exact) assert.ok(loose, 'the plane test is conservative');
    if (loose && !exact) planeOnly += 1;
    // Sampled points of the box inside the pyramid prove an intersection.
    let hit = false;
    for (let s = 0; s < 343 && !hit; ++s) {
      const p = [0, 1, 2].map((a) => lo[a] + (hi[a] - lo[a]) * ((Math.floor(s / 7 ** a) % 7) / 6));
      if (pointInFrustum(planes, p)) hit = true;
    }
    if (hit) assert.ok(exact, `box ${lo} ${hi} has a point in view`);
  }
  assert.ok(planeOnly > 0, 'some boxes only pass the plane test');
});

// The screen-space strategies ('sse', the default, and 'finest'): the LoD from the projected
// voxel size, barbs by their projected spacing, the budget fit that draws coarser instead of
// nothing, and the hysteresis while the camera moves.
// Camera: vertical fov 60 degrees, 600 CSS pixels high, so one unit at distance 1 is
// 300 / tan(30deg) = 519.6 px.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {fitThreshold, HYSTERESIS, targetFor, withHysteresis} from '../../src/core/lod-choice.js';

import {makeManifest} from './fixtures.mjs';
import {costTable, createSim, lookAt} from './sim-harness.mjs';

const PX_PER_UNIT = 300 / Math.tan(Math.PI / 6);
const one = (kinds = ['scalar']) => makeManifest({dims: [1, 1, 1], maxLod: 5, kinds});
// The region is [0, 100]^3; the camera looks at it along +y from distance D to its y = 0 face.
const facing = (D) => lookAt([50, -D, 50], [50, 50, 50]);
const projected = (D, lod) => (100 * PX_PER_UNIT) / D / 2 ** lod;

function makeResident(sim, lods, q = 0) {
  for (const l of lods) {
    const id = sim.keys.id(0, q, l);
    sim.cache.queue(id, {cpu: 8, gpu: 8, kept: 0});
    sim.cache.decoded(id, {texels: new Uint16Array(4)});
    sim.cache.uploaded(id, {uid: id + 1, bytes: 8});
  }
}
const drawnLod = (out) => (out.draw.length ? out.draw[0].lod : null);

test('sse: the coarsest LoD whose voxel projects to at most pixelError pixels', () => {
  for (const pixelError of [1.5, 4]) {
    for (const D of [20, 100, 300, 1000, 2500, 8000, 40000, 1e6]) {
      let want = 5;
      for (let l = 0; l <= 5; ++l) {
        if (projected(D, l) <= pixelError) {
          want = l;
          break;
        }
      }
      const sim = createSim({manifest: one(), maxConcurrent: 0});
      sim.policy.pixelError = pixelError;
      makeResident(sim, [0, 1, 2, 3, 4, 5]);
      const lod = drawnLod(sim.step(facing(D)));
      assert.equal(lod, want, `pixelError ${pixelError}, D ${D}: LoD ${lod}, expected ${want}`);
      if (lod < 5) assert.ok(projected(D, lod) <= pixelError);
      if (lod > 0) assert.ok(projected(D, lod - 1) > pixelError, 'the next coarser one is too coarse');
    }
  }
  // Inside the box: the finest.
  const sim = createSim({manifest: one(), maxConcurrent: 0});
  makeResident(sim, [0, 1, 2, 3, 4, 5]);
  assert.equal(drawnLod(sim.step(lookAt([50, 50, 50], [50, 90, 50]))), 5);
});

test('sse barbs: the finest LoD whose barbs stand at least barbSpacing pixels apart', () => {
  for (const D of [100, 400, 1500, 3000, 20000]) {
    let want = 0;
    for (let l = 5; l >= 0; --l) {
      if (projected(D, l) >= 16) {
        want = l;
        break;
      }
    }
    const sim = createSim({manifest: one(['vector']), maxConcurrent: 0});
    makeResident(sim, [0, 1, 2, 3, 4, 5]);
    assert.equal(drawnLod(sim.step(facing(D))), want, `D ${D}`);
  }
});

test('finest: every region in view at its finest LoD', () => {
  const sim = createSim({manifest: one(), strategy: 'finest', maxConcurrent: 0});
  makeResident(sim, [0, 1, 2, 3, 4, 5]);
  assert.equal(drawnLod(sim.step(facing(1e6))), 5);
});

// 12 x 12 x 3 regions of 100 m seen from a corner above: all of them in view, at many distances.
const field = makeManifest({dims: [12, 12, 3], maxLod: 5, range: (ix) => [ix[0] + ix[2], ix[0] + ix[2] + 2]});
const overview = lookAt([-400, -400, 900], [600, 600, 100], {fov: 60, aspect: 1.5});

/** Regions in view are each drawn, or ruled out by the value filter: never a hole. */
function assertNoHole(out, label) {
  assert.equal(out.complete, true, `${label}: complete`);
  assert.equal(out.draw.length + out.counts.culledRange, out.counts.visibleRegions, `${label}: a region in view is not drawn`);
}

test('budget: the threshold rises until the targets fit, drawing coarser and never nothing', () => {
  const free = createSim({manifest: field, maxConcurrent: 64});
  const outFree = free.settle(overview);
  assertNoHole(outFree, 'unlimited');
  assert.equal(outFree.counts.budgetLimited, false);
  assert.equal(outFree.counts.threshold, 1.5);
  const freeBytes = free.cache.gpuBytes;
  for (const share of [0.5, 0.1, 0.02]) {
    const budgets = {gpuBytes: Math.floor(freeBytes * share), cpuBytes: Infinity};
    const sim = createSim({manifest: field, budgets, maxConcurrent: 64});
    const out = sim.settle(overview);
    assertNoHole(out, `budget ${share}`);
    assert.equal(out.counts.budgetLimited, true);
    assert.ok(out.counts.threshold > 1.5);
    assert.ok(sim.cache.gpuCommitted() <= budgets.gpuBytes);
    // One threshold for the whole view: a region larger on screen never gets a coarser LoD.
    const S = sim.regions._scratch;
    const drawn = out.draw.map((d) => ({x: S.x0[d.regionIndex], lod: d.lod}));
    for (const a of drawn)
      for (const b of drawn) if (a.x > b.x) assert.ok(a.lod >= b.lod, `LoD ${a.lod} at x ${a.x} < ${b.lod} at ${b.x}`);
    // The targets use at most 80 % of the budget, and most of it.
    assert.ok(sim.cache.gpuBytes <= 0.8 * budgets.gpuBytes);
  }
  // A CPU budget binds too: vector tiles keep their components on the CPU.
  const vec = makeManifest({dims: [12, 12, 3], maxLod: 5, kinds: ['vector']});
  const v = createSim({manifest: vec, budgets: {gpuBytes: Infinity, cpuBytes: 2e6}, maxConcurrent: 64});
  v.policy.kind = 'vector';
  const out = v.settle(overview);
  assertNoHole(out, 'cpu budget');
  assert.ok(v.cache.cpuCommitted() <= 2e6);
});

test('budget below LoD 0 everywhere: the regions largest on screen are drawn, then nothing', () => {
  const lod0 = costTable(field)[0][0].gpu;
  const budgets = {gpuBytes: lod0 * 100, cpuBytes: Infinity};  // 80 of 432 regions at LoD 0
  const sim = createSim({manifest: field, budgets, maxConcurrent: 64});
  const out = sim.settle(overview);
  assert.equal(out.complete, true);
  assert.ok(out.draw.length >= 70 && out.draw.length <= 80, `${out.draw.length} drawn`);
  assert.ok(out.draw.every((d) => d.lod === 0));
  const S = sim.regions._scratch;
  const cut = Math.min(...out.draw.map((d) => S.x0[d.regionIndex]));
  const drawn = new Set(out.draw.map((d) => d.regionIndex));
  for (let k = 0; k < S.visible.length && k < out.counts.visibleRegions; ++k) {
    const i = S.visible[k];
    if (!drawn.has(i)) assert.ok(S.x0[i] <= cut, 'a region larger on screen than a drawn one is missing');
  }
});

test('no hole on a random camera path, at every settled pose, under a tight budget', () => {
  const budgets = {gpuBytes: 3e6, cpuBytes: 3e6};
  const sim = createSim({manifest: field, budgets, maxConcurrent: 16, minLatency: 1, maxLatency: 6, seed: 4});
  let x = 0;
  for (let k = 0; k < 25; ++k) {
    x = (x * 7 + 3) % 11;
    const pos = [100 * x, -300 + 40 * k, 150 + 30 * (k % 5)];
    const cam = lookAt(pos, [600, 600, 100 + 20 * (k % 3)], {fov: 40 + 5 * (k % 6), aspect: 1.3});
    const out = sim.settle(cam, k % 2 ? {kind: 'iso', value: 6.5} : null);
    assertNoHole(out, `pose ${k}`);
    assert.ok(sim.cache.gpuCommitted() <= budgets.gpuBytes);
  }
});

test('hysteresis: a camera wobbling around a threshold keeps the LoD; once still, the exact one', () => {
  // LoD 3 voxel = 1.5 px at D = 100 * 519.6 / (1.5 * 8) = 4330 m.
  const Dstar = (100 * PX_PER_UNIT) / (1.5 * 8);
  const moving = createSim({manifest: one(), maxConcurrent: 0, settled: false});
  const still = createSim({manifest: one(), maxConcurrent: 0, settled: true});
  for (const s of [moving, still]) makeResident(s, [0, 1, 2, 3, 4, 5]);
  const seenMoving = new Set();
  const seenStill = new Set();
  for (let k = 0; k < 20; ++k) {
    const D = Dstar * (k % 2 ? 1.04 : 0.96);
    seenMoving.add(drawnLod(moving.step(facing(D))));
    seenStill.add(drawnLod(still.step(facing(D))));
  }
  assert.equal(seenMoving.size, 1, `moving: LoDs ${[...seenMoving]}`);
  assert.deepEqual([...seenStill].sort(), [3, 4]);
  // Moving on past the band changes it.
  const far = drawnLod(moving.step(facing(Dstar * 2 ** (HYSTERESIS + 0.1))));
  assert.equal(far, 3);
  const near = drawnLod(moving.step(facing(Dstar * 2 ** (-1 - HYSTERESIS - 0.1))));
  assert.equal(near, 5);
});

test('lod-choice: targets, the hysteresis band and the fit', () => {
  assert.equal(targetFor(2.2, false, 5), 3);
  assert.equal(targetFor(2.2, true, 5), 2);
  assert.equal(targetFor(-3, false, 5), 0);
  assert.equal(targetFor(9, false, 5), 5);
  assert.equal(withHysteresis(3, 3.1, false, 5), 3, 'just past 3: keeps 3');
  assert.equal(withHysteresis(3, 3.5, false, 5), 4);
  assert.equal(withHysteresis(-1, 3.1, false, 5), 4, 'no previous LoD: the exact one');
  // The fit: 4 regions at x0 = 10, 9, 8, 7 with costs 8^l; budget for LoDs [3, 2, 1, 0] = 585.
  const x0 = Float64Array.from([10, 9, 8, 7]);
  const cost = [1, 8, 64, 512, 4096, 32768];
  const all = Uint16Array.from([63, 63, 63, 63]);
  const caps = Int8Array.from([5, 5, 5, 5]);
  const fit = fitThreshold(x0, all, caps, 4, cost, 585, 0, false, 5);
  assert.equal(fit.fits, true);
  const lods = [...x0].map((x) => targetFor(x - fit.s, false, 5));
  assert.deepEqual(lods, [3, 2, 1, 0]);
  assert.ok(lods.reduce((a, l) => a + cost[l], 0) <= 585);
  // A filter that rules a region out makes it free.
  const fit2 = fitThreshold(x0, Uint16Array.from([0, 63, 63, 63]), caps, 4, cost, 585, 0, false, 5);
  assert.ok(fit2.s < fit.s);
  assert.equal(fitThreshold(x0, all, caps, 4, cost, 3, 0, false, 5).fits, false);
});

test('sse stops at the finest LoD that holds information; finest does not', () => {
  // Measured voxels per LoD 1, 8, 64, 64, 64, 64: LoDs 3-5 repeat LoD 2 (cells of LoD 2 size).
  const m = one();
  const measured = [1, 8, 64, 64, 64, 64];
  m.regions[0].tiles._flags.inferred = measured.map((n, l) => 8 ** l - n);
  for (const [strategy, want] of [['sse', 2], ['finest', 5]]) {
    const sim = createSim({manifest: m, strategy, maxConcurrent: 0});
    assert.equal(sim.regions.infoMax[0], 2);
    makeResident(sim, [0, 1, 2, 3, 4, 5]);
    assert.equal(drawnLod(sim.step(facing(20))), want, strategy);
  }
  // Where every LoD adds measured voxels, nothing changes.
  const full = createSim({manifest: one(), maxConcurrent: 0});
  assert.equal(full.regions.infoMax[0], 5);
});

test('fastLog2 stays within 6e-6 of Math.log2', async () => {
  const {fastLog2} = await import('../../src/core/lod-choice.js');
  let worst = 0;
  for (let k = -2000; k <= 2000; ++k) {
    for (const f of [1, 1.0001, 1.25, Math.SQRT2, 1.5, 1.9999]) {
      const v = f * 2 ** (k / 10);
      worst = Math.max(worst, Math.abs(fastLog2(v) - Math.log2(v)));
    }
  }
  assert.ok(worst < 6e-6, `worst ${worst}`);
  assert.equal(fastLog2(8), 3);
  assert.equal(fastLog2(0), -Infinity);
  assert.equal(fastLog2(Infinity), Infinity);
  assert.equal(fastLog2(1e-310), Math.log2(1e-310));
});

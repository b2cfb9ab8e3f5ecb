// The thesis' LoD rules (3.4.2, Tables 4.4/4.5: the 'thesis' strategy) on a single region, one
// rule at a time, with the frustum and value culling every strategy has.
// Region: a 100 m cube centred at (50, 50, 50): size s = 50 (half the mean dimension), ext = 100.
// Camera on the -y side looking at the centre, vertical fov 60 degrees, so the region's share of
// the screen height is 100 / (2 d tan 30deg) = 86.60 / d (as a fraction).
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {THESIS_SCALAR, THESIS_VECTOR} from '../../src/core/policy.js';

import {makeManifest} from './fixtures.mjs';
import {createSim, lookAt} from './sim-harness.mjs';

const C = [50, 50, 50];
const at = (d, {away = false} = {}) => lookAt([50, 50 - d, 50], away ? [50, -1e6, 50] : C);
const one = (kinds = ['scalar']) => makeManifest({dims: [1, 1, 1], kinds});
const lodsOf = (sim, ids) => ids.map((id) => sim.keys.lod(id)).sort((a, b) => a - b);

/** Puts tiles of the region straight onto the "GPU" through the real cache transitions. */
function makeResident(sim, lods, q = 0) {
  for (const l of lods) {
    const id = sim.keys.id(0, q, l);
    sim.cache.queue(id, {cpu: 8, gpu: 8});
    sim.cache.decoded(id, {texels: new Uint16Array(4)});
    sim.cache.uploaded(id, {uid: id + 1, bytes: 8});
  }
}

test('tables 4.4 and 4.5 are the thesis values', () => {
  assert.deepEqual(
      THESIS_SCALAR.map((r) => [r.load, r.swap, r.unload]),
      [[12, 10, 16], [10, 20, 14], [8, 30, 12], [6, 40, 10], [3, 50, 9], [2, 70, 8]]);
  assert.deepEqual(
      THESIS_VECTOR.map((r) => [r.load, r.render, r.unload]),
      [[4.5, 3.5, 11], [4, 2.8, 10], [3.5, 2.3, 9], [3, 2, 8], [2.5, 1.7, 7], [2, 1.5, 6]]);
});

test('thesis load rule: the target is the finest LoD with d < load * size, fetched only in view', () => {
  // load distances with s = 50: 600, 500, 400, 300, 150, 100; the share thresholds are lowered to
  // 1% so that the load rule alone decides. The placeholder is 3 LoDs coarser than the target.
  const policy = {
    strategy: 'thesis',
    kind: 'scalar',
    prefetchMargin: 0.2,
    pixelError: 1.5,
    barbSpacing: 16,
    lods: THESIS_SCALAR.map((r) => ({...r, swap: 1})),
  };
  const cases = [[610, []], [590, [0]], [499, [0, 1]], [399, [0, 2]], [299, [0, 3]], [149, [1, 4]], [99, [2, 5]]];
  for (const [d, want] of cases) {
    const sim = createSim({manifest: one(), policy, maxConcurrent: 100});
    assert.deepEqual(lodsOf(sim, sim.step(at(d)).fetch.map((f) => f.id)), want, `d=${d}`);
    const away = createSim({manifest: one(), policy, maxConcurrent: 100});
    assert.deepEqual(away.step(at(d, {away: true})).fetch, [], `d=${d}, looking away`);
  }
});

test('scalar swap rule: the drawn LoD is the finest whose screen-height share >= swap %', () => {
  // share thresholds: LoD0 10% at d <= 866.0, 20% 433.0, 30% 288.7, 40% 216.5, 50% 173.2, 70% 123.7
  const cases =
      [[900, null], [860, 0], [440, 0], [430, 1], [290, 1], [285, 2], [215, 3], [170, 4], [125, 4], [120, 5], [5, 5]];
  for (const [d, lod] of cases) {
    // Unload ratios raised so that only the swap rule decides (the thesis' own unload distances
    // would evict LoD 0 before its share drops under 10%).
    const policy = {
      strategy: 'thesis',
      kind: 'scalar',
      prefetchMargin: 0.2,
      pixelError: 1.5,
      barbSpacing: 16,
      lods: THESIS_SCALAR.map((r) => ({...r, unload: 100}))
    };
    const sim = createSim({manifest: one(), policy, maxConcurrent: 0});
    makeResident(sim, [0, 1, 2, 3, 4, 5]);
    const out = sim.step(at(d));
    const drawn = out.draw.map((x) => x.lod);
    assert.deepEqual(drawn, lod === null ? [] : [lod], `d=${d}`);
  }
});

test('vector render rule: finest LoD with d < render * size', () => {
  // render distances with s = 50: 175, 140, 115, 100, 85, 75
  const cases = [[180, null], [170, 0], [139, 1], [114, 2], [99, 3], [84, 4], [74, 5]];
  for (const [d, lod] of cases) {
    const policy = {
      strategy: 'thesis',
      kind: 'vector',
      prefetchMargin: 0.2,
      pixelError: 1.5,
      barbSpacing: 16,
      lods: THESIS_VECTOR.map((r) => ({...r, unload: 100}))
    };
    const sim = createSim({manifest: one(['vector']), policy, maxConcurrent: 0});
    makeResident(sim, [0, 1, 2, 3, 4, 5]);
    const out = sim.step(at(d));
    assert.deepEqual(out.draw.map((x) => x.lod), lod === null ? [] : [lod], `d=${d}`);
  }
  // and the vector load rule: 225, 200, 175, 150, 125, 100: at 160 LoD 2 is loadable, but only
  // LoD 0 is drawable (render 175 > 160 > 140), so the target is min(0, 2) = 0; at 120 it is
  // min(2, 4) = 2, with a LoD 0 placeholder
  const sim = createSim({manifest: one(['vector']), strategy: 'thesis', maxConcurrent: 100});
  assert.deepEqual(lodsOf(sim, sim.step(at(160)).fetch.map((f) => f.id)), [0]);
  const near = createSim({manifest: one(['vector']), strategy: 'thesis', maxConcurrent: 100});
  assert.deepEqual(lodsOf(near, near.step(at(112)).fetch.map((f) => f.id)), [0, 2]);
});

test('unload rule with hysteresis: kept between load and unload distance, evicted beyond', () => {
  // LoD 2: load 400, unload 600; swap at 1% so that LoD 2 is drawable at all these distances
  const policy = {
    strategy: 'thesis',
    kind: 'scalar',
    prefetchMargin: 0.2,
    pixelError: 1.5,
    barbSpacing: 16,
    lods: THESIS_SCALAR.map((r) => ({...r, swap: 1})),
  };
  const sim = createSim({manifest: one(), policy, maxConcurrent: 100});
  makeResident(sim, [2]);
  const id = sim.keys.id(0, 0, 2);
  let out = sim.step(at(500));
  assert.ok(!out.evict.includes(id), 'kept at 500 (past load, before unload)');
  assert.ok(!out.fetch.some((f) => f.id === id));
  out = sim.step(at(599));
  assert.ok(!out.evict.includes(id));
  out = sim.step(at(601));
  assert.ok(out.evict.includes(id), 'evicted past 600');
  // Coming back: not reloaded until inside the load distance again.
  sim.cache.evict(id);
  out = sim.step(at(450));
  assert.ok(!out.fetch.some((f) => f.id === id));
  out = sim.step(at(399));
  assert.ok(out.fetch.some((f) => f.id === id));
});

test(
    'thesis strategy fetches the target LoD tf = min(finest drawable, finest loadable) and a placeholder 3 LoDs coarser',
    () => {
      const cases = [
        [550, [0]], [450, [0]], [420, [0, 1]], [350, [0, 1]], [250, [0, 2]], [160, [0, 3]], [140, [1, 4]], [90, [2, 5]]
      ];
      for (const [d, want] of cases) {
        const sim = createSim({manifest: one(), strategy: 'thesis', maxConcurrent: 100});
        assert.deepEqual(lodsOf(sim, sim.step(at(d)).fetch.map((f) => f.id)), want, `d=${d}`);
      }
      // With a coarser tile already cached there is no placeholder.
      const sim = createSim({manifest: one(), strategy: 'thesis', maxConcurrent: 100});
      makeResident(sim, [1]);
      assert.deepEqual(lodsOf(sim, sim.step(at(160)).fetch.map((f) => f.id)), [3]);
    });

test('no hole during refinement: the coarser resident LoD is drawn while the finer one loads', () => {
  const sim = createSim({manifest: one(), strategy: 'thesis', maxConcurrent: 100, minLatency: 3, maxLatency: 3});
  makeResident(sim, [0]);
  let out = sim.step(at(160));  // wants LoD 3
  assert.deepEqual(out.fetch.map((f) => sim.keys.lod(f.id)), [3]);
  assert.deepEqual(out.draw.map((x) => x.lod), [0]);
  assert.equal(out.complete, false);
  out = sim.step(at(160));
  assert.deepEqual(out.draw.map((x) => x.lod), [0], 'still the coarse tile while LoD 3 is in flight');
  out = sim.settle(at(160));
  assert.deepEqual(out.draw.map((x) => x.lod), [3]);
  assert.equal(out.complete, true);
});

test('zooming out: a finer resident LoD is drawn while the coarser target loads', () => {
  const sim = createSim({manifest: one(), strategy: 'thesis', maxConcurrent: 100});
  makeResident(sim, [4]);
  const out = sim.step(at(300));  // td = 1; LoD 4 is kept until 450
  assert.deepEqual(out.draw.map((x) => x.lod), [4]);
  assert.deepEqual(lodsOf(sim, out.fetch.map((f) => f.id)), [1], 'no placeholder: LoD 4 is shown meanwhile');
});

test('a resident tile past its unload distance is evicted and not drawn', () => {
  const sim = createSim({manifest: one(), strategy: 'thesis', maxConcurrent: 0});
  makeResident(sim, [0]);
  const out = sim.step(at(820));  // drawable (share 10.6% >= 10%) but past unload (800)
  assert.deepEqual(out.draw, []);
  assert.deepEqual(out.evict, [sim.keys.id(0, 0, 0)]);
});

test('overview (thesis strategy, off by default): LoD 0 of regions in view far beyond the thesis distances', () => {
  const far = 2000;  // past LoD 0's load (600) and unload (800), share 4.3% < 10%
  const off = createSim({manifest: one(), strategy: 'thesis', maxConcurrent: 100});
  assert.deepEqual(off.step(at(far)).fetch, []);
  const sim = createSim({manifest: one(), strategy: 'thesis', maxConcurrent: 100});
  sim.policy.overview = 50;  // 2500 m
  assert.deepEqual(lodsOf(sim, sim.step(at(far)).fetch.map((f) => f.id)), [0]);
  const out = sim.settle(at(far));
  assert.deepEqual(out.draw.map((d) => d.lod), [0]);
  assert.deepEqual(sim.step(at(2900)).evict, [], 'kept up to 1.2 x the overview distance');
  assert.deepEqual(sim.step(at(3100)).evict, [sim.keys.id(0, 0, 0)]);
  assert.deepEqual(sim.step(at(far, {away: true})).fetch, [], 'only regions in view');
});

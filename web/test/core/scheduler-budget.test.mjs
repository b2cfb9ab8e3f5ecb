// Hard memory budgets over random camera paths, budget changes, refusals, failures and the
// completion flag that ready() waits for.
import assert from 'node:assert/strict';
import {test} from 'node:test';


import {makeManifest} from './fixtures.mjs';
import {costTable, createSim, lookAt, rng} from './sim-harness.mjs';

const manifest = makeManifest({dims: [10, 10, 3], maxLod: 5, range: (ix) => [ix[0] + ix[2], ix[0] + ix[2] + 2]});
const MB = 1 << 20;

function randomPath(seed, n) {
  const r = rng(seed);
  const poses = [];
  let pos = [500, 500, 150];
  for (let k = 0; k < n; ++k) {
    // Mostly small moves, sometimes a jump; random look direction, sometimes straight down.
    const jump = r() < 0.1;
    pos = jump ? [r() * 1000, r() * 1000, r() * 300] :
                 [pos[0] + (r() - 0.5) * 60, pos[1] + (r() - 0.5) * 60, pos[2] + (r() - 0.5) * 20];
    pos = pos.map((v, a) => Math.min(a === 2 ? 300 : 1000, Math.max(0, v)));  // stay in the domain
    const target = r() < 0.1 ? [pos[0] + 1, pos[1], pos[2] - 100] :
                               [pos[0] + (r() - 0.5) * 200, pos[1] + (r() - 0.5) * 200, pos[2] + (r() - 0.5) * 40];
    poses.push(lookAt(pos, target, {fov: 30 + r() * 60, aspect: 0.5 + r() * 1.5}));
  }
  return poses;
}

for (const strategy of ['sse', 'finest', 'thesis']) {
  test(`${strategy}: GPU and CPU budgets are never exceeded on random camera paths`, () => {
    let refusedAll = 0;
    for (const seed of [1, 2, 3, 4]) {
      // Small budgets (an LoD 5 tile is 157 kB) so that they bind often.
      const budgets = {gpuBytes: 400000 + seed * 10000, cpuBytes: 350000};
      const sim = createSim(
          {manifest, strategy, budgets, maxConcurrent: 30, seed, minLatency: 1, maxLatency: 5, failRate: 0.05});
      const filter = seed % 2 ? {kind: 'iso', value: 5} : null;
      let refused = 0;
      for (const cam of randomPath(seed, 150)) {
        const out = sim.step(cam, filter);
        refused += out.counts.refused;
        assert.ok(
            sim.cache.gpuCommitted() <= budgets.gpuBytes, `gpu ${sim.cache.gpuCommitted()} > ${budgets.gpuBytes}`);
        assert.ok(
            sim.cache.cpuCommitted() <= budgets.cpuBytes, `cpu ${sim.cache.cpuCommitted()} > ${budgets.cpuBytes}`);
        assert.ok(sim.cache.gpuBytes <= budgets.gpuBytes);
        // Every drawn tile is on the GPU and drawn once per region.
        const seen = new Set();
        for (const d of out.draw) {
          assert.equal(sim.cache.state(sim.keys.id(d.regionIndex, 0, d.lod)), 'gpu');
          assert.ok(!seen.has(d.regionIndex));
          seen.add(d.regionIndex);
        }
      }
      assert.ok(sim.requests > 500, `seed ${seed}: only ${sim.requests} requests`);
      assert.ok(sim.peakGpu <= budgets.gpuBytes);
      assert.ok(sim.peakGpu > 0.7 * budgets.gpuBytes, 'the budget was under pressure');
      refusedAll += refused;
    }
    assert.ok(refusedAll > 0, 'some fetches had to be refused');
  });
}

test('a lowered budget is restored within one frame, evicting what is not drawn first', () => {
  const sim =
      createSim({manifest, strategy: 'sse', budgets: {gpuBytes: 64 * MB, cpuBytes: 64 * MB}, maxConcurrent: 50});
  const cam = lookAt([500, -50, 150], [500, 500, 150]);
  const near = lookAt([500, 400, 150], [500, 500, 150]);
  sim.settle(near);
  sim.settle(cam);
  const used = sim.cache.gpuBytes;
  assert.ok(used > 0);
  const drawnBytes =
      sim.last.draw.reduce((a, d) => a + sim.cache.get(sim.keys.id(d.regionIndex, 0, d.lod)).gpuBytes, 0);
  assert.ok(used > drawnBytes, 'some cached tiles are not drawn');
  // Budget between what is drawn and what is cached: only undrawn tiles go.
  const drawnBefore = sim.last.draw.length;
  sim.budgets = {gpuBytes: Math.floor((drawnBytes + used) / 2), cpuBytes: 64 * MB};
  let out = sim.step(cam);
  assert.ok(sim.cache.gpuCommitted() <= sim.budgets.gpuBytes);
  assert.equal(out.draw.length, drawnBefore);
  // Budget below what is drawn: drawn tiles are dropped too, and the budget holds.
  sim.budgets = {gpuBytes: Math.floor(drawnBytes / 3), cpuBytes: 64 * MB};
  out = sim.step(cam);
  assert.ok(sim.cache.gpuCommitted() <= sim.budgets.gpuBytes);
  for (const d of out.draw) assert.equal(sim.cache.state(sim.keys.id(d.regionIndex, 0, d.lod)), 'gpu');
});

test('thesis: a tile that can never fit is refused, and the view still completes', () => {
  const lod5 = costTable(manifest)[0][5].gpu;
  const sim =
      createSim({manifest, strategy: 'thesis', budgets: {gpuBytes: lod5 - 1, cpuBytes: 64 * MB}, maxConcurrent: 10});
  const cam = lookAt([550, 420, 150], [550, 550, 150]);  // LoD 5 wanted for the region ahead
  const out = sim.settle(cam);
  assert.equal(out.complete, true);
  assert.ok(out.counts.refused > 0);
  assert.ok(out.draw.length > 0, 'coarser tiles drawn instead');
  assert.ok(sim.cache.gpuCommitted() <= lod5 - 1);
});

test('failed tiles are retried after a back-off and the view completes', () => {
  const sim = createSim({manifest, strategy: 'sse', maxConcurrent: 8, failRate: 0.3, seed: 9});
  const cam = lookAt([500, 100, 150], [500, 500, 150]);
  let out;
  let sawBlocked = false;
  for (let k = 0; k < 400; ++k) {
    out = sim.step(cam);
    if (sim.cache.failedEntries().length > 0) sawBlocked = true;
    if (out.complete && sim.inFlight() === 0 && sim.cache.failedEntries().length === 0) break;
  }
  assert.ok(sawBlocked);
  assert.ok(sim.cache.counters.failed > 0);
  assert.equal(out.complete, true);
  assert.equal(sim.cache.failedEntries().length, 0);
});

test('complete is false while visible tiles are missing and true once all are drawn at their target', () => {
  const sim = createSim({manifest, strategy: 'sse', maxConcurrent: 4, minLatency: 2, maxLatency: 2});
  const cam = lookAt([500, 100, 150], [500, 500, 150]);
  const first = sim.step(cam);
  assert.equal(first.complete, false);
  const out = sim.settle(cam);
  assert.equal(out.complete, true);
  assert.ok(out.draw.length > 0);
  assert.equal(out.counts.visibleWaiting, 0);
});

test('the draw list never loses a region while the camera approaches (no hole during refinement)', () => {
  const sim = createSim({manifest, strategy: 'sse', maxConcurrent: 3, minLatency: 1, maxLatency: 8, seed: 5});
  const target = [550, 550, 150];
  let prev = new Map();
  for (let k = 0; k <= 120; ++k) {
    const y = -400 + k * 7;  // from 950 m away to 110 m away, looking straight at the target
    const out = sim.step(lookAt([550, y, 150], target, {fov: 50, aspect: 1.3}));
    const now = new Map(out.draw.map((d) => [d.regionIndex, d.lod]));
    for (const [ri, lod] of prev) {
      // A region may only stop being drawn when it left the view or passed its unload distance
      // (the camera moves forward: regions beside and behind it drop out of the view).
      if (now.has(ri)) continue;
      const r = sim.regions;
      const ahead = r.cy[ri] - y > r.size[ri] * 4;
      const centred = Math.abs(r.cx[ri] - 550) < 60 && Math.abs(r.cz[ri] - 150) < 60;
      assert.ok(!(ahead && centred), `frame ${k}: region ${r.ids[ri]} (lod ${lod}) vanished`);
    }
    prev = now;
  }
});

test('thesis: visiting only the grid cells near the camera gives the same answer as scanning every region', () => {
  const m = makeManifest({dims: [12, 10, 3], maxLod: 4, skip: (id) => id % 7 === 3});
  for (const strategy of ['thesis']) {
    const a =
        createSim({manifest: m, strategy, budgets: {gpuBytes: 300000, cpuBytes: 200000}, maxConcurrent: 10, seed: 3});
    const b =
        createSim({manifest: m, strategy, budgets: {gpuBytes: 300000, cpuBytes: 200000}, maxConcurrent: 10, seed: 3});
    assert.ok(a.regions.grid);
    b.regions.grid = null;  // full scan
    a.policy.overview = 30;
    b.policy.overview = a.policy.overview;
    for (const cam of randomPath(11, 120)) {
      const oa = a.step(cam, {kind: 'iso', value: 6});
      const ob = b.step(cam, {kind: 'iso', value: 6});
      for (const f of ['fetch', 'draw', 'evict', 'cancel', 'complete']) assert.deepEqual(oa[f], ob[f], f);
    }
  }
});

test('a tight budget settles instead of thrashing (wanted tiles are not evicted for other fetches)', () => {
  for (const strategy of ['sse', 'finest', 'thesis']) {
    const sim = createSim({manifest, strategy, budgets: {gpuBytes: 200000, cpuBytes: 200000}, maxConcurrent: 8});
    const cam = lookAt([520, 480, 150], [600, 600, 120]);
    const out = sim.settle(cam, null, 300);
    assert.equal(out.complete, true, `${strategy}: settles`);
    const evicted = sim.cache.counters.evicted;
    const requests = sim.requests;
    for (let k = 0; k < 20; ++k) sim.step(cam);
    assert.equal(sim.requests, requests, `${strategy}: no more requests once settled`);
    assert.equal(sim.cache.counters.evicted, evicted, `${strategy}: no more evictions`);
    assert.ok(sim.cache.gpuCommitted() <= 200000);
  }
});

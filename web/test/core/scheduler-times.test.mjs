// A time series in the scheduler: tiles are keyed by time; while playing, the next time's tiles at
// the targets of the regions in view are fetched after the view's own, so the step to it needs no
// request; a budget for one time is shared by the two.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {WANT_AHEAD, WANT_VISIBLE} from '../../src/core/budget.js';

import {makeManifest} from './fixtures.mjs';
import {createSim, lookAt} from './sim-harness.mjs';

const manifest = makeManifest({dims: [4, 4, 1], maxLod: 3});
const cam = lookAt([200, -300, 200], [200, 200, 50]);
const times = ['0.1', '0.2', '0.3'];

test('the next time is fetched after the view, and stepping to it needs no request', () => {
  const sim = createSim({manifest, times, maxConcurrent: 100});
  let out = sim.settle(cam);
  const drawn = out.draw.map((d) => [d.regionIndex, d.lod]);
  assert.ok(drawn.length > 0);
  assert.ok(out.draw.every((d) => sim.keys.time(d.id) === 0));
  // Playing: the next time's tiles of the drawn targets, nothing else.
  sim.ahead = 1;
  out = sim.step(cam);
  assert.ok(out.counts.aheadMissing > 0);
  const ahead = out.fetch.filter((f) => sim.keys.time(f.id) === 1);
  assert.equal(ahead.length, out.fetch.length, 'only the next time is wanted');
  assert.ok(ahead.every((f) => f.cls === WANT_AHEAD));
  assert.deepEqual(
      ahead.map((f) => [sim.keys.regionIndex(f.id), sim.keys.lod(f.id)]).sort((a, b) => a[0] - b[0]),
      [...drawn].sort((a, b) => a[0] - b[0]));
  out = sim.settle(cam);
  assert.equal(out.counts.aheadMissing, 0);
  // Step: the view at time 1 is complete at once; time 2 comes next.
  sim.time = 1;
  sim.ahead = 2;
  const requests = sim.requests;
  out = sim.step(cam);
  assert.deepEqual(out.draw.map((d) => [d.regionIndex, d.lod]), drawn);
  assert.ok(out.draw.every((d) => sim.keys.time(d.id) === 1));
  assert.equal(out.complete, true);
  assert.ok(out.fetch.every((f) => sim.keys.time(f.id) === 2));
  assert.equal(sim.requests - requests, out.fetch.length);
});

test('the view\'s own tiles come before the next time\'s', () => {
  const sim = createSim({manifest, times, maxConcurrent: 3, minLatency: 2, maxLatency: 2});
  sim.ahead = 1;
  const first = sim.step(cam);
  assert.ok(first.fetch.every((f) => f.cls === WANT_VISIBLE && sim.keys.time(f.id) === 0));
  let sawAhead = false;
  for (let k = 0; k < 200 && !sawAhead; ++k) {
    const out = sim.step(cam);
    if (out.fetch.some((f) => sim.keys.time(f.id) === 1)) {
      sawAhead = true;
      assert.equal(out.counts.pendingVisible + out.counts.visibleWaiting, out.fetch.filter((f) => f.cls === WANT_VISIBLE).length,
                   'no next-time request while the view still waits for its own');
    }
  }
  assert.ok(sawAhead);
});

test('playing shares the budget between the two times: both fit, drawn coarser', () => {
  const still = createSim({manifest, times, maxConcurrent: 100});
  still.settle(cam);
  const oneTime = still.cache.gpuBytes;
  const budgets = {gpuBytes: Math.floor(oneTime * 1.3), cpuBytes: Infinity};
  const sim = createSim({manifest, times, budgets, maxConcurrent: 100});
  let out = sim.settle(cam);
  assert.equal(out.counts.budgetLimited, false);
  sim.ahead = 1;
  out = sim.settle(cam);
  assert.equal(out.counts.budgetLimited, true);
  assert.equal(out.counts.aheadMissing, 0, 'the next time fits too');
  assert.ok(sim.cache.gpuCommitted() <= budgets.gpuBytes);
  assert.equal(out.draw.length + out.counts.culledRange, out.counts.visibleRegions, 'no hole');
});

// The tile cache's state machine, byte accounting and failure back-off.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {defaultLods, defaultPolicy, validatePolicy} from '../../src/core/policy.js';
import {prepareRegions} from '../../src/core/regions.js';
import {TileCache} from '../../src/core/tile-cache.js';
import {decodedBytes, KeySpace, tileEdge} from '../../src/core/tile-key.js';

import {makeManifest} from './fixtures.mjs';

const setup = () => {
  const m = makeManifest({dims: [2, 2, 1], maxLod: 3});
  const keys = new KeySpace(prepareRegions(m));
  return {keys, cache: new TileCache(keys, {retryBaseMs: 100, retryMaxMs: 350})};
};

test('keys with times: numbers, slots and {region, quantity, lod, time} round-trip', () => {
  const m = makeManifest({dims: [3, 2, 2], maxLod: 4});
  const R = prepareRegions(m);
  const keys = new KeySpace(R, ['0.1', '0.2', '0.3']);
  const seen = new Set();
  for (let t = 0; t < 3; ++t) {
    for (let i = 0; i < R.n; ++i) {
      for (let q = 0; q < keys.Q; ++q) {
        for (let l = 0; l <= 4; ++l) {
          const id = keys.id(i, q, l, t);
          assert.ok(!seen.has(id));
          seen.add(id);
          assert.deepEqual([keys.regionIndex(id), keys.quantity(id), keys.lod(id), keys.time(id)], [i, q, l, t]);
          assert.equal(keys.slot(id), keys.slotOf(q, t));
          assert.equal(keys.fromKey(keys.toKey(id)), id);
        }
      }
    }
  }
  assert.equal(keys.toKey(keys.id(1, 0, 2, 2)).time, '0.3');
  assert.equal(keys.fromKey({region: R.ids[0], quantity: 'p', lod: 0, time: '9'}), undefined);
  // Past 2^31: a million regions, a thousand times.
  const big = new KeySpace({...R, n: 1e6}, Array.from({length: 1000}, (_, k) => String(k)));
  const id = big.id(999999, 1, 3, 999);
  assert.ok(id > 2 ** 31);
  assert.deepEqual([big.regionIndex(id), big.quantity(id), big.lod(id), big.time(id)], [999999, 1, 3, 999]);
});

test('keys round-trip between numbers and {region, quantity, lod}', () => {
  const {keys} = setup();
  const id = keys.id(3, 1, 2);
  assert.deepEqual(keys.toKey(id), {region: 3, quantity: '_flags', lod: 2, time: '0'});
  assert.equal(keys.fromKey({region: 3, quantity: '_flags', lod: 2}), id);
  assert.equal(keys.fromKey({region: 9, quantity: 'p', lod: 0}), undefined);
  assert.equal(keys.label(keys.id(1, 0, 3)), '1/p/3');
  assert.equal(tileEdge(5, 1), 34);
  assert.equal(decodedBytes(5, 1, {kind: 'vector', components: 3}), 34 ** 3 * 12);
  assert.equal(decodedBytes(2, 0, {kind: 'flags', components: 1}), 64);
});

test('queued -> fetching -> decoded -> gpu -> evicted, with bytes and masks', () => {
  const {keys, cache} = setup();
  const id = keys.id(2, 0, 3);
  assert.equal(cache.state(id), 'evicted');
  cache.queue(id, {cpu: 1000, gpu: 500, kept: 100}, 1);
  assert.equal(cache.state(id), 'queued');
  assert.equal(cache.cpuCommitted(), 1000);
  assert.equal(cache.gpuCommitted(), 500);
  assert.equal(cache.inFlight, 1);
  assert.equal(cache.pending[0][2], 1 << 3);
  cache.start(id);
  assert.equal(cache.state(id), 'fetching');
  // A vector tile: its texels and the components it keeps.
  cache.decoded(id, {texels: new Uint16Array(250), cpu: new Float32Array(25)}, 321);
  assert.equal(cache.state(id), 'decoded');
  assert.equal(cache.cpuBytes, 600);
  assert.equal(cache.cpuReserved, 0);
  assert.equal(cache.inFlight, 0);
  assert.equal(cache.waitingUpload, 1);
  assert.equal(cache.counters.bytesFetched, 321);
  const texture = {uid: 1, bytes: 500};
  cache.uploaded(id, texture, 5);
  assert.equal(cache.state(id), 'gpu');
  assert.equal(cache.get(id).texture, texture);
  assert.equal(cache.cpuBytes, 100, 'what the tile keeps stays counted');
  assert.equal(cache.waitingUpload, 0);
  assert.equal(cache.gpuBytes, 500);
  assert.equal(cache.gpuReserved, 0);
  assert.equal(cache.resident[0][2], 1 << 3);
  assert.equal(cache.pending[0][2], 0);
  assert.deepEqual(cache.summary().byState, {queued: 0, fetching: 0, decoded: 0, gpu: 1, failed: 0});
  assert.equal(cache.summary().byLod[3].gpu, 1);
  assert.deepEqual(cache.evict(id), {state: 'gpu', gpuBytes: 500, cpuBytes: 100, texture});
  assert.equal(cache.state(id), 'evicted');
  assert.equal(cache.gpuBytes, 0);
  assert.equal(cache.cpuBytes, 0);
  assert.equal(cache.resident[0][2], 0);
  assert.equal(cache.counters.evicted, 1);
  // A flags tile keeps its texels, counted once.
  const f = keys.id(2, 1, 1);
  const bytes = new Uint8Array(64);
  cache.queue(f, {cpu: 64, gpu: 64, kept: 64});
  cache.decoded(f, {texels: bytes, cpu: bytes});
  assert.equal(cache.cpuBytes, 64);
  cache.uploaded(f, {uid: 2, bytes: 64});
  assert.equal(cache.cpuBytes, 64);
});

test('cancelling in flight releases the reservations and counts a cancellation', () => {
  const {keys, cache} = setup();
  const a = keys.id(0, 0, 1);
  const b = keys.id(1, 0, 1);
  cache.queue(a, {cpu: 10, gpu: 10});
  cache.queue(b, {cpu: 20, gpu: 20});
  cache.start(b);
  cache.evict(a);
  cache.evict(b);
  assert.equal(cache.counters.cancelled, 2);
  assert.equal(cache.cpuCommitted() + cache.gpuCommitted() + cache.inFlight, 0);
  assert.equal(cache.evict(a), null, 'evicting twice is harmless');
});

test('illegal transitions throw', () => {
  const {keys, cache} = setup();
  const id = keys.id(0, 0, 0);
  assert.throws(() => cache.uploaded(id, {uid: 1, bytes: 1}), /cannot mark uploaded in state evicted/);
  cache.queue(id, {cpu: 1, gpu: 1});
  assert.throws(() => cache.queue(id, {cpu: 1, gpu: 1}), /cannot queue in state queued/);
  assert.throws(() => cache.uploaded(id, {uid: 1, bytes: 1}), /cannot mark uploaded in state queued/);
  cache.decoded(id, {texels: new Uint8Array(1)});
  cache.uploaded(id, {uid: 1, bytes: 1});
  assert.throws(() => cache.fail(id, 'x'), /cannot fail in state gpu/);
  assert.throws(() => cache.decoded(id, {texels: new Uint8Array(1)}), /cannot accept a decoded tile in state gpu/);
});

test('failures back off (doubling, capped), permanent ones stay', () => {
  const {keys, cache} = setup();
  const id = keys.id(0, 0, 2);
  const retryAt = [];
  let now = 0;
  for (let k = 0; k < 4; ++k) {
    cache.queue(id, {cpu: 5, gpu: 5}, now);
    cache.fail(id, 'HTTP 503', {now});
    assert.equal(cache.blocked[0][0], 1 << 2);
    assert.equal(cache.cpuCommitted(), 0);
    retryAt.push(cache.get(id).retryAt - now);
    cache.tick(now + 1);
    assert.equal(cache.state(id), 'failed', 'still cooling down');
    now = cache.get(id).retryAt;
    cache.tick(now);
    assert.equal(cache.state(id), 'evicted');
    assert.equal(cache.blocked[0][0], 0);
  }
  assert.deepEqual(retryAt, [100, 200, 350, 350]);
  // success resets the back-off
  cache.queue(id, {cpu: 5, gpu: 5}, now);
  cache.decoded(id, {texels: new Uint8Array(5)});
  cache.evict(id);
  cache.queue(id, {cpu: 5, gpu: 5}, now);
  cache.fail(id, 'HTTP 503', {now});
  assert.equal(cache.get(id).retryAt - now, 100);
  const p = keys.id(1, 0, 2);
  cache.queue(p, {cpu: 5, gpu: 5});
  cache.fail(p, 'HTTP 404', {permanent: true});
  assert.equal(cache.failedEntries().length, 2);
  cache.tick(1e12);
  assert.equal(cache.state(p), 'failed');
  assert.equal(cache.state(id), 'evicted');
  assert.deepEqual(cache.failedEntries().map((e) => e.id), [p]);
});

test('policy: thesis defaults, extension past LoD 5 and validation messages', () => {
  const lods = defaultLods('scalar', 7);
  assert.equal(lods.length, 8);
  assert.deepEqual(lods[6], {load: 1.5, unload: 6, swap: 80});
  assert.equal(validatePolicy(defaultPolicy('scalar', 7), 7), null);
  assert.equal(validatePolicy(defaultPolicy('vector', 9), 9), null);
  const bad = (f, kind = 'scalar') => {
    const p = defaultPolicy(kind, 5);
    f(p);
    return validatePolicy(p, 5);
  };
  assert.equal(
      bad((p) => {
        p.lods[2].unload = 7;
      }),
      'policy.lods[2].unload: must be >= load (8)');
  assert.equal(
      bad((p) => {
        p.lods[3].load = 9;
      }),
      'policy.lods[3].load: must be <= LoD 2\'s (8)');
  assert.equal(
      bad((p) => {
        p.lods[3].swap = 20;
      }),
      'policy.lods[3].swap: must be >= LoD 2\'s (30)');
  assert.equal(
      bad((p) => {
        p.lods[1].swap = 120;
      }),
      'policy.lods[1].swap: expected a percentage <= 100');
  assert.equal(bad((p) => {
                 p.lods[0].render = 5;
               }, 'vector'), 'policy.lods[0].render: must be <= load (4.5)');
  assert.equal(
      bad((p) => {
        p.lods[4].load = -1;
      }),
      'policy.lods[4].load: expected a positive number');
  assert.equal(
      bad((p) => {
        p.lods.pop();
      }),
      'policy.lods: expected 6 entries (max_lod+1)');
  assert.equal(
      bad((p) => {
        p.strategy = 'x';
      }),
      'policy.strategy: expected one of sse, finest, thesis');
  assert.equal(
      bad((p) => {
        p.pixelError = 0;
      }),
      'policy.pixelError: expected a positive number of pixels');
  assert.equal(
      bad((p) => {
        p.prefetchMargin = -1;
      }),
      'policy.prefetchMargin: expected a number in [0, 4]');
});

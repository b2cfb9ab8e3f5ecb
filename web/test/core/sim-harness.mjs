// A deterministic, frame-stepped stand-in for the network + worker + GPU around the real
// scheduler and the real TileCache: each admitted fetch completes after a (seeded) random number
// of frames, then is uploaded at once with the texture size the plan gives. Used by the scheduler
// tests (random camera paths, budgets, cancellation) and by bench/web.
import {texturePlan, tileCost} from '../../src/core/gpu-tile.js';
import {defaultPolicy} from '../../src/core/policy.js';
import {prepareRegions} from '../../src/core/regions.js';
import {schedule} from '../../src/core/scheduler.js';
import {TileCache} from '../../src/core/tile-cache.js';
import {KeySpace} from '../../src/core/tile-key.js';

/** Small seeded PRNG (mulberry32) so random paths are reproducible. */
export function rng(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

export function lookAt(position, target, {fov = 60, aspect = 1.5, up = [0, 0, 1], heightPx = 600} = {}) {
  return {
    position,
    direction: [target[0] - position[0], target[1] - position[1], target[2] - position[2]],
    up,
    fov,
    aspect,
    heightPx,
  };
}

/** Per quantity and LoD, the bytes of one tile (what the session computes from the plans). */
export function costTable(manifest, caps = {}) {
  return manifest.quantities.map(
      (q) => Array.from({length: manifest.max_lod + 1}, (_, l) => tileCost(texturePlan(q, caps), q, l, manifest.halo)));
}

export function createSim({
  manifest,
  quantity = 0,
  companion = -1,
  strategy = 'sse',
  policy = null,
  budgets = {
    gpuBytes: Infinity,
    cpuBytes: Infinity
  },
  maxConcurrent = 8,
  seed = 1,
  minLatency = 1,
  maxLatency = 4,
  failRate = 0,
  settled = true,
  times = ['0'],
}) {
  const regions = prepareRegions(manifest);
  const keys = new KeySpace(regions, times);
  const cache = new TileCache(keys, {retryBaseMs: 3, retryMaxMs: 20});
  const kind = manifest.quantities[quantity].kind;
  const pol = policy ?? defaultPolicy(kind, manifest.max_lod, strategy);
  const random = rng(seed);
  const flight = new Map();  // id -> frame at which it completes
  const sim = {
    regions,
    keys,
    cache,
    policy: pol,
    budgets,
    quantity,
    frame: 0,
    bytesFetched: 0,
    requests: 0,
    cancelled: 0,
    peakGpu: 0,
    peakCpu: 0,
    last: null,
    fetchedIds: [],
    settled,  // what the scheduler is told; tests of hysteresis set it to false
    time: 0,  // the time shown and the time fetched ahead (-1: none)
    ahead: -1,
    scheduleMs: [],     // wall time of each schedule() call (the benchmark reads it)
    scheduleCpuMs: [],  // CPU time of the same calls (robust on a busy machine)
  };

  const cost = costTable(manifest);
  let uid = 0;
  const tileBytes = (id) => {
    const k = keys.toKey(id);
    return manifest.regions[keys.regionIndex(id)].tiles[k.quantity].bytes[k.lod];
  };

  sim.step = (camera, filter = null) => {
    sim.frame += 1;
    const now = sim.frame;
    cache.tick(now);
    const t0 = performance.now();
    const c0 = process.cpuUsage();
    const out = schedule({
      regions,
      keys,
      cache,
      camera,
      quantity: sim.quantity,
      companion,
      policy: sim.policy,
      filter,
      budgets: sim.budgets,
      maxConcurrent,
      cost,
      settled: sim.settled,
      time: sim.time,
      ahead: sim.ahead,
    });
    sim.scheduleMs.push(performance.now() - t0);
    const c1 = process.cpuUsage(c0);
    sim.scheduleCpuMs.push((c1.user + c1.system) / 1000);
    for (const id of out.cancel) {
      cache.evict(id);
      flight.delete(id);
      sim.cancelled += 1;
    }
    for (const id of out.evict) cache.evict(id);
    for (const f of out.fetch) {
      cache.queue(f.id, f.est, now);
      cache.start(f.id);
      flight.set(f.id, now + minLatency + Math.floor(random() * (maxLatency - minLatency + 1)));
      sim.requests += 1;
      sim.fetchedIds.push(f.id);
    }
    for (const d of out.draw) cache.touch(d.id, now);
    sim.peakGpu = Math.max(sim.peakGpu, cache.gpuCommitted());
    sim.peakCpu = Math.max(sim.peakCpu, cache.cpuCommitted());
    // Network: completions for this frame, then immediate upload.
    for (const [id, at] of [...flight]) {
      if (at > now) continue;
      flight.delete(id);
      if (random() < failRate) {
        cache.fail(id, 'simulated 503', {now});
        continue;
      }
      const e = cache.get(id);
      // The cache only reads the array's size; no real array, so the simulation does not make
      // garbage that would show up as GC pauses in the scheduler timings.
      cache.decoded(id, {texels: {byteLength: e.estCpu, buffer: null}, cpu: null}, tileBytes(id));
      sim.bytesFetched += tileBytes(id);
      cache.uploaded(id, {uid: ++uid, bytes: e.estGpu}, now);
      sim.peakGpu = Math.max(sim.peakGpu, cache.gpuCommitted());
    }
    sim.last = out;
    return out;
  };

  /** Steps with a fixed camera until the scheduler reports completion (or maxFrames). */
  sim.settle = (camera, filter = null, maxFrames = 500) => {
    let out;
    for (let k = 0; k < maxFrames; ++k) {
      out = sim.step(camera, filter);
      if (out.complete && flight.size === 0 && out.fetch.length === 0 && !out.counts.aheadMissing) return out;
    }
    return out;
  };

  sim.inFlight = () => flight.size;
  return sim;
}

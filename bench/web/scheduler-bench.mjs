// Benchmark of the browser client's tile scheduler (web/src/core/scheduler.js), in Node.
// Prints figures; it is not a test.
//   1. Time of one scheduler frame over 100k regions along a fly-through, with the cache filling
//      and emptying as in the app (goal: median <= 1 ms).
//   2. Bytes fetched on a fixed fly-through with the full policy (frustum + target LoD only, and
//      with value culling) against the thesis' distance-only policy (goal: <= 0.5x), and how
//      often both draw the same LoD for a visible region once loading has settled.
// Network, worker and GPU are simulated (web/test/core/sim-harness.mjs): each request completes
// after 1-3 frames; tile sizes are the manifest's compressed sizes.
//   node bench/web/scheduler-bench.mjs [--quick]
import os from 'node:os';

import {makeManifest} from '../../web/test/core/fixtures.mjs';
import {createSim, lookAt} from '../../web/test/core/sim-harness.mjs';

const quick = process.argv.includes('--quick');
// Timings on a shared machine: the load average says how much to trust the tail (p95, max).
console.log(`node ${process.version}, ${os.cpus().length} CPUs, load average ${
    os.loadavg().map((x) => x.toFixed(1)).join(' ')}`);
const MB = 1 << 20;
const pct = (a, p) => {
  const s = [...a].sort((x, y) => x - y);
  return s[Math.min(s.length - 1, Math.floor(p * s.length))];
};

// ---- 1. scheduler time, 100k regions -------------------------------------------------------
{
  const dims = quick ? [50, 50, 4] : [100, 100, 10];  // 100,000 regions of 100 m
  const t0 = performance.now();
  const manifest = makeManifest({dims, size: 100, maxLod: 5, range: (ix) => [ix[0] % 7, (ix[0] % 7) + 2 + ix[2]]});
  const sim = createSim({
    manifest,
    strategy: 'full',
    maxConcurrent: 8,
    minLatency: 1,
    maxLatency: 3,
    budgets: {gpuBytes: 256 * MB, cpuBytes: 64 * MB},
  });
  const prepMs = performance.now() - t0;
  const frames = quick ? 300 : 1000;
  const L = dims[0] * 100;
  for (let k = 0; k < frames; ++k) {
    // Fly diagonally at 150 m, 2 m per frame (120 m/s at 60 fps, about the app's WASD speed here),
    // yawing left and right, looking slightly down.
    const pos = [L * 0.3 + 1.4 * k, L * 0.3 + 1.4 * k, 150];
    const yaw = Math.PI / 4 + 0.6 * Math.sin(k / 40);
    const target = [pos[0] + Math.cos(yaw) * 500, pos[1] + Math.sin(yaw) * 500, 100];
    sim.step(lookAt(pos, target, {fov: 60, aspect: 16 / 9}), k % 200 < 100 ? null : {kind: 'iso', value: 3});
  }
  const ms = sim.scheduleMs.slice(20);  // after the first frames (JIT warm-up)
  console.log(`scheduler, ${sim.regions.n} regions (manifest + prepare ${prepMs.toFixed(0)} ms), ${ms.length} frames:`);
  const cpu = sim.scheduleCpuMs.slice(20);
  console.log(`  wall time per frame: median ${pct(ms, 0.5).toFixed(3)} ms  p95 ${pct(ms, 0.95).toFixed(3)} ms  max ${
      Math.max(...ms).toFixed(3)} ms  (goal: median <= 1 ms)`);
  console.log(`  CPU time per frame:  median ${pct(cpu, 0.5).toFixed(3)} ms  p95 ${
      pct(cpu, 0.95).toFixed(3)} ms  (what the wall time would be on an idle core)`);
  const res = sim.cache.summary().byLod.map((x) => x.gpu);
  console.log(`  requests ${sim.requests}, cancelled ${sim.cancelled}, peak GPU ${
      (sim.peakGpu / MB).toFixed(1)} MB of 256, tiles on the GPU at the end by LoD: ${res.join(' ')}`);
}

// ---- 2. bytes fetched: full policy vs the thesis' distance-only policy ------------------------
{
  const dims = quick ? [20, 20, 4] : [40, 40, 6];
  const manifest = makeManifest({dims, size: 100, maxLod: 5, range: (ix) => [ix[0] % 9, (ix[0] % 9) + 1.5]});
  const L = dims[0] * 100;
  const poses = [];
  const n = quick ? 20 : 40;
  for (let k = 0; k < n; ++k) {
    const f = k / (n - 1);
    const pos = [L * (0.15 + 0.7 * f), L * 0.5 + 300 * Math.sin(4 * f), 160];
    const yaw = 0.5 * Math.sin(6 * f);
    poses.push(
        lookAt(pos, [pos[0] + Math.cos(yaw) * 400, pos[1] + Math.sin(yaw) * 400, 120], {fov: 60, aspect: 16 / 9}));
  }
  const run = (strategy, filter) => {
    const sim = createSim({manifest, strategy, maxConcurrent: 64, minLatency: 1, maxLatency: 3});
    const draws = [];
    for (const cam of poses) draws.push(new Map(sim.settle(cam, filter, 2000).draw.map((d) => [d.regionIndex, d.lod])));
    return {sim, draws};
  };
  const thesis = run('thesis', null);
  for (const [label, filter] of [
           ['frustum + target LoD', null], ['frustum + target LoD + iso culling', {kind: 'iso', value: 4.2}]]) {
    const full = run('full', filter);
    let same = 0;
    let total = 0;
    full.draws.forEach((m, k) => {
      for (const [ri, lod] of m) {
        total += 1;
        if (thesis.draws[k].get(ri) === lod) same += 1;
      }
    });
    const ratio = full.sim.bytesFetched / thesis.sim.bytesFetched;
    console.log(`fly-through, ${full.sim.regions.n} regions, ${poses.length} poses, full policy (${label}):`);
    console.log(`  bytes fetched: full ${(full.sim.bytesFetched / MB).toFixed(2)} MB (${
        full.sim.requests} requests)  thesis ${(thesis.sim.bytesFetched / MB).toFixed(2)} MB (${
        thesis.sim.requests} requests)  ratio ${ratio.toFixed(3)}  (goal <= 0.5)`);
    console.log(`  drawn LoD of visible regions identical to the thesis policy's: ${same} of ${total} (${
        ((100 * same) / Math.max(1, total)).toFixed(1)}%)`);
  }
}

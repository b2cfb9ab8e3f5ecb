// Benchmark of the browser client's tile scheduler (web/src/core/scheduler.js), in Node.
// Prints figures; it is not a test.
//   1. Time of one scheduler frame over 100k regions of 100 m (100 x 100 x 10) along three camera
//      paths, with the cache filling and emptying as in the app, for each strategy: a low flight
//      looking at the horizon (tens of thousands of regions in view), a flight looking down from
//      300 m, and the camera outside the study area seeing all of it.
//   2. Bytes fetched along a fly-through over 9,600 regions, per strategy, once each pose has
//      settled, and how many regions each draws.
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
  const dims = quick ? [50, 50, 4] : [100, 100, 10];
  const t0 = performance.now();
  const manifest = makeManifest({dims, size: 100, maxLod: 5, range: (ix) => [ix[0] % 7, (ix[0] % 7) + 2 + ix[2]]});
  const prepMs = performance.now() - t0;
  const L = dims[0] * 100;
  const frames = quick ? 200 : 600;
  const paths = {
    // 150 m up, 2 m per frame (120 m/s at 60 fps), yawing, looking slightly down to the horizon.
    'low flight': (k) => {
      const pos = [L * 0.3 + 1.4 * k, L * 0.3 + 1.4 * k, 150];
      const yaw = Math.PI / 4 + 0.6 * Math.sin(k / 40);
      return lookAt(pos, [pos[0] + Math.cos(yaw) * 500, pos[1] + Math.sin(yaw) * 500, 100],
                    {fov: 60, aspect: 16 / 9, heightPx: 720});
    },
    // Looking down from 300 m above the top, drifting.
    'looking down': (k) => {
      const pos = [L * 0.3 + 2 * k, L * 0.4 + k, dims[2] * 100 + 300];
      return lookAt(pos, [pos[0] + 50, pos[1] + 80, 0], {fov: 60, aspect: 16 / 9, heightPx: 720});
    },
    // Outside, the whole study area in view, orbiting.
    'whole area': (k) => {
      const a = k / 200;
      const c = [L / 2, L / 2, 0];
      return lookAt([c[0] + 1.2 * L * Math.cos(a), c[1] + 1.2 * L * Math.sin(a), 0.8 * L], c,
                    {fov: 45, aspect: 16 / 9, heightPx: 720});
    },
  };
  console.log(`scheduler, ${dims.join(' x ')} = ${dims[0] * dims[1] * dims[2]} regions (manifest + prepare ${
      prepMs.toFixed(0)} ms), ${frames} frames per path, GPU budget 256 MB, 8 requests at a time:`);
  console.log('| path | strategy | regions in view (median) | drawn at the end | CPU ms per frame median | p95 | wall median |');
  console.log('|---|---|---|---|---|---|---|');
  for (const [name, cam] of Object.entries(paths)) {
    for (const strategy of ['sse', 'thesis']) {
      const sim = createSim({
        manifest,
        strategy,
        settled: false,
        maxConcurrent: 8,
        minLatency: 1,
        maxLatency: 3,
        budgets: {gpuBytes: 256 * MB, cpuBytes: 64 * MB},
      });
      const inView = [];
      for (let k = 0; k < frames; ++k) {
        sim.step(cam(k), k % 200 < 100 ? null : {kind: 'iso', value: 3});
        inView.push(sim.last.counts.visibleRegions);
      }
      const cpu = sim.scheduleCpuMs.slice(20);  // after the first frames (JIT warm-up)
      const wall = sim.scheduleMs.slice(20);
      console.log(`| ${name} | ${strategy} | ${pct(inView, 0.5)} | ${sim.last.draw.length} | ${pct(cpu, 0.5).toFixed(3)} | ${
          pct(cpu, 0.95).toFixed(3)} | ${pct(wall, 0.5).toFixed(3)} |`);
    }
  }
}

// ---- 2. bytes fetched per strategy ----------------------------------------------------------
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
    poses.push(lookAt(pos, [pos[0] + Math.cos(yaw) * 400, pos[1] + Math.sin(yaw) * 400, 120],
                      {fov: 60, aspect: 16 / 9, heightPx: 720}));
  }
  console.log(`\nfly-through over ${dims.join(' x ')} regions, ${poses.length} poses, each settled:`);
  console.log('| strategy | filter | MB fetched | requests | regions drawn per pose (mean) | of the regions in view that can show something |');
  console.log('|---|---|---|---|---|---|');
  for (const filter of [null, {kind: 'iso', value: 4.2}]) {
    let showable = 0;  // regions in view minus those the filter rules out, as sse (which visits all) counts them
    for (const strategy of ['sse', 'thesis', 'finest']) {
      const sim = createSim({manifest, strategy, maxConcurrent: 64, minLatency: 1, maxLatency: 3});
      let drawn = 0;
      for (const cam of poses) {
        const out = sim.settle(cam, filter, 2000);
        drawn += out.draw.length;
        if (strategy === 'sse') showable += out.counts.visibleRegions - out.counts.culledRange;
      }
      console.log(`| ${strategy} | ${filter ? `iso ${filter.value}` : 'none'} | ${(sim.bytesFetched / MB).toFixed(2)} | ${
          sim.requests} | ${(drawn / poses.length).toFixed(0)} | ${(100 * drawn / Math.max(1, showable)).toFixed(0)} % |`);
    }
  }
}

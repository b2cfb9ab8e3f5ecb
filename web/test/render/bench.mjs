#!/usr/bin/env node
// Prints renderer frame times in headless Chromium for a grid of synthetic
// regions: per mode (iso, volume, barbs) and LoD, the median of a few frames
// (gl.finish() included through readPixels). With SwiftShader these are CPU
// figures, useful to compare changes on one machine, not GPU frame rates.
//
//   node web/test/render/bench.mjs [--size 640x360] [--grid 4] [--lods 3,4] [--frames 3]

import {browserUnavailable, launch, openHarness, startStaticServer} from './browser/harness.mjs';

const arg = (k, d) => {
  const i = process.argv.indexOf(k);
  return i > 0 ? process.argv[i + 1] : d;
};
const [W, H] = arg('--size', '640x360').split('x').map(Number);
const grid = Number(arg('--grid', 4));
const lods = arg('--lods', '3,4').split(',').map(Number);
const frames = Number(arg('--frames', 3));

const why = await browserUnavailable();
if (why) {
  console.log(`skipped: ${why}`);
  process.exit(0);
}
const server = await startStaticServer();
const chrome = await launch();
try {
  const {page} = await openHarness(chrome.browser, server.url, {width: W, height: H});
  console.log(`${grid}x${grid}x1 regions of 50 m, ${W}x${H} px, median of ${frames} frames`);
  console.log('lod  mode     ms/frame  drawCalls  barbs  gpuMB');
  for (const lod of lods) {
    await page.evaluate(() => harness.setup({manifest: {origin: [0, 0, 0], grid: {region_size: [50, 50, 50]}}}));
    const draw = [];
    for (let j = 0; j < grid; ++j) {
      for (let i = 0; i < grid; ++i) {
        const bounds = {min: [50 * i, 50 * j, 0], max: [50 * (i + 1), 50 * (j + 1), 50]};
        const region = j * grid + i;
        await page.evaluate(({region, lod, bounds}) => {
          harness.upload({region, quantity: 'p', lod}, lod, 1, bounds, 'Math.sin(x / 17) * Math.cos(y / 23) + z / 60');
          harness.upload(
              {region, quantity: 'U', lod}, lod, 1, bounds, '[1 + Math.sin(y / 9), Math.cos(x / 13), 0.1]', 3);
        }, {region, lod, bounds});
        draw.push({region, lod, bounds});
      }
    }
    const c = 25 * grid;
    const view =
        {position: [-0.4 * c, -0.8 * c, 1.2 * c], target: [c, c, 10], up: [0, 0, 1], fov: 45, width: W, height: H};
    for (const [mode, quantity, extra] of [
             ['iso', 'p', {iso: 0.3, range: [-1, 1.8]}], ['volume', 'p', {range: [0.2, 1.8], opacity: 0.05}],
             ['barbs', 'U', {barbScale: 3}]]) {
      const times = [];
      let stats = null;
      for (let f = 0; f < frames; ++f) {
        const t0 = Date.now();
        stats = await page.evaluate(
            ({view, draw, p}) => harness.render(view, draw, p),
            {view, draw: draw.map((d) => ({...d, quantity})), p: {mode, quantity, ...extra}});
        times.push(Date.now() - t0);
      }
      times.sort((a, b) => a - b);
      const ms = times[Math.floor(times.length / 2)];
      console.log(
          `${String(lod).padEnd(4)} ${mode.padEnd(8)} ${String(ms).padStart(8)}  ${
              String(stats.drawCalls).padStart(9)}  ` +
          `${String(stats.barbs).padStart(5)}  ${(stats.gpuBytes / 2 ** 20).toFixed(2).padStart(5)}`);
    }
  }
} finally {
  await chrome.close();
  await server.close();
}

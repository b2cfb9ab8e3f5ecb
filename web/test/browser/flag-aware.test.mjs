// The flag-aware ray-march sampler (src/render/shaders/raymarch.js, flagAwareTexture) against the
// plain GPU LINEAR sampling, in the real client (headless Chromium, cfdtiles-serve, a dataset from
// cfdtiles-synth + cfdtiles-preprocess build).
//
// The dataset is built so that every value the flag-aware sampler may return is known:
//  - 4 x 2 x 4 cells over 1 x 1 x 2 m, regions of 1 m (1 x 1 x 2 regions), finest LoD 2 (4 voxels
//    per region axis). p = sin(2 pi xi) cos(2 pi eta) + zeta with eta = 1/4 or 3/4 only, so
//    p = zeta (to 2e-16): one value per cell layer, c = 0.125, 0.375, 0.625, 0.875.
//  - x: one cell per voxel, all measured. y and z: cells of 2 voxels, so only every other voxel
//    layer holds a cell centre; the others are inferred (48 of 64 voxels per region) and, their
//    parent voxel being the cell, hold that cell's value. --bounds shifts the region grid
//    (y by -1/16 m, z by -3/16 m) so no cell centre lies on a voxel face.
//  - Plain trilinear therefore ramps between the two cell values across the texel pair
//    (inferred copy of cell k, measured voxel of cell k+1), through values no cell has. The
//    flag-aware sampler leaves the inferred texel out; every 2x2x2 neighbourhood inside the data
//    holds measured texels of a single z layer, so it returns exactly a cell value.
//  - Where a neighbourhood holds no measured texel at all, the sampler falls back to plain
//    trilinear: at the y-min face (the clamped halo copies the inferred voxel 0; all 8 texels are
//    inferred whatever z, so the z ramps come back) and at the z-min face (harmless: the texels
//    there all hold 0.125). The slice plane removes y < 0.07 m, i.e. that band; without it the
//    band shows, which checks the fallback branch. The camera sits at z = 0 looking horizontally
//    along +x, so the ground patch (z = 0) is seen edge-on and covers no pixel.
// What is asserted, in volume mode (values outside the range are transparent):
//  - Gap ranges (between two cell values, e.g. [0.19, 0.31]): flag-aware on, the image is
//    background only; off, the ramps show as coloured bands.
//  - A range holding one cell value (0.375): flag-aware on, every coloured pixel is that value's
//    colour over the background (one hue); off, the ramps add other hues.
//  - flagAware on but no flags loaded (params.flags false) draws the same image as flagAware off.
// Can it fail? Yes: served from a copy of web/ (CFDTILES_WEB_DIR=/path/to/copy) whose shader
// keeps the inferred texels (flag test replaced by true: the 8-tap is then plain trilinear), the
// gap check fails (353 coloured pixels in the first gap) and the one-value image equals the plain
// one (1068 coloured, 644 off-hue); without the renormalisation (measured, not measured / wsum)
// the gap check fails too and 1447 of 1875 pixels are off-hue; with the fallback returning 0 in
// place of plain trilinear, the no-slice check fails (0 pixels in the band). Measured on SwiftShader as
// committed: gaps 0 (flag-aware) against 353, 459, 808 (plain) coloured pixels; one value 1153
// pixels, none off-hue (worst 0.9), against 644 off-hue of 1068 (worst 115) plain; no slice: 79
// band pixels flag-aware, 411 plain.
// CFDTILES_FLAGAWARE_SHOTS=DIR keeps the screenshots.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import {after, before, describe, it} from 'node:test';

import {colormapLUT} from '../../src/render/colormaps.js';

import {launchBrowser, makeDataset, missingPrerequisites, startServer, WEB_DIR} from './launch.mjs';
import {compareImages, decodePng} from './png.mjs';

const why = missingPrerequisites();
if (why) console.log(`# flag-aware test skipped: ${why}`);

const W = 160;
const H = 200;
const CELL_VALUES = [0.125, 0.375, 0.625, 0.875];
const SYNTH = ['--cells', '4,2,4', '--size', '1,1,2'];
const BOUNDS = ['--bounds=0,-0.0625,-0.1875,1,0.9375,1.8125'];
// Keeps y >= 0.07 (the renderer keeps normal . x + d <= 0): cuts the fallback band at the y-min face.
const SLICE = {
  normal: [0, -1, 0],
  d: 0.07
};
const CAMERA = {
  position: [-2.5, 0.5, 0],
  target: [0.5, 0.5, 0],
  up: [0, 0, 1],
  fov: 80
};
const TOL = 3;      // a pixel is "coloured" when a channel differs from the background by more
const HUE_TOL = 4;  // largest distance (0-255 RGB) from the line background -> expected colour
// Holds only the cell value 0.375, at t = 0.5 of the colormap.
const ONE_VALUE_RANGE = [0.3, 0.45];
const SHOTS_DIR = process.env.CFDTILES_FLAGAWARE_SHOTS || null;

describe('flag-aware sampling in the client (headless Chromium)', {skip: why || false, timeout: 120000}, () => {
  let ds;
  let server;
  let browser;
  let page;
  const errors = [];
  let noFlagsImage = null;

  before(async () => {
    ds = await makeDataset({name: 'layers', synth: SYNTH, regionSize: 1, maxLod: 2, build: BOUNDS});
    server = await startServer({datasetDirs: {layers: ds.dir}, webDir: process.env.CFDTILES_WEB_DIR || WEB_DIR});
    browser = await launchBrowser();
    page = await browser.newPage({viewport: {width: W, height: H}});
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(`${server.url}?dataset=layers&quantity=p&mode=volume`);
    await page.waitForFunction(
        () => window.cfdtiles && (window.cfdtiles.stats().dataset || window.cfdtiles.stats().error), null,
        {timeout: 30000});
    assert.equal(await page.evaluate(() => window.cfdtiles.stats().error), null);
    await page.addStyleTag({content: '#overlay, #panel { display: none !important; }'});
    // LoD 2 everywhere, whatever the distance; fixed camera, no jitter.
    const err = await page.evaluate(
        () => window.cfdtiles.setLods('scalar', [0, 1, 2].map(() => ({load: 1000, swap: 0.01, unload: 2000}))));
    assert.equal(err, null);
    await page.evaluate(({cam, slice}) => {
      window.cfdtiles.setParams({jitter: false, opacity: 0.3, colormap: 'viridis', slice});
      window.cfdtiles.setCamera(cam);
    }, {cam: CAMERA, slice: SLICE});
  });

  after(async () => {
    if (browser) await browser.close();
    if (server) await server.close();
    if (ds) ds.cleanup();
  });

  async function shot(label, {range, flags, flagAware, interpolation = 'linear'}) {
    const s = await page.evaluate(({range, flags, flagAware, interpolation}) => {
      window.cfdtiles.setParams({range, flags, flagAware, interpolation});
      return window.cfdtiles.ready();
    }, {range, flags, flagAware, interpolation});
    assert.equal(s.error, null);
    assert.equal(s.missing.length, 0, JSON.stringify(s.missing));
    const png = await page.screenshot();
    if (SHOTS_DIR) fs.writeFileSync(path.join(SHOTS_DIR, `${label}.png`), png);
    return {image: decodePng(png), stats: s};
  }

  const px = (img, x, y) => Array.from(img.data.subarray(4 * (y * img.width + x), 4 * (y * img.width + x) + 3));

  /** Pixels that differ from the background (the top-left pixel). */
  function coloured(img) {
    const bg = px(img, 0, 0);
    const out = [];
    for (let y = 0; y < img.height; ++y)
      for (let x = 0; x < img.width; ++x) {
        const p = px(img, x, y);
        if (p.some((v, c) => Math.abs(v - bg[c]) > TOL)) out.push({x, y, p});
      }
    return {bg, pixels: out};
  }

  // Expected colour of the value 0.375: the LUT at t = 0.5, i.e. halfway between entries 127 and
  // 128 (LINEAR). A pixel is bg + A (C - bg) for some opacity A when only that value was composited.
  const lut = colormapLUT('viridis');
  const C = [0, 1, 2].map((c) => (lut[4 * 127 + c] + lut[4 * 128 + c]) / 2);
  function offHue({bg, pixels}) {
    const dir = C.map((v, c) => v - bg[c]);
    const n2 = dir.reduce((s, v) => s + v * v, 0);
    let worst = 0, off = 0;
    for (const {p} of pixels) {
      const d = p.map((v, c) => v - bg[c]);
      const A = d.reduce((s, v, c) => s + v * dir[c], 0) / n2;
      const r = Math.hypot(...d.map((v, c) => v - A * dir[c]));
      worst = Math.max(worst, r);
      if (r > HUE_TOL) ++off;
    }
    return {worst, off, count: pixels.length};
  }

  it('the dataset has the intended layout: 48 of 64 voxels inferred at LoD 2, p = the cell values', async () => {
    const m = await page.evaluate(() => window.cfdtiles.getState().manifest);
    assert.equal(m.regions.length, 2);
    for (const r of m.regions) {
      assert.deepEqual(r.tiles._flags.inferred, [0, 0, 48]);
      const k = r.index[2];
      assert.ok(Math.abs(r.tiles.p.min[2] - CELL_VALUES[2 * k]) < 1e-6, JSON.stringify(r.tiles.p));
      assert.ok(Math.abs(r.tiles.p.max[2] - CELL_VALUES[2 * k + 1]) < 1e-6, JSON.stringify(r.tiles.p));
    }
  });

  // First, before any flags tile is on the GPU: the default flagAware: true changes nothing then.
  it('flagAware on without flags loaded draws what plain sampling draws', async () => {
    const range = ONE_VALUE_RANGE;
    const on = await shot('noflags-flagaware', {range, flags: false, flagAware: true});
    const off = await shot('noflags-plain', {range, flags: false, flagAware: false});
    assert.equal(on.stats.renderer.flagAwareRegions, 0);
    const d = compareImages(on.image, off.image);
    assert.equal(d.max, 0, `${d.over(0)} pixels differ`);
    assert.ok(coloured(on.image).pixels.length > 500, 'the view shows the data');
    noFlagsImage = on.image;
  });

  it('between two cell values: nothing drawn flag-aware, ramps drawn with plain sampling', async () => {
    const report = [];
    for (let g = 0; g + 1 < CELL_VALUES.length; ++g) {
      const mid = (CELL_VALUES[g] + CELL_VALUES[g + 1]) / 2;
      const range = [mid - 0.06, mid + 0.06];
      const on = await shot(`gap${g}-flagaware`, {range, flags: true, flagAware: true});
      const off = await shot(`gap${g}-plain`, {range, flags: true, flagAware: false});
      assert.deepEqual(on.stats.drawnByLod, off.stats.drawnByLod);
      assert.ok(on.stats.drawnByLod[2] >= 1, JSON.stringify(on.stats.drawnByLod));
      assert.equal(on.stats.renderer.flagAwareRegions, on.stats.drawnByLod[2]);
      assert.equal(off.stats.renderer.flagAwareRegions, 0);
      const a = coloured(on.image), b = coloured(off.image);
      report.push(`[${range.map((v) => v.toFixed(2))}] flag-aware ${a.pixels.length}, plain ${b.pixels.length}`);
      assert.equal(a.pixels.length, 0, `flag-aware, range ${range}: ${JSON.stringify(a.pixels.slice(0, 5))}`);
      assert.ok(b.pixels.length > 200, `plain, range ${range}: only ${b.pixels.length} coloured pixels`);
    }
    console.log(`# flag-aware test, coloured pixels: ${report.join('; ')}`);
  });

  it('without the slice plane, the y-min band (no measured texel) falls back to plain trilinear', async () => {
    const range = [0.19, 0.31];
    await page.evaluate(() => window.cfdtiles.setParams({slice: null}));
    try {
      const on = await shot('band-flagaware', {range, flags: true, flagAware: true});
      const off = await shot('band-plain', {range, flags: true, flagAware: false});
      const band = coloured(on.image).pixels;
      const a = band.length, b = coloured(off.image).pixels.length;
      // Looking along +x with z up, -y is to the right: the band is right of the centre column (y = 0.5).
      assert.deepEqual(band.filter((q) => q.x < W / 2), [], 'flag-aware pixels outside the y-min band');
      console.log(`# flag-aware test, no slice, range [${range}]: flag-aware ${a}, plain ${b} coloured pixels`);
      // The band is 1/8 of the y extent: its ramps show, the rest of the box stays clear.
      assert.ok(a > 20 && a < b / 2, `flag-aware ${a}, plain ${b}`);
    } finally {
      await page.evaluate((slice) => window.cfdtiles.setParams({slice}), SLICE);
    }
  });

  it('a range holding one cell value: one colour flag-aware, other colours from the ramps without', async () => {
    const on = await shot('one-flagaware', {range: ONE_VALUE_RANGE, flags: true, flagAware: true});
    const off = await shot('one-plain', {range: ONE_VALUE_RANGE, flags: true, flagAware: false});
    assert.equal(on.stats.renderer.flagAwareRegions, on.stats.drawnByLod[2]);
    const a = offHue(coloured(on.image)), b = offHue(coloured(off.image));
    console.log(`# flag-aware test, one-value range: flag-aware ${a.count} coloured, ${a.off} off-hue (worst ${
        a.worst.toFixed(1)}); plain ${b.count} coloured, ${b.off} off-hue (worst ${b.worst.toFixed(1)})`);
    assert.ok(a.count > 500, `flag-aware shows the 0.375 layer (${a.count} pixels)`);
    assert.equal(a.off, 0, `flag-aware: worst distance from the expected hue ${a.worst}`);
    assert.ok(b.off > 100, `plain: only ${b.off} pixels off the hue of 0.375`);
    // The flags tile changes the image only through the sampler: with flagAware off it is the
    // image drawn before any flags tile was loaded.
    assert.equal(compareImages(off.image, noFlagsImage).max, 0);
    assert.deepEqual(errors, []);
  });

  // params.interpolation 'nearest' (a NEAREST sampler over the value texture): every sample is
  // one voxel's value, and every voxel here holds a cell value (inferred ones their parent's,
  // which is the cell's), so no flags are needed for what the flag-aware sampler shows: gap
  // ranges draw nothing, the one-value range one hue; and no fallback band, even unsliced.
  it('nearest interpolation: only voxel values, without flags and without the slice plane', async () => {
    await page.evaluate(() => window.cfdtiles.setParams({slice: null}));
    try {
      const report = [];
      for (let g = 0; g + 1 < CELL_VALUES.length; ++g) {
        const mid = (CELL_VALUES[g] + CELL_VALUES[g + 1]) / 2;
        const range = [mid - 0.06, mid + 0.06];
        const near = await shot(`gap${g}-nearest`, {range, flags: false, flagAware: true, interpolation: 'nearest'});
        const lin = await shot(`gap${g}-linear`, {range, flags: false, flagAware: true});
        assert.ok(near.stats.drawnByLod[2] >= 1, JSON.stringify(near.stats.drawnByLod));
        assert.equal(near.stats.renderer.nearestRegions, near.stats.drawnByLod[2]);
        assert.equal(near.stats.renderer.flagAwareRegions, 0);
        assert.equal(lin.stats.renderer.nearestRegions, 0);
        const a = coloured(near.image).pixels.length, b = coloured(lin.image).pixels.length;
        report.push(`[${range.map((v) => v.toFixed(2))}] nearest ${a}, linear ${b}`);
        assert.equal(a, 0, `nearest, range ${range}: ${a} coloured pixels`);
        assert.ok(b > 200, `linear, range ${range}: only ${b} coloured pixels`);
      }
      const one = offHue(coloured(
          (await shot('one-nearest', {range: ONE_VALUE_RANGE, flags: false, flagAware: true, interpolation: 'nearest'}))
              .image));
      console.log(`# nearest interpolation, coloured pixels: ${report.join('; ')}; one-value range ${
          one.count} coloured, ${one.off} off-hue (worst ${one.worst.toFixed(1)})`);
      assert.ok(one.count > 500, `nearest shows the 0.375 layer (${one.count} pixels)`);
      assert.equal(one.off, 0, `nearest: worst distance from the expected hue ${one.worst}`);
      assert.deepEqual(errors, []);
    } finally {
      await page.evaluate((slice) => window.cfdtiles.setParams({slice, interpolation: 'linear'}), SLICE);
    }
  });
});

// What a newcomer sees with the defaults (strategy sse, default camera, first page load), in
// headless Chromium against the real cfdtiles-serve over datasets made by cfdtiles-synth +
// cfdtiles-preprocess: the same URL gives the same pixels; a study area of thousands of regions
// kilometres wide at a UTM offset is drawn, not blank; barbs are visible; setDataset works as
// soon as window.cfdtiles exists. Skips (with the reason) when the binaries or the browser are
// missing.
import assert from 'node:assert/strict';
import {after, before, describe, it} from 'node:test';

import {decodePng} from './png.mjs';
import {launchBrowser, makeDataset, missingPrerequisites, startServer} from './launch.mjs';

const why = missingPrerequisites();
if (why) console.log(`# browser tests skipped: ${why}`);

describe('the default view (headless Chromium)', {skip: why || false, timeout: 600000}, () => {
  let town;
  let wide;
  let server;
  let browser;

  before(async () => {
    // 200 x 160 x 100 m with 4 buildings, regions of 40 m: 60 regions, LoDs 0-4.
    town = await makeDataset(
        {name: 'town', synth: ['--cells', '40,32,16', '--buildings', '4'], regionSize: 40, maxLod: 4});
    // 4.8 x 7 km x 720 m at a UTM offset, regions of 200 m: 24 x 35 x 4 = 3,360 regions, LoDs 0-5.
    wide = await makeDataset({
      name: 'wide',
      synth: ['--size', '4757.16,7048.26,720.02', '--offset', '500000,5700000,0', '--cells', '48,70,8', '--buildings', '12'],
      regionSize: 200,
      maxLod: 5,
    });
    server = await startServer({datasetDirs: {town: town.dir, wide: wide.dir}});
    browser = await launchBrowser();
  });

  after(async () => {
    if (browser) await browser.close();
    if (server) await server.close();
    for (const d of [town, wide]) if (d) d.cleanup();
  });

  /** Opens the app; errors collects page errors. */
  async function open(query, {width = 800, height = 600} = {}) {
    const page = await browser.newPage({viewport: {width, height}});
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    page.on('console', (m) => {
      if (m.type() === 'error' && !/Failed to load resource/.test(m.text())) errors.push(m.text());
    });
    await page.goto(`${server.url}?${query}`);
    await page.waitForFunction(() => window.cfdtiles, null, {timeout: 30000});
    return {page, errors};
  }

  /** The canvas alone: overlays and panel hidden (they hold timings). */
  async function canvasPixels(page) {
    await page.addStyleTag({content: '#overlay, #panel { display: none !important; }'});
    return decodePng(await page.screenshot({timeout: 120000}));
  }

  const ready = (page) => page.evaluate(() => window.cfdtiles.ready());

  it('the same URL and camera give pixel-identical pictures, in iso and volume modes', async () => {
    for (const mode of ['iso', 'volume']) {
      const shots = [];
      for (let k = 0; k < 2; ++k) {
        // A pixel error at which the regions take several LoDs, none the finest.
        const {page, errors} = await open(`dataset=town&quantity=p&mode=${mode}&pixelError=10`, {width: 400, height: 300});
        if (k === 1) {
          // Another path to the same view: from 1.3 times as far, approaching in frame steps, so
          // the LoD hysteresis holds coarser LoDs on the way; once still, the picture must be
          // that of the direct load.
          await ready(page);
          await page.evaluate(async () => {
            const c = window.cfdtiles.getState().camera;
            const at = (f) => c.position.map((p, a) => c.target[a] + (p - c.target[a]) * f);
            await window.cfdtiles.setCamera({position: at(1.3)});
            await window.cfdtiles.ready();
            for (let s = 1; s <= 8; ++s) {
              window.cfdtiles.setCamera({position: at(1.3 - 0.3 * s / 8)});
              await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
            }
            window.cfdtiles.setCamera({position: c.position});
          });
        }
        const s = await ready(page);
        assert.equal(s.strategy, 'sse');
        assert.ok(s.drawn > 0);
        assert.ok(s.drawnByLod.filter((n) => n > 0).length >= 2, `LoDs drawn: ${s.drawnByLod}`);
        shots.push(await canvasPixels(page));
        assert.deepEqual(errors, []);
        await page.close();
      }
      const [a, b] = shots;
      assert.equal(a.width, b.width);
      let differ = 0;
      for (let i = 0; i < a.data.length; ++i)
        if (a.data[i] !== b.data[i]) differ += 1;
      assert.equal(differ, 0, `${mode}: ${differ} bytes differ`);
    }
  });

  it('a study area of thousands of regions, km wide at a UTM offset: drawn from the default camera', async () => {
    const {page, errors} = await open('dataset=wide&quantity=p&mode=iso', {width: 640, height: 480});
    const s = await ready(page);
    const state = await page.evaluate(() => window.cfdtiles.getState());
    const regions = state.manifest.regions.length;
    assert.ok(regions >= 3000, `${regions} regions`);
    assert.equal(s.error, null);
    assert.ok(s.visibleRegions >= 0.9 * regions, `${s.visibleRegions} of ${regions} regions in view`);
    // Every region in view is drawn, or cannot contain the iso value at its LoD.
    assert.equal(s.drawn + s.culledRange, s.visibleRegions);
    assert.ok(s.drawn >= 0.5 * regions, `${s.drawn} regions drawn`);
    assert.ok(s.gpuCommitted <= s.gpuBudget && s.peakGpuBytes <= s.gpuBudget);
    assert.ok(s.drawnByLod.slice(1).some((n) => n > 0), `LoDs drawn: ${s.drawnByLod}`);
    const img = await canvasPixels(page);
    let lit = 0;
    for (let i = 0; i < img.data.length; i += 4) {
      const [r, g, b] = [img.data[i], img.data[i + 1], img.data[i + 2]];
      if (Math.max(Math.abs(r - g), Math.abs(g - b)) > 30) lit += 1;  // coloured: the iso-surface
    }
    assert.ok(lit > 0.05 * img.width * img.height, `${lit} coloured pixels`);
    assert.deepEqual(errors, []);
    await page.close();
  });

  it('barbs are visible from the default camera', async () => {
    const {page, errors} = await open('dataset=town&quantity=U');
    const s = await ready(page);
    assert.equal(s.mode, 'barbs');
    assert.ok(s.renderer.barbs > 100, `${s.renderer.barbs} barbs`);
    const img = await canvasPixels(page);
    // Barbs are coloured by their direction; background and buildings are grey.
    let coloured = 0;
    for (let i = 0; i < img.data.length; i += 4) {
      const [r, g, b] = [img.data[i], img.data[i + 1], img.data[i + 2]];
      if (Math.max(r, g, b) - Math.min(r, g, b) > 40) coloured += 1;
    }
    assert.ok(coloured > 2000, `${coloured} coloured barb pixels at 800 x 600`);
    // And nothing is still loading once ready() resolved.
    const t = s.tiles.byState;
    assert.equal(t.queued + t.fetching + t.decoded, 0);
    assert.deepEqual(errors, []);
    await page.close();
  });

  it('setDataset as soon as window.cfdtiles exists waits for the dataset list', async () => {
    const page = await browser.newPage({viewport: {width: 320, height: 240}});
    // The large manifest opens first; the call comes before the list is loaded.
    await page.goto(`${server.url}?dataset=wide`, {waitUntil: 'commit'});
    await page.waitForFunction(() => window.cfdtiles, null, {timeout: 30000, polling: 5});
    const result = await page.evaluate(async () => {
      const early = window.cfdtiles.getState().datasets.length;
      await window.cfdtiles.setDataset('town');
      const unknown = await window.cfdtiles.setDataset('nope').then(() => null, (e) => e.message);
      return {early, now: window.cfdtiles.getState().dataset, unknown};
    });
    assert.equal(result.early, 0, 'the call was made before the list was there');
    assert.equal(result.now, 'town');
    assert.match(result.unknown, /unknown dataset 'nope'/);
    const s = await ready(page);
    assert.equal(s.dataset, 'town');
    await page.close();
  });
});

// The view in the URL, the saved picture, the analysis tools' page controls and the iso-surface
// download, in the real client (headless Chromium, cfdtiles-serve; a cfdtiles-synth case at a UTM offset with 3 times).
// Skips (with the reason) when the binaries or the browser are missing.
import assert from 'node:assert/strict';
import {createRequire} from 'node:module';
import {after, before, describe, it} from 'node:test';

import {decodePng} from './png.mjs';
import {launchBrowser, makeDataset, missingPrerequisites, startServer} from './launch.mjs';

const validator = createRequire(import.meta.url)('gltf-validator');
const why = missingPrerequisites();
if (why) console.log(`# browser tests skipped: ${why}`);

describe('URL state, picture and analysis controls (headless Chromium)', {skip: why || false, timeout: 300000}, () => {
  let ds;
  let server;
  let browser;

  before(async () => {
    ds = await makeDataset({
      name: 'utm',
      synth: ['--cells', '24,20,10', '--offset', '512345.678,5723456.789,12.5', '--times', '3'],
      regionSize: 60,
      maxLod: 3,
      build: ['--times', 'all'],
    });
    server = await startServer({datasetDirs: {utm: ds.dir}});
    browser = await launchBrowser();
  });

  after(async () => {
    if (browser) await browser.close();
    if (server) await server.close();
    if (ds) ds.cleanup();
  });

  async function open(url, size = {width: 480, height: 360}) {
    const page = await browser.newPage({viewport: size});
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(url);
    await page.waitForFunction(() => window.cfdtiles, null, {timeout: 30000});
    await page.evaluate(() => window.cfdtiles.ready());
    return {page, errors};
  }

  const settledHash = async (page) => {
    // The hash is written once the view has been the same for a while.
    await page.waitForTimeout(800);
    return page.evaluate(() => location.hash);
  };

  it('a URL round trip restores the camera to the bit at UTM coordinates, and mode, quantity, time, range', async () => {
    const {page, errors} = await open(`${server.url}?dataset=utm`);
    const camera = {
      position: [512345.678 + 31.000001, 5723456.789 - 77.123456789, 12.5 + 150.0000007],
      target: [512345.678 + 100.5, 5723456.789 + 80.25, 12.5 + 10],
      up: [0, 0, 1],
      fov: 41.5,
    };
    await page.evaluate(async (c) => {
      await window.cfdtiles.setQuantity('U');
      await window.cfdtiles.setMode('volume');
      await window.cfdtiles.setTime('2');
      await window.cfdtiles.setParams({range: [1.25, 7.5], interpolation: 'nearest', colormap: 'coolwarm'});
      await window.cfdtiles.setCamera(c);
    }, camera);
    const hash = await settledHash(page);
    assert.match(hash, /camera=/);
    const before = await page.evaluate(() => window.cfdtiles.getState());
    await page.close();
    const again = await open(`${server.url}${hash}`);
    const s = await again.page.evaluate(() => window.cfdtiles.getState());
    for (const k of ['position', 'target', 'up']) {
      for (let a = 0; a < 3; ++a) assert.ok(Math.abs(s.camera[k][a] - camera[k][a]) <= 1e-6, `${k}[${a}]: ${s.camera[k][a]}`);
      assert.deepEqual(s.camera[k], before.camera[k], `${k} to the bit`);
    }
    assert.equal(s.camera.fov, 41.5);
    assert.equal(s.params.quantity, 'U');
    assert.equal(s.params.mode, 'volume');
    assert.equal(s.time, '2');
    assert.deepEqual(s.params.range, [1.25, 7.5]);
    assert.equal(s.params.interpolation, 'nearest');
    assert.equal(s.params.colormap, 'coolwarm');
    assert.deepEqual([...errors, ...again.errors], []);
    await again.page.close();
  });

  it('Back and Forward step through the views', async () => {
    const {page} = await open(`${server.url}?dataset=utm`);
    const h0 = await settledHash(page);
    await page.evaluate(() => window.cfdtiles.setMode('volume'));
    const h1 = await settledHash(page);
    await page.evaluate(() => window.cfdtiles.setTime('3'));
    const h2 = await settledHash(page);
    assert.ok(h0 !== h1 && h1 !== h2);
    await page.goBack();
    await page.waitForFunction(() => window.cfdtiles.getState().time === '1', null, {timeout: 10000});
    assert.equal(await page.evaluate(() => window.cfdtiles.getState().params.mode), 'volume');
    await page.goBack();
    await page.waitForFunction(() => window.cfdtiles.getState().params.mode === 'iso', null, {timeout: 10000});
    await page.goForward();
    await page.waitForFunction(() => window.cfdtiles.getState().params.mode === 'volume', null, {timeout: 10000});
    await page.goForward();
    await page.waitForFunction(() => window.cfdtiles.getState().time === '3', null, {timeout: 10000});
    await page.close();
  });

  it('the saved picture is the canvas with the legend, without the panel', async () => {
    const {page} = await open(`${server.url}?dataset=utm&quantity=p&mode=iso`);
    const png = await page.evaluate(async () => {
      const b = await window.cfdtiles.screenshot();
      return Array.from(new Uint8Array(await b.arrayBuffer()));
    });
    const img = decodePng(Buffer.from(png));
    const size = await page.evaluate(() => [document.getElementById('view').width, document.getElementById('view').height]);
    assert.deepEqual([img.width, img.height], size);
    // The legend's colour bar in the lower right: many distinct colours along one row.
    const y = img.height - 8 - 74 + 30;
    const colours = new Set();
    for (let x = img.width - 240; x < img.width - 24; ++x) {
      const o = (y * img.width + x) * 4;
      colours.add(`${img.data[o]},${img.data[o + 1]},${img.data[o + 2]}`);
    }
    assert.ok(colours.size > 50, `${colours.size} colours along the legend's bar`);
    // The picture itself is there (the iso-surface is not the background).
    const mid = ((img.height >> 1) * img.width + (img.width >> 1)) * 4;
    assert.ok(img.data[mid + 3] === 255);
    await page.close();
  });

  it('the page controls: a probe click shows the value, the histogram drag sets the range', async () => {
    const {page, errors} = await open(`${server.url}?dataset=utm&quantity=p&mode=iso`, {width: 1280, height: 800});
    await page.evaluate(() => {
      const c = [...document.querySelectorAll('.lil-controller')].find((e) => /click in the view/.test(e.textContent));
      const sel = c.querySelector('select');
      sel.value = [...sel.options].find((o) => o.textContent === 'probe').value;
      sel.dispatchEvent(new Event('change'));
    });
    // Click across the middle until the probe finds the surface.
    let shown = '';
    for (let x = 200; x < 1000 && !/p = /.test(shown); x += 40) {
      await page.mouse.click(x, 400);
      await page.waitForTimeout(300);
      shown = (await page.textContent('.cfd-analysis')) ?? '';
    }
    assert.match(shown, /p = [-\d.e]+/);
    assert.match(shown, /region \d+, LoD \d, (measured|inferred)/);
    // The line tool: two clicks on the data give the plot and its CSV.
    await page.evaluate(() => {
      const c = [...document.querySelectorAll('.lil-controller')].find((e) => /click in the view/.test(e.textContent));
      const sel = c.querySelector('select');
      sel.value = [...sel.options].find((o) => o.textContent === 'line').value;
      sel.dispatchEvent(new Event('change'));
    });
    let clicks = 0;
    for (let x = 200; x < 1100 && clicks < 2; x += 40) {
      await page.mouse.click(x, 400);
      await page.waitForTimeout(300);
      const t = (await page.textContent('.cfd-analysis')) ?? '';
      if (/line from|along the line/.test(t)) clicks += 1;
      if (/along the line/.test(t)) break;
    }
    await page.waitForSelector('.cfd-line-plot', {timeout: 10000});
    assert.ok((await page.locator('.cfd-line-plot path').getAttribute('d')).length > 20, 'a line is drawn');
    const [csvDownload] = await Promise.all([page.waitForEvent('download'), page.click('.cfd-analysis a')]);
    const csv = await (await csvDownload.createReadStream()).toArray();
    const rows = Buffer.concat(csv).toString().trim().split('\n');
    assert.equal(rows[0], 'distance,x,y,z,value,lod');
    assert.equal(rows.length, 201);
    await page.evaluate(() => {
      const b = [...document.querySelectorAll('.lil-controller')].find((e) => e.textContent.trim() === 'histogram');
      b.querySelector('button').click();
    });
    await page.waitForSelector('.cfd-histogram', {timeout: 10000});
    const box = await page.locator('.cfd-histogram').boundingBox();
    await page.mouse.move(box.x + box.width * 0.35, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width * 0.6, box.y + box.height / 2, {steps: 4});
    await page.mouse.up();
    const s = await page.evaluate(() => window.cfdtiles.getState());
    const [lo, hi] = s.valueRange;
    const frac = (v) => (v - lo) / (hi - lo);
    const [a, b] = s.params.range;
    // The plot spans 48 .. 312 of 320 px: 35 % and 60 % of the box are these fractions of the range.
    const at = (f) => (f * 320 - 48) / (320 - 56);
    assert.ok(Math.abs(frac(a) - at(0.35)) < 0.02 && Math.abs(frac(b) - at(0.6)) < 0.02, `range ${a} .. ${b}`);
    assert.deepEqual(errors, []);
    await page.close();
  });
  it("the iso-surface button downloads the server's glTF of the quantity, iso value, time and drawn LoD", async () => {
    const {page, errors} = await open(`${server.url}?dataset=utm&quantity=p&mode=iso`);
    const time = (await page.evaluate(() => window.cfdtiles.getState())).times[1];
    await page.evaluate((t) => window.cfdtiles.setTime(t), time);
    await page.evaluate(() => window.cfdtiles.ready());
    const state = await page.evaluate(() => window.cfdtiles.getState());
    const {drawnByLod} = await page.evaluate(() => window.cfdtiles.stats());
    let lod = 0;  // the LoD most drawn regions have, ties the finer
    drawnByLod.forEach((n, l) => {
      if (n > 0 && n >= drawnByLod[lod]) lod = l;
    });
    const ask = await page.evaluate(() => window.cfdtiles.isosurfaceRequest());
    assert.deepEqual({quantity: ask.quantity, value: ask.value, lod: ask.lod, time: ask.time},
                     {quantity: 'p', value: state.params.iso, lod, time});
    const [download] = await Promise.all([page.waitForEvent('download'), page.evaluate(() => {
      const c = [...document.querySelectorAll('.lil-controller')].find((e) => e.textContent.trim() === 'download iso-surface (glTF)');
      c.querySelector('button').click();
    })]);
    assert.match(download.suggestedFilename(), /\.glb$/);
    const bytes = Buffer.concat(await (await download.createReadStream()).toArray());
    const direct = Buffer.from(await (await fetch(new URL(ask.url, server.url))).arrayBuffer());
    assert.ok(bytes.equals(direct), 'the bytes the server gives for the request');
    assert.equal(bytes.toString('latin1', 0, 4), 'glTF');
    const json = JSON.parse(bytes.toString('utf8', 20, 20 + bytes.readUInt32LE(12)));
    assert.deepEqual(json.nodes[0].extras, {quantity: 'p', value: state.params.iso, lod, time});
    assert.ok(json.meshes && json.meshes[0].primitives.length === 1, 'a surface');
    assert.ok(Math.abs(json.nodes[0].translation[0] - 512345.678) < 1000, 'the origin in the translation');
    const report = await validator.validateBytes(new Uint8Array(bytes));
    assert.equal(report.issues.numErrors + report.issues.numWarnings, 0, JSON.stringify(report.issues.messages));
    assert.deepEqual(errors, []);
    await page.close();
  });
});

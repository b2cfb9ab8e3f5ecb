// A time series in the real client (headless Chromium, cfdtiles-serve, a dataset of 4 times made by
// cfdtiles-synth --times + cfdtiles-preprocess build --times all): setTime changes the picture and
// what is fetched, getState().time follows, the URL parameter time opens a time, playback steps
// through the times with the next one fetched ahead. Skips (with the reason) when the binaries or
// the browser are missing.
import assert from 'node:assert/strict';
import {after, before, describe, it} from 'node:test';

import {decodePng} from './png.mjs';
import {launchBrowser, makeDataset, missingPrerequisites, startServer} from './launch.mjs';

const why = missingPrerequisites();
if (why) console.log(`# browser tests skipped: ${why}`);
const TILE = /\/api\/datasets\/([^/]+)\/tiles\/(\d+)\/([^/?]+)\/(\d+)(\?time=([^&]+))?/;

describe('time series in the client (headless Chromium)', {skip: why || false, timeout: 300000}, () => {
  let ds;
  let server;
  let browser;

  before(async () => {
    ds = await makeDataset({
      name: 'series',
      synth: ['--cells', '40,32,16', '--buildings', '2', '--times', '4'],
      regionSize: 50,
      maxLod: 3,
      build: ['--times', 'all'],
    });
    server = await startServer({datasetDirs: {series: ds.dir}});
    browser = await launchBrowser();
  });

  after(async () => {
    if (browser) await browser.close();
    if (server) await server.close();
    if (ds) ds.cleanup();
  });

  async function open(query) {
    const page = await browser.newPage({viewport: {width: 320, height: 240}});
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    const tiles = [];
    page.on('request', (r) => {
      const m = r.url().match(TILE);
      if (m) tiles.push({time: m[6] ? decodeURIComponent(m[6]) : null, quantity: m[3]});
    });
    await page.goto(`${server.url}?dataset=series&quantity=p&mode=volume${query}`);
    await page.waitForFunction(() => window.cfdtiles, null, {timeout: 30000});
    return {page, errors, tiles};
  }

  const shot = async (page) => {
    await page.addStyleTag({content: '#overlay, #panel { display: none !important; }'});
    return decodePng(await page.screenshot({timeout: 120000}));
  };
  const differing = (a, b) => {
    let n = 0;
    for (let i = 0; i < a.data.length; ++i)
      if (a.data[i] !== b.data[i]) n += 1;
    return n;
  };

  it('setTime changes the picture and getState().time follows; the URL opens a time', async () => {
    const {page, errors, tiles} = await open('');
    await page.evaluate(() => window.cfdtiles.ready());
    let state = await page.evaluate(() => window.cfdtiles.getState());
    assert.deepEqual(state.times, ['1', '2', '3', '4']);
    assert.equal(state.time, '1');
    assert.ok(tiles.length > 0 && tiles.every((t) => t.time === '1'), 'every tile of the first time');
    const first = await shot(page);
    tiles.length = 0;
    await page.evaluate(() => window.cfdtiles.setTime('3'));
    const s = await page.evaluate(() => window.cfdtiles.ready());
    state = await page.evaluate(() => window.cfdtiles.getState());
    assert.equal(state.time, '3');
    assert.equal(s.time, '3');
    assert.ok(tiles.length > 0 && tiles.every((t) => t.time === '3'), `fetched: ${JSON.stringify(tiles.slice(0, 3))}`);
    const third = await shot(page);
    assert.ok(differing(first, third) > 1000, 'another time, another picture');
    await assert.rejects(page.evaluate(() => window.cfdtiles.setTime('9')), /unknown time '9'; times: 1 2 3 4/);
    assert.deepEqual(errors, []);
    await page.close();
    // The same time opened from the URL gives the same picture.
    const again = await open('&time=3');
    const s3 = await again.page.evaluate(() => window.cfdtiles.ready());
    assert.equal(s3.time, '3');
    assert.equal(differing(await shot(again.page), third), 0);
    await again.page.close();
  });

  it('plays through every time, fetching the next one ahead, and pauses', async () => {
    const {page, errors, tiles} = await open('');
    await page.evaluate(() => window.cfdtiles.ready());
    const seen = await page.evaluate(async () => {
      const times = new Set();
      window.cfdtiles.setSpeed(4);
      window.cfdtiles.play();
      const t0 = performance.now();
      while (times.size < 4 && performance.now() - t0 < 60000) {
        times.add(window.cfdtiles.getState().time);
        await new Promise((r) => setTimeout(r, 20));
      }
      window.cfdtiles.pause();
      return [...times];
    });
    assert.deepEqual(seen.sort(), ['1', '2', '3', '4']);
    const s = await page.evaluate(() => window.cfdtiles.stats());
    assert.equal(s.playback.playing, false);
    assert.ok(s.playback.steps >= 3, `${s.playback.steps} steps`);
    assert.ok(s.playback.stalls <= s.playback.steps);
    assert.deepEqual([...new Set(tiles.map((t) => t.time))].sort(), ['1', '2', '3', '4']);
    assert.deepEqual(errors, []);
    await page.close();
  });
});

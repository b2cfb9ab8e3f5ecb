// The real app in headless Chromium, once through cfdtiles-serve and once straight from nginx
// serving the dataset directory as static files (docker/nginx/static-pack.conf, no
// cfdtiles-serve: manifest.json + tiles.idx + Range requests into tiles.pack): same draw list,
// the same image (pixel difference under a small tolerance) and the same decoded tiles.
// Skips (with the reason) when nginx, the binaries or the browser are missing.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import {after, before, describe, it} from 'node:test';

import {launchBrowser, makeDataset, missingPrerequisites, startServer, WEB_DIR} from '../browser/launch.mjs';
import {parseIndex} from '../../src/core/static-source.js';

import {missingNginx, startNginx} from './nginx.mjs';

const why = missingNginx() || missingPrerequisites();
if (why) console.log(`# static-vs-server browser test skipped: ${why}`);

const W = 240;
const H = 180;
const QUERY = 'dataset=town&quantity=p&mode=iso';
const CHANNEL_TOLERANCE = 3;  // per 8-bit channel: rounding in blending
const MAX_DIFFERENT = 0.002;  // share of pixels allowed beyond it

describe(
    'the app from a static host renders what it renders from cfdtiles-serve', {skip: why || false, timeout: 240000},
    () => {
      let ds;
      let server;
      let nginx;
      let browser;
      const runs = {};
      const tileKeys = [];

      before(async () => {
        // 200 x 160 x 100 m box, 3 buildings, regions of 50 m: 4 x 4 x 2 regions, LoDs 0-4 (LoD 4
        // mostly inferred, so its tiles are predicted: the workers rebuild them from their chains).
        ds = await makeDataset(
            {name: 'town', synth: ['--cells', '40,32,16', '--buildings', '3'], regionSize: 50, maxLod: 4});
        const index = parseIndex(fs.readFileSync(path.join(ds.dir, 'tiles.idx')));
        assert.ok(index.ok && index.entries.some((e) => e.predicted), 'the dataset holds predicted tiles');
        server = await startServer({datasetDirs: {town: ds.dir}});
        nginx = await startNginx(
            'static-pack.conf', {'/srv/cfdtiles/web': WEB_DIR, '/srv/cfdtiles/datasets/': `${ds.root}/`});
        browser = await launchBrowser();
        const manifest = JSON.parse(fs.readFileSync(path.join(ds.dir, 'manifest.json'), 'utf8'));
        for (const r of manifest.regions)
          for (const q of manifest.quantities)
            for (let lod = 0; lod <= manifest.max_lod; ++lod) tileKeys.push({region: r.id, quantity: q.name, lod});
      });

      after(async () => {
        if (browser) await browser.close();
        if (nginx) await nginx.close();
        if (server) await server.close();
        if (ds) ds.cleanup();
      });

      /** Opens the app, waits until the view is complete; returns its screenshot, stats, requests, tiles. */
      async function capture(url) {
        const page = await browser.newPage({viewport: {width: W, height: H}});
        const errors = [];
        page.on('pageerror', (e) => errors.push(e.message));
        page.on('console', (m) => {
          if (m.type() === 'error') errors.push(m.text());
        });
        const requests = [];
        page.on('request', (r) => requests.push({url: r.url(), range: r.headers().range ?? null}));
        await page.goto(url);
        try {
          await page.waitForFunction(
              () => window.cfdtiles && (window.cfdtiles.stats().dataset || window.cfdtiles.stats().error), null,
              {timeout: 30000});
        } catch (e) {
          throw new Error(`${url}: the app did not open the dataset (${e.message}); page errors: ${errors.join('; ')}`);
        }
        const stats = await page.evaluate(() => window.cfdtiles.ready());
        const png = await page.locator('#view').screenshot();
        const kind = await page.evaluate(() => window.sourceKind);
        const appRequests = requests.slice();  // before the tile comparison's own fetches
        // The analysis tools through this source: a line across the study area and the histogram.
        const analysis = await page.evaluate(async () => {
          const m = window.cfdtiles.getState().manifest;
          const a = m.bounds.min.map((v, k) => v + 0.1 * (m.bounds.max[k] - v));
          const b = m.bounds.max.map((v, k) => v - 0.1 * (v - m.bounds.min[k]));
          return {line: await window.cfdtiles.sampleLine(a, b, 64), histogram: await window.cfdtiles.histogram(16)};
        });
        // Every tile of the dataset, decoded from this page's source the way the worker does.
        const tiles = await page.evaluate(async (keys) => {
          const out = {};
          for (const k of keys) out[`${k.region}/${k.quantity}/${k.lod}`] = await window.decodeVia('town', k);
          return out;
        }, tileKeys);
        await page.close();
        return {png, stats, requests: appRequests, errors, kind, tiles, analysis};
      }

      it('loads the same tiles and draws the same list, the static one with Range requests only', async () => {
        runs.server = await capture(`${server.url}test/static/app.html?${QUERY}`);
        runs.static = await capture(`${nginx.url}test/static/app.html?static=/datasets/town/&${QUERY}`);
        for (const [name, r] of Object.entries(runs)) {
          assert.deepEqual(r.errors, [], `${name}: page errors`);
          assert.equal(r.stats.error, null, `${name}: app error`);
          assert.equal(r.stats.failed, 0, `${name}: failed tiles`);
          assert.ok(r.stats.drawn > 0, `${name}: something drawn`);
        }
        assert.equal(runs.server.kind, 'server');
        assert.equal(runs.static.kind, 'static');
        assert.deepEqual(runs.static.stats.drawnByLod, runs.server.stats.drawnByLod);
        assert.equal(runs.static.stats.uploaded, runs.server.stats.uploaded);
        assert.equal(runs.static.stats.gpuBytes, runs.server.stats.gpuBytes);
        const api = runs.static.requests.filter((r) => r.url.includes('/api/'));
        assert.deepEqual(api, [], 'the static page never asks for the API');
        const packReqs = runs.static.requests.filter((r) => r.url.endsWith('/datasets/town/tiles.pack'));
        // Every tile asked for is fetched, and with it the frames a predicted tile is rebuilt from
        // (its flags tile, ancestors the worker does not hold): the same frames as from the server.
        assert.ok(packReqs.length >= runs.static.stats.requests, 'one pack request per tile at least');
        const serverTiles = runs.server.requests.filter((r) => /\/api\/datasets\/town\/tiles\//.test(r.url));
        assert.equal(new Set(packReqs.map((r) => r.range)).size, new Set(serverTiles.map((r) => r.url)).size,
                     'the same distinct frames as from the server');
        for (const r of packReqs) assert.match(r.range ?? '', /^bytes=\d+-\d+$/);
        const packLog = nginx.log().filter((l) => l.includes('"GET /datasets/town/tiles.pack '));
        assert.ok(packLog.length >= packReqs.length);
        // 206, or 304 where the browser revalidates a range it holds (nginx's default headers
        // leave the pack revalidatable).
        for (const l of packLog) assert.match(l, /" (206|304) /, `nginx answers every pack request with 206: ${l}`);
        assert.ok(packLog.some((l) => /" 206 /.test(l)));
      });

      it('decodes every tile of the dataset to the same values through both sources', () => {
        assert.ok(tileKeys.length > 0);
        for (const k of Object.keys(runs.server.tiles)) {
          const a = runs.server.tiles[k];
          const b = runs.static.tiles[k];
          assert.equal(a.error, undefined, `server ${k}: ${a.error}`);
          assert.equal(b.error, undefined, `static ${k}: ${b.error}`);
          assert.equal(a.status, 200);
          assert.equal(b.status, 206);
          assert.deepEqual(b.shape, a.shape, k);
          assert.equal(b.min, a.min, k);
          assert.equal(b.max, a.max, k);
          assert.deepEqual(b.data, a.data, `${k}: decoded values`);
        }
        assert.equal(Object.keys(runs.static.tiles).length, tileKeys.length);
      });

      it('samples a line and counts the histogram the same through both sources', () => {
        const {server: a, static: b} = runs;
        assert.ok(a.analysis.line.values.filter(Number.isFinite).length > 32, 'the line meets the data');
        assert.deepEqual(b.analysis.line, a.analysis.line);
        assert.ok(a.analysis.histogram.counts.reduce((x, y) => x + y, 0) > 0);
        assert.deepEqual(b.analysis.histogram, a.analysis.histogram);
      });

      it('renders the same image', async () => {
        // Decode both PNG screenshots in a page (no PNG library in node) and compare pixels.
        const page = await browser.newPage();
        const cmp = await page.evaluate(async ([a, b, tolerance]) => {
          const pixels = async (b64) => {
            const bmp = await createImageBitmap(await (await fetch(`data:image/png;base64,${b64}`)).blob());
            const c = new OffscreenCanvas(bmp.width, bmp.height);
            const g = c.getContext('2d');
            g.drawImage(bmp, 0, 0);
            return {w: bmp.width, h: bmp.height, d: g.getImageData(0, 0, bmp.width, bmp.height).data};
          };
          const pa = await pixels(a);
          const pb = await pixels(b);
          if (pa.w !== pb.w || pa.h !== pb.h) return {size: [pa.w, pa.h, pb.w, pb.h]};
          let different = 0;
          let maxDiff = 0;
          const colours = new Set();
          for (let i = 0; i < pa.d.length; i += 4) {
            let m = 0;
            for (let c = 0; c < 3; ++c) m = Math.max(m, Math.abs(pa.d[i + c] - pb.d[i + c]));
            maxDiff = Math.max(maxDiff, m);
            if (m > tolerance) different += 1;
            colours.add((pa.d[i] << 16) | (pa.d[i + 1] << 8) | pa.d[i + 2]);
          }
          return {w: pa.w, h: pa.h, different, maxDiff, colours: colours.size};
        }, [runs.server.png.toString('base64'), runs.static.png.toString('base64'), CHANNEL_TOLERANCE]);
        await page.close();
        assert.equal(cmp.size, undefined, `screenshot sizes ${cmp.size}`);
        assert.equal(cmp.w, W);
        assert.ok(cmp.colours > 50, `the image shows the data (${cmp.colours} colours), not a blank canvas`);
        assert.ok(
            cmp.different <= MAX_DIFFERENT * W * H,
            `${cmp.different} pixels differ by more than ${CHANNEL_TOLERANCE} (max ${cmp.maxDiff})`);
        console.log(`static vs server: ${cmp.different} of ${W * H} pixels differ, max channel diff ${cmp.maxDiff}`);
      });
    });

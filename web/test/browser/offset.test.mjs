// Far from the origin (the extremes of coordinates): the same synthetic case generated twice, once at the
// origin and once offset by 1e7 m in x and y, with 1 mm cells. float32 has a spacing of 1 m at 1e7,
// so a client that put absolute coordinates on the GPU would collapse the whole 32 mm domain into
// one float32 step. The client keeps every GPU position relative to manifest.origin, in doubles
// until then (web/src/render/camera-math.js, renderer.js); this test checks the result pixel by
// pixel: the offset dataset, seen from the same camera pose relative to the data, must render the
// same image as the dataset at the origin (iso-surface and volume modes), and must keep doing so
// while the camera moves in steps of a fifth of a cell (no jitter: each step's image matches the
// origin dataset's, and each step changes the image by a similar amount; absolute float32
// positions would freeze the image and then jump by a whole metre).
//
// Can it fail? Yes: served from a copy of web/ whose renderer uses absolute coordinates
// (CFDTILES_WEB_DIR=/path/to/copy; `origin` forced to [0, 0, 0] in renderer.js and near/far taken
// from the distance to the target in camera-math.js), the first comparison fails: most pixels
// differ (at 200 x 150: 19,870 in iso, 25,278 in volume mode, of 30,000), the offset view being blank.
// With that copy and an offset of 1e4 m (float32 spacing ~1 mm there) the image is blocky (7,500 of
// 19,200 pixels differ) and jitters: per step it changes by 2-3 (origin) against 0.7-28 (offset)
// per pixel, frozen one step and jumping the next, which the step check catches.
// CFDTILES_OFFSET_SHOTS=DIR keeps the screenshots.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import {after, before, describe, it} from 'node:test';

import {launchBrowser, makeDataset, missingPrerequisites, startServer, WEB_DIR} from './launch.mjs';
import {compareImages, decodePng} from './png.mjs';

const why = missingPrerequisites();
if (why) console.log(`# offset test skipped: ${why}`);

const W = 160;
const H = 120;
const OFFSET = [1e7, 1e7, 0];
// 32 x 24 x 16 cells of 1 mm, two buildings; regions of 8 mm (4 x 3 x 2), LoD 0-3, so LoD 3 voxels are the
// cells and every cell centre lies 0.5 mm from any voxel face at every LoD: both datasets bin every
// cell into the same voxel (a centre on a face would go either way with the 2e-9 m spacing of doubles
// at 1e7, and the tiles would differ before the client sees them).
const SYNTH = ['--cells', '32,24,16', '--size', '0.032,0.024,0.016', '--buildings', '2', '--seed', '3'];
// Tolerance, per pixel: the largest RGB channel difference (0-255). Both datasets hold the same values
// up to the float32 rounding of cell centres 1e7 m away (relative 1e-9) and the GPU stores R16F, so
// an iso-surface edge pixel may flip; anything systematic shows in many pixels. Measured on
// SwiftShader: largest difference 1, no pixel over the tolerance, in both modes at all 21 poses.
const PIXEL_TOL = 4;          // a pixel differs when its largest channel difference exceeds this
const MAX_DIFFERING = 0.001;  // share of pixels allowed to differ (19 of 19,200)
const STEPS = 20;
const SHOTS_DIR = process.env.CFDTILES_OFFSET_SHOTS || null;  // set: every screenshot is written there
const STEP = [0.2e-3, 0.1e-3, -0.05e-3];                      // metres per step: 0.23 mm, about a fifth of a cell

describe(
    'a dataset offset by 1e7 m renders like the same dataset at the origin', {skip: why || false, timeout: 120000},
    () => {
      let near;
      let far;
      let server;
      let browser;
      const pages = {};
      const measured = {};

      before(async () => {
        near = await makeDataset({name: 'near', synth: SYNTH, regionSize: 0.008, maxLod: 3});
        far = await makeDataset(
            {name: 'far', synth: [...SYNTH, '--offset', OFFSET.join(',')], regionSize: 0.008, maxLod: 3});
        server = await startServer(
            {datasetDirs: {near: near.dir, far: far.dir}, webDir: process.env.CFDTILES_WEB_DIR || WEB_DIR});
        browser = await launchBrowser();
        // Both pages at once: loading the client and its shaders is most of the set-up time.
        await Promise.all(['near', 'far'].map(async (name) => {
          const page = await browser.newPage({viewport: {width: W, height: H}});
          const errors = [];
          page.on('pageerror', (e) => errors.push(e.message));
          await page.goto(`${server.url}?dataset=${name}&quantity=p&mode=iso`);
          await page.waitForFunction(
              () => window.cfdtiles && (window.cfdtiles.stats().dataset || window.cfdtiles.stats().error), null,
              {timeout: 30000});
          assert.equal(await page.evaluate(() => window.cfdtiles.stats().error), null, `dataset ${name}`);
          // Only the 3D view is compared: the stats overlay, legend and panel show numbers that differ.
          await page.addStyleTag({content: '#overlay, #panel { display: none !important; }'});
          const origin = await page.evaluate(() => window.cfdtiles.getState().manifest.origin);
          pages[name] = {page, errors, origin};
        }));
      });

      after(async () => {
        if (browser) await browser.close();
        if (server) await server.close();
        if (near) near.cleanup();
        if (far) far.cleanup();
        const m = Object.entries(measured).map(([k, v]) => `${k}: max ${v.max}, differing ${v.over}`);
        if (m.length) console.log(`# offset test, largest channel difference per pixel: ${m.join('; ')}`);
      });

      /** Camera pose given relative to the dataset origin, applied in world coordinates (doubles). */
      async function shot(name, rel, settings, step) {
        const {page, origin} = pages[name];
        const add = (v) => v.map((x, k) => origin[k] + x);
        const s = await page.evaluate(({cam, settings}) => {
          const c = window.cfdtiles;
          c.setMode(settings.mode);
          c.setRange(settings.range[0], settings.range[1]);
          c.setIso(settings.iso);
          c.setParams({opacity: settings.opacity});
          c.setCamera(cam);
          return c.ready();
        }, {cam: {position: add(rel.position), target: add(rel.target), up: [0, 0, 1], fov: 50}, settings});
        assert.equal(s.error, null);
        assert.equal(s.missing.length, 0, JSON.stringify(s.missing));
        const png = await page.screenshot();
        if (SHOTS_DIR) fs.writeFileSync(path.join(SHOTS_DIR, `${name}-${settings.mode}-${step}.png`), png);
        return {image: decodePng(png), drawn: s.drawnByLod.join(',')};
      }

      /** Pixels that differ from the top-left corner (background) by more than the tolerance. */
      function foreground(img) {
        let k = 0;
        for (let p = 0; p < img.width * img.height; ++p) {
          let m = 0;
          for (let c = 0; c < 3; ++c) m = Math.max(m, Math.abs(img.data[4 * p + c] - img.data[c]));
          if (m > PIXEL_TOL) ++k;
        }
        return k;
      }

      function record(label, d) {
        const over = d.over(PIXEL_TOL);
        const m = measured[label] || {max: 0, over: 0};
        measured[label] = {max: Math.max(m.max, d.max), over: Math.max(m.over, over)};
        return over;
      }

      const POSE = {position: [-0.014, -0.024, 0.014], target: [0.001, 0.001, -0.004]};
      const MODES = [
        {mode: 'iso', iso: 0.45, range: [-1, 2], opacity: 0.05},
        {mode: 'volume', iso: 0.45, range: [-0.5, 1.5], opacity: 0.15},
      ];

      for (const settings of MODES) {
        it(`${settings.mode}: same image, and no jitter over ${STEPS} camera steps of 0.23 mm`, async () => {
          const nearSteps = [];
          const farSteps = [];
          for (let i = 0; i <= STEPS; ++i) {
            const rel = {
              position: POSE.position.map((x, k) => x + i * STEP[k]),
              target: POSE.target.map((x, k) => x + i * STEP[k]),
            };
            const [a, b] = await Promise.all([shot('near', rel, settings, i), shot('far', rel, settings, i)]);
            assert.equal(b.drawn, a.drawn, `step ${i}: the same LoDs are drawn`);
            const d = compareImages(a.image, b.image);
            const over = record(settings.mode, d);
            assert.ok(
                over <= MAX_DIFFERING * d.pixels,
                `step ${i}: ${over} of ${d.pixels} pixels differ by more than ${PIXEL_TOL} (max ${d.max})`);
            nearSteps.push(a.image);
            farSteps.push(b.image);
            if (i === 0) {
              assert.ok(foreground(a.image) > 0.05 * d.pixels, 'the view shows the data, not only background');
              continue;
            }
            // The motion is visible (else "no jitter" would be vacuous) and the offset dataset
            // moved by as much as the one at the origin (frozen-then-jumping images would not).
            const moveNear = compareImages(nearSteps[i - 1], a.image).mean;
            const moveFar = compareImages(farSteps[i - 1], b.image).mean;
            assert.ok(moveNear > 0, `step ${i}: the camera step changes the image`);
            assert.ok(
                Math.abs(moveFar - moveNear) <= 0.1 * moveNear + 0.05,
                `step ${i}: the image changed by ${moveFar.toFixed(3)} (offset) vs ${
                    moveNear.toFixed(3)} (origin) per pixel`);
          }
          assert.deepEqual(pages.near.errors, []);
          assert.deepEqual(pages.far.errors, []);
        });
      }
    });

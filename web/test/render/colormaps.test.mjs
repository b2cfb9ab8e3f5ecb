import assert from 'node:assert/strict';
import {describe, it} from 'node:test';

import {colormapLUT, COLORMAPS, sampleColormap} from '../../src/render/colormaps.js';

const to8 = (c) => c.map((v) => Math.round(v * 255));

describe('colormaps', () => {
  it('viridis has matplotlib\'s end and middle colours', () => {
    assert.deepEqual(to8(sampleColormap('viridis', 0)), [68, 1, 84]);
    assert.deepEqual(to8(sampleColormap('viridis', 1)), [253, 231, 37]);
    assert.deepEqual(to8(sampleColormap('viridis', 0.5)), [33, 144, 140]);
  });
  it('cool-to-warm is Moreland\'s: blue, grey 221, red', () => {
    assert.deepEqual(to8(sampleColormap('coolwarm', 0)), [59, 76, 192]);
    assert.deepEqual(to8(sampleColormap('coolwarm', 0.5)), [221, 221, 221]);
    assert.deepEqual(to8(sampleColormap('coolwarm', 1)), [180, 4, 38]);
  });
  it('fast runs from dark blue through pale yellow to dark red', () => {
    const [lo, mid, hi] = [0, 0.5, 1].map((t) => to8(sampleColormap('fast', t)));
    assert.ok(lo[2] > lo[0] && lo[2] > 100, `low end ${lo}`);
    assert.ok(mid.every((v) => v > 190), `middle ${mid}`);
    assert.ok(hi[0] > hi[1] && hi[0] > 130, `high end ${hi}`);
  });
  it('viridis lightness rises monotonically (perceptual ordering)', () => {
    const luma = (c) => 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    let prev = -1;
    for (let i = 0; i <= 100; ++i) {
      const l = luma(sampleColormap('viridis', i / 100));
      assert.ok(l > prev, `t=${i / 100}`);
      prev = l;
    }
  });
  it('clamps t, maps NaN to the low end, and rejects unknown names', () => {
    for (const name of Object.keys(COLORMAPS)) {
      assert.deepEqual(sampleColormap(name, -3), sampleColormap(name, 0));
      assert.deepEqual(sampleColormap(name, 7), sampleColormap(name, 1));
      assert.deepEqual(sampleColormap(name, NaN), sampleColormap(name, 0));
    }
    assert.throws(() => sampleColormap('jet', 0.5), /unknown colormap "jet"/);
  });
  it('builds a 256-entry RGBA lookup table', () => {
    const lut = colormapLUT('viridis');
    assert.equal(lut.length, 1024);
    assert.deepEqual([...lut.slice(0, 4)], [68, 1, 84, 255]);
    assert.deepEqual([...lut.slice(1020)], [253, 231, 37, 255]);
  });
});

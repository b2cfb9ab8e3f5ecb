import assert from 'node:assert/strict';
import {describe, it} from 'node:test';

import {formatTicks, legendTicks, prettyUnits} from '../../src/render/legend.js';

describe('legendTicks', () => {
  it('gives 1-2-5 steps inside the range, close to the asked count', () => {
    assert.deepEqual(legendTicks(0, 1, 5), [0, 0.2, 0.4, 0.6, 0.8, 1]);
    assert.deepEqual(legendTicks(-12.3, 45.6, 5), [-10, 0, 10, 20, 30, 40]);
    assert.deepEqual(legendTicks(-1, 1, 5), [-1, -0.5, 0, 0.5, 1]);
    assert.deepEqual(legendTicks(0, 7, 5), [0, 2, 4, 6]);
    assert.deepEqual(legendTicks(99990, 100050, 4), [100000, 100020, 100040]);
  });
  it('every tick is a multiple of a 1/2/5 step and lies in [min, max]', () => {
    for (const [a, b] of [[0.013, 0.71], [-3e-5, 8e-5], [101325, 101900], [-7, -2], [0, 1234567]]) {
      const t = legendTicks(a, b, 5);
      assert.ok(t.length >= 3 && t.length <= 8, `${a}..${b}: ${t}`);
      const step = t[1] - t[0];
      const mant = step / 10 ** Math.floor(Math.log10(step) + 1e-9);
      assert.ok([1, 2, 5].some((m) => Math.abs(mant - m) < 1e-6), `step ${step}`);
      for (const v of t) {
        assert.ok(v >= a && v <= b, `${v} outside ${a}..${b}`);
        assert.ok(Math.abs(v / step - Math.round(v / step)) < 1e-6);
      }
    }
  });
  it('handles reversed, degenerate and non-finite ranges', () => {
    assert.deepEqual(legendTicks(1, 0, 5), [0, 0.2, 0.4, 0.6, 0.8, 1]);
    assert.deepEqual(legendTicks(3, 3, 5), [3]);
    assert.deepEqual(legendTicks(NaN, 1, 5), []);
    assert.deepEqual(legendTicks(0, Infinity, 5), []);
  });
});

describe('formatTicks', () => {
  it('uses as many decimals as the step needs, alike for all ticks', () => {
    assert.deepEqual(formatTicks([0, 0.2, 0.4]), ['0', '0.2', '0.4']);
    assert.deepEqual(formatTicks([-1, -0.5, 0, 0.5, 1]), ['-1.0', '-0.5', '0', '0.5', '1.0']);
    assert.deepEqual(formatTicks([100000, 100020]), ['100000', '100020']);
  });
  it('switches to exponents for very large and very small values', () => {
    assert.deepEqual(formatTicks([2e6, 4e6]), ['2e+6', '4e+6']);
    assert.deepEqual(formatTicks([1e-7, 1.5e-7]), ['1.0e-7', '1.5e-7']);
  });
});

describe('prettyUnits', () => {
  it('writes exponents as superscripts', () => {
    assert.equal(prettyUnits('m^2 s^-2'), 'm\u00b2 s\u207b\u00b2');
    assert.equal(prettyUnits('kg m^-3'), 'kg m\u207b\u00b3');
    assert.equal(prettyUnits('m s^-1'), 'm s\u207b\u00b9');
    assert.equal(prettyUnits('K'), 'K');
    assert.equal(prettyUnits(''), '');
  });
});

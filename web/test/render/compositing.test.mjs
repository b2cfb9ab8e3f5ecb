import assert from 'node:assert/strict';
import {describe, it} from 'node:test';

import {compositeRay, compositeStep, correctOpacity, over} from '../../src/render/compositing.js';

const constant = (colour, alpha) => () => ({colour, alpha});

describe('front-to-back compositing (eq. 3.5/3.6)', () => {
  it('one step follows eq. 3.6 for alpha and premultiplies colour', () => {
    const acc = compositeStep({r: 0.1, g: 0, b: 0, a: 0.4}, [1, 0.5, 0], 0.5);
    assert.ok(Math.abs(acc.a - (0.4 + 0.6 * 0.5)) < 1e-15);
    assert.ok(Math.abs(acc.r - (0.1 + 0.3)) < 1e-15 && Math.abs(acc.g - 0.15) < 1e-15);
  });
  it('corrects opacity for the step length', () => {
    assert.ok(Math.abs(correctOpacity(0.3, 1, 1) - 0.3) < 1e-15);
    assert.ok(Math.abs(correctOpacity(0.3, 2, 1) - (1 - 0.7 ** 2)) < 1e-15);
    assert.ok(Math.abs(correctOpacity(0.3, 0.5, 1) - (1 - Math.sqrt(0.7))) < 1e-15);
    assert.equal(correctOpacity(0, 3, 1), 0);
    assert.equal(correctOpacity(1, 0.1, 1), 1);
  });
  it('a constant medium gives 1-(1-a)^(L/ds0) whatever the step and jitter', () => {
    const a = 0.05, ds0 = 0.1, L = 2.3;
    const want = 1 - (1 - a) ** (L / ds0);
    for (const ds of [0.013, 0.05, 0.1, 0.37]) {
      for (const jitter of [0.01, 0.5, 0.99]) {
        const acc = compositeRay(0, L, ds, ds0, jitter, constant([1, 1, 1], a), 1.1);
        assert.ok(Math.abs(acc.a - want) < 1e-12, `ds ${ds} jitter ${jitter}: ${acc.a} vs ${want}`);
        assert.ok(Math.abs(acc.r - want) < 1e-12);
      }
    }
  });
  it('a smooth medium converges as steps shrink', () => {
    const sample = (t) => ({colour: [t / 3, 1 - t / 3, 0.5], alpha: 0.2 * Math.exp(-((t - 1.5) ** 2))});
    const ref = compositeRay(0, 3, 0.001, 0.05, 0.5, sample, 2);
    let prevErr = Infinity;
    for (const ds of [0.2, 0.1, 0.05, 0.025]) {
      const acc = compositeRay(0, 3, ds, 0.05, 0.5, sample, 2);
      const err = Math.abs(acc.r - ref.r) + Math.abs(acc.g - ref.g) + Math.abs(acc.a - ref.a);
      assert.ok(err < 0.02, `ds ${ds}: error ${err}`);
      assert.ok(err < prevErr);
      prevErr = err;
    }
  });
  it('two boxes composited front-to-back inside and "over" between equal one ray', () => {
    const sample = (t) => ({colour: [Math.sin(t) ** 2, 0.3, t / 4], alpha: 0.1 + 0.05 * t});
    const whole = compositeRay(0, 4, 0.25, 0.1, 1, sample, 2);
    const near = compositeRay(0, 2, 0.25, 0.1, 1, sample, 2);
    const far = compositeRay(2, 4, 0.25, 0.1, 1, sample, 2);
    const both = over(near, far);
    for (const k of ['r', 'g', 'b', 'a']) assert.ok(Math.abs(both[k] - whole[k]) < 1e-12, k);
  });
  it('stops early once opaque', () => {
    let calls = 0;
    compositeRay(0, 100, 0.1, 0.1, 1, () => (++calls, {colour: [1, 1, 1], alpha: 0.5}), 0.995);
    assert.ok(calls <= 9, `${calls} samples`);
  });
});

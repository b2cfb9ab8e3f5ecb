import assert from 'node:assert/strict';
import {describe, it} from 'node:test';

import {fromHalf, toHalf, toHalfArray} from '../../src/core/half.js';

describe('float32 -> half conversion', () => {
  it('encodes exact values exactly', () => {
    assert.equal(toHalf(0), 0);
    assert.equal(toHalf(-0), 0x8000);
    assert.equal(toHalf(1), 0x3c00);
    assert.equal(toHalf(-2), 0xc000);
    assert.equal(toHalf(0.5), 0x3800);
    assert.equal(toHalf(65504), 0x7bff);
    assert.equal(toHalf(2 ** -24), 0x0001);  // smallest subnormal
    assert.equal(toHalf(2 ** -14), 0x0400);  // smallest normal
  });
  it('rounds to nearest even and overflows to infinity', () => {
    assert.equal(toHalf(1 + 2 ** -11), 0x3c00);      // halfway, even stays
    assert.equal(toHalf(1 + 3 * 2 ** -11), 0x3c02);  // halfway, rounds up to even
    assert.equal(toHalf(65520), 0x7c00);
    assert.equal(toHalf(1e6), 0x7c00);
    assert.equal(toHalf(-Infinity), 0xfc00);
    assert.equal(toHalf(2 ** -26), 0);
  });
  it('keeps NaN a NaN', () => {
    assert.ok(Number.isNaN(fromHalf(toHalf(NaN))));
  });
  it('round-trips [0,1] within half precision (relative 2^-11)', () => {
    const src = Float32Array.from({length: 2001}, (_, i) => i / 2000);
    const h = toHalfArray(src);
    for (let i = 0; i < src.length; ++i) {
      const back = fromHalf(h[i]);
      assert.ok(Math.abs(back - src[i]) <= Math.max(src[i] * 2 ** -11, 2 ** -25), `${src[i]} -> ${back}`);
    }
  });
});

describe('toHalfArray', () => {
  it('gives what toHalf gives, bit for bit, on every class of float32', async () => {
    const {rng} = await import('./sim-harness.mjs');
    const r = rng(3);
    const f = new Float32Array(200000);
    const u = new Uint32Array(f.buffer);
    for (let i = 0; i < u.length; ++i) u[i] = Math.floor(r() * 2 ** 32);  // any bit pattern
    const edges = [0, -0, 1, 65504, 65519.99, 65520, 2 ** -14, 2 ** -14 * (1 - 2 ** -12), 2 ** -24, 2 ** -25, NaN,
                   Infinity, -Infinity, 1 + 2 ** -11, 1 + 3 * 2 ** -11];
    f.set(edges);
    for (let i = edges.length; i < 100000; ++i) f[i] = (r() - 0.5) * 2 ** (r() * 40 - 20);  // mostly normal halves
    const h = toHalfArray(f);
    for (let i = 0; i < f.length; ++i) {
      if (Number.isNaN(f[i])) assert.ok(Number.isNaN(fromHalf(h[i])));
      else assert.equal(h[i], toHalf(f[i]), `${f[i]}`);
    }
  });
});

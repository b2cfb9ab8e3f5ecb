// flagAwareTrilinear (src/core/texcoord.js), the JS reference of the ray-marcher's flag-aware
// sampler: trilinear over the 8 texels around a sample, the inferred ones (flag bit 0: no cell
// centre, value copied from the parent LoD) left out and the weights of the measured ones
// renormalised; plain trilinear when none of them is measured.
//
// The reference below is written independently: tent weights max(0, 1 - |t - i|) summed over
// every texel of the tile, not the 8-corner enumeration of the implementation, so a wrong
// corner, axis order, clamp or weight shows as a mismatch.
//
// Can it fail? Yes, the last block runs the same comparison on broken variants and expects
// mismatches: without the renormalisation (returning sum(w v) over the measured texels, not
// divided by their weight sum) a sample with 3 measured texels of weights summing to 0.4 comes
// out at 0.4 times the right value, i.e. shrinks towards 0 wherever inferred texels are near;
// with inferred texels kept (plain trilinear) the inferred values leak in.
import assert from 'node:assert/strict';
import {describe, it} from 'node:test';

import {flagAwareTrilinear} from '../../src/core/texcoord.js';
import {rng} from '../core/sim-harness.mjs';

const INFERRED = 1;
const CLAMPED = 2;  // halo voxel copied by clamping: not "inferred", so it counts as measured

function randomTile(rand, edge, inferredShare) {
  const n = edge ** 3;
  const values = new Float32Array(n);
  const flags = new Uint8Array(n);
  for (let i = 0; i < n; ++i) {
    values[i] = rand() * 200 - 100;
    flags[i] = (rand() < inferredShare ? INFERRED : 0) | (rand() < 0.2 ? CLAMPED : 0);
  }
  return {values, flags};
}

/** Brute force: tent weights over the whole tile; measured-only, renormalised, else plain. */
function reference(values, flags, edge, tc) {
  const t = tc.map((u) => Math.min(Math.max(u * edge - 0.5, 0), edge - 1));
  let plain = 0, measured = 0, wsum = 0;
  for (let k = 0; k < edge; ++k)
    for (let j = 0; j < edge; ++j)
      for (let i = 0; i < edge; ++i) {
        const w = Math.max(0, 1 - Math.abs(t[0] - i)) * Math.max(0, 1 - Math.abs(t[1] - j)) *
            Math.max(0, 1 - Math.abs(t[2] - k));
        if (w <= 0) continue;
        const at = i + edge * (j + edge * k);
        plain += w * values[at];
        if ((flags[at] & INFERRED) === 0) {
          measured += w * values[at];
          wsum += w;
        }
      }
  return {value: wsum > 0 ? measured / wsum : plain, plain, wsum};
}

const close = (a, b) => Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(b));

/**
 * Compares fn with the reference on `count` random samples of random tiles (edges 3..10, some
 * samples outside [0,1] to exercise the clamp); returns the mismatches.
 */
function mismatches(fn, {seed, count, inferredShare}) {
  const rand = rng(seed);
  const bad = [];
  for (let s = 0; s < count; ++s) {
    const edge = 3 + Math.floor(rand() * 8);
    const {values, flags} = randomTile(rand, edge, inferredShare);
    for (let q = 0; q < 20; ++q) {
      const tc = [0, 1, 2].map(() => rand() * 1.2 - 0.1);
      const want = reference(values, flags, edge, tc).value;
      const got = fn(values, flags, edge, tc);
      if (!close(got, want)) bad.push({edge, tc, got, want});
    }
  }
  return bad;
}

/** The implementation with one step removed, to show the comparison catches it. */
function brokenVariant({renormalise, skipInferred}) {
  return (values, flags, edge, tc) => {
    const t = tc.map((u) => Math.min(Math.max(u * edge - 0.5, 0), edge - 1));
    const lo = t.map(Math.floor), f = t.map((x, d) => x - lo[d]);
    let plain = 0, measured = 0, wsum = 0;
    for (let c = 0; c < 8; ++c) {
      let w = 1, at = 0;
      for (let d = 2; d >= 0; --d) {
        const hi = (c >> d) & 1;
        w *= hi ? f[d] : 1 - f[d];
        at = at * edge + (hi ? Math.min(lo[d] + 1, edge - 1) : lo[d]);
      }
      if (w === 0) continue;
      plain += w * values[at];
      if (!skipInferred || (flags[at] & INFERRED) === 0) {
        measured += w * values[at];
        wsum += w;
      }
    }
    return wsum > 0 ? (renormalise ? measured / wsum : measured) : plain;
  };
}

describe('flag-aware trilinear reference (flagAwareTrilinear)', () => {
  it('matches a brute-force reference on random tiles with random flags', () => {
    for (const inferredShare of [0.1, 0.5, 0.9]) {
      const bad = mismatches(flagAwareTrilinear, {seed: 7 + Math.round(inferredShare * 10), count: 60, inferredShare});
      assert.deepEqual(bad, [], `inferred share ${inferredShare}: ${JSON.stringify(bad.slice(0, 3))}`);
    }
  });

  it('with every texel measured, or every texel inferred, is plain trilinear', () => {
    const rand = rng(11);
    for (let s = 0; s < 40; ++s) {
      const edge = 3 + Math.floor(rand() * 6);
      const {values} = randomTile(rand, edge, 0);
      const measured = new Uint8Array(edge ** 3).map(() => (rand() < 0.5 ? CLAMPED : 0));
      const inferred = new Uint8Array(edge ** 3).fill(INFERRED);
      for (let q = 0; q < 20; ++q) {
        const tc = [rand(), rand(), rand()];
        const {plain} = reference(values, measured, edge, tc);
        assert.ok(close(flagAwareTrilinear(values, measured, edge, tc), plain), `all measured at ${tc}`);
        assert.ok(close(flagAwareTrilinear(values, inferred, edge, tc), plain), `all inferred at ${tc}`);
      }
    }
  });

  it('ignores inferred values wherever a measured texel is among the 8 (checkerboard)', () => {
    // Measured texels 0.25, inferred ones 0.9 in a 3D checkerboard: every 2x2x2 block holds
    // measured texels, so the flag-aware field is 0.25 everywhere, where plain trilinear is not.
    const edge = 6, values = new Float32Array(edge ** 3), flags = new Uint8Array(edge ** 3);
    for (let k = 0; k < edge; ++k)
      for (let j = 0; j < edge; ++j)
        for (let i = 0; i < edge; ++i) {
          const inferred = (i + j + k) % 2 === 1;
          values[i + edge * (j + edge * k)] = inferred ? 0.9 : 0.25;
          flags[i + edge * (j + edge * k)] = inferred ? INFERRED : 0;
        }
    const rand = rng(5);
    let plainDiffers = 0;
    for (let q = 0; q < 500; ++q) {
      const tc = [rand(), rand(), rand()];
      assert.ok(close(flagAwareTrilinear(values, flags, edge, tc), 0.25), `at ${tc}`);
      if (reference(values, flags, edge, tc).plain > 0.3) ++plainDiffers;
    }
    assert.ok(plainDiffers > 400, `plain trilinear mixes in the inferred 0.9 (${plainDiffers} of 500)`);
  });

  it('on a texel centre returns that texel, measured or not', () => {
    // edge 8: (i + 0.5) / 8 * 8 - 0.5 is exactly i, so only one texel has a non-zero weight.
    // An inferred texel's own value comes back there (no measured texel has weight > 0, so the
    // plain fallback applies, as in the shader and preprocess/accuracy/src/sampler.cpp), while
    // 1e-6 texel away its measured neighbour takes over: the rule is discontinuous at inferred
    // texel centres, a set of measure zero for a ray-marcher.
    const edge = 8, rand = rng(3);
    const {values, flags} = randomTile(rand, edge, 0.5);
    for (let s = 0; s < 100; ++s) {
      const ijk = [0, 1, 2].map(() => Math.floor(rand() * edge));
      const at = ijk[0] + edge * (ijk[1] + edge * ijk[2]);
      assert.equal(flagAwareTrilinear(values, flags, edge, ijk.map((i) => (i + 0.5) / edge)), values[at]);
    }
    const v = new Float32Array(edge ** 3).fill(5), fl = new Uint8Array(edge ** 3).fill(INFERRED);
    const centre = 3 + 8 * (3 + 8 * 3);
    v[centre] = 100;     // inferred, at texel (3,3,3)
    fl[centre + 1] = 0;  // its +x neighbour (4,3,3) is measured, value 5
    const tc = [3.5 / 8, 3.5 / 8, 3.5 / 8];
    assert.equal(flagAwareTrilinear(v, fl, edge, tc), 100);
    assert.ok(close(flagAwareTrilinear(v, fl, edge, [(3.5 + 1e-6) / 8, tc[1], tc[2]]), 5));
  });

  it('clamps at the tile border like CLAMP_TO_EDGE', () => {
    const edge = 6, rand = rng(9);
    const {values, flags} = randomTile(rand, edge, 0.5);
    const lo = 0.5 / edge, hi = 1 - 0.5 / edge;
    for (let s = 0; s < 100; ++s) {
      const tc = [rand(), rand(), rand()];
      for (let d = 0; d < 3; ++d) {
        for (const [outside, border] of [[-0.2, lo], [0, lo], [lo * 0.5, lo], [1, hi], [1.3, hi]]) {
          const a = [...tc], b = [...tc];
          a[d] = outside;
          b[d] = border;
          assert.equal(flagAwareTrilinear(values, flags, edge, a), flagAwareTrilinear(values, flags, edge, b));
        }
      }
    }
    // The corner texel itself, from outside the tile on every axis.
    assert.equal(flagAwareTrilinear(values, flags, edge, [1.5, 1.5, 1.5]), values[edge ** 3 - 1]);
    assert.equal(flagAwareTrilinear(values, flags, edge, [-1, -1, -1]), values[0]);
  });

  it('the comparison catches a missing renormalisation or inferred texels kept', () => {
    const opts = {seed: 21, count: 40, inferredShare: 0.5};
    // The harness itself: a faithful re-implementation passes.
    assert.deepEqual(mismatches(brokenVariant({renormalise: true, skipInferred: true}), opts), []);
    const noRenorm = mismatches(brokenVariant({renormalise: false, skipInferred: true}), opts);
    const keepsInferred = mismatches(brokenVariant({renormalise: true, skipInferred: false}), opts);
    // 800 samples each; most (about 650 of 800: a clamped axis halves the texels) have some inferred texel with a
    // non-zero weight among the 8.
    assert.ok(noRenorm.length > 400, `without renormalisation: ${noRenorm.length} of 800 differ`);
    assert.ok(keepsInferred.length > 400, `with inferred texels kept: ${keepsInferred.length} of 800 differ`);
    // Without renormalisation the value shrinks by the measured weight sum (here < 1).
    const m = noRenorm[0];
    assert.ok(Math.abs(m.got) < Math.abs(m.want), JSON.stringify(m));
  });
});

import assert from 'node:assert/strict';
import {describe, it} from 'node:test';

import {haloTexcoord, haloTexcoordTransform, lodFromShape, stepLength} from '../../src/core/texcoord.js';

// What GL's linear filtering with CLAMP_TO_EDGE returns for a 1D texture at u.
function sampleLinear(texels, u) {
  const n = texels.length;
  const x = Math.min(Math.max(u * n - 0.5, 0), n - 1);
  const i = Math.min(Math.floor(x), n - 2);
  const f = x - i;
  return texels[i] * (1 - f) + texels[i + 1] * f;
}

// 1D tile of region [r0, r0 + 1] at LoD lod with halo h for field f (halo = neighbour's voxels).
function tile1d(f, r0, lod, h) {
  const n = 2 ** lod;
  return Array.from({length: n + 2 * h}, (_, i) => f(r0 + (i - h + 0.5) / n));
}

describe('halo texture coordinates', () => {
  it('puts voxel centres on texel centres', () => {
    for (const lod of [0, 2, 5]) {
      for (const h of [0, 1]) {
        const n = 2 ** lod;
        for (let v = 0; v < n; ++v) {
          const u = haloTexcoord((v + 0.5) / n, lod, h);
          assert.ok(Math.abs(u - (v + h + 0.5) / (n + 2 * h)) < 1e-12);
        }
      }
    }
  });
  it('the shader transform equals the formula', () => {
    const {scale, offset} = haloTexcoordTransform(3, 1);
    for (const p of [0, 0.3, 1]) assert.ok(Math.abs(p * scale + offset - haloTexcoord(p, 3, 1)) < 1e-12);
  });
  it('is continuous across a region boundary with a halo, not without', () => {
    const f = (x) => 3 * x + 1;  // linear field, regions [0,1] and [1,2]
    for (const lod of [1, 3, 5]) {
      const a1 = tile1d(f, 0, lod, 1), b1 = tile1d(f, 1, lod, 1);
      const jump1 = Math.abs(sampleLinear(a1, haloTexcoord(1, lod, 1)) - sampleLinear(b1, haloTexcoord(0, lod, 1)));
      assert.ok(jump1 < 1e-12, `lod ${lod} halo 1 jump ${jump1}`);
      // With a halo a linear field is reproduced exactly everywhere, edges included.
      assert.ok(Math.abs(sampleLinear(a1, haloTexcoord(1, lod, 1)) - f(1)) < 1e-12);
      const a0 = tile1d(f, 0, lod, 0), b0 = tile1d(f, 1, lod, 0);
      const jump0 = Math.abs(sampleLinear(a0, haloTexcoord(1, lod, 0)) - sampleLinear(b0, haloTexcoord(0, lod, 0)));
      assert.ok(Math.abs(jump0 - 3 / 2 ** lod) < 1e-12, `lod ${lod} halo 0 jump ${jump0}`);
    }
  });
  it('reads the LoD from the tile edge', () => {
    assert.equal(lodFromShape(34, 1), 5);
    assert.equal(lodFromShape(32, 0), 5);
    assert.equal(lodFromShape(3, 1), 0);
    assert.equal(lodFromShape(33, 1), -1);
    assert.equal(lodFromShape(2, 1), -1);
  });
  it('step length follows the voxel size of the drawn LoD', () => {
    assert.equal(stepLength([0, 0, 0], [64, 32, 64], 5, 2), 0.5);
    assert.equal(stepLength([0, 0, 0], [64, 32, 64], 3, 2), 2);
    // Coarse LoDs are sampled at least 8 x stepsPerVoxel times per edge.
    assert.equal(stepLength([0, 0, 0], [64, 64, 64], 0, 1), 8);
    assert.equal(stepLength([0, 0, 0], [64, 64, 64], 2, 2), 4);
  });
});

import assert from 'node:assert/strict';
import {describe, it} from 'node:test';

import {arrowMesh, BARB_STRIDE, generateBarbs} from '../../src/render/barbs.js';

// Vector tile (halo h) of region [lo, hi] at LoD lod with U = f(x, y, z) at voxel centres.
function vectorTile(lod, h, lo, hi, f) {
  const n = 2 ** lod, N = n + 2 * h;
  const data = new Float32Array(N * N * N * 3);
  const centre = (q, a) => lo[a] + (q - h + 0.5) * ((hi[a] - lo[a]) / n);
  for (let k = 0; k < N; ++k)
    for (let j = 0; j < N; ++j)
      for (let i = 0; i < N; ++i) {
        data.set(f(centre(i, 0), centre(j, 1), centre(k, 2)), ((k * N + j) * N + i) * 3);
      }
  return {data, shape: [N, N, N, 3], halo: h};
}

const lo = [100, 200, 0], hi = [108, 204, 6];
const field = (x, y, z) => [x - 104, 0.5 * (y - 202), Math.sin(z)];

describe('barb instances', () => {
  it('one instance per own voxel at its centre, halo skipped', () => {
    for (const h of [0, 1]) {
      const t = vectorTile(2, h, lo, hi, field);
      const {instances, count} = generateBarbs(t, {boundsMin: lo, boundsMax: hi});
      assert.equal(count, 64);
      assert.equal(instances.length, 64 * BARB_STRIDE);
      // First instance: voxel (0,0,0), centre lo + half a voxel.
      assert.deepEqual([...instances.slice(0, 3)], [101, 200.5, 0.75]);
      const want = field(101, 200.5, 0.75);
      for (let k = 0; k < 3; ++k) assert.ok(Math.abs(instances[3 + k] - want[k]) < 1e-6);
    }
  });
  it('counts the voxels passing the x, y, z and magnitude filters', () => {
    const t = vectorTile(3, 1, lo, hi, field);
    const filter = {x: [-3, 2.5], y: [-0.6, 1], z: [-0.5, 2], mag: [0.5, 3]};
    const n = 8;
    let want = 0;
    for (let k = 0; k < n; ++k)
      for (let j = 0; j < n; ++j)
        for (let i = 0; i < n; ++i) {
          const u = field(lo[0] + (i + 0.5), lo[1] + (j + 0.5) * 0.5, lo[2] + (k + 0.5) * 0.75);
          const m = Math.hypot(...u);
          const ok =
              u[0] >= -3 && u[0] <= 2.5 && u[1] >= -0.6 && u[1] <= 1 && u[2] >= -0.5 && u[2] <= 2 && m >= 0.5 && m <= 3;
          if (ok) ++want;
        }
    assert.ok(want > 20 && want < 500, `test field should be partly filtered (${want})`);
    assert.equal(generateBarbs(t, {boundsMin: lo, boundsMax: hi, filter}).count, want);
    // Each range alone filters something.
    for (const key of Object.keys(filter)) {
      assert.ok(generateBarbs(t, {boundsMin: lo, boundsMax: hi, filter: {[key]: filter[key]}}).count < 512, key);
    }
  });
  it('hides inferred voxels unless asked, and clips by the slice plane', () => {
    const t = vectorTile(2, 1, lo, hi, field);
    const N = 6, flags = new Uint8Array(N * N * N);
    flags[((1 * N + 1) * N) + 1] = 1;      // own voxel (0,0,0)
    flags[((2 * N + 3) * N) + 4] = 1 | 2;  // own voxel (3,2,1)
    flags[0] = 1;                          // a halo voxel: irrelevant
    flags[((1 * N + 1) * N) + 2] = 2;      // clamped-halo bit alone does not hide
    const base = {boundsMin: lo, boundsMax: hi, flags};
    assert.equal(generateBarbs(t, base).count, 62);
    assert.equal(generateBarbs(t, {...base, showInferred: true}).count, 64);
    // Keep x <= 104 (the region's middle): half the voxels.
    assert.equal(generateBarbs(t, {...base, showInferred: true, slice: {normal: [1, 0, 0], d: -104}}).count, 32);
  });
  it('skips NaN vectors and refuses scalar tiles', () => {
    const t = vectorTile(1, 0, lo, hi, () => [NaN, 0, 0]);
    assert.equal(generateBarbs(t, {boundsMin: lo, boundsMax: hi}).count, 0);
    assert.throws(
        () => generateBarbs({data: new Float32Array(8), shape: [2, 2, 2, 1], halo: 0}, {boundsMin: lo, boundsMax: hi}),
        /vector tile/);
  });
  it('the arrow mesh spans x in [0, 1] with unit normals', () => {
    const m = arrowMesh();
    assert.equal(m.length % 18, 0);  // whole triangles of 6 floats per vertex
    let minX = Infinity, maxX = -Infinity;
    for (let i = 0; i < m.length; i += 6) {
      minX = Math.min(minX, m[i]);
      maxX = Math.max(maxX, m[i]);
      assert.ok(Math.abs(Math.hypot(m[i + 3], m[i + 4], m[i + 5]) - 1) < 1e-6);
    }
    assert.equal(minX, 0);
    assert.equal(maxX, 1);
  });
});

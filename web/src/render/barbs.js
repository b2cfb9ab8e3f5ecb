// Barb instances (thesis 3.4.2 "Barbs", alg. 5.1): one arrow per voxel of the
// drawn LoD, placed at the voxel centre, carrying the voxel's vector. Voxels
// outside the user's x/y/z/magnitude ranges (thesis Fig. 4.12), voxels whose
// value was inferred from the parent LoD (unless asked for), and voxels on the
// clipped side of the slice plane get no instance. Done on the CPU once per
// (tile, filter) change; the GPU then draws all of a region's barbs in one
// instanced call.

/** Floats per instance: centre xyz (relative to origin) and vector xyz. */
export const BARB_STRIDE = 6;

const inRange = (v, r) => !r || (v >= r[0] && v <= r[1]);

/**
 * tile: {data: Float32Array, shape: [N,N,N,C>=3], halo}
 * opts: {boundsMin, boundsMax (origin-relative), filter: {x,y,z,mag}, flags: Uint8Array|null,
 *        showInferred, slice: null | {normal:[a,b,c], d} (origin-relative: keep a·p+d <= 0)}
 * returns {instances: Float32Array(count * BARB_STRIDE), count}
 */
export function generateBarbs(tile, opts) {
  const [nz, ny, nx, c] = tile.shape;
  const h = tile.halo || 0;
  if (c < 3) throw new Error(`barbs need a vector tile (got ${c} component(s))`);
  const n = nx - 2 * h;
  const data = tile.data;
  const flags = opts.showInferred ? null : opts.flags || null;
  const f = opts.filter || {};
  const slice = opts.slice;
  const lo = opts.boundsMin;
  const vs = [0, 1, 2].map((k) => (opts.boundsMax[k] - lo[k]) / n);
  const out = new Float32Array(n * n * n * BARB_STRIDE);
  let count = 0;
  for (let k = 0; k < n; ++k) {
    const pz = lo[2] + (k + 0.5) * vs[2];
    for (let j = 0; j < n; ++j) {
      const py = lo[1] + (j + 0.5) * vs[1];
      for (let i = 0; i < n; ++i) {
        const voxel = ((k + h) * ny + (j + h)) * nx + (i + h);
        if (flags && flags[voxel] & 1) continue;
        const o = voxel * c;
        const x = data[o], y = data[o + 1], z = data[o + 2];
        const mag = Math.sqrt(x * x + y * y + z * z);
        if (!(mag === mag)) continue;  // NaN vectors are not drawn
        if (!inRange(x, f.x) || !inRange(y, f.y) || !inRange(z, f.z) || !inRange(mag, f.mag)) continue;
        const px = lo[0] + (i + 0.5) * vs[0];
        if (slice && slice.normal[0] * px + slice.normal[1] * py + slice.normal[2] * pz + slice.d > 0) continue;
        const w = count * BARB_STRIDE;
        out[w] = px, out[w + 1] = py, out[w + 2] = pz;
        out[w + 3] = x, out[w + 4] = y, out[w + 5] = z;
        ++count;
      }
    }
  }
  return {instances: out.subarray(0, count * BARB_STRIDE), count};
}

/**
 * Arrow mesh along +x from 0 to 1: an octagonal shaft and a cone head, with
 * normals. Interleaved [px,py,pz,nx,ny,nz] per vertex, non-indexed triangles.
 */
export function arrowMesh(sides = 6, shaftRadius = 0.035, headRadius = 0.1, headStart = 0.7) {
  const v = [];
  const ring = (a) => [Math.cos(a), Math.sin(a)];
  const push = (p, nrm) => v.push(p[0], p[1], p[2], nrm[0], nrm[1], nrm[2]);
  const coneSlope = headRadius / (1 - headStart);
  for (let s = 0; s < sides; ++s) {
    const [c0, s0] = ring((2 * Math.PI * s) / sides);
    const [c1, s1] = ring((2 * Math.PI * (s + 1)) / sides);
    // Shaft side (two triangles).
    const a0 = [0, shaftRadius * c0, shaftRadius * s0], a1 = [0, shaftRadius * c1, shaftRadius * s1];
    const b0 = [headStart, a0[1], a0[2]], b1 = [headStart, a1[1], a1[2]];
    push(a0, [0, c0, s0]), push(b0, [0, c0, s0]), push(b1, [0, c1, s1]);
    push(a0, [0, c0, s0]), push(b1, [0, c1, s1]), push(a1, [0, c1, s1]);
    // Cone side.
    const h0 = [headStart, headRadius * c0, headRadius * s0], h1 = [headStart, headRadius * c1, headRadius * s1];
    const nn = (c, s_) => {  // outward cone normal at the direction (c, s_) around the axis
      const r = Math.hypot(c, s_), l = Math.hypot(coneSlope, 1);
      return [coneSlope / l, c / r / l, s_ / r / l];
    };
    push(h0, nn(c0, s0)), push(h1, nn(c1, s1)), push([1, 0, 0], nn((c0 + c1) / 2, (s0 + s1) / 2));
    // Cone base and shaft start caps.
    push([headStart, 0, 0], [-1, 0, 0]), push(h1, [-1, 0, 0]), push(h0, [-1, 0, 0]);
    push([0, 0, 0], [-1, 0, 0]), push(a1, [-1, 0, 0]), push(a0, [-1, 0, 0]);
  }
  return new Float32Array(v);
}

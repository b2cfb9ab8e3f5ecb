// Mapping from region-local positions to tile texture coordinates, and the
// ray-march step size. The same formulas are written in GLSL in
// shaders/raymarch.js; these JS versions are the tested reference.
//
// A tile of LoD d with halo h has N = 2^d + 2h texels per axis; texel i holds
// region-local voxel i - h. The texture coordinate of region-local p in [0,1]
// is u = (h + p * 2^d) / (2^d + 2h): voxel centres land on texel centres and,
// with a one-voxel halo, two neighbouring regions sample identical values on
// their shared face (thesis Fig. 4.8), so linear filtering shows no seam.

/** Texture coordinate (one axis) of region-local position p for a tile. */
export function haloTexcoord(p, lod, halo) {
  const n = 2 ** lod;
  return (halo + p * n) / (n + 2 * halo);
}

/** Scale and offset so that u = p * scale + offset (what the shader gets). */
export function haloTexcoordTransform(lod, halo) {
  const n = 2 ** lod;
  return {scale: n / (n + 2 * halo), offset: halo / (n + 2 * halo)};
}

/** LoD of a tile from its edge length and halo; -1 when the shape is not 2^d + 2h. */
export function lodFromShape(edge, halo) {
  const n = edge - 2 * halo;
  if (n < 1 || (n & (n - 1)) !== 0) return -1;
  return Math.log2(n);
}

/**
 * Ray-march step length in world units: stepsPerVoxel samples per voxel of
 * the drawn LoD along the region's smallest voxel edge, so the step count
 * follows the voxels crossed rather than a fixed number (the thesis' 1024).
 * Coarse LoDs (fewer than 8 voxels per edge) are still sampled as if they had
 * 8: their trilinear field varies within a voxel, and a transfer function
 * sampled once per 35 m voxel turns into jitter noise.
 */
export function stepLength(boundsMin, boundsMax, lod, stepsPerVoxel) {
  const n = Math.max(2 ** lod, 8);
  const voxel =
      Math.min((boundsMax[0] - boundsMin[0]) / n, (boundsMax[1] - boundsMin[1]) / n, (boundsMax[2] - boundsMin[2]) / n);
  return voxel / Math.max(1e-3, stepsPerVoxel);
}

/**
 * Flag-aware trilinear sample of a one-channel tile (the JS reference of
 * flagAwareTexture in shaders/raymarch.js and of the accuracy tool's
 * "trilinear"): of the 8 texels around texture coordinate tc = [u, v, w] in
 * [0,1]^3, those with a non-zero weight and flag bit 0 (inferred) clear keep
 * their trilinear weights, renormalised; plain trilinear when none is measured.
 * values and flags hold edge^3 entries, x fastest.
 */
export function flagAwareTrilinear(values, flags, edge, tc) {
  const lo = [], f = [];
  for (let d = 0; d < 3; ++d) {
    const t = Math.min(Math.max(tc[d] * edge - 0.5, 0), edge - 1);
    lo.push(Math.floor(t));
    f.push(t - Math.floor(t));
  }
  let plain = 0, measured = 0, wsum = 0;
  for (let c = 0; c < 8; ++c) {
    let w = 1;
    const idx = [];
    for (let d = 0; d < 3; ++d) {
      const hi = (c >> d) & 1;
      w *= hi ? f[d] : 1 - f[d];
      idx.push(hi ? Math.min(lo[d] + 1, edge - 1) : lo[d]);
    }
    if (w === 0) continue;
    const i = idx[0] + edge * (idx[1] + edge * idx[2]);
    plain += w * values[i];
    if ((flags[i] & 1) === 0) {
      measured += w * values[i];
      wsum += w;
    }
  }
  return wsum > 0 ? measured / wsum : plain;
}

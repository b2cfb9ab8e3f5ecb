// Values of the field on the CPU, read from decoded tiles with the rule the picture uses, so the
// numbers the analysis tools report are those of what is drawn: the same texel layout and halo
// (texcoord.js), the same LINEAR / NEAREST filtering with clamp-to-edge as WebGL, vectors by their
// magnitude (the texture the ray-marcher samples), and the flag-aware rule of the shader
// (flagAwareTrilinear). The tiles hold the stored values in float32, so nearest at the finest LoD
// gives the cells' own means exactly (the GPU's half floats are within 2^-11 of the tile's range).
import {dequantise} from './decode.js';
import {flagAwareTrilinear, haloTexcoord} from './texcoord.js';

/**
 * A decoded tile as the sampler reads it: {values (one per voxel: the value, or |v| of a
 * vector), n (voxels per axis, halo included), halo, lod}.
 */
export function valueTile(stored, halo) {
  const [n, , , c] = stored.shape;
  const data = dequantise(stored.bytes, stored.encoding, stored.min, stored.max);
  let values = data;
  if (c > 1) {
    values = new Float32Array(n * n * n);
    for (let i = 0; i < values.length; ++i) {
      const o = i * c;
      values[i] = Math.sqrt(data[o] * data[o] + data[o + 1] * data[o + 1] + data[o + 2] * data[o + 2]);
    }
  }
  const lod = Math.round(Math.log2(n - 2 * halo));
  return {values, n, halo, lod};
}

/** Texture coordinates of region-local position p (each axis in [0, 1]). */
function texcoord(t, p) {
  return [haloTexcoord(p[0], t.lod, t.halo), haloTexcoord(p[1], t.lod, t.halo), haloTexcoord(p[2], t.lod, t.halo)];
}

/** Index of the texel a NEAREST sampler reads at p (clamped, as CLAMP_TO_EDGE). */
export function texelAt(t, p) {
  const tc = texcoord(t, p);
  const idx = tc.map((u) => Math.min(t.n - 1, Math.max(0, Math.floor(u * t.n))));
  return idx[0] + t.n * (idx[1] + t.n * idx[2]);
}

function trilinear(t, tc) {
  const n = t.n;
  const lo = [];
  const f = [];
  for (let d = 0; d < 3; ++d) {
    const u = Math.min(Math.max(tc[d] * n - 0.5, 0), n - 1);
    const i = Math.min(Math.floor(u), n - 2 >= 0 ? n - 2 : 0);
    lo.push(i);
    f.push(n > 1 ? u - i : 0);
  }
  let v = 0;
  for (let c = 0; c < 8; ++c) {
    let w = 1;
    let idx = 0;
    let stride = 1;
    for (let d = 0; d < 3; ++d) {
      const hi = (c >> d) & 1;
      w *= hi ? f[d] : 1 - f[d];
      idx += Math.min(lo[d] + hi, n - 1) * stride;
      stride *= n;
    }
    if (w !== 0) v += w * t.values[idx];
  }
  return v;
}

/**
 * The value at region-local position p in [0, 1]^3 by rule 'linear', 'nearest' or 'flag-aware'
 * (flags: the region's `_flags` tile bytes at the same LoD; without them flag-aware is linear).
 */
export function sampleAt(t, p, rule, flags = null) {
  if (rule === 'nearest') return t.values[texelAt(t, p)];
  const tc = texcoord(t, p);
  if (rule === 'flag-aware' && flags) return flagAwareTrilinear(t.values, flags, t.n, tc);
  return trilinear(t, tc);
}

/** [t0, t1] where the ray origin + t dir (t >= 0) is inside the box, or null. */
export function rayBox(origin, dir, min, max) {
  let t0 = 0;
  let t1 = Infinity;
  for (let a = 0; a < 3; ++a) {
    if (dir[a] === 0) {
      if (origin[a] < min[a] || origin[a] > max[a]) return null;
      continue;
    }
    let u = (min[a] - origin[a]) / dir[a];
    let v = (max[a] - origin[a]) / dir[a];
    if (u > v) [u, v] = [v, u];
    if (u > t0) t0 = u;
    if (v < t1) t1 = v;
    if (t0 > t1) return null;
  }
  return [t0, t1];
}

/**
 * Adds the region's own voxels (the halo left out) of tile t to counts over bins [edges[k],
 * edges[k+1]) (the last bin closed); with flags, only the measured ones (bit 0 clear). Values
 * within float32 rounding outside the edges count in the end bins (a voxel holding the extreme
 * cell alone stores it rounded to float32); NaN and values further out are not counted.
 */
export function addToHistogram(t, flags, edges, counts) {
  const {n, halo} = t;
  const bins = counts.length;
  const tol = 2 ** -22 * Math.max(Math.abs(edges[0]), Math.abs(edges[bins]));
  const lo = edges[0];
  const hi = edges[bins];
  const w = (hi - lo) / bins;
  for (let z = halo; z < n - halo; ++z) {
    for (let y = halo; y < n - halo; ++y) {
      for (let x = halo; x < n - halo; ++x) {
        const i = x + n * (y + n * z);
        if (flags && (flags[i] & 1)) continue;
        const v = t.values[i];
        if (!(v >= lo - tol && v <= hi + tol)) continue;
        counts[w > 0 ? Math.min(bins - 1, Math.max(0, Math.floor((v - lo) / w))) : 0] += 1;
      }
    }
  }
}

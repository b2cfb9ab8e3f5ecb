// What a tile becomes on the GPU, decided before it is fetched, and the conversion of its stored
// elements into those texture bytes (run in the decode worker, so the main thread only uploads).
//
// The renderer declares its capabilities once (`caps`); texturePlan() then fixes, per quantity,
// the texture format and what is kept on the CPU. So the bytes a tile will take are known before
// it is requested (tileCost), and the worker hands over bytes that go to texImage3D as they are.
//
//   quantity         texture                          value = offset + texel * scale
//   scalar q8        r8, the stored bytes             min, max - min (exact: q / 255)
//   scalar q16       r16 (EXT_texture_norm16), as is  min, max - min (exact: q / 65535)
//                    else r16f of (v - lo) / (hi - lo)
//   scalar f16       r16f, the stored halves          0, 1 (exact)
//   scalar f32       r16f of (v - lo) / (hi - lo)     lo, hi - lo (per-tile normalising keeps half
//                    (r32f as is when asked for and   floats precise for any range, e.g. absolute
//                    linear filtering of floats works) pressures of 1e5 Pa)
//   vector           r16f of |v| normalised; the      lo, hi - lo of |v|
//                    float32 components stay on the
//                    CPU (barbs)
//   _flags           r8ui (texelFetch only); the      -
//                    bytes stay on the CPU (barb filter)
// lo/hi are the tile's finite value range (of |v| for vectors): the renderer's iso test per tile.
import {dequantise, view16} from './decode.js';
import {toHalfArray} from './half.js';
import {tileEdge} from './tile-key.js';

/** Bytes per texel of each texture format. */
export const TEXEL_BYTES = Object.freeze({r8: 1, r16: 2, r16f: 2, r32f: 4, r8ui: 1});

/**
 * @param quantity  a manifest quantity {kind, encoding, components}
 * @param caps      {norm16: bool (EXT_texture_norm16), float32: bool (r32f wanted and filterable)}
 * @returns {{format, texel: 'raw'|'normalised'|'magnitude', keep: null|'components'|'flags'}}
 */
export function texturePlan(quantity, caps = {}) {
  if (quantity.kind === 'flags') return {format: 'r8ui', texel: 'raw', keep: 'flags'};
  if (quantity.kind === 'vector') return {format: 'r16f', texel: 'magnitude', keep: 'components'};
  switch (quantity.encoding) {
    case 'q8':
      return {format: 'r8', texel: 'raw', keep: null};
    case 'q16':
      return caps.norm16 ? {format: 'r16', texel: 'raw', keep: null} : {format: 'r16f', texel: 'normalised', keep: null};
    case 'f16':
      return {format: 'r16f', texel: 'raw', keep: null};
    default:
      return caps.float32 ? {format: 'r32f', texel: 'raw', keep: null} :
                            {format: 'r16f', texel: 'normalised', keep: null};
  }
}

/**
 * Bytes of one tile of LoD `lod`, known before it is fetched:
 *   gpu   its texture
 *   kept  what stays on the CPU while it is resident (vector components, the flags bytes)
 *   cpu   what the decoded tile holds between the worker and the upload (texels and kept)
 */
export function tileCost(plan, quantity, lod, halo) {
  const n = tileEdge(lod, halo);
  const voxels = n * n * n;
  const gpu = voxels * TEXEL_BYTES[plan.format];
  if (plan.keep === 'components') {
    const kept = voxels * quantity.components * 4;
    return {gpu, kept, cpu: gpu + kept};
  }
  // The kept flags are the texture's own bytes.
  return {gpu, kept: plan.keep === 'flags' ? voxels : 0, cpu: gpu};
}

/** A whole, transferable typed array over exactly these elements (copied only when it must). */
function own(view) {
  return view.byteOffset === 0 && view.byteLength === view.buffer.byteLength ? view : view.slice();
}

/** [lo, hi] of the finite values; the tile's min/max when they are given and finite. */
function finiteRange(values, min, max) {
  if (Number.isFinite(min) && Number.isFinite(max) && max >= min) return [min, max];
  let lo = Infinity;
  let hi = -Infinity;
  for (let i = 0; i < values.length; ++i) {
    const v = values[i];
    if (v < lo) lo = v;  // NaN compares false both ways
    if (v > hi) hi = v;
  }
  return lo <= hi ? [lo, hi] : [0, 0];
}

function normalisedHalves(values, lo, hi) {
  const t = new Float32Array(values.length);
  const range = hi - lo;
  for (let i = 0; i < values.length; ++i) {
    const v = values[i];
    // NaN stays NaN (the ray-marcher shows it in the NaN colour); a constant tile is all 0.
    t[i] = range > 0 ? Math.min(1, Math.max(0, (v - lo) / range)) : v === v ? 0 : NaN;
  }
  return toHalfArray(t);
}

/**
 * Stored elements (decodeStored's result) -> the GPU-ready tile.
 * @param stored  {bytes, shape: [N,N,N,C], min, max, encoding}
 * @param plan    texturePlan() of the tile's quantity
 * @param halo    the dataset's halo
 * @returns {{ok: true, tile} | {ok: false, error}}
 *   tile: {format, n, c, halo, texels (typed array for texImage3D), offset, scale, lo, hi,
 *          cpu: Float32Array components | Uint8Array flags | null}
 */
export function toGpuTile(stored, plan, halo) {
  const [n, , , c] = stored.shape;
  const voxels = n * n * n;
  const base = {format: plan.format, n, c, halo, offset: 0, scale: 1, lo: 0, hi: 0, cpu: null};
  if (plan.format === 'r8ui') {
    if (stored.encoding !== 'u8' || c !== 1) return {ok: false, error: 'flags tile: expected one u8 per voxel'};
    const texels = own(stored.bytes);
    return {ok: true, tile: {...base, texels, cpu: texels}};
  }
  if (plan.texel === 'raw') {
    if (c !== 1) return {ok: false, error: `raw ${plan.format} texture of a ${c}-component tile`};
    const {encoding, min, max} = stored;
    if ((encoding === 'q8' && plan.format === 'r8') || (encoding === 'q16' && plan.format === 'r16')) {
      const texels = encoding === 'q8' ? own(stored.bytes) : own(view16(stored.bytes, voxels));
      return {ok: true, tile: {...base, texels, offset: min, scale: max > min ? max - min : 0, lo: min, hi: max}};
    }
    if ((encoding === 'f16' && plan.format === 'r16f') || (encoding === 'f32' && plan.format === 'r32f')) {
      const texels = encoding === 'f16' ? own(view16(stored.bytes, voxels)) : dequantise(stored.bytes, 'f32');
      const needScan = !(Number.isFinite(min) && Number.isFinite(max));
      const [lo, hi] = finiteRange(needScan ? dequantise(stored.bytes, encoding) : [], min, max);
      return {ok: true, tile: {...base, texels, lo, hi}};
    }
    return {ok: false, error: `no raw ${plan.format} texture for encoding ${encoding}`};
  }
  const values = dequantise(stored.bytes, stored.encoding, stored.min, stored.max);
  if (plan.texel === 'magnitude') {
    if (c < 3) return {ok: false, error: `magnitude texture of a ${c}-component tile`};
    const mag = new Float32Array(voxels);
    for (let i = 0; i < voxels; ++i) {
      const o = i * c;
      mag[i] = Math.sqrt(values[o] * values[o] + values[o + 1] * values[o + 1] + values[o + 2] * values[o + 2]);
    }
    // The tile's min/max are over the components, not the magnitudes.
    const [lo, hi] = finiteRange(mag);
    return {
      ok: true,
      tile: {...base, texels: normalisedHalves(mag, lo, hi), offset: lo, scale: hi - lo, lo, hi, cpu: values},
    };
  }
  if (c !== 1) return {ok: false, error: `normalised texture of a ${c}-component tile`};
  const [lo, hi] = finiteRange(values, stored.min, stored.max);
  return {ok: true, tile: {...base, texels: normalisedHalves(values, lo, hi), offset: lo, scale: hi - lo, lo, hi}};
}

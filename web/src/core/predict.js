// Predicted tiles (docs/dataset-format.md "Predicted tiles"; the C++ twin is
// shared/src/tile_predict.cpp): a value tile of LoD >= 1 stores only what its parent tile and
// its flags tile do not say. Rebuilding one needs both, as dense stored elements:
//   flags & 2 (clamped halo)       the tile's own voxel at the clamped index, filled last
//   flags & 1 (inferred), f32/f16  the parent's element, as it is
//   otherwise                      the next stream element XOR the parent's element
// The parent voxel of tile index i is floor((i - halo) / 2) + halo on each axis.
// Works on untrusted bytes: returns {ok: false, error} on any inconsistency, never throws.
import {encodingByName} from './encodings.js';

const INFERRED = 1;
const CLAMPED = 2;

function words(bytes, size) {
  if (size === 1) return bytes;
  const aligned = bytes.byteOffset % size === 0 ? bytes : bytes.slice();
  const n = aligned.length / size;
  return size === 2 ? new Uint16Array(aligned.buffer, aligned.byteOffset, n) :
                      new Uint32Array(aligned.buffer, aligned.byteOffset, n);
}

/**
 * @param stream  Uint8Array: the predicted stream (decompressed, unshuffled)
 * @param flags   Uint8Array: the flags tile of the same LoD (N^3 bytes)
 * @param parent  Uint8Array: the parent tile's dense stored elements
 * @returns {{ok: true, bytes: Uint8Array} | {ok: false, error}}
 */
export function unpredict(stream, flags, parent, lod, halo, components, encoding) {
  const enc = encodingByName(encoding);
  if (!enc || enc.name === 'u8') return {ok: false, error: `encoding ${encoding} cannot be predicted`};
  if (!(lod >= 1)) return {ok: false, error: 'a predicted tile at LoD 0'};
  const n = 2 ** lod, N = n + 2 * halo, P = n / 2 + 2 * halo, C = components;
  const skip = encoding === 'f32' || encoding === 'f16';
  if (flags.length !== N * N * N) return {ok: false, error: `flags tile of ${flags.length} voxels, expected ${N ** 3}`};
  if (parent.length !== P * P * P * C * enc.size)
    return {ok: false, error: `parent tile of ${parent.length} bytes, expected ${P ** 3 * C * enc.size}`};
  let stored = 0;
  for (let v = 0; v < flags.length; ++v) {
    const f = flags[v];
    if (!(f & CLAMPED) && !(skip && (f & INFERRED))) ++stored;
  }
  if (stream.length !== stored * C * enc.size)
    return {ok: false, error: `predicted stream of ${stream.length} bytes, its flags say ${stored * C * enc.size}`};
  const s = words(stream, enc.size), p = words(parent, enc.size);
  const out = new Uint8Array(N * N * N * C * enc.size);
  const o = words(out, enc.size);
  const up = (i) => Math.floor((i - halo) / 2) + halo;
  let next = 0;
  for (let k = 0; k < N; ++k) {
    const pk = up(k);
    for (let j = 0; j < N; ++j) {
      const prow = P * (up(j) + P * pk), row = N * (j + N * k);
      for (let i = 0; i < N; ++i) {
        const v = row + i, f = flags[v];
        if (f & CLAMPED) continue;
        const pv = (prow + up(i)) * C, ov = v * C;
        if (skip && (f & INFERRED)) {
          for (let c = 0; c < C; ++c) o[ov + c] = p[pv + c];
        } else {
          for (let c = 0; c < C; ++c) o[ov + c] = s[next++] ^ p[pv + c];
        }
      }
    }
  }
  const clamp = (i) => Math.min(Math.max(i, halo), halo + n - 1);
  for (let k = 0; k < N; ++k)
    for (let j = 0; j < N; ++j)
      for (let i = 0; i < N; ++i) {
        const v = i + N * (j + N * k);
        if (!(flags[v] & CLAMPED)) continue;
        const src = (clamp(i) + N * (clamp(j) + N * clamp(k))) * C;
        for (let c = 0; c < C; ++c) o[v * C + c] = o[src + c];
      }
  return {ok: true, bytes: out};
}

// GPU residency of tiles. Scalar tiles become one-channel 3D textures holding
// (v - min) / (max - min): normalising per tile keeps half floats (R16F, the
// default) precise for any value range, e.g. absolute pressures ~1e5 Pa that
// plain half floats would round to 64 Pa steps. Vector tiles keep their
// components on the CPU for barb generation and upload their magnitude as a
// texture, so |U| can also be iso-surfaced or volume-rendered. Flags tiles
// ("_flags", uint8, bit 0 = inferred) stay on the CPU for the barb filter and
// become an R8UI texture (NEAREST, read with texelFetch) for the flag-aware
// ray-march sampler, which leaves inferred voxels out of the interpolation.

import {toHalfArray} from './half.js';
import {lodFromShape} from './texcoord.js';

export const tileId = (key) => `${key.region}|${key.quantity}|${key.lod}`;

function checkTile(key, tile) {
  const what = `tile ${tileId(key)}`;
  if (!tile || !Array.isArray(tile.shape) || tile.shape.length !== 4)
    throw new Error(`${what}: shape must be [N,N,N,C]`);
  const [nz, ny, nx, c] = tile.shape;
  if (nz !== ny || ny !== nx || !(c >= 1)) throw new Error(`${what}: shape ${tile.shape} is not [N,N,N,C]`);
  if (!tile.data || tile.data.length !== nx * ny * nz * c) {
    throw new Error(`${what}: ${tile.data ? tile.data.length : 0} values for shape ${tile.shape}`);
  }
  const halo = tile.halo || 0;
  const lod = lodFromShape(nx, halo);
  if (lod < 0) throw new Error(`${what}: edge ${nx} is not 2^lod + 2*halo (halo ${halo})`);
  if (key.lod !== undefined && key.lod !== lod) throw new Error(`${what}: edge ${nx} means LoD ${lod}`);
  return {n: nx, c, halo, lod};
}

// Per-tile value range over finite values; falls back to the given min/max.
function finiteRange(values, hintMin, hintMax) {
  if (Number.isFinite(hintMin) && Number.isFinite(hintMax) && hintMax >= hintMin) return [hintMin, hintMax];
  let lo = Infinity, hi = -Infinity;
  for (const v of values) {
    if (!Number.isFinite(v)) continue;
    if (v < lo) lo = v;
    if (v > hi) hi = v;
  }
  return Number.isFinite(lo) ? [lo, Math.max(lo, hi)] : [0, 0];
}

export function createTileStore(gl, {useFloat32}) {
  const tiles = new Map();
  let textureBytes = 0;

  function upload3D(n, normalised) {
    const tex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_3D, tex);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    if (useFloat32) {
      gl.texImage3D(gl.TEXTURE_3D, 0, gl.R32F, n, n, n, 0, gl.RED, gl.FLOAT, normalised);
    } else {
      gl.texImage3D(gl.TEXTURE_3D, 0, gl.R16F, n, n, n, 0, gl.RED, gl.HALF_FLOAT, toHalfArray(normalised));
    }
    gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    for (const w of [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T, gl.TEXTURE_WRAP_R]) {
      gl.texParameteri(gl.TEXTURE_3D, w, gl.CLAMP_TO_EDGE);
    }
    return {tex, bytes: n * n * n * (useFloat32 ? 4 : 2)};
  }

  // Integer textures are only complete with NEAREST filtering; the shader reads them with
  // texelFetch anyway.
  function uploadFlags3D(n, flags) {
    const tex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_3D, tex);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    gl.texImage3D(gl.TEXTURE_3D, 0, gl.R8UI, n, n, n, 0, gl.RED_INTEGER, gl.UNSIGNED_BYTE, flags);
    gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    for (const w of [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T, gl.TEXTURE_WRAP_R]) {
      gl.texParameteri(gl.TEXTURE_3D, w, gl.CLAMP_TO_EDGE);
    }
    return {tex, bytes: n * n * n};
  }

  function release(key) {
    const id = tileId(key);
    const t = tiles.get(id);
    if (!t) return;
    if (t.tex) gl.deleteTexture(t.tex);
    if (t.flagTex) gl.deleteTexture(t.flagTex);
    textureBytes -= t.bytes;
    if (t.barbs) t.barbs.dispose();
    tiles.delete(id);
  }

  function upload(key, tile) {
    const {n, c, halo, lod} = checkTile(key, tile);
    release(key);
    const entry =
        {key, n, c, halo, lod, tex: null, flagTex: null, bytes: 0, valMin: 0, valRange: 0, cpu: null, barbs: null};
    if (key.quantity === '_flags') {
      entry.cpu = tile.data instanceof Uint8Array ? tile.data : Uint8Array.from(tile.data);
      if (c === 1) {
        const up = uploadFlags3D(n, entry.cpu);
        entry.flagTex = up.tex;
        entry.bytes = up.bytes;
      }
    } else {
      let values = tile.data;
      let hintMin = tile.min, hintMax = tile.max;
      if (c > 1) {
        entry.cpu = tile.data instanceof Float32Array ? tile.data : Float32Array.from(tile.data);
        values = new Float32Array(n * n * n);
        for (let i = 0; i < values.length; ++i) {
          let s = 0;
          for (let k = 0; k < Math.min(3, c); ++k) s += tile.data[i * c + k] ** 2;
          values[i] = Math.sqrt(s);
        }
        hintMin = hintMax = undefined;  // the tile's min/max are over components, not magnitudes
      }
      const [lo, hi] = finiteRange(values, hintMin, hintMax);
      const range = hi - lo;
      const normalised = new Float32Array(values.length);
      for (let i = 0; i < values.length; ++i) {
        const v = values[i];
        normalised[i] = range > 0 ? Math.min(1, Math.max(0, (v - lo) / range)) : (v === v ? 0 : NaN);
      }
      const up = upload3D(n, normalised);
      entry.tex = up.tex;
      entry.bytes = up.bytes;
      entry.valMin = lo;
      entry.valRange = range;
    }
    textureBytes += entry.bytes;
    tiles.set(tileId(key), entry);
    return entry.bytes;
  }

  return {
    upload,
    release,
    get: (key) => tiles.get(tileId(key)),
    get textureBytes() {
      return textureBytes;
    },
    get textureCount() {
      let k = 0;
      for (const t of tiles.values())
        if (t.tex || t.flagTex) ++k;
      return k;
    },
    *
        entries() {
          yield* tiles.values();
        },
    dispose() {
      for (const t of [...tiles.values()]) release(t.key);
    },
  };
}

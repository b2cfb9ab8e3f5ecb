// GPU residency of tiles. The decode worker has already turned each tile into the bytes of its
// texture (core/gpu-tile.js: the format was chosen from this renderer's capabilities when the
// dataset opened), so an upload is one texImage3D. A texture is the value tile's own record on
// the GPU side: {uid, bytes, tex, format, n, c, halo, lod, offset, scale, lo, hi, cpu, barbs}
// (value = offset + texel * scale; lo/hi: the tile's value range). Vector tiles keep their float32
// components (`cpu`) for barb generation; `_flags` tiles (r8ui, read with texelFetch by the
// flag-aware sampler) keep their bytes for the barb filter.

import {TEXEL_BYTES} from '../core/gpu-tile.js';

import {lodFromShape} from '../core/texcoord.js';

const TEXEL_TYPES = {
  r8: (gl) => [gl.R8, gl.RED, gl.UNSIGNED_BYTE, gl.LINEAR],
  r16: (gl, ext) => [ext.norm16.R16_EXT, gl.RED, gl.UNSIGNED_SHORT, gl.LINEAR],
  r16f: (gl) => [gl.R16F, gl.RED, gl.HALF_FLOAT, gl.LINEAR],
  r32f: (gl) => [gl.R32F, gl.RED, gl.FLOAT, gl.LINEAR],
  // Integer textures are only complete with NEAREST filtering.
  r8ui: (gl) => [gl.R8UI, gl.RED_INTEGER, gl.UNSIGNED_BYTE, gl.NEAREST],
};

function checkTile(tile) {
  if (!tile || !(tile.format in TEXEL_TYPES)) throw new Error(`tile: unknown texture format ${tile && tile.format}`);
  const {n, halo = 0} = tile;
  const lod = lodFromShape(n, halo);
  if (lod < 0) throw new Error(`tile: edge ${n} is not 2^lod + 2*halo (halo ${halo})`);
  if (!tile.texels || tile.texels.length !== n * n * n) {
    throw new Error(`tile: ${tile.texels ? tile.texels.length : 0} texels for edge ${n}`);
  }
  return lod;
}

/**
 * caps: what the store can do, for texturePlan(): norm16 (EXT_texture_norm16), float32 (r32f
 * asked for and OES_texture_float_linear present).
 */
export function createTileStore(gl, {preferFloat32 = false} = {}) {
  const ext = {norm16: gl.getExtension('EXT_texture_norm16')};
  const floatLinear = !!gl.getExtension('OES_texture_float_linear');
  const caps = Object.freeze({norm16: !!ext.norm16, float32: preferFloat32 && floatLinear, floatLinear});
  let textureBytes = 0;
  let textures = 0;
  let uid = 0;

  function upload(tile) {
    const lod = checkTile(tile);
    if (tile.format === 'r16' && !ext.norm16) throw new Error('tile: r16 textures need EXT_texture_norm16');
    const [internal, format, type, filter] = TEXEL_TYPES[tile.format](gl, ext);
    const n = tile.n;
    const tex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_3D, tex);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    gl.texImage3D(gl.TEXTURE_3D, 0, internal, n, n, n, 0, format, type, tile.texels);
    gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, filter);
    gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, filter);
    for (const w of [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T, gl.TEXTURE_WRAP_R])
      gl.texParameteri(gl.TEXTURE_3D, w, gl.CLAMP_TO_EDGE);
    const bytes = n * n * n * TEXEL_BYTES[tile.format];
    textureBytes += bytes;
    textures += 1;
    return {
      uid: ++uid,
      bytes,
      tex,
      format: tile.format,
      flagsTexture: tile.format === 'r8ui',
      n,
      c: tile.c,
      halo: tile.halo || 0,
      lod,
      offset: tile.offset,
      scale: tile.scale,
      lo: tile.lo,
      hi: tile.hi,
      cpu: tile.cpu ?? null,
      barbs: null,
    };
  }

  function release(t) {
    if (!t || !t.tex) return;
    gl.deleteTexture(t.tex);
    t.tex = null;
    textureBytes -= t.bytes;
    textures -= 1;
    if (t.barbs) t.barbs.dispose();
    t.barbs = null;
  }

  return {
    caps,
    upload,
    release,
    get textureBytes() {
      return textureBytes;
    },
    get textureCount() {
      return textures;
    },
  };
}

// Decoding of one stored tile (docs/dataset-format.md, "Encodings"): zstd frame -> optional byte
// unshuffle -> dequantise -> Float32Array (Uint8Array for `_flags`), shape [N][N][N][C] (z,y,x,c).
// The zstd decompressor is passed in, so the same code runs in the worker and in Node tests.
// Works on untrusted bytes: returns {ok: false, error} on any inconsistency, never throws.
// decodeStored stops before dequantising, at the stored elements, which gpu-tile.js turns into
// texture bytes (q8 bytes are an R8 texture as they are); decodeTile goes on to values.
import {encodingByName} from './encodings.js';

const MAX_TILE_ELEMENTS = 1 << 28;  // 2^28 elements: a 512^3 scalar tile, far past any real LoD

/**
 * Tile metadata from the server's response headers.
 * @param get  (name) => header value or null (Headers.get)
 * @returns {{ok: true, meta} | {ok: false, error}}
 */
export function parseTileHeaders(get) {
  const shapeText = get('X-Tile-Shape');
  const encoding = get('X-Tile-Encoding');
  if (shapeText === null) return {ok: false, error: 'missing X-Tile-Shape header'};
  if (encoding === null) return {ok: false, error: 'missing X-Tile-Encoding header'};
  const shape = shapeText.split(',').map((s) => Number(s.trim()));
  if (shape.length !== 4 || !shape.every((v) => Number.isInteger(v) && v > 0)) {
    return {ok: false, error: `X-Tile-Shape: expected 4 positive integers, got '${shapeText}'`};
  }
  const shuffleText = get('X-Tile-Shuffle') ?? '0';
  if (shuffleText !== '0' && shuffleText !== '1') {
    return {ok: false, error: `X-Tile-Shuffle: expected 0 or 1, got '${shuffleText}'`};
  }
  const num = (name) => {
    const t = get(name);
    if (t === null) return null;
    const v = Number(t);
    return Number.isFinite(v) ? v : NaN;
  };
  const min = num('X-Tile-Min');
  const max = num('X-Tile-Max');
  if (Number.isNaN(min) || Number.isNaN(max)) return {ok: false, error: 'X-Tile-Min/X-Tile-Max: not numbers'};
  const predictedText = get('X-Tile-Predicted') ?? '0';
  if (predictedText !== '0' && predictedText !== '1') {
    return {ok: false, error: `X-Tile-Predicted: expected 0 or 1, got '${predictedText}'`};
  }
  return {ok: true, meta: {shape, encoding, shuffle: shuffleText === '1', predicted: predictedText === '1', min, max}};
}

/**
 * The content size a zstd frame header records, or an error. The format requires it, and checking
 * it before decompressing means a frame cannot make the decoder allocate or write more than the
 * tile's known size (a "zstd bomb").
 */
export function zstdContentSize(b) {
  if (b.length < 6) return {ok: false, error: `zstd frame too short (${b.length} bytes)`};
  if (b[0] !== 0x28 || b[1] !== 0xb5 || b[2] !== 0x2f || b[3] !== 0xfd)
    return {ok: false, error: 'not a zstd frame (bad magic)'};
  const fhd = b[4];
  if (fhd & 0x08) return {ok: false, error: 'zstd frame header: reserved bit set'};
  const fcsFlag = fhd >> 6;
  const single = (fhd >> 5) & 1;
  const dictBytes = [0, 1, 2, 4][fhd & 3];
  const fcsBytes = fcsFlag === 0 ? single : 1 << fcsFlag;
  if (fcsBytes === 0) return {ok: false, error: 'zstd frame does not record its content size'};
  const at = 5 + (single ? 0 : 1) + dictBytes;
  if (b.length < at + fcsBytes) return {ok: false, error: 'zstd frame header truncated'};
  let v = 0;
  for (let k = fcsBytes - 1; k >= 0; --k) v = v * 256 + b[at + k];
  if (fcsBytes === 2) v += 256;
  return {ok: true, size: v};
}

/** Inverse of the byte shuffle: planes (all byte 0s, all byte 1s, ...) back to elements. */
export function unshuffle(src, elementSize) {
  if (elementSize === 1) return src;
  const n = src.length / elementSize;
  const out = new Uint8Array(src.length);
  for (let b = 0; b < elementSize; ++b) {
    const plane = b * n;
    for (let i = 0; i < n; ++i) out[i * elementSize + b] = src[plane + i];
  }
  return out;
}

/** IEEE 754 half -> float, via a 64k-entry table built on first use. */
let halfTable = null;
export function halfToFloatTable() {
  if (halfTable) return halfTable;
  halfTable = new Float32Array(65536);
  for (let h = 0; h < 65536; ++h) {
    const s = h & 0x8000 ? -1 : 1;
    const e = (h >> 10) & 0x1f;
    const f = h & 0x3ff;
    let v;
    if (e === 0)
      v = f * 2 ** -24;
    else if (e === 31)
      v = f === 0 ? Infinity : NaN;
    else
      v = (1 + f / 1024) * 2 ** (e - 15);
    halfTable[h] = s * v;
  }
  return halfTable;
}

// Typed arrays use the platform's byte order; on little-endian hosts (every browser in practice)
// aligned elements are read through a typed view (a copy at memory speed, or one load per element)
// instead of a DataView call per element. Big-endian hosts and unaligned bytes take the DataView.
const LITTLE_ENDIAN = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

export function view16(bytes, n) {
  if (LITTLE_ENDIAN && bytes.byteOffset % 2 === 0) return new Uint16Array(bytes.buffer, bytes.byteOffset, n);
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  return Uint16Array.from({length: n}, (_, i) => dv.getUint16(i * 2, true));
}

/**
 * Turns raw (decompressed) little-endian element bytes into values.
 * @returns Float32Array for f32/f16/q16/q8, Uint8Array for u8.
 */
export function dequantise(bytes, encoding, min, max) {
  const n = bytes.length / encodingByName(encoding).size;
  switch (encoding) {
    case 'u8':
      return bytes.byteOffset === 0 && bytes.byteLength === bytes.buffer.byteLength ? bytes : bytes.slice();
    case 'f32': {
      if (LITTLE_ENDIAN && bytes.byteOffset % 4 === 0)
        return new Float32Array(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + n * 4));
      const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
      const out = new Float32Array(n);
      for (let i = 0; i < n; ++i) out[i] = view.getFloat32(i * 4, true);
      return out;
    }
    case 'f16': {
      const t = halfToFloatTable();
      const h = view16(bytes, n);
      const out = new Float32Array(n);
      for (let i = 0; i < n; ++i) out[i] = t[h[i]];
      return out;
    }
    case 'q16':
    case 'q8': {
      // max == min: every q is 0 and the value is min (nothing divides by the range).
      const step = max > min ? (max - min) / encodingByName(encoding).levels : 0;
      const q = encoding === 'q16' ? view16(bytes, n) : bytes;
      const out = new Float32Array(n);
      for (let i = 0; i < n; ++i) out[i] = min + q[i] * step;
      return out;
    }
    default:
      throw new Error(`unknown encoding ${encoding}`);
  }
}

/**
 * Decompresses and unshuffles one tile, checking it against its metadata.
 * @param stored      Uint8Array: the zstd frame as stored
 * @param meta        {shape: [N,N,N,C], encoding, shuffle, predicted, min, max}; a predicted tile's
 *                    frame holds its stream (predict.js), at most the tile's size
 * @param decompress  (Uint8Array) => Uint8Array (fzstd.decompress), called with the frame only
 * @param expected    optional {shape, encoding}: what the manifest says the tile must be
 * @returns {{ok: true, stored: {bytes, shape, min, max, encoding}} | {ok: false, error}}
 *   bytes: the little-endian stored elements, unshuffled
 */
export function decodeStored(stored, meta, decompress, expected = null) {
  const enc = encodingByName(meta.encoding);
  if (!enc) return {ok: false, error: `unknown encoding '${meta.encoding}'`};
  const shape = meta.shape;
  if (expected) {
    if (expected.encoding && expected.encoding !== meta.encoding) {
      return {ok: false, error: `encoding ${meta.encoding}, manifest says ${expected.encoding}`};
    }
    if (expected.shape && expected.shape.join(',') !== shape.join(',')) {
      return {ok: false, error: `shape ${shape.join('x')}, manifest says ${expected.shape.join('x')}`};
    }
  }
  if (shape[0] !== shape[1] || shape[1] !== shape[2]) return {ok: false, error: `tile not cubic: ${shape.join('x')}`};
  const elements = shape[0] * shape[1] * shape[2] * shape[3];
  if (!(elements <= MAX_TILE_ELEMENTS)) return {ok: false, error: `tile too large: ${shape.join('x')}`};
  if (enc.levels && !(Number.isFinite(meta.min) && Number.isFinite(meta.max))) {
    return {ok: false, error: `encoding ${meta.encoding} needs the tile min/max`};
  }
  const predicted = meta.predicted === true;
  if (predicted && enc.name === 'u8') return {ok: false, error: 'a u8 tile cannot be predicted'};
  const fcs = zstdContentSize(stored);
  if (!fcs.ok) return fcs;
  const rawSize = predicted ? fcs.size : elements * enc.size;
  if (predicted ? !(fcs.size <= elements * enc.size && fcs.size % enc.size === 0) : fcs.size !== rawSize)
    return {ok: false, error: `zstd frame holds ${fcs.size} bytes, expected ${predicted ? 'at most ' : ''}${elements * enc.size}`};
  let raw;
  try {
    // No output buffer: fzstd 0.1.1 tests it with `w == 1`, which turns a typed array into a
    // string of all its bytes; that took 86 % of the decode time (14x slower on LoD 5 tiles).
    // Without one, fzstd allocates the content size of the frame header, checked just above.
    raw = decompress(stored);
  } catch (e) {
    return {ok: false, error: `zstd: ${e && e.message ? e.message : e}`};
  }
  if (!raw || raw.length !== rawSize) {
    return {ok: false, error: `zstd frame holds ${raw ? raw.length : 0} bytes, expected ${rawSize}`};
  }
  const bytes = meta.shuffle ? unshuffle(raw, enc.size) : raw;
  return {ok: true, stored: {bytes, shape, min: meta.min, max: meta.max, encoding: meta.encoding, predicted}};
}

/**
 * Decodes one tile to values (decodeStored, then dequantise).
 * @returns {{ok: true, tile: {data, shape, min, max, encoding}} | {ok: false, error}}
 */
export function decodeTile(stored, meta, decompress, expected = null) {
  const r = decodeStored(stored, meta, decompress, expected);
  if (!r.ok) return r;
  const s = r.stored;
  const data = dequantise(s.bytes, s.encoding, s.min, s.max);
  return {ok: true, tile: {data, shape: s.shape, min: s.min, max: s.max, encoding: s.encoding}};
}

// Float32 -> IEEE 754 binary16 conversion for R16F texture uploads.
// WebGL2 takes half floats as Uint16Array; JS has no native half type, so we
// convert via the float32 bit pattern (round to nearest even, NaN/Inf kept).

const f32 = new Float32Array(1);
const u32 = new Uint32Array(f32.buffer);

/** Converts one float to its half-float bit pattern. */
export function toHalf(value) {
  f32[0] = value;
  const x = u32[0];
  const sign = (x >>> 16) & 0x8000;
  const exp = (x >>> 23) & 0xff;
  let mant = x & 0x7fffff;
  if (exp === 0xff) {  // Inf or NaN (keep a mantissa bit so NaN stays NaN)
    return sign | 0x7c00 | (mant ? 0x200 : 0);
  }
  const e = exp - 127 + 15;
  if (e >= 0x1f) return sign | 0x7c00;  // overflow -> Inf
  if (e <= 0) {                         // subnormal half or zero
    if (e < -10) return sign;
    mant |= 0x800000;
    const shift = 14 - e;
    let half = mant >>> shift;
    const rem = mant & ((1 << shift) - 1);
    const halfway = 1 << (shift - 1);
    if (rem > halfway || (rem === halfway && (half & 1))) half += 1;
    return sign | half;
  }
  let half = (e << 10) | (mant >>> 13);
  const rem = mant & 0x1fff;
  if (rem > 0x1000 || (rem === 0x1000 && (half & 1))) half += 1;  // may carry into exp: correct
  return sign | half;
}

/** Converts a half-float bit pattern back to a number (used by tests and CPU checks). */
export function fromHalf(h) {
  const sign = h & 0x8000 ? -1 : 1;
  const exp = (h >>> 10) & 0x1f;
  const mant = h & 0x3ff;
  if (exp === 0) return sign * mant * 2 ** -24;
  if (exp === 0x1f) return mant ? NaN : sign * Infinity;
  return sign * (1 + mant / 1024) * 2 ** (exp - 15);
}

/**
 * Converts a whole Float32Array; returns a new Uint16Array, bit for bit what toHalf gives. Works on
 * the float bits in place (no per-element trip through a scratch float), with the common case,
 * a normal half, first: about 5x faster than a loop of toHalf on a decode worker's tiles.
 */
export function toHalfArray(src) {
  const f = src instanceof Float32Array ? src : Float32Array.from(src);
  const bits = new Uint32Array(f.buffer, f.byteOffset, f.length);
  const out = new Uint16Array(f.length);
  for (let i = 0; i < bits.length; ++i) {
    const x = bits[i];
    const ax = x & 0x7fffffff;
    if (ax >= 0x38800000 && ax < 0x477ff000) {
      // Normal half: rebias the exponent, keep 10 mantissa bits, round to nearest even (a carry
      // into the exponent is right, up to 65504).
      let h = (ax - 0x38000000) >>> 13;
      const rem = ax & 0x1fff;
      if (rem > 0x1000 || (rem === 0x1000 && (h & 1))) h += 1;
      out[i] = ((x >>> 16) & 0x8000) | h;
    } else {
      out[i] = toHalf(f[i]);
    }
  }
  return out;
}

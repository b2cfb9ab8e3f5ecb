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

/** Converts a whole array; returns a new Uint16Array. */
export function toHalfArray(src) {
  const out = new Uint16Array(src.length);
  for (let i = 0; i < src.length; ++i) out[i] = toHalf(src[i]);
  return out;
}

// Which LoD each region in view should show: the rules of the three strategies, and the budget
// fit of the screen-space ones. Pure functions over numbers; the scheduler calls them per region.
//
// Screen-space error ('sse', the default): a voxel of LoD l of a region whose largest dimension is
// `ext` projects to about p0 / 2^l pixels, with p0 = ext * pxPerUnit / dist (dist: camera to the
// nearest point of the region's box; pxPerUnit = view height in CSS pixels / (2 tan(fov / 2))).
// The target is the coarsest LoD whose voxel projects to at most tau pixels:
//   target = clamp(ceil(log2(p0 / tau)), 0, maxLod),   tau = params.pixelError (about 1.5)
// Barbs: the finest LoD whose voxels (one barb each) are at least `spacing` pixels apart:
//   target = clamp(floor(log2(p0 / spacing)), 0, maxLod)
// 'finest' is the same with tau = 0 (every region at its finest LoD). 'sse' takes no region past
// the finest LoD that holds information (regions.js infoMax: finer ones only repeat it).
//
// Budget: all three LoD rules cost the same bytes per LoD in every region, so the best picture a
// budget allows is one threshold for the whole view: the smallest tau (largest spacing) whose
// targets fit. fitThreshold() finds it from a histogram of log2(p0), so its cost does not grow
// with the number of tries; regions whose target tile cannot show anything under the value filter
// cost nothing.
//
// Hysteresis (while the camera moves): a region keeps last frame's target while log2(p0 / tau)
// stays within HYSTERESIS of the range that gives it, so LoDs do not flicker at a threshold. Once
// the camera has been still, the scheduler passes settled = true and every region takes its exact
// target, so a view's final picture does not depend on how the camera got there.

export const NO_LOD = -1;
export const HYSTERESIS = 0.2;  // in octaves of projected size (about 15 %)
const BINS_PER_OCTAVE = 8;

const F64 = new Float64Array(1);
const U32 = new Uint32Array(F64.buffer);
const HI = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1 ? 1 : 0;  // the exponent's word
const TWO_OVER_LN2 = 2 / Math.LN2;

/**
 * log2(v) for a positive, finite v, within 6e-6 (the exponent from the float's bits, the mantissa
 * m in [1, 2) by the series of atanh((m - 1) / (m + 1))); about 3x faster than Math.log2, which
 * was a third of the per-region cost of a frame. The LoD rules only need it well inside the
 * hysteresis band (0.2 octave).
 */
export function fastLog2(v) {
  F64[0] = v;
  const hi = U32[HI];
  const e = (hi >>> 20) - 1023;
  if (e === -1023 || e === 1024) return Math.log2(v);  // subnormal, zero, infinite, NaN
  U32[HI] = (hi & 0x000fffff) | 0x3ff00000;
  const m = F64[0];
  const t = (m - 1) / (m + 1);
  const t2 = t * t;
  return e + TWO_OVER_LN2 * t * (1 + t2 * (1 / 3 + t2 * (1 / 5 + t2 * (1 / 7 + t2 / 9))));
}

/** log2 of the projected size, in pixels, of a region's LoD 0 voxel. */
export function log2Projected(ext, dist, pxPerUnit) {
  return fastLog2((ext * pxPerUnit) / Math.max(dist, ext * 1e-6));
}

/**
 * The target LoD for x = log2(p0) - log2(threshold): ceil for a pixel error (at most the
 * threshold), floor for a barb spacing (at least the threshold).
 */
export function targetFor(x, atLeast, maxLod) {
  const l = atLeast ? Math.floor(x) : Math.ceil(x);
  return l <= 0 ? 0 : l > maxLod ? maxLod : l;
}

/** Last frame's target `prev` while it stays within the hysteresis band of x, else the new one. */
export function withHysteresis(prev, x, atLeast, maxLod) {
  const now = targetFor(x, atLeast, maxLod);
  if (prev === NO_LOD || prev === now) return now;
  const lo = targetFor(x - HYSTERESIS, atLeast, maxLod);
  const hi = targetFor(x + HYSTERESIS, atLeast, maxLod);
  return prev >= lo && prev <= hi ? prev : now;
}

/**
 * The smallest log2 threshold s >= s0 (s0 = -Infinity: no lower bound, the 'finest' strategy) at
 * which the regions' targets fit the budget.
 * @param x0      Float64Array, log2(p0) of each region in view (first n entries)
 * @param masks   Uint16Array, per region: bit l set when its tile of LoD l can show anything
 *                under the value filter (regions.js passMask)
 * @param caps    Int8Array, per region: the finest LoD it may take (regions.js infoMax)
 * @param cost    per LoD, the budget share one region's tiles take (gpu and cpu folded into one
 *                number: the larger fraction of its budget)
 * @param budget  what the targets may take, same unit as cost
 * @returns {{s, fits}} fits = false when even every region at LoD 0 does not fit
 */
export function fitThreshold(x0, masks, caps, n, cost, budget, s0, atLeast, maxLod) {
  const L1 = maxLod + 1;
  const total = (s) => {
    let sum = 0;
    for (let k = 0; k < n; ++k) {
      const l = Math.min(targetFor(x0[k] - s, atLeast, maxLod), caps[k]);
      if ((masks[k] >> l) & 1) sum += cost[l];
    }
    return sum;
  };
  let lo = Infinity;
  let hi = -Infinity;
  for (let k = 0; k < n; ++k) {
    if (x0[k] < lo) lo = x0[k];
    if (x0[k] > hi) hi = x0[k];
  }
  if (n === 0) return {s: s0, fits: true};
  const start = Number.isFinite(s0) ? s0 : lo - L1;
  if (total(start) <= budget) return {s: start, fits: true};
  // Histogram of x0 in bins of 1/BINS_PER_OCTAVE octave, each bin counting, per cap and LoD, the
  // regions whose tile at that LoD passes the filter. A bin's x is its upper edge, so the binned
  // cost is never below the true one and the s found always fits.
  const bin0 = Math.floor(lo * BINS_PER_OCTAVE);
  const bins = Math.floor(hi * BINS_PER_OCTAVE) - bin0 + 1;
  const counts = new Float64Array(bins * L1 * L1);
  for (let k = 0; k < n; ++k) {
    const b = ((Math.floor(x0[k] * BINS_PER_OCTAVE) - bin0) * L1 + caps[k]) * L1;
    const m = masks[k];
    for (let l = 0; l < L1; ++l) counts[b + l] += (m >> l) & 1;
  }
  const binned = (s) => {
    let sum = 0;
    for (let b = 0; b < bins; ++b) {
      const t = targetFor((bin0 + b + 1) / BINS_PER_OCTAVE - s, atLeast, maxLod);
      for (let c = 0; c < L1; ++c) {
        const l = t < c ? t : c;
        sum += counts[(b * L1 + c) * L1 + l] * cost[l];
      }
    }
    return sum;
  };
  let a = start;                  // does not fit
  let z = hi + L1 + 1;            // every region at LoD 0
  if (binned(z) > budget) return {s: z, fits: false};
  for (let it = 0; it < 40 && z - a > 1 / 64; ++it) {
    const m = 0.5 * (a + z);
    if (binned(m) <= budget)
      z = m;
    else
      a = m;
  }
  return {s: z, fits: true};
}

// ---- the thesis' distance rules (3.4.2, Tables 4.4/4.5; policy.js) -----------------------------

/**
 * The thesis rules of one region at centre distance d with size s and largest dimension ext:
 *   drawMax  finest drawable LoD (scalar: screen-height share >= swap %; vector: d < render * s)
 *   load     finest loadable LoD (d < load * s)
 *   keep     bit l set while d <= unload_l * s (tiles past it are evicted)
 * NO_LOD where none applies. overview > 0 (beyond the thesis): LoD 0 of regions in the prefetch
 * pyramid within overview * s is drawable and loadable.
 */
export function thesisRules(lods, vector, d, s, ext, tanHalf, inPrefetch, overview, overviewKeep) {
  const L = lods.length - 1;
  let drawMax = NO_LOD;
  if (vector) {
    for (let l = L; l >= 0; --l) {
      if (d < lods[l].render * s) {
        drawMax = l;
        break;
      }
    }
  } else {
    const sharePct = d > 0 ? (100 * ext) / (2 * d * tanHalf) : Infinity;
    for (let l = L; l >= 0; --l) {
      if (sharePct >= lods[l].swap) {
        drawMax = l;
        break;
      }
    }
  }
  let keep = 0;
  for (let l = 0; l <= L; ++l)
    if (d <= lods[l].unload * s) keep |= 1 << l;
  if (overview > 0 && d <= overviewKeep * overview * s) keep |= 1;
  let load = NO_LOD;
  for (let l = L; l >= 0; --l) {
    if (d < lods[l].load * s) {
      load = l;
      break;
    }
  }
  if (overview > 0 && inPrefetch && d < overview * s) {
    if (drawMax < 0) drawMax = 0;
    if (load < 0) load = 0;
  }
  return {drawMax, load, keep};
}

// The scheduler's policy: the strategy that picks each region's LoD, its screen-space settings, and
// the thesis' LoD transition rules (thesis 3.4.2, Tables 4.4/4.5) that the 'thesis' strategy uses.
//
// All distances are ratios of the region "size", which is half the mean of the region's three
// dimensions (thesis Fig. 3.20), so the same ratios work for any region size.
//   scalar LoD l (Table 4.4): load when d < load*size, unload when d > unload*size, drawable when
//     the region's share of the screen height is >= swap percent (Unity LODGroup semantics).
//   vector LoD l (Table 4.5): load when d < load*size, drawable when d < render*size, unload when
//     d > unload*size.
// unload > load gives hysteresis: a tile just left behind stays in memory for a while.

/** Thesis Table 4.4, scalars: LoD 0..5. swap = % of screen height. */
export const THESIS_SCALAR = Object.freeze([
  {load: 12, swap: 10, unload: 16},
  {load: 10, swap: 20, unload: 14},
  {load: 8, swap: 30, unload: 12},
  {load: 6, swap: 40, unload: 10},
  {load: 3, swap: 50, unload: 9},
  {load: 2, swap: 70, unload: 8},
]);

/** Thesis Table 4.5, vectors: LoD 0..5. */
export const THESIS_VECTOR = Object.freeze([
  {load: 4.5, render: 3.5, unload: 11},
  {load: 4, render: 2.8, unload: 10},
  {load: 3.5, render: 2.3, unload: 9},
  {load: 3, render: 2, unload: 8},
  {load: 2.5, render: 1.7, unload: 7},
  {load: 2, render: 1.5, unload: 6},
]);

/**
 * Ratios for LoDs 0..maxLod. The thesis tables stop at LoD 5; finer LoDs (not in the thesis)
 * continue the tables' trend: distances shrink by 3/4 per level, the swap share grows by 10
 * points up to 95%, so the ordering rules of validatePolicy keep holding.
 */
export function defaultLods(kind, maxLod) {
  const table = kind === 'vector' ? THESIS_VECTOR : THESIS_SCALAR;
  const lods = [];
  for (let l = 0; l <= maxLod; ++l) {
    if (l < table.length) {
      lods.push({...table[l]});
      continue;
    }
    const p = lods[l - 1];
    const next = {load: p.load * 0.75, unload: p.unload * 0.75};
    if (kind === 'vector')
      next.render = p.render * 0.75;
    else
      next.swap = Math.min(95, p.swap + 10);
    lods.push(next);
  }
  return lods;
}

/** The strategies (scheduler.js): screen-space error (default), every region finest, the thesis. */
export const STRATEGIES = Object.freeze(['sse', 'finest', 'thesis']);

/** Screen-space defaults: a voxel projects to at most 1.5 px; barbs stand about 16 px apart. */
export const DEFAULT_PIXEL_ERROR = 1.5;
export const DEFAULT_BARB_SPACING = 16;

/**
 * The scheduler's policy object.
 *  strategy: 'sse' | 'finest' | 'thesis' (see scheduler.js)
 *  pixelError: 'sse', scalars: the largest projected voxel size wanted, in CSS pixels
 *  barbSpacing: 'sse', barbs: the smallest projected distance between barbs, in CSS pixels
 *  prefetchMargin: the frustum used for fetching is this much wider (fraction of the view's
 *            tangent) than the one used for drawing, so turning the camera a little finds tiles
 *            already loaded and small camera jitter does not cancel requests.
 *  lods: 'thesis': the distance ratios of Tables 4.4/4.5
 *  overview: 'thesis' only, beyond the thesis: LoD 0 of regions in view within overview * size is
 *            loaded and drawn even where the thesis rules show nothing (a study area seen from
 *            afar is not blank). 0 = off, the thesis behaviour; the app turns it on.
 */
export function defaultPolicy(kind, maxLod, strategy = 'sse') {
  return {
    strategy,
    kind,
    pixelError: DEFAULT_PIXEL_ERROR,
    barbSpacing: DEFAULT_BARB_SPACING,
    prefetchMargin: 0.2,
    overview: 0,
    lods: defaultLods(kind, maxLod),
  };
}

/** The overview distance the app uses (ratio of the region size, like the LoD ratios). */
export const APP_OVERVIEW = 40;

function finitePositive(v) {
  return typeof v === 'number' && Number.isFinite(v) && v > 0;
}

/**
 * Checks a policy; returns null when valid, otherwise a message naming the bad property.
 * Rules (thesis 4.2): finer LoDs never load/draw/unload farther than coarser ones, unload >= load,
 * and for vectors render <= load (a tile must be loaded before it can be drawn).
 */
export function validatePolicy(policy, maxLod) {
  if (!policy || typeof policy !== 'object') return 'policy: expected an object';
  if (!STRATEGIES.includes(policy.strategy)) return `policy.strategy: expected one of ${STRATEGIES.join(', ')}`;
  for (const f of ['pixelError', 'barbSpacing']) {
    if (!finitePositive(policy[f])) return `policy.${f}: expected a positive number of pixels`;
  }
  if (policy.kind !== 'scalar' && policy.kind !== 'vector') {
    return 'policy.kind: expected \'scalar\' or \'vector\'';
  }
  const m = policy.prefetchMargin;
  if (typeof m !== 'number' || !Number.isFinite(m) || m < 0 || m > 4) {
    return 'policy.prefetchMargin: expected a number in [0, 4]';
  }
  const ov = policy.overview ?? 0;
  if (typeof ov !== 'number' || !Number.isFinite(ov) || ov < 0) return 'policy.overview: expected a number >= 0';
  if (!Array.isArray(policy.lods) || policy.lods.length !== maxLod + 1) {
    return `policy.lods: expected ${maxLod + 1} entries (max_lod+1)`;
  }
  const second = policy.kind === 'vector' ? 'render' : 'swap';
  for (let l = 0; l <= maxLod; ++l) {
    const e = policy.lods[l];
    const at = `policy.lods[${l}]`;
    if (!e || typeof e !== 'object') return `${at}: expected an object`;
    for (const f of ['load', second, 'unload']) {
      if (!finitePositive(e[f])) return `${at}.${f}: expected a positive number`;
    }
    if (e.unload < e.load) return `${at}.unload: must be >= load (${e.load})`;
    if (policy.kind === 'vector' && e.render > e.load) {
      return `${at}.render: must be <= load (${e.load})`;
    }
    if (policy.kind === 'scalar' && e.swap > 100) return `${at}.swap: expected a percentage <= 100`;
    if (l === 0) continue;
    const p = policy.lods[l - 1];
    if (e.load > p.load) return `${at}.load: must be <= LoD ${l - 1}'s (${p.load})`;
    if (e.unload > p.unload) return `${at}.unload: must be <= LoD ${l - 1}'s (${p.unload})`;
    if (policy.kind === 'vector' && e.render > p.render) {
      return `${at}.render: must be <= LoD ${l - 1}'s (${p.render})`;
    }
    if (policy.kind === 'scalar' && e.swap < p.swap) {
      return `${at}.swap: must be >= LoD ${l - 1}'s (${p.swap})`;
    }
  }
  return null;
}

// The view-driven tile scheduler: a pure function from (camera, regions, policy, budgets, cache
// state) to what to fetch, draw, evict and cancel this frame. No DOM, no WebGL, no network; it
// reads the cache and never changes it (the caller applies the result).
//
// One frame, in named phases:
//   visitRegions    (visit.js) each region near enough to matter: how far inside the view it is (frustum.js:
//                   OUT, KEEP, PREFETCH, VISIBLE) and the numbers its LoD rule needs
//   chooseTargets   per region, the LoD it should show (lod-choice.js):
//                     'sse'     coarsest LoD whose voxel projects to <= policy.pixelError px (barbs:
//                               finest whose voxels are >= policy.barbSpacing px apart), with one
//                               threshold raised for the whole view until the targets fit
//                               TARGET_SHARE of both budgets; hysteresis while the camera moves
//                     'finest'  every region's finest LoD, fitted to the budget the same way
//                     'thesis'  the thesis' distance rules (Tables 4.4/4.5) and the overview
//   chooseDraws     one LoD per visible region: the finest resident one <= its target (drawMax
//                   for 'thesis'), else the coarsest resident one above it, so a region never
//                   disappears while another LoD loads; nothing where the value filter (iso
//                   value, volume range, barb filters) rules that tile out
//   collectWants    tiles to fetch: each visible region's target, a placeholder PLACEHOLDER_STEPS
//                   coarser while it has nothing else, the companion flags tile; while a time
//                   series plays, the same targets at the next time (input.ahead); a coarse tile
//                   for regions in the prefetch pyramid. Order: visible, then the next time, then
//                   prefetch; coarse before fine, near before far
//   reviewCache, enforceBudget, admit (budget.js): cancellations, evictions and admissions
import {admit, enforceBudget, reviewCache, WANT_AHEAD, WANT_PREFETCH, WANT_VISIBLE} from './budget.js';
import {PREFETCH, ViewPyramids, VISIBLE} from './frustum.js';
import {fitThreshold, NO_LOD, targetFor, withHysteresis} from './lod-choice.js';
import {passMask} from './regions.js';
import {evaluate, visitRegions} from './visit.js';
import {WantList} from './wants.js';

export {STRATEGIES} from './policy.js';

const PLACEHOLDER_STEPS = 3;  // a region with nothing else first gets its target LoD minus this
const TARGET_SHARE = 0.8;     // the view's targets fit this share of each budget; the rest is for
                              // tiles in transition (placeholders, the LoDs being replaced)
const WANTS_KEPT = 32;        // at least this many of the best wants are kept each frame

const highestBit = (m) => 31 - Math.clz32(m);  // -1 for 0
const lowestBit = (m) => (m === 0 ? -1 : 31 - Math.clz32(m & -m));

/** Per-region memory kept on the prepared regions across frames (allocated once per dataset). */
function scratch(R) {
  if (!R._scratch) {
    R._scratch = {
      frame: 0,
      stamp: new Uint32Array(R.n),      // frame in which the region was evaluated
      level: new Uint8Array(R.n),       // OUT .. VISIBLE
      dist: new Float64Array(R.n),      // camera to the region's centre
      x0: new Float64Array(R.n),        // log2 of the LoD 0 voxel's projected size (px)
      target: new Int8Array(R.n),       // the LoD the region should show
      drawMax: new Int8Array(R.n),      // the finest LoD it may draw
      keep: new Uint16Array(R.n),       // LoDs it may keep (the thesis' unload rule)
      drawn: new Int8Array(R.n),
      prevTarget: new Int8Array(R.n),   // last frame's target, for hysteresis
      prevFrame: new Uint32Array(R.n),  // frame of prevTarget
      visible: new Int32Array(R.n),     // regions in view this frame (first nVisible)
      prefetch: new Int32Array(R.n),
      x0Visible: new Float64Array(R.n),
      maskVisible: new Uint16Array(R.n),
      capVisible: new Int8Array(R.n),
      wants: new WantList(),
      mask: new Uint16Array(R.n),       // LoDs whose tile passes the value filter (passMask)
      maskKey: null,
    };
  }
  return R._scratch;
}

/** The value filter's pass masks of quantity q, recomputed only when the filter changes. */
function passMasks(S, R, q, L1, filter) {
  const key = `${q}|${JSON.stringify(filter)}`;
  if (S.maskKey !== key) {
    for (let i = 0; i < R.n; ++i) S.mask[i] = passMask(R.ranges[q], L1, i, filter);
    S.maskKey = key;
  }
  return S.mask;
}

/**
 * @param {object} input
 *   regions   prepareRegions(manifest)
 *   keys      KeySpace
 *   cache     TileCache (read only here)
 *   camera    {position, direction, up, fov (vertical, degrees), aspect, heightPx (CSS pixels)}
 *   quantity  index of the quantity shown; companion: index of a quantity wanted alongside at the
 *             same LoD (the `_flags` tiles), or -1
 *   time      index of the time shown (default 0); ahead: index of the time to fetch next (the
 *             drawn targets at that time, below the view's own wants), or -1
 *   policy    policy.js: strategy, kind, pixelError, barbSpacing, lods, prefetchMargin, overview
 *   filter    regions.js tilePasses filter (null: no value culling)
 *   budgets   {gpuBytes, cpuBytes}; maxConcurrent: requests in flight at most
 *   cost      per quantity index, per LoD: {gpu, cpu, kept} bytes of one tile (gpu-tile.js tileCost)
 *   settled   true once the camera has been still: exact targets, no hysteresis
 * @returns {{fetch, draw, evict, cancel, complete, counts}}
 *   fetch   [{id, lod, cls, distance, est}] to start now, highest priority first
 *   draw    [{regionIndex, region, lod, id, flagsId}] one entry per region drawn (flagsId -1: none)
 *   evict   ids of decoded/GPU tiles to free; cancel: ids of queued/fetching tiles to abort
 *   complete true when every tile wanted for the visible regions is on the GPU, failed, or
 *            refused by the budget (nothing more will change without a camera or setting change)
 */
export function schedule(input) {
  const f = beginFrame(input);
  visitRegions(f);
  chooseTargets(f);
  chooseDraws(f);
  collectWants(f);
  reviewCache(f);
  enforceBudget(f);
  admit(f);
  return {
    fetch: f.fetch,
    draw: f.draw,
    evict: f.evict,
    cancel: f.cancel,
    complete: f.counts.pendingVisible === 0 && f.counts.visibleWaiting === 0,
    counts: f.counts,
  };
}

function beginFrame(input) {
  const {regions: R, keys, cache, camera, policy} = input;
  const S = scratch(R);
  S.frame = (S.frame + 1) >>> 0 || 1;
  const q = input.quantity;
  const comp = input.companion ?? -1;
  const time = input.time ?? 0;
  const ahead = input.ahead ?? -1;
  const slot = keys.slotOf(q, time);
  const compSlot = comp >= 0 ? keys.slotOf(comp, time) : -1;
  const aheadSlot = ahead >= 0 ? keys.slotOf(q, ahead) : -1;
  const aheadCompSlot = ahead >= 0 && comp >= 0 ? keys.slotOf(comp, ahead) : -1;
  for (const x of [slot, compSlot, aheadSlot, aheadCompSlot]) if (x >= 0) cache.ensureSlot(x);
  const strategy = policy.strategy;
  const tanHalf = Math.tan((camera.fov * Math.PI) / 360);
  const L = keys.L1 - 1;
  const f = {
    R, keys, cache, camera, policy, S, q, comp, L, time, ahead, slot, compSlot, aheadSlot, aheadCompSlot,
    L1: keys.L1,
    frame: S.frame,
    thesis: strategy === 'thesis',
    vector: policy.kind === 'vector',
    filter: input.filter ?? null,
    mask: passMasks(S, R, q, keys.L1, input.filter ?? null),
    // 'sse' stops where a region's LoDs stop holding new information; 'finest' does not.
    cap: strategy === 'sse' ? R.infoMax : null,
    px: camera.position[0],
    py: camera.position[1],
    pz: camera.position[2],
    settled: !!input.settled,
    budgets: input.budgets,
    maxConcurrent: input.maxConcurrent,
    tanHalf,
    pxPerUnit: (camera.heightPx ?? 600) / (2 * tanHalf),
    view: new ViewPyramids(camera, policy.prefetchMargin),
    overview: strategy === 'thesis' ? policy.overview || 0 : 0,
    estQ: input.cost[q],
    estC: comp >= 0 ? input.cost[comp] : null,
    // log2 of the screen-space threshold: pixel error (at most), barb spacing (at least)
    s0: strategy === 'finest' ? -Infinity : Math.log2(policy.kind === 'vector' ? policy.barbSpacing : policy.pixelError),
    s: 0,
    nVisible: 0,
    nPrefetch: 0,
    draw: [],
    wants: S.wants,
    fetch: [],
    evict: [],
    cancel: [],
    candidates: [],
    gpuFree: 0,
    cpuFree: 0,
    inFlight: cache.inFlight,
    counts: {
      visibleRegions: 0,
      wanted: 0,
      refused: 0,
      culledFrustum: 0,
      culledRange: 0,
      pendingVisible: 0,
      visibleWaiting: 0,
      threshold: 0,
      budgetLimited: false,
      aheadMissing: 0,  // drawn targets of the next time not yet on the GPU
    },
  };
  // Only the best few wants are kept (wants.js); admit() asks for all of them when it must.
  f.wants.reset(Math.max(WANTS_KEPT, 4 * input.maxConcurrent));
  f.collectAll = () => {
    f.wants.reset(Infinity);
    collectWants(f);
  };
  f.evaluate = (i) => evaluate(f, i);
  f.passes = (i, lod) => passes(f, i, lod);
  f.finestUseful = (i) => finestUseful(f, i);
  return f;
}

const passes = (f, i, lod) => ((f.mask[i] >> lod) & 1) === 1;

/** The finest LoD region i may still use this frame (what reviewCache keeps in flight). */
function finestUseful(f, i) {
  const {S} = f;
  if (f.thesis || S.level[i] >= PREFETCH) return Math.max(S.drawMax[i], S.target[i]);
  return Math.min(f.cap ? f.cap[i] : f.L, targetFor(S.x0[i] - f.s, f.vector, f.L));
}

// ---- chooseTargets --------------------------------------------------------------------------

function chooseTargets(f) {
  const {S} = f;
  f.counts.visibleRegions = f.nVisible;
  if (f.thesis) return;
  const {budgets, L} = f;
  // One region's targets as a share of the budgets: the larger of GPU and CPU (kept bytes); twice
  // that while the next time is fetched alongside.
  const cost = [];
  const times = f.ahead >= 0 ? 2 : 1;
  for (let l = 0; l <= L; ++l) {
    let gpu = f.estQ[l].gpu;
    let kept = f.estQ[l].kept;
    if (f.estC) {
      gpu += f.estC[l].gpu;
      kept += f.estC[l].kept;
    }
    cost.push(times * Math.max(gpu / budgets.gpuBytes, kept / budgets.cpuBytes));
  }
  const x0 = S.x0Visible;
  const masks = S.maskVisible;
  const caps = S.capVisible;
  const cap = f.cap;
  for (let k = 0; k < f.nVisible; ++k) {
    const i = S.visible[k];
    x0[k] = S.x0[i];
    masks[k] = f.mask[i];
    caps[k] = cap ? cap[i] : L;
  }
  const fit = fitThreshold(x0, masks, caps, f.nVisible, cost, TARGET_SHARE, f.s0, f.vector, L);
  f.s = fit.s;
  f.counts.threshold = 2 ** fit.s;
  f.counts.budgetLimited = fit.s > f.s0;
  for (let k = 0; k < f.nVisible; ++k) {
    const i = S.visible[k];
    const x = S.x0[i] - f.s;
    const prev = S.prevFrame[i] === f.frame - 1 ? S.prevTarget[i] : NO_LOD;
    const t = Math.min(caps[k], f.settled ? targetFor(x, f.vector, L) : withHysteresis(prev, x, f.vector, L));
    S.target[i] = S.drawMax[i] = t;
    S.prevTarget[i] = t;
    S.prevFrame[i] = f.frame;
  }
  for (let k = 0; k < f.nPrefetch; ++k) {
    const i = S.prefetch[k];
    S.target[i] = S.drawMax[i] = Math.min(cap ? cap[i] : L, targetFor(S.x0[i] - f.s, f.vector, L));
  }
  if (!fit.fits) dropFarthest(f, cost);
}

/** Not even LoD 0 everywhere fits: the regions largest on screen keep it, the rest draw nothing. */
function dropFarthest(f, cost) {
  const {S} = f;
  const order = Array.from(S.visible.subarray(0, f.nVisible)).sort((a, b) => S.x0[b] - S.x0[a]);
  let used = 0;
  for (const i of order) {
    if (!passes(f, i, 0)) continue;
    used += cost[0];
    if (used > TARGET_SHARE) S.target[i] = S.drawMax[i] = NO_LOD;
  }
}

// ---- chooseDraws ----------------------------------------------------------------------------

function chooseDraws(f) {
  const {S, cache, keys} = f;
  const resident = cache.resident[f.slot];
  const cRes = f.comp >= 0 ? cache.resident[f.compSlot] : null;
  for (let k = 0; k < f.nVisible; ++k) {
    const i = S.visible[k];
    const top = S.drawMax[i];
    if (top < 0) continue;
    const res = resident[i] & S.keep[i];
    let sel = highestBit(res & ((2 << top) - 1));
    if (sel < 0) {
      const above = res >> (top + 1);
      if (above !== 0) sel = top + 1 + lowestBit(above);
    }
    if (sel < 0 || !passes(f, i, sel)) continue;  // collectWants counts what the filter rules out
    S.drawn[i] = sel;
    const withFlags = cRes !== null && (cRes[i] & S.keep[i] & (1 << sel)) !== 0;
    f.draw.push({
      regionIndex: i,
      region: f.R.ids[i],
      lod: sel,
      id: keys.id(i, f.q, sel, f.time),
      flagsId: withFlags ? keys.id(i, f.comp, sel, f.time) : -1,
    });
  }
}

// ---- collectWants ---------------------------------------------------------------------------

function want(f, id, cls, lod, isComp, d, visTarget) {
  f.wants.add(id, ((cls * f.L1 + lod) << 1) | isComp, d, visTarget);
}

/** The first LoD in [from, to] that is not blocked and can show something; -1 if none. */
function firstUsable(f, i, from, to, blocked) {
  for (let l = Math.max(0, from); l <= to; ++l)
    if (((blocked >> l) & 1) === 0 && passes(f, i, l)) return l;
  return -1;
}

function collectWants(f) {
  const {S, cache, keys, q, comp, time} = f;
  f.counts.culledRange = 0;
  f.counts.pendingVisible = 0;
  f.counts.aheadMissing = 0;
  const resident = cache.resident[f.slot];
  const pending = cache.pending[f.slot];
  const blocked = cache.blocked[f.slot];
  for (let k = 0; k < f.nVisible; ++k) {
    const i = S.visible[k];
    const t = S.target[i];
    if (t < 0) continue;
    if (!passes(f, i, t)) {
      if (S.drawn[i] === NO_LOD) f.counts.culledRange += 1;
      continue;
    }
    const d = S.dist[i];
    const bit = 1 << t;
    const have = resident[i] | pending[i];
    if ((resident[i] & bit) === 0) {
      if ((pending[i] & bit) !== 0)
        f.counts.pendingVisible += 1;
      else if ((blocked[i] & bit) === 0)
        want(f, keys.id(i, q, t, time), WANT_VISIBLE, t, 0, d, 1);
      // Placeholder: something coarse to show at once while nothing else is there.
      if (t > 0 && (have & ~bit) === 0) {
        const l = firstUsable(f, i, t - PLACEHOLDER_STEPS, t - 1, blocked[i]);
        if (l >= 0) want(f, keys.id(i, q, l, time), WANT_VISIBLE, l, 0, d, 0);
      }
    }
    if (comp >= 0 && ((cache.resident[f.compSlot][i] | cache.blocked[f.compSlot][i]) & bit) === 0) {
      if ((cache.pending[f.compSlot][i] & bit) !== 0)
        f.counts.pendingVisible += 1;
      else
        want(f, keys.id(i, comp, t, time), WANT_VISIBLE, t, 1, d, 1);
    }
    if (f.ahead >= 0) wantAhead(f, i, t, d);
  }
  // Regions next to the view: one coarse tile, so that turning the camera shows them at once.
  for (let k = 0; k < f.nPrefetch; ++k) {
    const i = S.prefetch[k];
    const t = S.target[i];
    if (t < 0 || ((resident[i] | pending[i]) & ((2 << t) - 1)) !== 0) continue;
    const l = firstUsable(f, i, t - PLACEHOLDER_STEPS, t, blocked[i]);
    if (l >= 0) want(f, keys.id(i, q, l, time), WANT_PREFETCH, l, 0, S.dist[i], 0);
  }
  f.counts.wanted = f.wants.total;
}

/** The next time's tiles of region i at its target LoD t (and its companion's). */
function wantAhead(f, i, t, d) {
  const {cache, keys} = f;
  const bit = 1 << t;
  const pairs = [[f.q, f.aheadSlot, 0]];
  if (f.comp >= 0) pairs.push([f.comp, f.aheadCompSlot, 1]);
  for (const [q, slot, isComp] of pairs) {
    if ((cache.resident[slot][i] & bit) !== 0) continue;
    if ((cache.blocked[slot][i] & bit) !== 0) continue;  // failed: playback does not wait for it
    f.counts.aheadMissing += 1;
    if ((cache.pending[slot][i] & bit) === 0) want(f, keys.id(i, q, t, f.ahead), WANT_AHEAD, t, isComp, d, 0);
  }
}

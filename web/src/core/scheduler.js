// The view-driven tile scheduler: a pure function from (camera, regions, policy, budgets, cache
// state) to what to fetch, draw, evict and cancel this frame. No DOM, no WebGL, no network; it
// reads the cache and never changes it (the caller applies the result).
//
// Per region, with d = |camera - region centre| and s = region size (half its mean dimension):
//   loadable(l)  d < load_l * s                                   (thesis, both kinds)
//   drawable(l)  scalar: ext / (2 d tan(fov/2)) >= swap_l / 100    (share of the screen height,
//                        ext = largest region dimension, as Unity's LODGroup measures it)
//                vector: d < render_l * s
//   unloadable(l) d > unload_l * s: a cached tile is evicted       (hysteresis: unload > load)
//   td = finest drawable LoD; tf = min(td, finest loadable LoD) is the LoD the region should show.
// Drawing (one LoD per region, thesis 3.4.2): the finest LoD on the GPU that is <= td; when there
// is none, the coarsest one on the GPU above td. So a region keeps showing its coarser tile while a
// finer one loads (no hole during refinement) and a finer one while a coarser one loads (zooming out).
//
// Strategies:
//   'thesis'  fetch every loadable LoD of every region, whatever the view (the thesis' behaviour).
//   'full'    fetch only for regions in the (slightly widened) view frustum, only tiles whose value
//             range can contain the iso value / volume range / barb filters, only tf plus one coarse
//             placeholder while tf is missing (regions in the widened frustum but not in view get
//             the coarse tile only). Priority: visible before prefetch, coarse before fine,
//             near before far. Hard budgets; a concurrency cap; requests no longer wanted are
//             cancelled (region left the widened frustum, LoD too fine now, past unload, other
//             quantity, or filtered out).
// Budgets (both strategies): a fetch is admitted only when its estimated texture and decoded bytes
// fit; to make room, cached tiles not drawn this frame are evicted, least useful first (other
// quantity or out of view, then prefetch-only, then visible but superseded; LRU inside a class).
// Drawn tiles are only evicted when the budget itself was lowered below what is drawn.
import {boxInPyramidExact, pyramidRays} from './frustum.js';
import {tilePasses} from './regions.js';
import {decodedBytes} from './tile-key.js';

const CLASS_VISIBLE = 0;
const CLASS_PREFETCH = 1;
const NO_LOD = -1;
const OVERVIEW_KEEP = 1.2;  // overview tiles are unloaded past 1.2 x the overview distance
// Boxes closer than this many region extents get the exact pyramid test on top of the plane test
// (the plane test passes some boxes near the apex that are out of view; those are the finest,
// largest tiles).
const EXACT_RANGE = 3;

/** Planes (as [nx,ny,nz] lists) and edge rays of a view pyramid, for the exact test. */
function exactPyramid(camera, margin) {
  const P = pyramid(camera, margin);
  const normals = [0, 1, 2, 3].map((k) => [P[k * 3], P[k * 3 + 1], P[k * 3 + 2]]);
  return {normals, rays: pyramidRays(camera, margin)};
}

/** Plane normals of the view pyramid, flattened for the hot loop (see frustum.js for the maths). */
function pyramid(camera, margin) {
  const f = norm(camera.direction);
  let r = [
    f[1] * camera.up[2] - f[2] * camera.up[1], f[2] * camera.up[0] - f[0] * camera.up[2],
    f[0] * camera.up[1] - f[1] * camera.up[0]
  ];
  r = norm(r);
  const u = [r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]];
  const tv = Math.tan((camera.fov * Math.PI) / 360) * (1 + margin);
  const th = tv * camera.aspect;
  const planes = new Float64Array(15);
  const put = (k, a, b, sgn) => {
    const v = norm([f[0] * a + b[0] * sgn, f[1] * a + b[1] * sgn, f[2] * a + b[2] * sgn]);
    planes[k * 3] = v[0];
    planes[k * 3 + 1] = v[1];
    planes[k * 3 + 2] = v[2];
  };
  put(0, th, r, 1);
  put(1, th, r, -1);
  put(2, tv, u, 1);
  put(3, tv, u, -1);
  planes[12] = f[0];
  planes[13] = f[1];
  planes[14] = f[2];
  return planes;
}

function norm(v) {
  const n = Math.hypot(v[0], v[1], v[2]);
  return n > 0 ? [v[0] / n, v[1] / n, v[2] / n] : [0, 0, 0];
}

function boxVisible(P, R, i, px, py, pz) {
  for (let k = 0; k < 15; k += 3) {
    const nx = P[k];
    const ny = P[k + 1];
    const nz = P[k + 2];
    const x = (nx >= 0 ? R.maxx[i] : R.minx[i]) - px;
    const y = (ny >= 0 ? R.maxy[i] : R.miny[i]) - py;
    const z = (nz >= 0 ? R.maxz[i] : R.minz[i]) - pz;
    if (nx * x + ny * y + nz * z < 0) return false;
  }
  return true;
}

const highestBit = (m) => 31 - Math.clz32(m);  // -1 for 0
const lowestBit = (m) => (m === 0 ? -1 : 31 - Math.clz32(m & -m));

/** Per-frame scratch memory kept on the prepared regions (allocated once per dataset). */
function scratch(R) {
  if (!R._scratch) {
    R._scratch = {
      frame: 0,
      stamp: new Uint32Array(R.n),
      td: new Int8Array(R.n),
      tf: new Int8Array(R.n),
      tl: new Int8Array(R.n),
      // bit 0 visible, bit 1 inside the widened (prefetch) frustum, bit 2 inside the still wider
      // frustum that keeps requests alive (cancel hysteresis)
      vis: new Uint8Array(R.n),
      dist: new Float64Array(R.n),
      drawn: new Int8Array(R.n),
      keep: new Uint16Array(R.n),  // bit l set while d <= unload_l * s
    };
  }
  return R._scratch;
}

/**
 * @param {object} input
 *   regions   prepareRegions(manifest)
 *   keys      KeySpace
 *   cache     TileCache (read only here)
 *   camera    {position, direction, up, fov (vertical, degrees), aspect}
 *   quantity  index of the quantity shown; companion: index of a quantity wanted alongside at the
 *             same LoD (the `_flags` tiles), or -1
 *   policy    see policy.js; filter: see regions.js tilePasses (null: no value culling)
 *   budgets   {gpuBytes, cpuBytes}; maxConcurrent: requests in flight at most
 *   gpuFactor optional: texture bytes per decoded byte, per quantity index (learned from uploads)
 * @returns {{fetch, draw, evict, cancel, complete, counts}}
 *   fetch   [{id, lod, cls, distance, est: {cpu, gpu}}] to start now, highest priority first
 *   draw    [{regionIndex, region, lod, flags}] one entry per region drawn
 *   evict   ids of decoded/GPU tiles to free; cancel: ids of queued/fetching tiles to abort
 *   complete true when every tile wanted for the visible regions is on the GPU, failed, or
 *            refused by the budget (nothing more will change without a camera or setting change)
 */
export function schedule(input) {
  const {regions: R, keys, cache, camera, policy} = input;
  const q = input.quantity;
  const comp = input.companion ?? -1;
  const filter = policy.strategy === 'full' ? input.filter ?? null : null;
  const full = policy.strategy === 'full';
  const vector = policy.kind === 'vector';
  const L1 = keys.L1;
  const L = L1 - 1;
  const lods = policy.lods;
  const S = scratch(R);
  S.frame = (S.frame + 1) >>> 0 || 1;
  const frame = S.frame;

  const px = camera.position[0];
  const py = camera.position[1];
  const pz = camera.position[2];
  const strict = pyramid(camera, 0);
  const wide = pyramid(camera, policy.prefetchMargin);
  // A request is cancelled only once its region leaves a frustum wider again than the prefetch
  // one, so camera jitter at the edge of the view does not cancel and re-request the same tiles.
  const keepMargin = 2 * policy.prefetchMargin + 0.1;
  const keepAlive = pyramid(camera, keepMargin);
  let exact = null;  // built on first use
  const exactIn = (i, which) => {
    if (!exact) {
      exact = [exactPyramid(camera, 0), exactPyramid(camera, policy.prefetchMargin), exactPyramid(camera, keepMargin)];
    }
    const x = exact[which];
    return boxInPyramidExact(
        camera.position, x.rays, x.normals, [R.minx[i], R.miny[i], R.minz[i]], [R.maxx[i], R.maxy[i], R.maxz[i]]);
  };
  const tanHalf = Math.tan((camera.fov * Math.PI) / 360);
  // Overview (full strategy, beyond the thesis): LoD 0 of every region in the (prefetch) view
  // within overview * size is loaded and drawn even where the thesis rules would show nothing, so
  // a study area seen from afar is not blank. 0 turns it off.
  const overview = full ? policy.overview || 0 : 0;
  const maxLoad = Math.max(lods[0].load, overview);
  const ranges = R.ranges[q];

  const resident = cache.resident[q];
  const pendingM = cache.pending[q];
  const blockedM = cache.blocked[q];
  const cRes = comp >= 0 ? cache.resident[comp] : null;
  const cPend = comp >= 0 ? cache.pending[comp] : null;
  const cBlk = comp >= 0 ? cache.blocked[comp] : null;

  // Estimated bytes per LoD for the quantity and its companion.
  const est = (qi) => {
    const quant = R.quantities[qi];
    const factor = input.gpuFactor?.[qi] ?? 1;
    return lods.map((_, l) => {
      const cpu = decodedBytes(l, R.halo, quant);
      return {cpu, gpu: Math.ceil(cpu * factor)};
    });
  };
  const estQ = est(q);
  const estC = comp >= 0 ? est(comp) : null;

  // Per-region rule evaluation, memoised for this frame (the cache pass needs it too).
  const evaluate = (i) => {
    if (S.stamp[i] === frame) return;
    S.stamp[i] = frame;
    const dx = R.cx[i] - px;
    const dy = R.cy[i] - py;
    const dz = R.cz[i] - pz;
    const d = Math.sqrt(dx * dx + dy * dy + dz * dz);
    const s = R.size[i];
    S.dist[i] = d;
    let td = NO_LOD;
    if (vector) {
      for (let l = L; l >= 0; --l) {
        if (d < lods[l].render * s) {
          td = l;
          break;
        }
      }
    } else {
      const sharePct = d > 0 ? (100 * R.ext[i]) / (2 * d * tanHalf) : Infinity;
      for (let l = L; l >= 0; --l) {
        if (sharePct >= lods[l].swap) {
          td = l;
          break;
        }
      }
    }
    let vis = 0;
    if (boxVisible(strict, R, i, px, py, pz))
      vis = 7;
    else if (boxVisible(wide, R, i, px, py, pz))
      vis = 6;
    else if (boxVisible(keepAlive, R, i, px, py, pz))
      vis = 4;
    if (vis !== 0 && d < EXACT_RANGE * R.ext[i]) {
      if (!exactIn(i, 2))
        vis = 0;
      else if (!exactIn(i, 1))
        vis = 4;
      else if (!exactIn(i, 0))
        vis = 6;
      else
        vis = 7;
    }
    S.vis[i] = vis;
    let keep = 0;
    for (let l = 0; l <= L; ++l)
      if (d <= lods[l].unload * s) keep |= 1 << l;
    if (overview > 0 && d <= OVERVIEW_KEEP * overview * s) keep |= 1;
    S.keep[i] = keep;
    let tl = NO_LOD;
    for (let l = L; l >= 0; --l) {
      if (d < lods[l].load * s) {
        tl = l;
        break;
      }
    }
    if (overview > 0 && (S.vis[i] & 2) !== 0 && d < overview * s) {
      if (td < 0) td = 0;
      if (tl < 0) tl = 0;
    }
    S.td[i] = td;
    S.tl[i] = tl;
    S.tf[i] = Math.min(td, tl);
    S.drawn[i] = NO_LOD;
  };

  const draw = [];
  // Wanted tiles: parallel arrays, sorted by (rank, distance) later.
  const wId = [];
  const wRank = [];
  const wDist = [];
  const wVisTarget = [];  // 1 when this want is what a visible region needs to be complete
  let pendingVisible = 0;
  let culledFrustum = 0;
  let culledRange = 0;
  let visibleRegions = 0;

  const want = (id, cls, lod, isComp, d, visTarget) => {
    wId.push(id);
    wRank.push(((cls * L1 + lod) << 1) | isComp);
    wDist.push(d);
    wVisTarget.push(visTarget);
  };

  // One region: draw choice and wanted tiles.
  const visit = (i) => {
    const have = resident[i] | pendingM[i];
    if (have === 0 && (comp < 0 || (cRes[i] | cPend[i]) === 0)) {
      // Nothing cached for this region: skip it cheaply when it is beyond every load distance.
      const dx = R.cx[i] - px;
      const dy = R.cy[i] - py;
      const dz = R.cz[i] - pz;
      const lim = maxLoad * R.size[i];
      if (dx * dx + dy * dy + dz * dz >= lim * lim) return;
    }
    evaluate(i);
    const d = S.dist[i];
    const td = S.td[i];
    const tl = S.tl[i];
    const tf = S.tf[i];
    const visible = (S.vis[i] & 1) !== 0;
    const inWide = (S.vis[i] & 2) !== 0;
    if (visible) visibleRegions += 1;

    // Draw: finest resident <= td, else coarsest resident above td (tiles past their unload
    // distance are evicted below, so they are not drawn either).
    if (visible && td >= 0) {
      const res = resident[i] & S.keep[i];
      let sel = highestBit(res & ((2 << td) - 1));
      if (sel < 0) {
        const above = res >> (td + 1);
        if (above !== 0) sel = td + 1 + lowestBit(above);
      }
      if (sel >= 0) {
        if (!filter || tilePasses(ranges, L1, i, sel, filter)) {
          S.drawn[i] = sel;
          draw.push({
            regionIndex: i,
            region: R.ids[i],
            lod: sel,
            flags: comp >= 0 && (cRes[i] & S.keep[i] & (1 << sel)) !== 0,
          });
        } else {
          culledRange += 1;
        }
      }
    }

    const blk = blockedM[i];
    if (!full) {
      // Thesis: every loadable LoD, in every direction, no value culling.
      for (let l = 0; l <= tl; ++l) {
        const bit = 1 << l;
        const visTarget = visible && l <= td ? 1 : 0;
        if (((have | blk) & bit) === 0)
          want(keys.id(i, q, l), 0, l, 0, d, visTarget);
        else if (visTarget && (pendingM[i] & bit) !== 0)
          pendingVisible += 1;
        if (comp >= 0 && ((cRes[i] | cPend[i] | cBlk[i]) & bit) === 0) {
          want(keys.id(i, comp, l), 0, l, 1, d, visTarget);
        }
      }
      return;
    }

    if (tf < 0) return;
    if (!inWide) {
      culledFrustum += 1;
      return;
    }
    if (!tilePasses(ranges, L1, i, tf, filter)) {
      culledRange += 1;
      return;
    }
    const tbit = 1 << tf;
    if (!visible) {
      // Prefetch (in the widened frustum only): one coarse tile, so that turning the camera shows
      // the region at once; its target LoD is fetched when it comes into view.
      if ((have & ((tbit << 1) - 1)) === 0) {
        for (let l = 0; l <= tf; ++l) {
          if (((blk >> l) & 1) === 0 && tilePasses(ranges, L1, i, l, filter)) {
            want(keys.id(i, q, l), CLASS_PREFETCH, l, 0, d, 0);
            break;
          }
        }
      }
      return;
    }
    const cls = CLASS_VISIBLE;
    if ((resident[i] & tbit) === 0) {
      if ((pendingM[i] & tbit) !== 0) {
        pendingVisible += 1;
      } else if ((blk & tbit) === 0) {
        want(keys.id(i, q, tf), cls, tf, 0, d, 1);
      }
      // Placeholder: the coarsest passing LoD while nothing coarser than tf is cached.
      if (tf > 0 && (have & (tbit - 1)) === 0) {
        for (let l = 0; l < tf; ++l) {
          if (((blk >> l) & 1) === 0 && tilePasses(ranges, L1, i, l, filter)) {
            want(keys.id(i, q, l), cls, l, 0, d, 0);
            break;
          }
        }
      }
    }
    if (comp >= 0 && ((cRes[i] | cBlk[i]) & tbit) === 0) {
      if ((cPend[i] & tbit) !== 0)
        pendingVisible += 1;
      else
        want(keys.id(i, comp, tf), cls, tf, 1, d, 1);
    }
  };

  // Regions that can matter lie within the largest keep distance of the camera; on a regular grid
  // only the grid cells in that box are visited (O(nearby), whatever the region count).
  const G = R.grid;
  if (G) {
    const reach = Math.max(lods[0].unload, lods[0].load, overview * OVERVIEW_KEEP) * G.maxSize;
    const lo = [0, 1, 2].map((a) => Math.max(0, Math.floor((camera.position[a] - reach - G.min[a]) / G.size[a])));
    const hi =
        [0, 1, 2].map((a) => Math.min(G.dims[a] - 1, Math.floor((camera.position[a] + reach - G.min[a]) / G.size[a])));
    for (let z = lo[2]; z <= hi[2]; ++z) {
      for (let y = lo[1]; y <= hi[1]; ++y) {
        const row = (z * G.dims[1] + y) * G.dims[0];
        for (let x = lo[0]; x <= hi[0]; ++x) {
          const i = G.slot[row + x];
          if (i >= 0) visit(i);
        }
      }
    }
  } else {
    for (let i = 0; i < R.n; ++i) visit(i);
  }

  // Cache pass: unload rule, cancellation, and the eviction candidates for the budget.
  const evict = [];
  const cancel = [];
  const candidates = [];  // {id, cls, needed, lastUsed, gpu, cpu}
  const drawnFlags = new Set();
  for (const e of draw)
    if (e.flags) drawnFlags.add(keys.id(e.regionIndex, comp, e.lod));
  let gpuFreed = 0;
  let cpuFreed = 0;
  let inFlight = cache.inFlight;
  for (const e of cache.entries.values()) {
    if (e.state === 'failed') continue;
    const i = e.ri;
    evaluate(i);
    const ours = e.q === q || e.q === comp;
    const beyond = ((S.keep[i] >> e.lod) & 1) === 0;  // past its unload distance
    const inFlightNow = e.state === 'queued' || e.state === 'fetching';
    if (inFlightNow) {
      let useful = ours && !beyond;
      if (useful && full) {
        useful = (S.vis[i] & 4) !== 0 && e.lod <= S.td[i] && (e.q !== q || tilePasses(ranges, L1, i, e.lod, filter));
      }
      if (!useful) {
        cancel.push(e.id);
        gpuFreed += e.estGpu;
        cpuFreed += e.estCpu;
        inFlight -= 1;
      }
      continue;
    }
    // decoded or gpu
    const gpu = e.state === 'gpu' ? e.gpuBytes : e.estGpu;
    const cpu = e.cpuBytes;
    if (beyond || (!ours && !full)) {
      evict.push(e.id);
      gpuFreed += gpu;
      cpuFreed += cpu;
      continue;
    }
    const isDrawn = ours && (e.q === q ? S.drawn[i] === e.lod : drawnFlags.has(e.id));
    if (isDrawn) continue;
    let cls = 2;  // visible but not drawn (superseded)
    if (!ours || (S.vis[i] & 2) === 0 || S.td[i] < 0 || e.lod > S.td[i])
      cls = 0;
    else if ((S.vis[i] & 1) === 0)
      cls = 1;
    // A tile the policy would request right now if it were missing is never evicted to make room
    // for another fetch (it would be fetched again at once: thrashing under a tight budget); only
    // a lowered budget frees it.
    const needed = ours && (full ? (S.vis[i] & 1) !== 0 && e.lod === S.tf[i] : e.lod <= S.tl[i]);
    candidates.push({id: e.id, cls, needed, lastUsed: e.lastUsed, gpu, cpu});
  }
  candidates.sort((a, b) => a.needed - b.needed || a.cls - b.cls || a.lastUsed - b.lastUsed);

  let gpuFree = input.budgets.gpuBytes - cache.gpuCommitted() + gpuFreed;
  let cpuFree = input.budgets.cpuBytes - cache.cpuCommitted() + cpuFreed;
  let next = 0;  // candidates[0..next) are evicted
  const takeCandidate = () => {
    const c = candidates[next++];
    evict.push(c.id);
    gpuFree += c.gpu;
    cpuFree += c.cpu;
  };

  // Budget lowered below what is committed: free tiles until it holds again, drawn ones last.
  if (gpuFree < 0 || cpuFree < 0) {
    while ((gpuFree < 0 || cpuFree < 0) && next < candidates.length) takeCandidate();
    if (gpuFree < 0 || cpuFree < 0) {
      for (const e of cache.entries.values()) {
        if ((e.state === 'queued' || e.state === 'fetching') && !cancel.includes(e.id)) {
          cancel.push(e.id);
          gpuFree += e.estGpu;
          cpuFree += e.estCpu;
          inFlight -= 1;
          if (gpuFree >= 0 && cpuFree >= 0) break;
        }
      }
    }
    if (gpuFree < 0 || cpuFree < 0) {
      // Drop drawn tiles, finest and farthest first.
      const order =
          draw.map((x, k) => k)
              .sort((a, b) => draw[b].lod - draw[a].lod || S.dist[draw[b].regionIndex] - S.dist[draw[a].regionIndex]);
      const dropped = new Set();
      for (const k of order) {
        if (gpuFree >= 0 && cpuFree >= 0) break;
        const x = draw[k];
        const id = keys.id(x.regionIndex, q, x.lod);
        const e = cache.get(id);
        evict.push(id);
        gpuFree += e.gpuBytes;
        dropped.add(k);
        if (x.flags) {
          const fid = keys.id(x.regionIndex, comp, x.lod);
          evict.push(fid);
          gpuFree += cache.get(fid).gpuBytes;
        }
      }
      for (let k = draw.length - 1; k >= 0; --k)
        if (dropped.has(k)) draw.splice(k, 1);
    }
  }

  // Admission in priority order.
  const order = new Array(wId.length);
  for (let k = 0; k < order.length; ++k) order[k] = k;
  order.sort((a, b) => wRank[a] - wRank[b] || wDist[a] - wDist[b]);
  const slots = Math.max(0, input.maxConcurrent - inFlight);
  const fetch = [];
  let refused = 0;
  let visibleWaiting = 0;
  for (const k of order) {
    const id = wId[k];
    const lod = keys.lod(id);
    const isComp = wRank[k] & 1;
    const cls = (wRank[k] >> 1) >= L1 ? CLASS_PREFETCH : CLASS_VISIBLE;
    const e = isComp ? estC[lod] : estQ[lod];
    if (fetch.length >= slots) {
      if (wVisTarget[k]) visibleWaiting += 1;
      continue;
    }
    // Room from candidates this fetch may displace: prefetch only displaces class 0.
    const maxCls = cls === CLASS_VISIBLE ? 2 : 0;
    let g = gpuFree;
    let c = cpuFree;
    let j = next;
    while ((g < e.gpu || c < e.cpu) && j < candidates.length && !candidates[j].needed && candidates[j].cls <= maxCls) {
      g += candidates[j].gpu;
      c += candidates[j].cpu;
      j += 1;
    }
    if (g < e.gpu || c < e.cpu) {
      refused += 1;
      continue;
    }
    while (next < j) takeCandidate();
    gpuFree -= e.gpu;
    cpuFree -= e.cpu;
    fetch.push({id, lod, cls, distance: wDist[k], est: e});
    if (wVisTarget[k]) visibleWaiting += 1;  // started now, not on the GPU yet
  }

  return {
    fetch,
    draw,
    evict,
    cancel,
    complete: pendingVisible === 0 && visibleWaiting === 0,
    counts: {
      visibleRegions,
      wanted: wId.length,
      refused,
      culledFrustum,
      culledRange,
      pendingVisible,
      visibleWaiting,
    },
  };
}

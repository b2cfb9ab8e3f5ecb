// The first phase of the scheduler's frame (scheduler.js): each region near enough to matter,
// how far inside the view it is (frustum.js levels) and the numbers its LoD rule needs (the
// projected size of its LoD 0 voxel, or the thesis' distance rules). `f` is the frame state
// scheduler.js builds.
import {OUT, PREFETCH, VISIBLE} from './frustum.js';
import {log2Projected, NO_LOD, thesisRules} from './lod-choice.js';

export const ALL_LODS = 0xffff;
export const OVERVIEW_KEEP = 1.2;  // thesis overview tiles are unloaded past 1.2 x the overview distance

/**
 * The geometric facts of region i this frame (memoised). level: its view level when the caller
 * knows it (a block wholly in view), else -1.
 */
export function evaluate(f, i, level = -1) {
  const {R, S} = f;
  if (S.stamp[i] === f.frame) return;
  S.stamp[i] = f.frame;
  const px = f.px;
  const py = f.py;
  const pz = f.pz;
  const dx = R.cx[i] - px;
  const dy = R.cy[i] - py;
  const dz = R.cz[i] - pz;
  const d = Math.sqrt(dx * dx + dy * dy + dz * dz);
  S.dist[i] = d;
  if (level < 0) level = f.view.classify(R, i, d);
  S.level[i] = level;
  S.drawn[i] = NO_LOD;
  if (f.thesis) {
    const r = thesisRules(
        f.policy.lods, f.vector, d, R.size[i], R.ext[i], f.tanHalf, level >= PREFETCH, f.overview, OVERVIEW_KEEP);
    S.drawMax[i] = r.drawMax;
    S.target[i] = Math.min(r.drawMax, r.load);
    S.keep[i] = r.keep;
    return;
  }
  // Distance to the nearest point of the box (0 inside it).
  const nx = Math.max(R.minx[i] - px, 0, px - R.maxx[i]);
  const ny = Math.max(R.miny[i] - py, 0, py - R.maxy[i]);
  const nz = Math.max(R.minz[i] - pz, 0, pz - R.maxz[i]);
  S.x0[i] = log2Projected(R.ext[i], Math.sqrt(nx * nx + ny * ny + nz * nz), f.pxPerUnit);
  S.keep[i] = ALL_LODS;
  S.target[i] = NO_LOD;  // chooseTargets sets them once the threshold is known
  S.drawMax[i] = NO_LOD;
}

// ---- visitRegions ---------------------------------------------------------------------------

export function visitRegions(f) {
  const {R, S, cache} = f;
  const visit = (i, known = -1) => {
    evaluate(f, i, known);
    const level = S.level[i];
    if (level === VISIBLE) {
      S.visible[f.nVisible++] = i;
    } else if (level === PREFETCH) {
      S.prefetch[f.nPrefetch++] = i;
    } else {
      f.counts.culledFrustum += 1;
    }
  };
  // The thesis rules load nothing beyond LoD 0's load distance: on a regular grid only the cells
  // within it (and the regions with tiles) are visited, O(nearby) whatever the region count.
  const G = R.grid;
  if (!f.thesis) {
    visitInView(f);
    return;
  }
  if (!G) {
    for (let i = 0; i < R.n; ++i) visit(i);
    return;
  }
  const lods = f.policy.lods;
  const reach = Math.max(lods[0].unload, lods[0].load, f.overview * OVERVIEW_KEEP) * G.maxSize;
  const p = f.camera.position;
  const lo = [0, 1, 2].map((a) => Math.max(0, Math.floor((p[a] - reach - G.min[a]) / G.size[a])));
  const hi = [0, 1, 2].map((a) => Math.min(G.dims[a] - 1, Math.floor((p[a] + reach - G.min[a]) / G.size[a])));
  const maxLoad = Math.max(lods[0].load, f.overview);
  for (let z = lo[2]; z <= hi[2]; ++z) {
    for (let y = lo[1]; y <= hi[1]; ++y) {
      const row = (z * G.dims[1] + y) * G.dims[0];
      for (let x = lo[0]; x <= hi[0]; ++x) {
        const i = G.slot[row + x];
        if (i < 0) continue;
        const cached = cache.resident[f.slot][i] | cache.pending[f.slot][i];
        if (cached === 0) {
          // Nothing cached and beyond every load distance: nothing to do for this region.
          const dx = R.cx[i] - p[0];
          const dy = R.cy[i] - p[1];
          const dz = R.cz[i] - p[2];
          const lim = maxLoad * R.size[i];
          if (dx * dx + dy * dy + dz * dz >= lim * lim) continue;
        }
        visit(i);
      }
    }
  }
}

/**
 * The screen-space strategies: every region in view matters, however far, so blocks of regions
 * are tested against the view first (whole blocks out of it are skipped, whole blocks in it need
 * no test per region). The same facts as evaluate(), in one loop over typed arrays: this is the
 * per-frame cost that grows with the regions in view.
 */
function visitInView(f) {
  const {R, S, frame} = f;
  const B = R.blocks;
  const {cx, cy, cz, minx, miny, minz, maxx, maxy, maxz, ext} = R;
  const {stamp, level: lev, dist, x0, keep, target, drawMax, drawn, visible, prefetch} = S;
  const {px, py, pz, pxPerUnit, view} = f;
  let nv = 0;
  let np = 0;
  let culled = 0;
  for (let b = 0; b < B.n; ++b) {
    const blockLevel = view.blockLevel(B, b);
    const first = B.start[b];
    const end = B.start[b + 1];
    if (blockLevel === OUT) {
      culled += end - first;
      continue;
    }
    for (let k = first; k < end; ++k) {
      const i = B.members[k];
      stamp[i] = frame;
      const dx = cx[i] - px;
      const dy = cy[i] - py;
      const dz = cz[i] - pz;
      const d = Math.sqrt(dx * dx + dy * dy + dz * dz);
      dist[i] = d;
      const level = blockLevel === VISIBLE ? VISIBLE : view.classify(R, i, d);
      lev[i] = level;
      drawn[i] = NO_LOD;
      keep[i] = ALL_LODS;
      target[i] = NO_LOD;
      drawMax[i] = NO_LOD;
      if (level === VISIBLE)
        visible[nv++] = i;
      else if (level === PREFETCH)
        prefetch[np++] = i;
      else
        culled += 1;
      if (level === OUT) continue;
      let nx = minx[i] - px;
      if (nx < 0) nx = px - maxx[i] > 0 ? px - maxx[i] : 0;
      let ny = miny[i] - py;
      if (ny < 0) ny = py - maxy[i] > 0 ? py - maxy[i] : 0;
      let nz = minz[i] - pz;
      if (nz < 0) nz = pz - maxz[i] > 0 ? pz - maxz[i] : 0;
      x0[i] = log2Projected(ext[i], Math.sqrt(nx * nx + ny * ny + nz * nz), pxPerUnit);
    }
  }
  f.nVisible = nv;
  f.nPrefetch = np;
  f.counts.culledFrustum += culled;
}

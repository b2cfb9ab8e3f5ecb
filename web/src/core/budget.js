// The budget side of the scheduler's frame (scheduler.js): which cached tiles may go, which
// requests are cancelled, and which wanted tiles are admitted. `f` is the frame state that
// scheduler.js builds; f.evaluate(i), f.passes(i, lod) and f.finestUseful(i) are its per-region
// answers.
//   reviewCache    requests no longer wanted are cancelled (region out of the keep-alive pyramid,
//                  LoD finer than it may now use, other quantity, ruled out by the value filter);
//                  'thesis' evicts tiles past their unload distance; every other tile not drawn
//                  becomes an eviction candidate: by class, then least recently used first
//   enforceBudget  a budget lowered below what is committed is restored at once, drawn tiles last
//   admit          fetches in priority order while the concurrency cap and both budgets allow,
//                  evicting candidates (never a visible region's target) to make room
import {KEEP, PREFETCH, VISIBLE} from './frustum.js';

export const WANT_VISIBLE = 0;       // fetch classes, in priority order: the view, the next time,
export const WANT_AHEAD = 1;         // the regions next to the view
export const WANT_PREFETCH = 2;
const EVICT_UNUSED = 0;       // eviction classes, evicted first to last: other quantity or time,
const EVICT_PREFETCH = 1;     // outside the prefetch pyramid or finer than the region shows; a
const EVICT_SUPERSEDED = 2;   // region next to the view; a region in view, not the LoD it draws;
const EVICT_AHEAD = 3;        // the next time's target of a region in view

// ---- reviewCache ----------------------------------------------------------------------------

export function reviewCache(f) {
  const {S, cache, q, comp, time, ahead} = f;
  const drawnFlags = new Set();
  for (const e of f.draw)
    if (e.flagsId >= 0) drawnFlags.add(e.flagsId);
  let gpuFreed = 0;
  let cpuFreed = 0;
  for (const e of cache.entries.values()) {
    if (e.state === 'failed') continue;
    const i = e.ri;
    f.evaluate(i);
    const mine = e.q === q || e.q === comp;
    const current = mine && e.t === time;
    const next = mine && ahead >= 0 && e.t === ahead;
    const ours = current || next;
    const beyond = ((S.keep[i] >> e.lod) & 1) === 0;  // the thesis' unload rule
    const level = S.level[i];
    if (e.state === 'queued' || e.state === 'fetching') {
      const useful = ours && !beyond && level >= KEEP && e.lod <= f.finestUseful(i) &&
          (e.q !== q || f.passes(i, e.lod));
      if (!useful) {
        f.cancel.push(e.id);
        gpuFreed += e.estGpu;
        cpuFreed += e.estCpu;
        f.inFlight -= 1;
      }
      continue;
    }
    // decoded or gpu
    const gpu = e.state === 'gpu' ? e.gpuBytes : e.estGpu;
    const cpu = e.cpuBytes;
    if (beyond) {
      f.evict.push(e.id);
      gpuFreed += gpu;
      cpuFreed += cpu;
      continue;
    }
    if (current && (e.q === q ? S.drawn[i] === e.lod && level === VISIBLE : drawnFlags.has(e.id))) continue;
    let cls = EVICT_SUPERSEDED;
    if (!ours || level < PREFETCH || S.drawMax[i] < 0 || e.lod > S.drawMax[i])
      cls = EVICT_UNUSED;
    else if (level === PREFETCH)
      cls = EVICT_PREFETCH;
    else if (next)
      cls = e.lod === S.target[i] ? EVICT_AHEAD : EVICT_UNUSED;
    // A tile the view would request right now if it were missing is never evicted to make room
    // for another fetch (it would be fetched again at once: thrashing under a tight budget); only
    // a lowered budget frees it.
    const needed = current && level === VISIBLE && e.lod === S.target[i];
    f.candidates.push({id: e.id, cls, needed, lastUsed: e.lastUsed, gpu, cpu});
  }
  f.candidates.sort((a, b) => a.needed - b.needed || a.cls - b.cls || a.lastUsed - b.lastUsed);
  f.gpuFree = f.budgets.gpuBytes - cache.gpuCommitted() + gpuFreed;
  f.cpuFree = f.budgets.cpuBytes - cache.cpuCommitted() + cpuFreed;
  f.next = 0;  // candidates[0..next) are evicted
}

function takeCandidate(f) {
  const c = f.candidates[f.next++];
  f.evict.push(c.id);
  f.gpuFree += c.gpu;
  f.cpuFree += c.cpu;
}

// ---- enforceBudget --------------------------------------------------------------------------

export function enforceBudget(f) {
  const over = () => f.gpuFree < 0 || f.cpuFree < 0;
  if (!over()) return;
  const {cache} = f;
  while (over() && f.next < f.candidates.length) takeCandidate(f);
  if (over()) {
    for (const e of cache.entries.values()) {
      if ((e.state === 'queued' || e.state === 'fetching') && !f.cancel.includes(e.id)) {
        f.cancel.push(e.id);
        f.gpuFree += e.estGpu;
        f.cpuFree += e.estCpu;
        f.inFlight -= 1;
        if (!over()) break;
      }
    }
  }
  if (!over()) return;
  // Drop drawn tiles, finest and farthest first.
  const {S, draw} = f;
  const order = draw.map((x, k) => k).sort(
      (a, b) => draw[b].lod - draw[a].lod || S.dist[draw[b].regionIndex] - S.dist[draw[a].regionIndex]);
  const dropped = new Set();
  for (const k of order) {
    if (!over()) break;
    const x = draw[k];
    for (const id of x.flagsId >= 0 ? [x.id, x.flagsId] : [x.id]) {
      const e = cache.get(id);
      f.evict.push(id);
      f.gpuFree += e.gpuBytes;
      f.cpuFree += e.cpuBytes;
    }
    S.drawn[x.regionIndex] = NO_LOD;
    dropped.add(k);
  }
  f.draw = draw.filter((_, k) => !dropped.has(k));
}

// ---- admit ----------------------------------------------------------------------------------

export function admit(f) {
  const saved = {next: f.next, gpuFree: f.gpuFree, cpuFree: f.cpuFree, fetch: f.fetch.length, evict: f.evict.length};
  const refused = admitFrom(f);
  if (refused === 0 || f.wants.overflow === 0) return;
  // Some of the best wants did not fit and others were not kept: undo, and go through all of
  // them (a tight budget; the rest might fit, or else count as refused, not as waiting).
  Object.assign(f, {next: saved.next, gpuFree: saved.gpuFree, cpuFree: saved.cpuFree});
  f.fetch.length = saved.fetch;
  f.evict.length = saved.evict;
  f.collectAll();
  admitFrom(f);
}

/** Admits from the kept wants in priority order; returns how many the budget refused. */
function admitFrom(f) {
  const {wants: w, keys, L1, candidates} = f;
  const slots = Math.max(0, f.maxConcurrent - f.inFlight);
  let refused = 0;
  let refusedVisible = 0;
  for (const k of w.ordered()) {
    if (f.fetch.length >= slots) break;  // the rest waits for a free slot
    const id = w.ids[k];
    const lod = keys.lod(id);
    const isComp = w.ranks[k] & 1;
    const cls = Math.floor((w.ranks[k] >> 1) / L1);
    const est = isComp ? f.estC[lod] : f.estQ[lod];
    // Room from candidates this fetch may displace: the view's own wants anything not needed, the
    // next time's what is not the next time's, a prefetch only unused tiles.
    const maxCls = cls === WANT_VISIBLE ? EVICT_AHEAD : cls === WANT_AHEAD ? EVICT_SUPERSEDED : EVICT_UNUSED;
    let g = f.gpuFree;
    let c = f.cpuFree;
    let j = f.next;
    while ((g < est.gpu || c < est.cpu) && j < candidates.length && !candidates[j].needed &&
           candidates[j].cls <= maxCls) {
      g += candidates[j].gpu;
      c += candidates[j].cpu;
      j += 1;
    }
    if (g < est.gpu || c < est.cpu) {
      refused += 1;
      refusedVisible += w.vis[k];
      continue;
    }
    while (f.next < j) takeCandidate(f);
    f.gpuFree -= est.gpu;
    f.cpuFree -= est.cpu;
    f.fetch.push({id, lod, cls, distance: w.dists[k], est});
  }
  f.counts.refused = refused;
  // Visible targets wanted and not refused: started now, or waiting for a slot.
  f.counts.visibleWaiting = w.visibleTargets - refusedVisible;
  return refused;
}

// Web Worker of the analysis tools (analysis.js): fetches the value tiles (and `_flags` tiles) it
// is asked about, keeps the last ones decoded (LRU, by bytes), and answers off the main thread:
//   {type: 'sample', req, tiles, points: Float64Array(3n) world, which: Int32Array(n), rule}
//      -> {type: 'sample', req, values: Float64Array(n) (NaN where which = -1), inferred: Uint8Array(n)}
//   {type: 'march', req, tiles, origin, dir, segments: [{tile, t0, t1}] (ascending t0), step, mode,
//      iso, range, rule} -> {type: 'march', req, hit: null | {t, value, tile, inferred}}
//      iso: the first crossing of the iso value, refined by bisection; volume and barbs: the
//      first sample inside the colour range (what the flat transfer function draws)
//   {type: 'histogram', req, tiles, edges: Float64Array(bins + 1)}
//      -> {type: 'histogram', req, counts: Float64Array(bins)} over the measured own voxels
//   tiles: [{request, flagsRequest (or null), bounds: {min, max}, halo}]
//   errors: {type, req, error}
import {addToHistogram, sampleAt, texelAt, valueTile} from './sampling.js';
import {fetchStored} from './tile-fetch.js';

const CACHE_BYTES = 96 << 20;
const cache = new Map();  // key -> {tile | flags, bytes}, in use order
let cached = 0;

const keyOf = (req) => `${req.url}|${req.range ? req.range.join('-') : ''}`;

async function load(req, halo, flags) {
  const key = keyOf(req);
  const hit = cache.get(key);
  if (hit) {
    cache.delete(key);
    cache.set(key, hit);
    return hit.value;
  }
  const r = await fetchStored(req);
  if (!r.ok) throw new Error(`${req.url}: ${r.error}`);
  const value = flags ? r.stored.bytes : valueTile(r.stored, halo);
  const bytes = flags ? value.byteLength : value.values.byteLength;
  cache.set(key, {value, bytes});
  cached += bytes;
  for (const [k, v] of cache) {
    if (cached <= CACHE_BYTES) break;
    cache.delete(k);
    cached -= v.bytes;
  }
  return value;
}

/** Every tile asked for, decoded: [{t, flags, bounds}]. */
function loadAll(tiles) {
  return Promise.all(tiles.map(async (d) => ({
                                 t: await load(d.request, d.halo, false),
                                 flags: d.flagsRequest ? await load(d.flagsRequest, d.halo, true) : null,
                                 bounds: d.bounds,
                               })));
}

const local = (b, p) => [0, 1, 2].map((a) => (p[a] - b.min[a]) / (b.max[a] - b.min[a]));

async function sample(m) {
  const tiles = await loadAll(m.tiles);
  const n = m.which.length;
  const values = new Float64Array(n).fill(NaN);
  const inferred = new Uint8Array(n);
  for (let k = 0; k < n; ++k) {
    const d = tiles[m.which[k]];
    if (!d) continue;
    const p = local(d.bounds, [m.points[3 * k], m.points[3 * k + 1], m.points[3 * k + 2]]);
    values[k] = sampleAt(d.t, p, m.rule, d.flags);
    if (d.flags) inferred[k] = d.flags[texelAt(d.t, p)] & 1;
  }
  return {values, inferred};
}

async function march(m) {
  const tiles = await loadAll(m.tiles);
  const at = (s, t) => {
    const d = tiles[s.tile];
    const p = local(d.bounds, [0, 1, 2].map((a) => m.origin[a] + t * m.dir[a]));
    return sampleAt(d.t, p, m.rule, d.flags);
  };
  const hitAt = (s, t) => {
    const d = tiles[s.tile];
    const p = local(d.bounds, [0, 1, 2].map((a) => m.origin[a] + t * m.dir[a]));
    return {t, value: sampleAt(d.t, p, m.rule, d.flags), tile: s.tile, inferred: d.flags ? d.flags[texelAt(d.t, p)] & 1 : 0};
  };
  for (const s of m.segments) {
    if (m.mode === 'iso') {
      let ta = s.t0;
      let fa = at(s, ta) - m.iso;
      for (let tb = Math.min(s.t1, ta + m.step); ta < s.t1; tb = Math.min(s.t1, tb + m.step)) {
        const fb = at(s, tb) - m.iso;
        if (fa === fa && fb === fb && (fa < 0) !== (fb < 0)) {
          let lo = ta;
          let hi = tb;
          for (let k = 0; k < 24; ++k) {
            const mid = 0.5 * (lo + hi);
            if ((at(s, mid) - m.iso < 0) === (fa < 0)) lo = mid;
            else hi = mid;
          }
          return hitAt(s, 0.5 * (lo + hi));
        }
        ta = tb;
        fa = fb;
        if (tb >= s.t1) break;
      }
    } else {
      for (let t = s.t0; t <= s.t1; t += m.step) {
        const v = at(s, t);
        if (v >= m.range[0] && v <= m.range[1]) return hitAt(s, t);
      }
    }
  }
  return null;
}

async function histogram(m) {
  const tiles = await loadAll(m.tiles);
  const counts = new Float64Array(m.edges.length - 1);
  for (const d of tiles) addToHistogram(d.t, d.flags, m.edges, counts);
  return counts;
}

self.onmessage = async (ev) => {
  const m = ev.data;
  try {
    if (m.type === 'sample') {
      const r = await sample(m);
      postMessage({type: 'sample', req: m.req, ...r}, [r.values.buffer, r.inferred.buffer]);
    } else if (m.type === 'march') {
      postMessage({type: 'march', req: m.req, hit: await march(m)});
    } else if (m.type === 'histogram') {
      const counts = await histogram(m);
      postMessage({type: 'histogram', req: m.req, counts}, [counts.buffer]);
    }
  } catch (e) {
    postMessage({type: m.type, req: m.req, error: e && e.message ? e.message : String(e)});
  }
};


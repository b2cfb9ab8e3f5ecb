// The analysis tools on the main thread's side: probe, line probe and histogram over what is
// drawn now (the session's last draw list: each region at the LoD it is drawn at). The geometry
// (which region and tile a point or a ray meets) is done here; fetching, decoding and sampling
// are done by analysis-worker.js with the rule the picture uses (sampling.js). Answers are
// promises. No DOM.
import {cameraBasis} from './frustum.js';
import {rayBox} from './sampling.js';
import {normalize} from './vec3.js';

/** The sampling rule of the picture for these params (renderer.js uses the same). */
export function ruleOf(params) {
  if (params.interpolation === 'nearest') return 'nearest';
  return params.flags === true && params.flagAware !== false ? 'flag-aware' : 'linear';
}

/**
 * The world ray through CSS pixel (x, y) of a view {position, target, up, fov (vertical,
 * degrees)} of cssWidth x cssHeight pixels: {origin, dir (unit)}, or null.
 */
export function pixelRay(view, cssWidth, cssHeight, x, y) {
  const basis = cameraBasis(normalize([0, 1, 2].map((a) => view.target[a] - view.position[a])), view.up);
  if (!basis) return null;
  const tv = Math.tan((view.fov * Math.PI) / 360);
  const th = tv * (cssWidth / cssHeight);
  const sx = ((2 * (x + 0.5)) / cssWidth - 1) * th;
  const sy = (1 - (2 * (y + 0.5)) / cssHeight) * tv;
  const {forward: f, right: r, up: u} = basis;
  return {origin: [...view.position], dir: normalize([0, 1, 2].map((a) => f[a] + sx * r[a] + sy * u[a]))};
}

export class Analysis {
  /** session: the open Session; makeWorker: () => Worker (tests, other hosts). */
  constructor(session, makeWorker = null) {
    this.session = session;
    const make = makeWorker ?? (() => new Worker(new URL('./analysis-worker.js', import.meta.url), {type: 'module'}));
    this.worker = make();
    this.next = 1;
    this.waiting = new Map();
    this.worker.onmessage = (ev) => {
      const w = this.waiting.get(ev.data.req);
      if (!w) return;
      this.waiting.delete(ev.data.req);
      if (ev.data.error) w.reject(new Error(ev.data.error));
      else w.resolve(ev.data);
    };
    this.worker.onerror = (ev) => {
      for (const w of this.waiting.values()) w.reject(new Error(ev.message || 'analysis worker failed'));
      this.waiting.clear();
    };
  }

  #ask(msg) {
    const req = this.next++;
    return new Promise((resolve, reject) => {
      this.waiting.set(req, {resolve, reject});
      this.worker.postMessage({...msg, req});
    });
  }

  /** The drawn regions: [{regionIndex, lod, tile}] with the worker's tile descriptions. */
  #drawn() {
    const s = this.session;
    const draw = s.last ? s.last.draw : [];
    return draw.map((d) => {
      const flagsId = s.flagsIndex >= 0 ? s.keys.id(d.regionIndex, s.flagsIndex, d.lod, s.time) : -1;
      return {
        regionIndex: d.regionIndex,
        lod: d.lod,
        tile: {
          request: s.valueRequest(d.id),
          flagsRequest: flagsId >= 0 ? s.valueRequest(flagsId) : null,
          bounds: s.manifest.regions[d.regionIndex].bounds,
          halo: s.manifest.halo,
        },
      };
    });
  }

  /** The region index containing world point p, or -1 (grid arithmetic, then the regions' boxes). */
  #regionAt(p) {
    const R = this.session.regions;
    const G = R.grid;
    if (G) {
      const ix = [0, 1, 2].map((a) => Math.floor((p[a] - G.min[a]) / G.size[a]));
      if (ix.some((v, a) => v < 0 || v >= G.dims[a])) return -1;
      return G.slot[ix[0] + G.dims[0] * (ix[1] + G.dims[1] * ix[2])];
    }
    for (let i = 0; i < R.n; ++i) {
      if (p[0] >= R.minx[i] && p[0] <= R.maxx[i] && p[1] >= R.miny[i] && p[1] <= R.maxy[i] && p[2] >= R.minz[i] &&
          p[2] <= R.maxz[i])
        return i;
    }
    return -1;
  }

  #quantity(params) {
    return this.session.manifest.quantities.find((q) => q.name === params.quantity);
  }

  /**
   * The value where ray {origin, dir} first meets what is drawn (iso: the surface; volume and
   * barbs: the first point inside the colour range): {position, value, quantity, units, lod,
   * region, inferred}, or null off the data.
   */
  async probe(ray, params) {
    const drawn = this.#drawn();
    const segments = [];
    let step = Infinity;
    drawn.forEach((d, k) => {
      const b = d.tile.bounds;
      const hit = rayBox(ray.origin, ray.dir, b.min, b.max);
      if (!hit || hit[1] <= hit[0]) return;
      segments.push({tile: k, t0: hit[0], t1: hit[1]});
      const voxel = Math.min(...[0, 1, 2].map((a) => (b.max[a] - b.min[a]) / 2 ** d.lod));
      step = Math.min(step, voxel / 4);
    });
    if (segments.length === 0) return null;
    segments.sort((a, b) => a.t0 - b.t0);
    const used = [...new Set(segments.map((s) => s.tile))];
    const remap = new Map(used.map((k, j) => [k, j]));
    const r = await this.#ask({
      type: 'march',
      tiles: used.map((k) => drawn[k].tile),
      origin: ray.origin,
      dir: ray.dir,
      segments: segments.map((s) => ({...s, tile: remap.get(s.tile)})),
      step,
      mode: params.mode,
      iso: params.iso,
      range: params.range,
      rule: ruleOf(params),
    });
    if (!r.hit) return null;
    const d = drawn[used[r.hit.tile]];
    const q = this.#quantity(params);
    return {
      position: [0, 1, 2].map((a) => ray.origin[a] + r.hit.t * ray.dir[a]),
      value: r.hit.value,
      quantity: q.kind === 'vector' ? `|${q.name}|` : q.name,
      units: q.units ?? '',
      lod: d.lod,
      region: this.session.regions.ids[d.regionIndex],
      inferred: r.hit.inferred === 1,
    };
  }

  /** n values along the segment a -> b: {positions, values (NaN off the drawn data), lods (null there)}. */
  async sampleLine(a, b, n, params) {
    const drawn = this.#drawn();
    const byRegion = new Map(drawn.map((d, k) => [d.regionIndex, k]));
    const positions = [];
    const which = new Int32Array(n).fill(-1);
    const used = [];
    const slot = new Map();
    for (let k = 0; k < n; ++k) {
      const f = n > 1 ? k / (n - 1) : 0;
      const p = [0, 1, 2].map((c) => a[c] + (b[c] - a[c]) * f);
      positions.push(p);
      const ri = this.#regionAt(p);
      const d = ri >= 0 ? byRegion.get(ri) : undefined;
      if (d === undefined) continue;
      if (!slot.has(d)) {
        slot.set(d, used.length);
        used.push(d);
      }
      which[k] = slot.get(d);
    }
    const lods = Array.from(which, (w) => (w >= 0 ? drawn[used[w]].lod : null));
    if (used.length === 0) return {positions, values: new Array(n).fill(NaN), lods};
    const r = await this.#ask({
      type: 'sample',
      tiles: used.map((k) => drawn[k].tile),
      points: Float64Array.from(positions.flat()),
      which,
      rule: ruleOf(params),
    });
    return {positions, values: Array.from(r.values), lods};
  }

  /** Counts of the drawn regions' measured voxels in `bins` bins over the quantity's range. */
  async histogram(bins, params, range) {
    const edges = Float64Array.from({length: bins + 1}, (_, k) => range[0] + ((range[1] - range[0]) * k) / bins);
    const drawn = this.#drawn();
    if (drawn.length === 0) return {edges: Array.from(edges), counts: new Array(bins).fill(0)};
    const r = await this.#ask({type: 'histogram', tiles: drawn.map((d) => d.tile), edges});
    return {edges: Array.from(edges), counts: Array.from(r.counts)};
  }

  dispose() {
    this.worker.terminate();
    for (const w of this.waiting.values()) w.reject(new Error('dataset closed'));
    this.waiting.clear();
  }
}

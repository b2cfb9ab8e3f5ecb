// One open dataset: its regions, tile cache and decode workers, and the per-frame step that runs
// the scheduler and applies its answer (cancel, evict, fetch, upload). Knows the renderer only
// through the interface documented in app.js; no DOM.
//
// The scheduler is the one authority on what is evicted; the cache's back-off is the one retry
// layer; the texture plan of each quantity (gpu-tile.js) is fixed when the dataset opens, from
// the renderer's capabilities, so every tile's cost is known before it is requested and the
// decode worker hands over texture bytes: the main thread only uploads.
import {texturePlan, tileCost} from './gpu-tile.js';
import {Loader} from './loader.js';
import {timesOf} from './manifest.js';
import {APP_OVERVIEW, defaultPolicy, STRATEGIES, validatePolicy} from './policy.js';
import {prepareRegions} from './regions.js';
import {schedule} from './scheduler.js';
import {TileCache} from './tile-cache.js';
import {KeySpace, tileEdge} from './tile-key.js';

const UPLOAD_BYTES_PER_FRAME = 32 << 20;  // keeps a frame responsive when many tiles arrive at once
// The camera counts as still (no LoD hysteresis: each region takes its exact target, so the final
// picture of a view does not depend on the path to it) once it has not moved for this long.
export const SETTLE_MS = 250;

export class Session {
  /**
   * @param opts name, manifest (validated), source, renderer ({caps, uploadTile, releaseTile}),
   *   budgets {gpuBytes, cpuBytes}, maxConcurrent, workers, retryBaseMs, strategy, makeWorker
   *   (optional), onChange()
   */
  constructor(opts) {
    this.name = opts.name;
    this.manifest = opts.manifest;
    this.source = opts.source;
    this.renderer = opts.renderer;
    this.onChange = opts.onChange ?? (() => {});
    this.regions = prepareRegions(opts.manifest);
    this.times = timesOf(opts.manifest);
    this.keys = new KeySpace(this.regions, this.times);
    this.time = 0;    // index of the time shown
    this.ahead = -1;  // index of the time fetched next (playback), -1: none
    this.cache = new TileCache(this.keys, {retryBaseMs: opts.retryBaseMs ?? 500});
    this.budgets = {...opts.budgets};  // setBudgets() changes them
    this.maxConcurrent = opts.maxConcurrent ?? 6;
    const quantities = opts.manifest.quantities;
    this.flagsIndex = quantities.findIndex((q) => q.kind === 'flags');
    this.plans = quantities.map((q) => texturePlan(q, opts.renderer.caps ?? {}));
    this.cost = quantities.map(
        (q, k) => Array.from({length: this.keys.L1}, (_, l) => tileCost(this.plans[k], q, l, opts.manifest.halo)));
    const pol = (kind) => ({...defaultPolicy(kind, opts.manifest.max_lod), overview: APP_OVERVIEW});
    this.policies = {scalar: pol('scalar'), vector: pol('vector')};
    this.strategy = opts.strategy ?? 'sse';
    this.peakGpu = 0;
    this.peakCpu = 0;
    this.last = null;  // last scheduler output
    this.schedulerMs = 0;
    this.cameraSig = '';
    this.stillSince = 0;
    this.loader = new Loader({
      workers: opts.workers ?? 2,
      makeWorker: opts.makeWorker,
      onFetching: (id) => {
        if (this.cache.state(id) === 'queued') this.cache.start(id);
      },
      onTile: (id, tile, netBytes) => {
        const s = this.cache.state(id);
        if (s !== 'queued' && s !== 'fetching') return;
        this.cache.decoded(id, tile, netBytes);
        this.onChange();
      },
      onError: (id, error, permanent) => {
        const s = this.cache.state(id);
        if (s !== 'queued' && s !== 'fetching') return;
        this.cache.fail(id, error, {permanent, now: performance.now()});
        this.onChange();
      },
      onWorkerError: (msg) => {
        this.workerError = msg;
        this.onChange();
      },
    });
  }

  /** New budgets; the peaks reported by stats() start again with the next step. */
  setBudgets(budgets) {
    this.budgets = {...budgets};
    this.peakGpu = 0;
    this.peakCpu = 0;
  }

  /** Sets the strategy; returns null or a message. */
  setStrategy(s) {
    if (!STRATEGIES.includes(s)) return `strategy: expected one of ${STRATEGIES.map((x) => `'${x}'`).join(', ')}`;
    this.strategy = s;
    return null;
  }

  /** Shows time index t (see manifest times); returns null or a message. */
  setTime(t) {
    if (!(Number.isInteger(t) && t >= 0 && t < this.times.length)) return `time: no time index ${t}`;
    this.time = t;
    return null;
  }

  /** Fetches time index t ahead of showing it (t = -1: nothing ahead). */
  setAhead(t) {
    this.ahead = Number.isInteger(t) && t >= 0 && t < this.times.length && t !== this.time ? t : -1;
  }

  /** Sets the overview distance (ratio of the region size, 0 = off) of both kinds. */
  setOverview(ratio) {
    if (!(Number.isFinite(ratio) && ratio >= 0)) return 'overview: expected a number >= 0';
    for (const k of ['scalar', 'vector']) this.policies[k] = {...this.policies[k], overview: ratio};
    return null;
  }

  /** Replaces the thesis LoD ratios of one kind; returns null or the validation message. */
  setLods(kind, lods) {
    const next = {...this.policies[kind], lods};
    const err = validatePolicy(next, this.manifest.max_lod);
    if (err) return err;
    this.policies[kind] = next;
    return null;
  }

  /** The policy of a frame: the kind's, with the strategy and the app's screen-space settings. */
  policy(kind, params) {
    const p = {...this.policies[kind], strategy: this.strategy};
    if (params.pixelError !== undefined) p.pixelError = params.pixelError;
    if (params.barbSpacing !== undefined) p.barbSpacing = params.barbSpacing;
    return p;
  }

  /**
   * One tile's request as the source makes it, with the shape and encoding it must have; a
   * predicted quantity's tile of LoD >= 1 carries the requests of its parent and flags tiles
   * (tile-fetch.js), and the region as the worker affinity, so one worker sees a region's LoDs.
   */
  valueRequest(id) {
    return this.#keyRequest(this.keys.toKey(id));
  }

  #keyRequest(key) {
    if (this.times.length === 1) delete key.time;  // the URLs of a single time stay as they were
    const q = this.manifest.quantities.find((x) => x.name === key.quantity);
    const halo = this.manifest.halo ?? 0;
    const n = tileEdge(key.lod, halo);
    const req = {
      ...this.source.tileRequest(this.name, key),
      expected: {shape: [n, n, n, q.kind === 'flags' ? 1 : q.components], encoding: q.encoding},
      lod: key.lod,
      halo,
      affinity: key.region,
    };
    if (q.predicted && key.lod > 0) {
      req.parent = this.#keyRequest({...key, lod: key.lod - 1});
      req.flags = this.#keyRequest({...key, quantity: '_flags'});
    }
    return req;
  }

  /** What the decode worker needs for one tile: the request, its texture plan, the halo. */
  #request(id) {
    return {...this.valueRequest(id), plan: this.plans[this.keys.quantity(id)], halo: this.manifest.halo};
  }

  #settled(camera, now) {
    const c = camera;
    const sig = [...c.position, ...c.direction, ...c.up, c.fov, c.aspect, c.heightPx].join(',');
    if (sig !== this.cameraSig) {
      this.cameraSig = sig;
      this.stillSince = now;
    }
    return now - this.stillSince >= SETTLE_MS;
  }

  /**
   * One frame of loading. camera: scheduler camera (Camera.toScheduler); params: app params.
   * Returns {draw (renderer draw list), signature (changes whenever the picture's tiles do),
   * complete (nothing for this view is queued, in flight or waiting to upload, the camera is
   * still, and every wanted tile is drawn or cannot be), aheadReady (the time fetched ahead has
   * every tile the view draws)}; with draw = false (loading between frames) only complete and
   * aheadReady.
   */
  step(camera, params, now = performance.now(), {draw: wantDraw = true} = {}) {
    const qi = this.manifest.quantities.findIndex((q) => q.name === params.quantity);
    const quant = this.manifest.quantities[qi];
    const kind = params.mode === 'barbs' ? 'vector' : 'scalar';
    const component = quant.kind === 'vector' ? 3 : 0;  // iso/volume on a vector: its magnitude
    let filter = null;
    if (params.mode === 'iso' && Number.isFinite(params.iso))
      filter = {kind: 'iso', value: params.iso, component};
    else if (params.mode === 'volume' && params.range)
      filter = {kind: 'range', min: params.range[0], max: params.range[1], component};
    else if (params.mode === 'barbs' && params.barbFilter)
      filter = {kind: 'vector', ...params.barbFilter};
    const wantFlags =
        this.flagsIndex >= 0 && (params.flags === true || (params.mode === 'barbs' && !params.showInferred));
    this.cache.tick(now);
    const settled = this.#settled(camera, now);

    const t0 = performance.now();
    const out = schedule({
      regions: this.regions,
      keys: this.keys,
      cache: this.cache,
      camera,
      quantity: qi,
      companion: wantFlags ? this.flagsIndex : -1,
      policy: this.policy(kind, params),
      filter,
      budgets: this.budgets,
      maxConcurrent: this.maxConcurrent,
      cost: this.cost,
      settled,
      time: this.time,
      ahead: this.ahead,
    });
    this.schedulerMs = performance.now() - t0;
    this.last = out;

    for (const id of out.cancel) {
      this.loader.cancel(id);
      this.cache.evict(id);
    }
    for (const id of out.evict) this.#free(id);
    for (const f of out.fetch) {
      this.cache.queue(f.id, f.est, now);
      this.loader.fetch(f.id, this.#request(f.id));
    }
    this.#upload(now);
    this.peakGpu = Math.max(this.peakGpu, this.cache.gpuCommitted());
    this.peakCpu = Math.max(this.peakCpu, this.cache.cpuCommitted());

    const idle = this.cache.inFlight === 0 && this.cache.waitingUpload === 0;
    const complete = out.complete && idle && settled;
    // The next time can be shown without a missing tile.
    const aheadReady = this.ahead >= 0 && out.counts.aheadMissing === 0 && out.complete;
    if (!wantDraw) return {complete, aheadReady};
    const regions = this.manifest.regions;
    const draw = [];
    let signature = '';
    for (const d of out.draw) {
      const e = this.cache.get(d.id);
      this.cache.touch(d.id, now);
      const flags = d.flagsId >= 0 ? this.cache.get(d.flagsId) : null;
      if (flags) this.cache.touch(d.flagsId, now);
      draw.push({tile: e.texture, flags: flags ? flags.texture : null, bounds: regions[d.regionIndex].bounds});
      signature += `${e.texture.uid}:${flags ? flags.texture.uid : 0},`;
    }
    return {draw, signature, complete, aheadReady};
  }

  #free(id) {
    const e = this.cache.evict(id);
    if (e && e.texture) this.renderer.releaseTile(e.texture);
  }

  // Uploads decoded tiles in the order they arrived, within a
  // per-frame byte cap. Their texture sizes were reserved exactly when they were admitted.
  #upload(now) {
    let bytes = 0;
    for (const e of this.cache.decodedEntries()) {
      if (bytes >= UPLOAD_BYTES_PER_FRAME) break;
      let texture;
      try {
        texture = this.renderer.uploadTile(e.tile);
      } catch (err) {
        // The renderer refused the tile (bad shape, out of GPU memory): never retry it blindly.
        this.cache.fail(e.id, `upload: ${err.message}`, {permanent: true, now});
        continue;
      }
      bytes += texture.bytes;
      this.cache.uploaded(e.id, texture, now);
    }
  }

  /** Tiles that failed, for the UI's "missing" list. */
  missing(now = performance.now()) {
    return this.cache.failedEntries().map((e) => ({
                                            key: this.keys.toKey(e.id),
                                            error: e.error,
                                            permanent: e.permanent,
                                            retryInMs: e.permanent ? null : Math.max(0, Math.round(e.retryAt - now)),
                                          }));
  }

  stats() {
    const c = this.cache;
    const {byState, byLod} = c.summary();
    const counts = this.last ? this.last.counts : {};
    const drawnByLod = new Array(this.keys.L1).fill(0);
    if (this.last)
      for (const d of this.last.draw) drawnByLod[d.lod] += 1;
    return {
      dataset: this.name,
      strategy: this.strategy,
      time: this.times[this.time],
      aheadMissing: counts.aheadMissing ?? 0,
      tiles: {byState, byLod},
      drawn: this.last ? this.last.draw.length : 0,
      drawnByLod,
      requests: c.counters.requests,
      cancelled: c.counters.cancelled,
      failed: c.counters.failed,
      retries: c.counters.retries,
      evicted: c.counters.evicted,
      uploaded: c.counters.uploaded,
      bytesFetched: c.counters.bytesFetched,
      inFlight: c.inFlight,
      gpuBytes: c.gpuBytes,
      gpuCommitted: c.gpuCommitted(),
      gpuBudget: this.budgets.gpuBytes,
      peakGpuBytes: this.peakGpu,  // since the budgets were last set
      cpuBytes: c.cpuBytes,
      cpuCommitted: c.cpuCommitted(),
      cpuBudget: this.budgets.cpuBytes,
      peakCpuBytes: this.peakCpu,
      visibleRegions: counts.visibleRegions ?? 0,
      pixelThreshold: counts.threshold ?? 0,
      budgetLimited: counts.budgetLimited ?? false,
      refused: counts.refused ?? 0,
      culledFrustum: counts.culledFrustum ?? 0,
      culledRange: counts.culledRange ?? 0,
      schedulerMs: this.schedulerMs,
      missing: this.missing(),
      workerError: this.workerError ?? null,
    };
  }

  /** Frees every texture and stops the workers (switching datasets). */
  dispose() {
    this.loader.dispose();
    for (const e of [...this.cache.entries.values()]) this.#free(e.id);
  }
}

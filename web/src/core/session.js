// One open dataset: its regions, tile cache and decode workers, and the per-frame step that runs
// the scheduler and applies its answer (cancel, evict, fetch, upload). Knows the renderer only
// through the interface documented in app.js; no DOM.
import {Loader} from './loader.js';
import {APP_OVERVIEW, defaultPolicy, validatePolicy} from './policy.js';
import {prepareRegions} from './regions.js';
import {schedule} from './scheduler.js';
import {TileCache} from './tile-cache.js';
import {KeySpace, tileEdge} from './tile-key.js';

const UPLOAD_BYTES_PER_FRAME = 32 << 20;  // keeps a frame responsive when many tiles arrive at once

export class Session {
  /**
   * @param opts name, manifest (validated), source, renderer, budgets {gpuBytes, cpuBytes},
   *   maxConcurrent, workers, retries, backoffMs, retryBaseMs, makeWorker (optional), onChange()
   */
  constructor(opts) {
    this.name = opts.name;
    this.manifest = opts.manifest;
    this.source = opts.source;
    this.renderer = opts.renderer;
    this.onChange = opts.onChange ?? (() => {});
    this.regions = prepareRegions(opts.manifest);
    this.keys = new KeySpace(this.regions);
    this.cache = new TileCache(this.keys, {retryBaseMs: opts.retryBaseMs ?? 3000});
    this.budgets = {...opts.budgets};
    this.maxConcurrent = opts.maxConcurrent ?? 6;
    this.flagsIndex = opts.manifest.quantities.findIndex((q) => q.kind === 'flags');
    const pol = (kind) => ({...defaultPolicy(kind, opts.manifest.max_lod), overview: APP_OVERVIEW});
    this.policies = {full: {scalar: pol('scalar'), vector: pol('vector')}};
    this.strategy = 'full';
    this.gpuFactor = opts.manifest.quantities.map(() => 1);  // texture bytes per decoded byte, learned
    this.retries = 0;
    this.peakGpu = 0;
    this.peakCpu = 0;
    this.last = null;  // last scheduler output
    this.schedulerMs = 0;
    this.loader = new Loader({
      workers: opts.workers ?? 2,
      retries: opts.retries,
      backoffMs: opts.backoffMs,
      makeWorker: opts.makeWorker,
      onFetching: (id, attempt) => {
        if (this.cache.state(id) === 'queued' || this.cache.state(id) === 'fetching') {
          this.cache.start(id, attempt);
          if (attempt > 1) this.retries += 1;
        }
      },
      onTile: (id, tile, netBytes) => {
        const s = this.cache.state(id);
        if (s !== 'queued' && s !== 'fetching') return;
        this.cache.decoded(id, {...tile, halo: this.manifest.halo}, netBytes);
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

  policy(kind) {
    return {...this.policies.full[kind], strategy: this.strategy};
  }

  /** Sets the overview distance (ratio of the region size, 0 = off) of both kinds. */
  setOverview(ratio) {
    if (!(Number.isFinite(ratio) && ratio >= 0)) return 'overview: expected a number >= 0';
    for (const k of ['scalar', 'vector']) this.policies.full[k] = {...this.policies.full[k], overview: ratio};
    return null;
  }

  /** Replaces the LoD ratios of one kind; returns null or the validation message. */
  setLods(kind, lods) {
    const next = {...this.policies.full[kind], lods};
    const err = validatePolicy({...next, strategy: this.strategy}, this.manifest.max_lod);
    if (err) return err;
    this.policies.full[kind] = next;
    return null;
  }

  /** What the worker needs for one tile: the source's request plus the expected shape. */
  #request(id) {
    const key = this.keys.toKey(id);
    const q = this.manifest.quantities[this.keys.quantity(id)];
    const n = tileEdge(key.lod, this.manifest.halo);
    return {
      ...this.source.tileRequest(this.name, key),
      expected: {shape: [n, n, n, q.kind === 'flags' ? 1 : q.components], encoding: q.encoding},
    };
  }

  /**
   * One frame of loading. view: scheduler camera; params: app params (mode, quantity, iso, ...).
   * Returns {draw (renderer drawList), complete, changed (GPU set changed)}.
   */
  step(camera, params, now = performance.now()) {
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

    const t0 = performance.now();
    const out = schedule({
      regions: this.regions,
      keys: this.keys,
      cache: this.cache,
      camera,
      quantity: qi,
      companion: wantFlags ? this.flagsIndex : -1,
      policy: this.policy(kind),
      filter,
      budgets: this.budgets,
      maxConcurrent: this.maxConcurrent,
      gpuFactor: this.gpuFactor,
    });
    this.schedulerMs = performance.now() - t0;
    this.last = out;

    let changed = false;
    for (const id of out.cancel) {
      this.loader.cancel(id);
      this.cache.evict(id);
    }
    for (const id of out.evict) changed = this.#free(id) || changed;
    for (const f of out.fetch) {
      this.cache.queue(f.id, f.est, now);
      this.loader.fetch(f.id, this.#request(f.id));
    }
    changed = this.#upload(out, qi, now) || changed;
    for (const d of out.draw) this.cache.touch(this.keys.id(d.regionIndex, qi, d.lod), now);
    this.peakGpu = Math.max(this.peakGpu, this.cache.gpuCommitted());
    this.peakCpu = Math.max(this.peakCpu, this.cache.cpuCommitted());

    const regions = this.manifest.regions;
    const draw =
        out.draw.filter((d) => this.cache.state(this.keys.id(d.regionIndex, qi, d.lod)) === 'gpu')
            .map((d) => ({region: d.region, lod: d.lod, quantity: quant.name, bounds: regions[d.regionIndex].bounds}));
    return {draw, complete: out.complete && !this.#decodedWaiting(), changed};
  }

  #free(id) {
    const e = this.cache.get(id);
    if (!e) return false;
    if (e.state === 'gpu') this.renderer.releaseTile(this.keys.toKey(id));
    this.cache.evict(id);
    return e.state === 'gpu';
  }

  #decodedWaiting() {
    for (const e of this.cache.entries.values())
      if (e.state === 'decoded') return true;
    return false;
  }

  // Uploads decoded tiles (within a per-frame byte cap). The admission reserved an estimate of the
  // texture size; the renderer returns the real one. The per-quantity factor learned here makes
  // later estimates exact; if a texture came out larger than reserved and the budget is passed,
  // tiles not drawn are released (least recently used first), then the new tile itself.
  #upload(out, qi, now) {
    let bytes = 0;
    let changed = false;
    const drawn = new Set();
    for (const d of out.draw) {
      drawn.add(this.keys.id(d.regionIndex, qi, d.lod));
      if (d.flags) drawn.add(this.keys.id(d.regionIndex, this.flagsIndex, d.lod));
    }
    for (const e of [...this.cache.entries.values()]) {
      if (e.state !== 'decoded') continue;
      if (bytes >= UPLOAD_BYTES_PER_FRAME) break;
      const key = this.keys.toKey(e.id);
      const decodedBytes = e.cpuBytes;
      let gpu;
      try {
        gpu = this.renderer.uploadTile(key, e.tile);
      } catch (err) {
        // The renderer refused the tile (bad shape, out of GPU memory): never retry it blindly.
        this.cache.fail(e.id, `upload: ${err.message}`, {permanent: true, now});
        continue;
      }
      bytes += decodedBytes;
      this.gpuFactor[e.q] = decodedBytes > 0 ? gpu / decodedBytes : this.gpuFactor[e.q];
      this.cache.uploaded(e.id, gpu, now);
      changed = true;
      if (this.cache.gpuCommitted() > this.budgets.gpuBytes) this.#shed(e.id, drawn);
    }
    return changed;
  }

  #shed(justUploaded, drawn) {
    const victims = [...this.cache.entries.values()]
                        .filter((e) => e.state === 'gpu' && e.id !== justUploaded && !drawn.has(e.id))
                        .sort((a, b) => a.lastUsed - b.lastUsed);
    for (const v of victims) {
      if (this.cache.gpuCommitted() <= this.budgets.gpuBytes) return;
      this.#free(v.id);
    }
    if (this.cache.gpuCommitted() > this.budgets.gpuBytes) this.#free(justUploaded);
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
      tiles: {byState, byLod},
      drawn: this.last ? this.last.draw.length : 0,
      drawnByLod,
      requests: c.counters.requests,
      cancelled: c.counters.cancelled,
      failed: c.counters.failed,
      retries: this.retries,
      evicted: c.counters.evicted,
      uploaded: c.counters.uploaded,
      bytesFetched: c.counters.bytesFetched,
      inFlight: c.inFlight,
      gpuBytes: c.gpuBytes,
      gpuCommitted: c.gpuCommitted(),
      gpuBudget: this.budgets.gpuBytes,
      peakGpuBytes: this.peakGpu,
      cpuBytes: c.cpuBytes,
      cpuCommitted: c.cpuCommitted(),
      cpuBudget: this.budgets.cpuBytes,
      peakCpuBytes: this.peakCpu,
      visibleRegions: counts.visibleRegions ?? 0,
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

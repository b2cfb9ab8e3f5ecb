// Main-thread side of the decode workers: a small pool, one request number per fetch (a tile
// re-requested after a cancellation gets a new number, so late messages of the old request are
// recognised and dropped), cancellation forwarded to the worker that owns the request.

export class Loader {
  /**
   * @param opts workers: pool size;
   *   onFetching(tileId), onTile(tileId, tile, netBytes, ms), onError(tileId, error, permanent)
   *   makeWorker: () => Worker (tests/other hosts); default: a module worker of decode-worker.js
   */
  constructor(opts) {
    this.opts = opts;
    const make =
        opts.makeWorker ?? (() => new Worker(new URL('./decode-worker.js', import.meta.url), {type: 'module'}));
    this.workers = [];
    this.nextReq = 1;
    this.byReq = new Map();   // req -> {tileId, worker}
    this.byTile = new Map();  // tileId -> req
    for (let k = 0; k < Math.max(1, opts.workers ?? 2); ++k) {
      const w = make();
      w.busy = 0;
      w.onmessage = (ev) => this.#message(w, ev.data);
      w.onerror = (ev) => this.#workerFailed(w, ev);
      this.workers.push(w);
    }
  }

  /**
   * Posts a fetch for tileId; request = source.tileRequest(...) plus expected {shape, encoding},
   * the texture plan and the halo (decode-worker.js).
   */
  fetch(tileId, request) {
    // A request with an affinity (its region) always goes to the same worker, whose recent
    // tiles then hold the ancestors a predicted tile is rebuilt from (tile-fetch.js).
    const w = Number.isInteger(request.affinity) ? this.workers[request.affinity % this.workers.length] :
                                                   this.workers.reduce((a, b) => (b.busy < a.busy ? b : a));
    const req = this.nextReq++;
    this.byReq.set(req, {tileId, worker: w});
    this.byTile.set(tileId, req);
    w.busy += 1;
    w.postMessage({type: 'fetch', req, ...request});
    return req;
  }

  cancel(tileId) {
    const req = this.byTile.get(tileId);
    if (req === undefined) return false;
    const r = this.byReq.get(req);
    this.#done(req);
    r.worker.postMessage({type: 'cancel', req});
    return true;
  }

  #done(req) {
    const r = this.byReq.get(req);
    if (!r) return null;
    this.byReq.delete(req);
    if (this.byTile.get(r.tileId) === req) this.byTile.delete(r.tileId);
    r.worker.busy -= 1;
    return r;
  }

  #message(w, m) {
    const r = this.byReq.get(m.req);
    if (!r) return;  // cancelled or superseded
    if (m.type === 'fetching') {
      this.opts.onFetching?.(r.tileId);
    } else if (m.type === 'tile') {
      this.#done(m.req);
      this.opts.onTile(r.tileId, m.tile, m.netBytes, m.ms);
    } else if (m.type === 'error') {
      this.#done(m.req);
      this.opts.onError(r.tileId, m.error, m.permanent);
    }
  }

  // A worker that failed to load (bad module path, syntax error) fails every request it holds.
  #workerFailed(w, ev) {
    const msg = ev && ev.message ? ev.message : 'decode worker failed to start';
    for (const [req, r] of [...this.byReq]) {
      if (r.worker !== w) continue;
      this.#done(req);
      this.opts.onError(r.tileId, msg, true);
    }
    this.opts.onWorkerError?.(msg);
  }

  dispose() {
    for (const w of this.workers) w.terminate();
    this.workers = [];
    this.byReq.clear();
    this.byTile.clear();
  }
}

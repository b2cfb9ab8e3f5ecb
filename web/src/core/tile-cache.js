// The client's tile cache: every tile the client knows about, its state, its bytes, its last use.
//
// State machine (one entry per tile id; "evicted" means the entry is removed):
//
//   (none) --queue--> queued --start--> fetching --decoded--> decoded --uploaded--> gpu
//                       |                  |                     |                   |
//                       +--cancel/evict----+-------evict---------+-------evict-------+--> evicted
//                       |                  |                     |
//                       +------fail--------+--------fail---------+--> failed
//   failed --(back-off passed: tick)--> evicted   (a permanent failure stays until the dataset
//                                                  is closed)
//
//  queued    the scheduler admitted it (its bytes are reserved in both budgets) and it was posted
//            to a decode worker, which has not started the request yet
//  fetching  the worker's HTTP request (with its retries) is running
//  decoded   the worker returned the decoded array; it sits in CPU memory until uploaded
//  gpu       uploaded to a texture; the CPU copy is dropped
//  failed    the worker gave up; retried after a back-off (doubling, capped), or never when the
//            failure is permanent (404, bad data); the UI lists these as missing
//
// Budgets: gpuBytes counts textures (actual sizes from the renderer) plus the reservations of
// tiles on their way (estimates); cpuBytes counts decoded arrays plus reservations of requests in
// flight. The scheduler only admits a fetch when both fit, so neither sum passes its budget.
// Illegal transitions throw: they are programming errors, not bad input.

export const STATES = Object.freeze(['queued', 'fetching', 'decoded', 'gpu', 'failed']);
const PENDING = new Set(['queued', 'fetching', 'decoded']);

export class TileCache {
  /**
   * @param keys  a KeySpace (tile-key.js)
   * @param opts  retryBaseMs (first back-off after a failure), retryMaxMs (cap)
   */
  constructor(keys, {retryBaseMs = 2000, retryMaxMs = 60000} = {}) {
    this.keys = keys;
    this.retryBaseMs = retryBaseMs;
    this.retryMaxMs = retryMaxMs;
    this.entries = new Map();
    const n = keys.prepared.n;
    // Per quantity and region: bit `lod` set when that tile is on the GPU / on its way / failed.
    this.resident = Array.from({length: keys.Q}, () => new Uint16Array(n));
    this.pending = Array.from({length: keys.Q}, () => new Uint16Array(n));
    this.blocked = Array.from({length: keys.Q}, () => new Uint16Array(n));
    this.failures = new Map();  // id -> consecutive failures (back-off escalation)
    this.gpuBytes = 0;
    this.gpuReserved = 0;
    this.cpuBytes = 0;
    this.cpuReserved = 0;
    this.inFlight = 0;  // queued + fetching
    this.counters = {requests: 0, cancelled: 0, evicted: 0, failed: 0, uploaded: 0, bytesFetched: 0};
  }

  get(id) {
    return this.entries.get(id);
  }

  state(id) {
    const e = this.entries.get(id);
    return e ? e.state : 'evicted';
  }

  #bits(e, which, on) {
    const arr = this[which][e.q];
    const bit = 1 << e.lod;
    arr[e.ri] = on ? arr[e.ri] | bit : arr[e.ri] & ~bit;
  }

  #expect(id, allowed, action) {
    const e = this.entries.get(id);
    const s = e ? e.state : 'evicted';
    if (!allowed.includes(s)) throw new Error(`tile ${this.keys.label(id)}: cannot ${action} in state ${s}`);
    return e;
  }

  /** (none) -> queued. est = {cpu, gpu} bytes the decoded tile and its texture will take. */
  queue(id, est, now = 0) {
    this.#expect(id, ['evicted'], 'queue');
    const e = {
      id,
      ri: this.keys.regionIndex(id),
      q: this.keys.quantity(id),
      lod: this.keys.lod(id),
      state: 'queued',
      estCpu: est.cpu,
      estGpu: est.gpu,
      cpuBytes: 0,
      gpuBytes: 0,
      lastUsed: now,
      tile: null,
      attempt: 0,
      error: null,
      retryAt: 0,
      permanent: false,
    };
    this.entries.set(id, e);
    this.cpuReserved += e.estCpu;
    this.gpuReserved += e.estGpu;
    this.inFlight += 1;
    this.counters.requests += 1;
    this.#bits(e, 'pending', true);
    return e;
  }

  /** queued -> fetching (the worker reports its request started; attempt counts retries). */
  start(id, attempt = 1) {
    const e = this.#expect(id, ['queued', 'fetching'], 'start');
    e.state = 'fetching';
    e.attempt = attempt;
  }

  /** queued|fetching -> decoded. tile = {data, shape, halo, min, max}; netBytes = bytes received. */
  decoded(id, tile, netBytes = 0) {
    const e = this.#expect(id, ['queued', 'fetching'], 'accept a decoded tile');
    e.state = 'decoded';
    e.tile = tile;
    e.cpuBytes = tile.data.byteLength;
    this.cpuReserved -= e.estCpu;
    this.cpuBytes += e.cpuBytes;
    this.inFlight -= 1;
    this.counters.bytesFetched += netBytes;
    this.failures.delete(id);
  }

  /** decoded -> gpu. gpuBytes = what the renderer says the texture takes. Returns the entry. */
  uploaded(id, gpuBytes, now = 0) {
    const e = this.#expect(id, ['decoded'], 'mark uploaded');
    e.state = 'gpu';
    this.cpuBytes -= e.cpuBytes;
    e.cpuBytes = 0;
    e.tile = null;
    this.gpuReserved -= e.estGpu;
    e.gpuBytes = gpuBytes;
    this.gpuBytes += gpuBytes;
    e.lastUsed = now;
    this.counters.uploaded += 1;
    this.#bits(e, 'pending', false);
    this.#bits(e, 'resident', true);
    return e;
  }

  /**
   * queued|fetching|decoded -> failed (decoded: the renderer refused the upload). Permanent
   * failures are never retried.
   */
  fail(id, error, {permanent = false, now = 0} = {}) {
    const e = this.#expect(id, ['queued', 'fetching', 'decoded'], 'fail');
    this.#release(e);
    const n = (this.failures.get(id) || 0) + 1;
    this.failures.set(id, n);
    e.state = 'failed';
    e.error = error;
    e.permanent = permanent;
    e.retryAt = permanent ? Infinity : now + Math.min(this.retryMaxMs, this.retryBaseMs * 2 ** (n - 1));
    this.counters.failed += 1;
    this.#bits(e, 'blocked', true);
  }

  /**
   * Any state -> evicted (entry removed). Returns what was freed and whether it was a
   * cancellation (queued/fetching), so the caller knows to abort the request or free the texture.
   */
  evict(id) {
    const e = this.entries.get(id);
    if (!e) return null;
    const was = e.state;
    this.#release(e);
    if (was === 'failed') this.#bits(e, 'blocked', false);
    this.entries.delete(id);
    if (was === 'queued' || was === 'fetching')
      this.counters.cancelled += 1;
    else if (was === 'decoded' || was === 'gpu')
      this.counters.evicted += 1;
    return {state: was, gpuBytes: e.gpuBytes, cpuBytes: e.cpuBytes};
  }

  #release(e) {
    switch (e.state) {
      case 'queued':
      case 'fetching':
        this.cpuReserved -= e.estCpu;
        this.gpuReserved -= e.estGpu;
        this.inFlight -= 1;
        this.#bits(e, 'pending', false);
        break;
      case 'decoded':
        this.cpuBytes -= e.cpuBytes;
        this.gpuReserved -= e.estGpu;
        this.#bits(e, 'pending', false);
        break;
      case 'gpu':
        this.gpuBytes -= e.gpuBytes;
        this.#bits(e, 'resident', false);
        break;
      default:
        break;
    }
    e.cpuBytes = 0;
    e.tile = null;
  }

  /** failed tiles whose back-off has passed become requestable again. */
  tick(now) {
    for (const e of this.entries.values()) {
      if (e.state === 'failed' && e.retryAt <= now) {
        this.#bits(e, 'blocked', false);
        this.entries.delete(e.id);
      }
    }
  }

  touch(id, now) {
    const e = this.entries.get(id);
    if (e) e.lastUsed = now;
  }

  isPending(e) {
    return PENDING.has(e.state);
  }

  /** GPU bytes in use or promised (what admission compares with the GPU budget). */
  gpuCommitted() {
    return this.gpuBytes + this.gpuReserved;
  }

  cpuCommitted() {
    return this.cpuBytes + this.cpuReserved;
  }

  /** Counts by state and by state per LoD, for stats(). */
  summary() {
    const byState = Object.fromEntries(STATES.map((s) => [s, 0]));
    const byLod = Array.from({length: this.keys.L1}, () => Object.fromEntries(STATES.map((s) => [s, 0])));
    for (const e of this.entries.values()) {
      byState[e.state] += 1;
      byLod[e.lod][e.state] += 1;
    }
    return {byState, byLod};
  }

  /** Failed tiles, for the "missing" list in the UI. */
  failedEntries() {
    return [...this.entries.values()].filter((e) => e.state === 'failed');
  }
}

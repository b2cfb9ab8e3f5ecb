// The client's tile cache: the one record of every tile the client knows about, keyed by its
// numeric id (tile-key.js): its state, its bytes, its last use, and while it is resident the
// renderer's texture.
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
//  fetching  the worker's HTTP request is running
//  decoded   the worker returned the tile's texture bytes (gpu-tile.js); they sit in CPU memory
//            until uploaded
//  gpu       uploaded: `texture` is the renderer's handle; only what the tile keeps on the CPU
//            (vector components, flags bytes) stays in CPU memory
//  failed    the request failed; the scheduler asks again once the back-off has passed (doubling
//            from retryBaseMs, capped), never when the failure is permanent (404, bad data); the
//            UI lists these as missing. This is the client's only retry layer.
//
// Budgets: gpuBytes counts textures plus the reservations of tiles on their way; cpuBytes counts
// decoded tiles and what resident tiles keep, plus the reservations of requests in flight. All
// sizes are known before a fetch (gpu-tile.js tileCost), so a reservation is exact. The scheduler
// only admits a fetch when both fit, so neither sum passes its budget.
// Illegal transitions throw: they are programming errors, not bad input.

export const STATES = Object.freeze(['queued', 'fetching', 'decoded', 'gpu', 'failed']);

/** Bytes a decoded tile holds: its texels and what it keeps (once if they are the same array). */
function heldBytes(tile) {
  if (!tile || !tile.texels) return 0;
  const cpu = tile.cpu && tile.cpu.buffer !== tile.texels.buffer ? tile.cpu.byteLength : 0;
  return tile.texels.byteLength + cpu;
}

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
    this.decodedIds = new Set();  // entries in state decoded, in the order they arrived
    this.failedIds = new Set();   // entries in state failed
    // Per slot (time and quantity, tile-key.js) and region: bit `lod` set when that tile is on the
    // GPU / on its way / failed. A slot's masks are made when first used (ensureSlot).
    this.resident = [];
    this.pending = [];
    this.blocked = [];
    this.failures = new Map();  // id -> consecutive failures (back-off escalation)
    this.gpuBytes = 0;
    this.gpuReserved = 0;
    this.cpuBytes = 0;
    this.cpuReserved = 0;
    this.inFlight = 0;  // queued + fetching
    this.waitingUpload = 0;  // decoded
    // retries: requests of a tile whose last request failed
    this.counters = {requests: 0, retries: 0, cancelled: 0, evicted: 0, failed: 0, uploaded: 0, bytesFetched: 0};
  }

  get(id) {
    return this.entries.get(id);
  }

  /** Makes the LoD masks of a slot (what the scheduler reads) if they are not there yet. */
  ensureSlot(slot) {
    if (this.resident[slot]) return;
    const n = this.keys.prepared.n;
    this.resident[slot] = new Uint16Array(n);
    this.pending[slot] = new Uint16Array(n);
    this.blocked[slot] = new Uint16Array(n);
  }

  state(id) {
    const e = this.entries.get(id);
    return e ? e.state : 'evicted';
  }

  #bits(e, which, on) {
    const arr = this[which][e.slot];
    const bit = 1 << e.lod;
    arr[e.ri] = on ? arr[e.ri] | bit : arr[e.ri] & ~bit;
  }

  #expect(id, allowed, action) {
    const e = this.entries.get(id);
    const s = e ? e.state : 'evicted';
    if (!allowed.includes(s)) throw new Error(`tile ${this.keys.label(id)}: cannot ${action} in state ${s}`);
    return e;
  }

  /**
   * (none) -> queued. est = tileCost(): {gpu, cpu, kept} bytes of its texture, of the decoded tile
   * and of what it keeps on the CPU once uploaded.
   */
  queue(id, est, now = 0) {
    this.#expect(id, ['evicted'], 'queue');
    this.ensureSlot(this.keys.slot(id));
    const e = {
      id,
      ri: this.keys.regionIndex(id),
      q: this.keys.quantity(id),
      lod: this.keys.lod(id),
      t: this.keys.time(id),
      slot: this.keys.slot(id),
      state: 'queued',
      estCpu: est.cpu,
      estGpu: est.gpu,
      estKept: est.kept ?? 0,
      cpuBytes: 0,
      gpuBytes: 0,
      lastUsed: now,
      tile: null,
      texture: null,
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
    if (this.failures.has(id)) this.counters.retries += 1;
    this.#bits(e, 'pending', true);
    return e;
  }

  /** queued -> fetching (the worker reports its request started; attempt counts retries). */
  start(id, attempt = 1) {
    const e = this.#expect(id, ['queued', 'fetching'], 'start');
    e.state = 'fetching';
    e.attempt = attempt;
  }

  /**
   * queued|fetching -> decoded. tile: toGpuTile()'s {texels, cpu, ...}; netBytes = bytes received.
   */
  decoded(id, tile, netBytes = 0) {
    const e = this.#expect(id, ['queued', 'fetching'], 'accept a decoded tile');
    e.state = 'decoded';
    e.tile = tile;
    e.cpuBytes = heldBytes(tile);
    this.cpuReserved -= e.estCpu;
    this.cpuBytes += e.cpuBytes;
    this.inFlight -= 1;
    this.waitingUpload += 1;
    this.decodedIds.add(id);
    this.counters.bytesFetched += netBytes;
    this.failures.delete(id);
  }

  /**
   * decoded -> gpu. texture: the renderer's handle, {bytes, ...}; what the tile keeps on the CPU
   * (its estKept) stays counted. Returns the entry.
   */
  uploaded(id, texture, now = 0) {
    const e = this.#expect(id, ['decoded'], 'mark uploaded');
    e.state = 'gpu';
    this.cpuBytes -= e.cpuBytes;
    e.cpuBytes = e.estKept;
    this.cpuBytes += e.cpuBytes;
    e.tile = null;
    e.texture = texture;
    this.waitingUpload -= 1;
    this.decodedIds.delete(id);
    this.gpuReserved -= e.estGpu;
    e.gpuBytes = texture.bytes;
    this.gpuBytes += e.gpuBytes;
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
    this.failedIds.add(id);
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
    const freedCpu = e.cpuBytes;
    const texture = e.texture;
    this.#release(e);
    if (was === 'failed') {
      this.#bits(e, 'blocked', false);
      this.failedIds.delete(id);
    }
    this.entries.delete(id);
    if (was === 'queued' || was === 'fetching')
      this.counters.cancelled += 1;
    else if (was === 'decoded' || was === 'gpu')
      this.counters.evicted += 1;
    return {state: was, gpuBytes: e.gpuBytes, cpuBytes: freedCpu, texture};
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
        this.waitingUpload -= 1;
        this.decodedIds.delete(e.id);
        this.#bits(e, 'pending', false);
        break;
      case 'gpu':
        this.gpuBytes -= e.gpuBytes;
        this.cpuBytes -= e.cpuBytes;
        this.#bits(e, 'resident', false);
        break;
      default:
        break;
    }
    e.cpuBytes = 0;
    e.tile = null;
    e.texture = null;
  }

  /** failed tiles whose back-off has passed become requestable again. */
  tick(now) {
    for (const id of this.failedIds) {
      const e = this.entries.get(id);
      if (e.retryAt <= now) {
        this.#bits(e, 'blocked', false);
        this.entries.delete(id);
        this.failedIds.delete(id);
      }
    }
  }

  touch(id, now) {
    const e = this.entries.get(id);
    if (e) e.lastUsed = now;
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
    return [...this.failedIds].map((id) => this.entries.get(id));
  }

  /** Decoded tiles waiting for their upload, in the order they arrived. */
  decodedEntries() {
    return [...this.decodedIds].map((id) => this.entries.get(id));
  }
}

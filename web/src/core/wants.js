// The tiles a frame would like to fetch, best first: by rank (fetch class, then LoD, then the
// quantity before its companion), then by distance. A view of 100k regions wants tens of
// thousands of tiles while only a few requests can start, so the list keeps only the best
// `capacity` of them in a binary heap (O(n log capacity), no sort of everything, no garbage) and
// counts the rest; with capacity Infinity it keeps all.

export class WantList {
  constructor() {
    this.cap = 0;
    this.ids = new Float64Array(64);  // tile ids can pass 2^31 (tile-key.js)
    this.ranks = new Int32Array(64);
    this.dists = new Float64Array(64);
    this.vis = new Uint8Array(64);
    this.reset(64);
  }

  /** Empties the list; it will keep the best `capacity` wants (Infinity: all). */
  reset(capacity) {
    this.cap = capacity;
    this.size = 0;
    this.total = 0;           // wants added
    this.visibleTargets = 0;  // of which are what a visible region needs to be complete
    this.overflow = 0;        // wants not kept
  }

  #grow() {
    const n = this.ids.length * 2;
    const grow = (a) => {
      const b = new a.constructor(n);
      b.set(a);
      return b;
    };
    this.ids = grow(this.ids);
    this.ranks = grow(this.ranks);
    this.dists = grow(this.dists);
    this.vis = grow(this.vis);
  }

  // a is worse than b: the heap keeps the worst kept want on top.
  #worse(a, b) {
    return this.ranks[a] > this.ranks[b] || (this.ranks[a] === this.ranks[b] && this.dists[a] > this.dists[b]);
  }

  #swap(a, b) {
    for (const arr of [this.ids, this.ranks, this.dists, this.vis]) {
      const t = arr[a];
      arr[a] = arr[b];
      arr[b] = t;
    }
  }

  #up(k) {
    while (k > 0) {
      const p = (k - 1) >> 1;
      if (!this.#worse(k, p)) return;
      this.#swap(k, p);
      k = p;
    }
  }

  #down(k) {
    for (;;) {
      const l = 2 * k + 1;
      if (l >= this.size) return;
      const r = l + 1;
      const w = r < this.size && this.#worse(r, l) ? r : l;
      if (!this.#worse(w, k)) return;
      this.#swap(w, k);
      k = w;
    }
  }

  /** rank: a small integer (lower first); visTarget: 1 when a visible region needs it. */
  add(id, rank, dist, visTarget) {
    this.total += 1;
    this.visibleTargets += visTarget;
    if (this.size < this.cap) {
      if (this.size === this.ids.length) this.#grow();
      const k = this.size++;
      this.ids[k] = id;
      this.ranks[k] = rank;
      this.dists[k] = dist;
      this.vis[k] = visTarget;
      if (this.cap !== Infinity) this.#up(k);
      return;
    }
    this.overflow += 1;
    if (this.size === 0) return;
    // Better than the worst kept one: it takes its place.
    const top = 0;
    if (this.ranks[top] < rank || (this.ranks[top] === rank && this.dists[top] <= dist)) return;
    this.ids[top] = id;
    this.ranks[top] = rank;
    this.dists[top] = dist;
    this.vis[top] = visTarget;
    this.#down(top);
  }

  /** Indices of the kept wants, best first. */
  ordered() {
    const order = new Array(this.size);
    for (let k = 0; k < this.size; ++k) order[k] = k;
    return order.sort((a, b) => this.ranks[a] - this.ranks[b] || this.dists[a] - this.dists[b]);
  }
}

// Tile keys. Inside the client a tile is one number,
//   ((time * R + regionIndex) * Q + quantity) * L1 + lod
// with regionIndex = position in manifest.regions (R of them), Q = number of quantities, L1 =
// max_lod + 1 and time = position in manifest.times: cheap to hash and compare in the per-frame
// loops, exact as a double up to 2^53 (a million times of a million regions). At the edges (URLs,
// stats) it becomes {region: <region id>, quantity: <name>, lod, time: <name>}. A (time, quantity)
// pair is a slot, time * Q + quantity: the tile cache keeps its per-region LoD masks by slot.

export class KeySpace {
  /** prepared: prepareRegions(manifest); times: the manifest's time names (default: one). */
  constructor(prepared, times = ['0']) {
    this.Q = prepared.quantities.length;
    this.L1 = prepared.maxLod + 1;
    this.R = prepared.n;
    this.times = times;
    this.prepared = prepared;
  }

  id(regionIndex, q, lod, time = 0) {
    return ((time * this.R + regionIndex) * this.Q + q) * this.L1 + lod;
  }

  regionIndex(id) {
    return Math.floor(id / (this.Q * this.L1)) % this.R;
  }

  quantity(id) {
    return Math.floor(id / this.L1) % this.Q;
  }

  lod(id) {
    return id % this.L1;
  }

  time(id) {
    return Math.floor(id / (this.R * this.Q * this.L1));
  }

  /** The slot (time * Q + quantity) of a tile id, or of a (quantity, time) pair. */
  slot(id) {
    return this.time(id) * this.Q + this.quantity(id);
  }

  slotOf(q, time = 0) {
    return time * this.Q + q;
  }

  /** The public form of a key: {region (id), quantity (name), lod, time (name)}. */
  toKey(id) {
    const i = this.regionIndex(id);
    return {
      region: this.prepared.ids[i],
      quantity: this.prepared.quantities[this.quantity(id)].name,
      lod: this.lod(id),
      time: this.times[this.time(id)],
    };
  }

  /** Inverse of toKey; undefined when the region, quantity or time is not in the dataset. */
  fromKey(key) {
    const i = this.prepared.indexOfId.get(key.region);
    const q = this.prepared.quantities.findIndex((x) => x.name === key.quantity);
    const t = key.time === undefined ? 0 : this.times.indexOf(key.time);
    if (i === undefined || q < 0 || t < 0 || !(key.lod >= 0 && key.lod < this.L1)) return undefined;
    return this.id(i, q, key.lod, t);
  }

  label(id) {
    const k = this.toKey(id);
    const t = this.times.length > 1 ? ` at ${k.time}` : '';
    return `${k.region}/${k.quantity}/${k.lod}${t}`;
  }
}

/** Voxels per axis of a tile of LoD `lod` with halo `halo` (dataset-format.md). */
export function tileEdge(lod, halo) {
  return (1 << lod) + 2 * halo;
}

/** Bytes of a decoded tile: float32 values, uint8 for flags. */
export function decodedBytes(lod, halo, quantity) {
  const n = tileEdge(lod, halo);
  return quantity.kind === 'flags' ? n * n * n : n * n * n * quantity.components * 4;
}

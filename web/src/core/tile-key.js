// Tile keys. Inside the client a tile is one number, (regionIndex * Q + quantity) * L1 + lod, with
// regionIndex = position in manifest.regions, Q = number of quantities, L1 = max_lod + 1: cheap
// to hash and compare in the per-frame loops. At the edges (renderer, URLs, stats) it becomes
// {region: <region id>, quantity: <name>, lod}.

export class KeySpace {
  constructor(prepared) {
    this.Q = prepared.quantities.length;
    this.L1 = prepared.maxLod + 1;
    this.prepared = prepared;
  }

  id(regionIndex, q, lod) {
    return (regionIndex * this.Q + q) * this.L1 + lod;
  }

  regionIndex(id) {
    return Math.floor(id / (this.Q * this.L1));
  }

  quantity(id) {
    return Math.floor(id / this.L1) % this.Q;
  }

  lod(id) {
    return id % this.L1;
  }

  /** The public form of a key: {region (id), quantity (name), lod}. */
  toKey(id) {
    const i = this.regionIndex(id);
    return {
      region: this.prepared.ids[i],
      quantity: this.prepared.quantities[this.quantity(id)].name,
      lod: this.lod(id),
    };
  }

  /** Inverse of toKey; undefined when the region or quantity is not in the dataset. */
  fromKey(key) {
    const i = this.prepared.indexOfId.get(key.region);
    const q = this.prepared.quantities.findIndex((x) => x.name === key.quantity);
    if (i === undefined || q < 0 || !(key.lod >= 0 && key.lod < this.L1)) return undefined;
    return this.id(i, q, key.lod);
  }

  label(id) {
    const k = this.toKey(id);
    return `${k.region}/${k.quantity}/${k.lod}`;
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

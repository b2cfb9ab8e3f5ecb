// Regions of a validated manifest laid out as typed arrays, so the scheduler can visit 100k regions
// per frame without touching objects. Built once per dataset.

/**
 * @param {object} manifest  a manifest accepted by validateManifest()
 * @returns prepared regions: n, ids, centres (cx, cy, cz), size (half the mean dimension, thesis
 *   3.4.2), ext (largest dimension: the screen-height share of the scalar swap rule), box corners,
 *   per quantity the value ranges used for culling (see cullRanges), and infoMax (see
 *   informationLimit).
 */
export function prepareRegions(manifest) {
  const regions = manifest.regions;
  const n = regions.length;
  const L1 = manifest.max_lod + 1;
  const f64 = () => new Float64Array(n);
  const r = {
    n,
    maxLod: manifest.max_lod,
    halo: manifest.halo,
    ids: new Float64Array(n),
    cx: f64(),
    cy: f64(),
    cz: f64(),
    size: f64(),
    ext: f64(),
    minx: f64(),
    miny: f64(),
    minz: f64(),
    maxx: f64(),
    maxy: f64(),
    maxz: f64(),
    quantities: manifest.quantities.map((q) => ({name: q.name, kind: q.kind, components: q.components})),
    ranges: [],
    indexOfId: new Map(),
  };
  for (let i = 0; i < n; ++i) {
    const g = regions[i];
    const lo = g.bounds.min;
    const hi = g.bounds.max;
    r.ids[i] = g.id;
    r.indexOfId.set(g.id, i);
    r.minx[i] = lo[0];
    r.miny[i] = lo[1];
    r.minz[i] = lo[2];
    r.maxx[i] = hi[0];
    r.maxy[i] = hi[1];
    r.maxz[i] = hi[2];
    r.cx[i] = (lo[0] + hi[0]) / 2;
    r.cy[i] = (lo[1] + hi[1]) / 2;
    r.cz[i] = (lo[2] + hi[2]) / 2;
    const dx = hi[0] - lo[0];
    const dy = hi[1] - lo[1];
    const dz = hi[2] - lo[2];
    r.size[i] = (dx + dy + dz) / 6;
    r.ext[i] = Math.max(dx, dy, dz);
  }
  for (const q of manifest.quantities) {
    r.ranges.push(q.kind === 'flags' ? null : cullRanges(manifest, q, L1));
  }
  r.grid = gridLookup(manifest);
  r.blocks = regionBlocks(manifest, r);
  r.infoMax = informationLimit(manifest);
  return r;
}

/**
 * Per region, the finest LoD that holds information its parent LoD does not: beyond it, no voxel
 * has cells of its own that its parent voxel lacks. A voxel with no cell centre is inferred (its
 * parent's value); when LoD l has no more measured voxels than LoD l-1, each measured parent
 * has one measured child holding the same cells, so LoD l is LoD l-1 repeated 2 x 2 x 2: the same
 * picture at 8 times the bytes (docs/dataset-format.md, `_flags.inferred`). maxLod where the
 * manifest has no flags.
 */
function informationLimit(manifest) {
  const L = manifest.max_lod;
  const out = new Int8Array(manifest.regions.length).fill(L);
  const flags = manifest.quantities.find((q) => q.kind === 'flags');
  if (!flags) return out;
  manifest.regions.forEach((g, i) => {
    const inferred = g.tiles[flags.name]?.inferred;
    if (!Array.isArray(inferred)) return;
    let limit = 0;
    for (let l = 1; l <= L; ++l) {
      const measured = 8 ** l - inferred[l];
      const parent = 8 ** (l - 1) - inferred[l - 1];
      if (measured > parent) limit = l;
    }
    out[i] = limit;
  });
  return out;
}

const BLOCK = 4;  // regions per axis of a block

/**
 * Regions grouped into blocks of BLOCK^3 grid cells (or of BLOCK^3 consecutive regions), each with
 * the box around its regions, so the scheduler can test a block against the view once for all of
 * them: members of block b are members[start[b] .. start[b+1]).
 */
function regionBlocks(manifest, r) {
  const [nx, ny, nz] = manifest.grid.dims;
  const bx = Math.ceil(nx / BLOCK);
  const by = Math.ceil(ny / BLOCK);
  const blockOf = (i) => {
    const [ix, iy, iz] = manifest.regions[i].index;
    return Math.floor(ix / BLOCK) + bx * (Math.floor(iy / BLOCK) + by * Math.floor(iz / BLOCK));
  };
  // Dense block numbering only when it is small; otherwise runs of consecutive regions.
  const dense = bx * by * Math.ceil(nz / BLOCK) <= 4 * r.n;
  const keyOf = dense ? blockOf : (i) => Math.floor(i / BLOCK ** 3);
  const ids = new Map();
  const of = new Int32Array(r.n);
  for (let i = 0; i < r.n; ++i) {
    const k = keyOf(i);
    if (!ids.has(k)) ids.set(k, ids.size);
    of[i] = ids.get(k);
  }
  const n = ids.size;
  const start = new Int32Array(n + 1);
  for (let i = 0; i < r.n; ++i) start[of[i] + 1] += 1;
  for (let b = 0; b < n; ++b) start[b + 1] += start[b];
  const fill = start.slice(0, n);
  const members = new Int32Array(r.n);
  const box = {
    minx: new Float64Array(n).fill(Infinity),
    miny: new Float64Array(n).fill(Infinity),
    minz: new Float64Array(n).fill(Infinity),
    maxx: new Float64Array(n).fill(-Infinity),
    maxy: new Float64Array(n).fill(-Infinity),
    maxz: new Float64Array(n).fill(-Infinity),
  };
  for (let i = 0; i < r.n; ++i) {
    const b = of[i];
    members[fill[b]++] = i;
    box.minx[b] = Math.min(box.minx[b], r.minx[i]);
    box.miny[b] = Math.min(box.miny[b], r.miny[i]);
    box.minz[b] = Math.min(box.minz[b], r.minz[i]);
    box.maxx[b] = Math.max(box.maxx[b], r.maxx[i]);
    box.maxy[b] = Math.max(box.maxy[b], r.maxy[i]);
    box.maxz[b] = Math.max(box.maxz[b], r.maxz[i]);
  }
  // Members in ascending region order within each block, blocks in order of their first region,
  // so a traversal by blocks visits regions in a fixed order.
  return {n, start, members, ...box};
}

/** Bit l set when tile (i, l) passes the filter (tilePasses), for l in [0, L1). */
export function passMask(ranges, L1, i, filter) {
  let m = 0;
  for (let l = 0; l < L1; ++l)
    if (tilePasses(ranges, L1, i, l, filter)) m |= 1 << l;
  return m;
}

const MAX_GRID_CELLS = 1 << 24;  // 64 MB of lookup at most; larger grids fall back to a full scan

/**
 * Region index by grid cell (-1: empty region), so the scheduler can visit only the cells near the
 * camera. null when the grid is too large for a dense table.
 */
function gridLookup(manifest) {
  const dims = manifest.grid.dims;
  const cells = dims[0] * dims[1] * dims[2];
  if (cells > MAX_GRID_CELLS) return null;
  const slot = new Int32Array(cells).fill(-1);
  manifest.regions.forEach((g, i) => {
    slot[g.id] = i;
  });
  const size = manifest.grid.region_size;
  return {dims, min: manifest.bounds.min, size, maxSize: (size[0] + size[1] + size[2]) / 6, slot};
}

/**
 * Per region and LoD, the interval of values a tile can show, [lo, hi] laid out as
 * lo[(i * L1 + lod) * C + c] with C = 1 (scalar) or 4 (vector: x, y, z, magnitude).
 *
 * For scalars with a halo the interval is the union over the region and its 26 neighbours: the
 * manifest's min/max cover the region's own voxels only, but trilinear interpolation inside the
 * region's box also mixes in halo voxels, which are copies of the neighbours' voxels at the same
 * LoD (or clamped own voxels). The union is therefore a safe bound for every interpolated value,
 * so culling with it never removes a surface that would have been drawn. Vectors are drawn per
 * voxel (barbs, no interpolation), so their own ranges are exact.
 */
function cullRanges(manifest, q, L1) {
  const regions = manifest.regions;
  const n = regions.length;
  const C = q.kind === 'vector' ? 4 : 1;
  const lo = new Float64Array(n * L1 * C);
  const hi = new Float64Array(n * L1 * C);
  for (let i = 0; i < n; ++i) {
    const t = regions[i].tiles[q.name];
    for (let l = 0; l < L1; ++l) {
      for (let c = 0; c < C; ++c) {
        const k = (i * L1 + l) * C + c;
        lo[k] = C === 1 ? t.min[l] : t.min[l][c];
        hi[k] = C === 1 ? t.max[l] : t.max[l][c];
      }
    }
  }
  if (C !== 1 || manifest.halo === 0) return {C, lo, hi};

  const [nx, ny, nz] = manifest.grid.dims;
  const slot = new Map();
  for (let i = 0; i < n; ++i) slot.set(regions[i].id, i);
  const ulo = new Float64Array(lo);
  const uhi = new Float64Array(hi);
  for (let i = 0; i < n; ++i) {
    const [ix, iy, iz] = regions[i].index;
    for (let dz = -1; dz <= 1; ++dz) {
      const z = iz + dz;
      if (z < 0 || z >= nz) continue;
      for (let dy = -1; dy <= 1; ++dy) {
        const y = iy + dy;
        if (y < 0 || y >= ny) continue;
        for (let dx = -1; dx <= 1; ++dx) {
          const x = ix + dx;
          if (x < 0 || x >= nx || (dx === 0 && dy === 0 && dz === 0)) continue;
          const j = slot.get(x + y * nx + z * nx * ny);
          if (j === undefined) continue;  // empty neighbour: the halo repeats own voxels
          for (let l = 0; l < L1; ++l) {
            const a = i * L1 + l;
            const b = j * L1 + l;
            if (lo[b] < ulo[a]) ulo[a] = lo[b];
            if (hi[b] > uhi[a]) uhi[a] = hi[b];
          }
        }
      }
    }
  }
  return {C, lo: ulo, hi: uhi};
}

/**
 * Whether tile (i, lod) can show anything under the filter.
 *  {kind: 'iso', value}          scalar: lo <= value <= hi
 *  {kind: 'range', min, max}     scalar: [lo, hi] meets [min, max]
 *                                (both with component: 3 to test a vector's magnitude)
 *  {kind: 'vector', x, y, z, mag} each an optional [a, b]: a barb is drawn only when every
 *                                component passes, so the tile must meet every given interval
 *  null                          everything passes
 */
export function tilePasses(ranges, L1, i, lod, filter) {
  if (!filter || !ranges) return true;
  const {C, lo, hi} = ranges;
  const k = (i * L1 + lod) * C;
  switch (filter.kind) {
    case 'iso': {
      const c = k + Math.min(C - 1, filter.component ?? 0);
      return lo[c] <= filter.value && filter.value <= hi[c];
    }
    case 'range': {
      const c = k + Math.min(C - 1, filter.component ?? 0);
      return hi[c] >= filter.min && lo[c] <= filter.max;
    }
    case 'vector': {
      const parts = [filter.x, filter.y, filter.z, filter.mag];
      for (let c = 0; c < 4 && c < C; ++c) {
        const p = parts[c];
        if (p && (hi[k + c] < p[0] || lo[k + c] > p[1])) return false;
      }
      return true;
    }
    default:
      return true;
  }
}

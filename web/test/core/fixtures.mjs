// Synthetic manifests for the unit tests and the benchmark: a full grid of cubic regions with
// per-LoD value ranges from a caller-supplied function. They pass validateManifest().
import {decodedBytes} from '../../src/core/tile-key.js';

/**
 * @param opts dims [nx, ny, nz]; size: region edge; origin: study-area min corner;
 *   maxLod, halo; kinds: e.g. ['scalar', 'vector']; range(regionIndex3, lod, qName) -> [min, max]
 *   for scalars (default: [ix, ix+1]); skip(id) -> true to leave a region empty.
 */
export function makeManifest({
  dims = [4, 4, 2],
  size = 100,
  origin = [0, 0, 0],
  maxLod = 5,
  halo = 1,
  kinds = ['scalar'],
  range = (ix) => [ix[0], ix[0] + 1],
  skip = () => false,
} = {}) {
  const [nx, ny, nz] = dims;
  const names = kinds.map((k, n) => (k === 'vector' ? (n ? `U${n}` : 'U') : n ? `p${n}` : 'p'));
  const quantities = kinds.map((kind, n) => ({
                                 name: names[n],
                                 kind,
                                 components: kind === 'vector' ? 3 : 1,
                                 encoding: 'f32',
                                 shuffle: true,
                                 min: kind === 'vector' ? [-10, -10, -10, 0] : -1e9,
                                 max: kind === 'vector' ? [10, 10, 10, 20] : 1e9,
                               }));
  quantities.push({name: '_flags', kind: 'flags', components: 1, encoding: 'u8', shuffle: false});
  const L1 = maxLod + 1;
  const regions = [];
  const empty = [];
  for (let iz = 0; iz < nz; ++iz) {
    for (let iy = 0; iy < ny; ++iy) {
      for (let ix = 0; ix < nx; ++ix) {
        const id = ix + iy * nx + iz * nx * ny;
        if (skip(id)) {
          empty.push(id);
          continue;
        }
        const lo = [origin[0] + ix * size, origin[1] + iy * size, origin[2] + iz * size];
        const tiles = {};
        quantities.forEach((q) => {
          const bytes = [];
          for (let l = 0; l < L1; ++l) bytes.push(Math.ceil(decodedBytes(l, halo, q) / 3));
          if (q.kind === 'flags') {
            tiles[q.name] = {bytes, inferred: bytes.map(() => 0)};
            return;
          }
          const min = [];
          const max = [];
          for (let l = 0; l < L1; ++l) {
            const [a, b] = range([ix, iy, iz], l, q.name);
            if (q.kind === 'vector') {
              min.push([a, a, a, 0]);
              max.push([b, b, b, Math.abs(b) * 2]);
            } else {
              min.push(a);
              max.push(b);
            }
          }
          tiles[q.name] = {bytes, min, max};
        });
        regions.push({
          id,
          index: [ix, iy, iz],
          bounds: {min: lo, max: [lo[0] + size, lo[1] + size, lo[2] + size]},
          cells: 10,
          tiles,
        });
      }
    }
  }
  const max = [origin[0] + nx * size, origin[1] + ny * size, origin[2] + nz * size];
  return {
    format: 'cfdtiles-dataset',
    version: 1,
    source: {path: '/synthetic', time: '0', cells: regions.length * 10, decomposed: false, input_bytes: 0},
    bounds: {min: [...origin], max},
    origin: origin.map((o, a) => (o + max[a]) / 2),
    grid: {requested_size: size, dims: [nx, ny, nz], region_size: [size, size, size]},
    max_lod: maxLod,
    halo,
    voxel_order: 'x-fastest',
    times: ['0'],
    pack: {file: 'tiles.pack', bytes: 0},
    index: {file: 'tiles.idx', entries: 0, entry_bytes: 64},
    quantities,
    regions,
    empty_regions: empty,
    geometry: [],
  };
}

// Validation of a dataset's manifest.json (docs/dataset-format.md) before the client uses it.
// Returns {ok: true, manifest} or {ok: false, error}, where error names the first bad property in
// JSON-path form, e.g. "manifest.regions[3].bounds.min: expected 3 numbers". Never throws.

import {ENCODING_NAMES} from './encodings.js';

const KINDS = ['scalar', 'vector', 'flags'];
export const MAX_LOD_LIMIT = 15;  // LoD bits live in 16-bit masks; 2^15 voxels per axis is far past use

class Bad extends Error {}

function fail(path, what) {
  throw new Bad(`${path}: ${what}`);
}

const isNum = (v) => typeof v === 'number' && Number.isFinite(v);
const isInt = (v) => Number.isInteger(v);

function obj(v, path) {
  if (v === null || typeof v !== 'object' || Array.isArray(v)) fail(path, 'expected an object');
  return v;
}

function arr(v, path, what = 'expected an array') {
  if (!Array.isArray(v)) fail(path, what);
  return v;
}

function num(v, path) {
  if (!isNum(v)) fail(path, 'expected a finite number');
  return v;
}

function int(v, path, lo, hi) {
  if (!isInt(v) || v < lo || v > hi) fail(path, `expected an integer in [${lo}, ${hi}]`);
  return v;
}

function str(v, path) {
  if (typeof v !== 'string' || v.length === 0) fail(path, 'expected a non-empty string');
  return v;
}

function vecN(v, n, path) {
  if (!Array.isArray(v) || v.length !== n || !v.every(isNum)) fail(path, `expected ${n} numbers`);
  return v;
}

function box(v, path) {
  obj(v, path);
  const min = vecN(v.min, 3, `${path}.min`);
  const max = vecN(v.max, 3, `${path}.max`);
  for (let k = 0; k < 3; ++k) {
    if (!(min[k] <= max[k])) fail(`${path}.max`, `component ${k} (${max[k]}) is below min (${min[k]})`);
  }
  return v;
}

function quantity(qv, k, path) {
  obj(qv, path);
  str(qv.name, `${path}.name`);
  if (!KINDS.includes(qv.kind)) fail(`${path}.kind`, `expected one of ${KINDS.join(', ')}`);
  const wantC = qv.kind === 'vector' ? 3 : 1;
  if (qv.components !== wantC) fail(`${path}.components`, `expected ${wantC} for kind ${qv.kind}`);
  if (!ENCODING_NAMES.includes(qv.encoding)) fail(`${path}.encoding`, `expected one of ${ENCODING_NAMES.join(', ')}`);
  if ((qv.kind === 'flags') !== (qv.encoding === 'u8')) {
    fail(`${path}.encoding`, qv.kind === 'flags' ? 'expected \'u8\' for flags' : '\'u8\' is only for flags');
  }
  if (typeof qv.shuffle !== 'boolean') fail(`${path}.shuffle`, 'expected true or false');
  if (qv.predicted !== undefined && typeof qv.predicted !== 'boolean') fail(`${path}.predicted`, 'expected true or false');
  if (qv.kind === 'scalar') {
    num(qv.min, `${path}.min`);
    num(qv.max, `${path}.max`);
  } else if (qv.kind === 'vector') {
    vecN(qv.min, 4, `${path}.min`);
    vecN(qv.max, 4, `${path}.max`);
  }
  if (qv.kind === 'flags' && qv.name !== '_flags') fail(`${path}.name`, 'the flags quantity must be named \'_flags\'');
  return k;
}

/** quantities[].time_ranges: one {min, max} per time (optional with one time). */
function timeRanges(qv, count, path) {
  if (qv.kind === 'flags') return;
  if (qv.time_ranges === undefined) {
    if (count > 1) fail(path, `expected one entry per time (${count})`);
    return;
  }
  const list = arr(qv.time_ranges, path);
  if (list.length !== count) fail(path, `expected ${count} entries (one per time), got ${list.length}`);
  list.forEach((r, t) => {
    obj(r, `${path}[${t}]`);
    if (qv.kind === 'scalar') {
      num(r.min, `${path}[${t}].min`);
      num(r.max, `${path}[${t}].max`);
    } else {
      vecN(r.min, 4, `${path}[${t}].min`);
      vecN(r.max, 4, `${path}[${t}].max`);
    }
  });
}

function regionTiles(t, quantities, L1, path) {
  obj(t, path);
  for (const qv of quantities) {
    const p = `${path}.${qv.name}`;
    const e = t[qv.name];
    if (e === undefined) fail(p, 'missing');
    obj(e, p);
    const bytes = arr(e.bytes, `${p}.bytes`);
    if (bytes.length !== L1) fail(`${p}.bytes`, `expected ${L1} entries (max_lod+1), got ${bytes.length}`);
    bytes.forEach((b, l) => int(b, `${p}.bytes[${l}]`, 0, Number.MAX_SAFE_INTEGER));
    if (qv.kind === 'flags') {
      if (e.inferred !== undefined) {
        const inf = arr(e.inferred, `${p}.inferred`);
        if (inf.length !== L1) fail(`${p}.inferred`, `expected ${L1} entries (max_lod+1), got ${inf.length}`);
        inf.forEach((b, l) => int(b, `${p}.inferred[${l}]`, 0, Number.MAX_SAFE_INTEGER));
      }
      continue;
    }
    for (const f of ['min', 'max']) {
      const a = arr(e[f], `${p}.${f}`);
      if (a.length !== L1) fail(`${p}.${f}`, `expected ${L1} entries (max_lod+1), got ${a.length}`);
      a.forEach((v, l) => (qv.kind === 'vector' ? vecN(v, 4, `${p}.${f}[${l}]`) : num(v, `${p}.${f}[${l}]`)));
    }
    for (let l = 0; l < L1; ++l) {
      const lo = qv.kind === 'vector' ? e.min[l] : [e.min[l]];
      const hi = qv.kind === 'vector' ? e.max[l] : [e.max[l]];
      for (let c = 0; c < lo.length; ++c) {
        if (lo[c] > hi[c]) fail(`${p}.max[${l}]`, `below min (${lo[c]} > ${hi[c]})`);
      }
    }
  }
}

function validate(m) {
  obj(m, 'manifest');
  if (m.format !== 'cfdtiles-dataset') fail('manifest.format', 'expected \'cfdtiles-dataset\'');
  if (m.version !== 1 && m.version !== 2)
    fail('manifest.version', `expected 1 or 2 (this client reads format versions 1 and 2), got ${JSON.stringify(m.version)}`);
  const bounds = box(m.bounds, 'manifest.bounds');
  vecN(m.origin, 3, 'manifest.origin');
  obj(m.grid, 'manifest.grid');
  const dims = m.grid.dims;
  if (!Array.isArray(dims) || dims.length !== 3 || !dims.every((v) => isInt(v) && v >= 1)) {
    fail('manifest.grid.dims', 'expected 3 positive integers');
  }
  const total = dims[0] * dims[1] * dims[2];
  if (!Number.isSafeInteger(total) || total > 2 ** 32) fail('manifest.grid.dims', 'region count too large');
  const rs = vecN(m.grid.region_size, 3, 'manifest.grid.region_size');
  if (!rs.every((v) => v > 0)) fail('manifest.grid.region_size', 'expected 3 positive numbers');
  const L = int(m.max_lod, 'manifest.max_lod', 0, MAX_LOD_LIMIT);
  const L1 = L + 1;
  int(m.halo, 'manifest.halo', 0, 1);
  if (m.voxel_order !== undefined && m.voxel_order !== 'x-fastest')
    fail('manifest.voxel_order', 'expected \'x-fastest\'');
  const times = m.times === undefined ? ['0'] : arr(m.times, 'manifest.times');
  if (times.length === 0) fail('manifest.times', 'expected at least one time');
  const seen = new Set();
  times.forEach((t, k) => {
    str(t, `manifest.times[${k}]`);
    if (seen.has(t)) fail(`manifest.times[${k}]`, `duplicate time '${t}'`);
    seen.add(t);
  });

  const qs = arr(m.quantities, 'manifest.quantities');
  if (qs.length === 0) fail('manifest.quantities', 'expected at least one quantity');
  const names = new Set();
  qs.forEach((qv, k) => {
    quantity(qv, k, `manifest.quantities[${k}]`);
    if (names.has(qv.name)) fail(`manifest.quantities[${k}].name`, `duplicate name '${qv.name}'`);
    names.add(qv.name);
    if (qv.kind === 'flags' && k !== qs.length - 1)
      fail(`manifest.quantities[${k}]`, '\'_flags\' must be the last quantity');
    timeRanges(qv, times.length, `manifest.quantities[${k}].time_ranges`);
  });
  if (!qs.some((qv) => qv.kind !== 'flags'))
    fail('manifest.quantities', 'expected at least one scalar or vector quantity');

  const regions = arr(m.regions, 'manifest.regions');
  let prev = -1;
  regions.forEach((r, k) => {
    const p = `manifest.regions[${k}]`;
    obj(r, p);
    const id = int(r.id, `${p}.id`, 0, total - 1);
    if (id <= prev) fail(`${p}.id`, `expected ascending ids (previous ${prev}, got ${id})`);
    prev = id;
    const ix = r.index;
    if (!Array.isArray(ix) || ix.length !== 3 || !ix.every(isInt)) fail(`${p}.index`, 'expected 3 integers');
    for (let a = 0; a < 3; ++a) {
      if (ix[a] < 0 || ix[a] >= dims[a]) fail(`${p}.index`, `component ${a} outside the grid (0..${dims[a] - 1})`);
    }
    if (ix[0] + ix[1] * dims[0] + ix[2] * dims[0] * dims[1] !== id) {
      fail(`${p}.index`, `does not match id ${id} (id = ix + iy*nx + iz*nx*ny)`);
    }
    box(r.bounds, `${p}.bounds`);
    for (let a = 0; a < 3; ++a) {
      if (!(r.bounds.max[a] > r.bounds.min[a])) fail(`${p}.bounds`, `empty extent on axis ${a}`);
    }
    if (r.cells !== undefined) int(r.cells, `${p}.cells`, 0, Number.MAX_SAFE_INTEGER);
    regionTiles(r.tiles, qs, L1, `${p}.tiles`);
  });
  if (m.empty_regions !== undefined) {
    arr(m.empty_regions, 'manifest.empty_regions')
        .forEach((v, k) => int(v, `manifest.empty_regions[${k}]`, 0, total - 1));
  }
  if (m.geometry !== undefined) {
    arr(m.geometry, 'manifest.geometry').forEach((g, k) => {
      obj(g, `manifest.geometry[${k}]`);
      str(g.file, `manifest.geometry[${k}].file`);
    });
  }
  return {bounds};
}

/** @returns {{ok: true, manifest: object} | {ok: false, error: string}} */
export function validateManifest(m) {
  try {
    validate(m);
    return {ok: true, manifest: m};
  } catch (e) {
    if (e instanceof Bad) return {ok: false, error: e.message};
    return {ok: false, error: `manifest: ${e.message}`};
  }
}

/** The scalar/vector quantities a user can pick (not `_flags`). */
export function viewableQuantities(manifest) {
  return manifest.quantities.filter((q) => q.kind !== 'flags');
}

// Quantities a CFD user looks at first, in order; cell-centre coordinates (C, Cx, ...) last.
const FIRST_LOOK = ['p', 'p_rgh', 'U', 'T', 'k', 'nut'];
const COORDINATES = /^C[xyz]?$/;

/** The quantity a dataset opens with: pressure, velocity, ... before anything else. */
export function defaultQuantity(manifest) {
  const qs = viewableQuantities(manifest);
  for (const name of FIRST_LOOK) {
    const q = qs.find((x) => x.name === name);
    if (q) return q;
  }
  return qs.find((q) => !COORDINATES.test(q.name)) ?? qs[0];
}

/** The time names of a manifest (a dataset without `times` holds one). */
export function timesOf(manifest) {
  return Array.isArray(manifest.times) && manifest.times.length ? manifest.times : ['0'];
}

/** The value range of quantity q at time t ([min, max]; vectors: of the magnitude). */
export function rangeAt(q, t) {
  const r = q.time_ranges ? q.time_ranges[t] : q;
  return q.kind === 'vector' ? [0, r.max[3]] : [r.min, r.max];
}

// A dataset read straight from a static HTTP host (nginx, an object store, a CDN) with no
// cfdtiles-serve: manifest.json and tiles.idx are fetched whole, then each tile is one Range
// request into tiles.pack (docs/dataset-format.md). Same interface as createServerSource
// (source.js), so the loader, the decode worker and the scheduler do not change:
//   listDatasets()          -> [{name}]  the datasets given to createStaticSource
//   loadManifest(name)      -> manifest JSON; also loads and checks the dataset's tiles.idx
//   tileRequest(name, key)  -> {url: pack URL, range: [first, last], meta: {shape, encoding, shuffle, min, max}}
//   geometryUrl(name, manifest) -> URL of the GLB named by the manifest, or null
//
// The index is parsed here (not in the worker) because tileRequest is synchronous: the scheduler
// asks for requests while it plans a frame. Its checks follow cfdtiles::PackReader's, except the
// XXH64 of the entries, which is not recomputed: the entries are cross-checked against the
// manifest instead (count, pack size, every tile present with the manifest's frame size), and the
// decoder refuses a frame whose content size differs from the shape the manifest implies.

import {ENCODINGS} from './encodings.js';

const HEADER_BYTES = 64;
const ENTRY_BYTES = 64;
const MAX_LOD = 9;

async function fetchOk(url, what, signal) {
  let res;
  try {
    res = await fetch(url, {signal});
  } catch (e) {
    throw new Error(`${what}: network error (${e.message})`);
  }
  if (!res.ok) throw new Error(`${what}: HTTP ${res.status}`);
  return res;
}

const magic = (view, at) => String.fromCharCode(...new Uint8Array(view.buffer, view.byteOffset + at, 8));

/**
 * Parses tiles.idx bytes (header + entries). Returns {ok: true, entries: [...], packBytes} or
 * {ok: false, error}; never throws on bad bytes.
 * entry: {region, quantity (index), lod, encoding (name), time, shuffle, predicted, offset, stored, raw, xxh64 (hex),
 *         min, max}
 */
export function parseIndex(bytes) {
  const buf = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
  if (buf.length < HEADER_BYTES) return {ok: false, error: `${buf.length} bytes, shorter than the 64-byte header`};
  const v = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
  if (magic(v, 0) !== 'CFDTIDX1') return {ok: false, error: 'bad magic (expected CFDTIDX1)'};
  const version = v.getUint32(8, true);
  if (version !== 1 && version !== 2) return {ok: false, error: `format version ${version}, expected 1 or 2`};
  if (v.getUint32(12, true) !== ENTRY_BYTES)
    return {ok: false, error: `entry size ${v.getUint32(12, true)}, expected 64`};
  const count = Number(v.getBigUint64(16, true));
  const packBytes = Number(v.getBigUint64(24, true));
  for (let i = 40; i < 64; ++i)
    if (buf[i] !== 0) return {ok: false, error: `reserved header byte ${i} is not 0`};
  if (buf.length !== HEADER_BYTES + ENTRY_BYTES * count)
    return {
      ok: false,
      error: `${buf.length} bytes, expected ${HEADER_BYTES + ENTRY_BYTES * count} for ${count} entries`
    };
  const entries = new Array(count);
  let prev = null;
  for (let k = 0; k < count; ++k) {
    const o = HEADER_BYTES + ENTRY_BYTES * k;
    const e = {
      region: v.getUint32(o, true),
      quantity: v.getUint16(o + 4, true),
      lod: v.getUint8(o + 6),
      encodingId: v.getUint8(o + 7),
      time: v.getUint32(o + 8, true),
      flags: v.getUint32(o + 12, true),
      offset: Number(v.getBigUint64(o + 16, true)),
      stored: Number(v.getBigUint64(o + 24, true)),
      raw: Number(v.getBigUint64(o + 32, true)),
      xxh64: v.getBigUint64(o + 40, true).toString(16).padStart(16, '0'),  // the server's ETag
      min: v.getFloat64(o + 48, true),
      max: v.getFloat64(o + 56, true),
    };
    const bad = (why) =>
        ({ok: false, error: `entry ${k} (region ${e.region}, quantity ${e.quantity}, lod ${e.lod}): ${why}`});
    if (e.encodingId >= ENCODINGS.length) return bad(`unknown encoding id ${e.encodingId}`);
    if (e.lod > MAX_LOD) return bad(`lod > ${MAX_LOD}`);
    if (e.flags & ~(version >= 2 ? 3 : 1)) return bad(`unknown flag bits 0x${e.flags.toString(16)}`);
    if ((e.flags & 2) && (e.lod === 0 || ENCODINGS[e.encodingId].name === 'u8'))
      return bad('predicted, but only value tiles of LoD >= 1 can be');
    if (e.stored === 0 || e.offset < HEADER_BYTES || e.offset + e.stored > packBytes)
      return bad(`frame [${e.offset}, +${e.stored}) outside the pack's [64, ${packBytes})`);
    if (e.raw % ENCODINGS[e.encodingId].size !== 0) return bad(`raw size ${e.raw} is not whole elements`);
    if (!(e.min <= e.max)) return bad(`min ${e.min} > max ${e.max}`);
    if (prev) {
      const order = [e.time - prev.time, e.region - prev.region, e.quantity - prev.quantity, e.lod - prev.lod];
      const first = order.find((d) => d !== 0);
      if (!(first > 0)) return bad('keys do not ascend strictly');
    }
    e.encoding = ENCODINGS[e.encodingId].name;
    e.shuffle = (e.flags & 1) === 1;
    e.predicted = (e.flags & 2) === 2;
    entries[k] = e;
    prev = e;
  }
  return {ok: true, entries, packBytes};
}

/**
 * Index entries by "time/region/quantityIndex/lod", checked against the manifest: every tile of
 * every time is there, and per tile the frames of all times add up to the manifest's bytes (which
 * are over all times).
 */
function tableFor(manifest, parsed, where) {
  const fail = (why) => {
    throw new Error(`${where}: ${why}`);
  };
  if (manifest.index && parsed.entries.length !== manifest.index.entries)
    fail(`${parsed.entries.length} entries, manifest index.entries says ${manifest.index.entries}`);
  if (manifest.pack && parsed.packBytes !== manifest.pack.bytes)
    fail(`pack size ${parsed.packBytes}, manifest pack.bytes says ${manifest.pack.bytes}`);
  const quantities = manifest.quantities || [];
  const table = new Map();
  const times = Array.isArray(manifest.times) && manifest.times.length ? manifest.times.length : 1;
  for (const e of parsed.entries) {
    if (e.quantity >= quantities.length) fail(`entry quantity ${e.quantity}, manifest has ${quantities.length}`);
    if (e.time >= times) fail(`entry time ${e.time}, manifest has ${times} time(s)`);
    table.set(`${e.time}/${e.region}/${e.quantity}/${e.lod}`, e);
  }
  // Every tile the manifest lists is in the index with the manifest's frame size: this stands in
  // for the entries' XXH64, which is not recomputed here (BigInt arithmetic over a large index
  // would stall the page).
  for (const r of manifest.regions || []) {
    quantities.forEach((q, qi) => {
      const bytes = (r.tiles && r.tiles[q.name] && r.tiles[q.name].bytes) || [];
      bytes.forEach((b, lod) => {
        let sum = 0;
        for (let t = 0; t < times; ++t) {
          const e = table.get(`${t}/${r.id}/${qi}/${lod}`);
          if (!e) fail(`no entry for region ${r.id}, quantity ${q.name}, lod ${lod}, time ${t}`);
          sum += e.stored;
        }
        if (sum !== b) fail(`region ${r.id} ${q.name} lod ${lod}: ${sum} bytes, manifest says ${b}`);
      });
    });
  }
  return table;
}

const fileName = (f, fallback) => (typeof f === 'string' && f && !f.includes('/') && !f.includes('..') ? f : fallback);

/**
 * @param datasets a dataset directory URL, or a list of them, or {name: url}; a URL's last path
 *   segment is its name. Relative URLs resolve against the page.
 */
export function createStaticSource(datasets) {
  const pageBase = typeof location !== 'undefined' ? location.href : undefined;
  const list = typeof datasets === 'string' ? [datasets] : datasets;
  const dirs = new Map();  // name -> dataset directory URL, ending in '/'
  const add = (name, url) => {
    const u = new URL(url.endsWith('/') ? url : `${url}/`, pageBase).href;
    dirs.set(name ?? decodeURIComponent(new URL(u).pathname.split('/').filter(Boolean).pop() ?? 'dataset'), u);
  };
  if (Array.isArray(list))
    for (const url of list) add(null, url);
  else
    for (const [name, url] of Object.entries(list)) add(name, url);
  const open = new Map();  // name -> {manifest, packUrl, table}

  const dirOf = (name) => {
    const d = dirs.get(name);
    if (!d) throw new Error(`no static dataset named '${name}'`);
    return d;
  };

  return {
    kind: 'static',
    async listDatasets() {
      return [...dirs.keys()].map((name) => ({name}));
    },
    async loadManifest(name, signal) {
      const dir = dirOf(name);
      const what = `dataset '${name}' manifest`;
      const res = await fetchOk(new URL('manifest.json', dir).href, what, signal);
      const text = await res.text();
      let manifest;
      try {
        manifest = JSON.parse(text);
      } catch (e) {
        throw new Error(`${what}: not JSON (${e.message})`);
      }
      if (!manifest || typeof manifest !== 'object') throw new Error(`${what}: not a JSON object`);
      const idxName = fileName(manifest.index && manifest.index.file, 'tiles.idx');
      const packName = fileName(manifest.pack && manifest.pack.file, 'tiles.pack');
      const idxWhat = `dataset '${name}' ${idxName}`;
      const idx = await fetchOk(new URL(idxName, dir).href, idxWhat, signal);
      const parsed = parseIndex(new Uint8Array(await idx.arrayBuffer()));
      if (!parsed.ok) throw new Error(`${idxWhat}: ${parsed.error}`);
      open.set(name, {manifest, packUrl: new URL(packName, dir).href, table: tableFor(manifest, parsed, idxWhat)});
      return manifest;
    },
    tileRequest(name, key) {
      const ds = open.get(name);
      if (!ds) throw new Error(`dataset '${name}': tileRequest before loadManifest`);
      const qi = ds.manifest.quantities.findIndex((q) => q.name === key.quantity);
      const t = key.time === undefined ? 0 : (ds.manifest.times ?? []).indexOf(key.time);
      const e = qi >= 0 && t >= 0 ? ds.table.get(`${t}/${key.region}/${qi}/${key.lod}`) : undefined;
      // A key the index lacks still gets a request (an empty range the worker reports as a bad
      // tile) so that the loader's failure path, not an exception in the frame loop, handles it.
      if (!e) return {url: `${ds.packUrl}#missing-${key.region}-${key.quantity}-${key.lod}`, range: [0, 0]};
      const q = ds.manifest.quantities[qi];
      const n = (1 << key.lod) + 2 * (ds.manifest.halo ?? 0);
      const components = q.kind === 'flags' ? 1 : q.components;
      return {
        url: ds.packUrl,
        range: [e.offset, e.offset + e.stored - 1],
        meta: {
          shape: [n, n, n, components],
          encoding: e.encoding,
          shuffle: e.shuffle,
          predicted: e.predicted,
          min: e.min,
          max: e.max,
        },
      };
    },
    geometryUrl(name, manifest) {
      const m = manifest ?? open.get(name)?.manifest;
      const g = m && Array.isArray(m.geometry) && m.geometry[0];
      return g ? new URL(fileName(g.file, 'geometry.glb'), dirOf(name)).href : null;
    },
  };
}

// Where a dataset's bytes come from. The rest of the client only talks to a source:
//   listDatasets()            -> [{name, ...}]
//   loadManifest(name)        -> the manifest JSON (validated by the caller)
//   tileRequest(name, key)    -> a plain, structured-cloneable description of one tile request;
//                                key: {region, quantity, lod, time?} (time: a name of the
//                                manifest's times; absent for a dataset of one time)
//                                for the decode worker: {url, range?: [first, last], meta?}
//                                meta (shape, encoding, shuffle, min, max) is given when the source
//                                knows it up front; otherwise the worker reads the X-Tile-* headers
//   geometryUrl(name)         -> URL of the GLB wall patches, or null
//   isosurfaceUrl(name, ask)  -> URL of an iso-surface as binary glTF; ask: {quantity, value,
//                                lod, time?, colorBy?}. Only the server source has it.
//
// createServerSource() talks to cfdtiles-serve's HTTP API. A static-host source (manifest.json +
// tiles.idx + Range requests into tiles.pack, docs/dataset-format.md) fits the same shape: its
// tileRequest returns the pack URL, the entry's byte range and the entry's meta, so neither the
// worker nor the scheduler changes.

async function getJson(url, what, signal) {
  let res;
  try {
    res = await fetch(url, {signal, headers: {Accept: 'application/json'}});
  } catch (e) {
    throw new Error(`${what}: network error (${e.message})`);
  }
  const text = await res.text();
  if (!res.ok) {
    let detail = '';
    try {
      const j = JSON.parse(text);
      detail = [j.error, j.detail].filter(Boolean).join(': ');
    } catch {
      detail = text.slice(0, 200);
    }
    throw new Error(`${what}: HTTP ${res.status}${detail ? ` (${detail})` : ''}`);
  }
  try {
    return JSON.parse(text);
  } catch (e) {
    throw new Error(`${what}: not JSON (${e.message})`);
  }
}

/** Accepts ["a", "b"], [{name: "a", ...}] or {datasets: [...]} and returns [{name, ...}]. */
export function normaliseDatasetList(j) {
  const list = Array.isArray(j) ? j : j && Array.isArray(j.datasets) ? j.datasets : null;
  if (!list) throw new Error('/api/datasets: expected a list of datasets');
  const named = list.map((d, k) => {
    if (typeof d === 'string') return {name: d};
    if (d && typeof d.name === 'string') return d;
    throw new Error(`/api/datasets[${k}]: expected a name`);
  });
  // A server lists datasets it cannot serve (damaged, being repaired) with their error: they
  // are not offered, and the console says why.
  for (const d of named) {
    if (d.status === 'unavailable') console.warn(`dataset '${d.name}' is unavailable: ${d.error}`);
  }
  return named.filter((d) => d.status !== 'unavailable');
}

export function createServerSource(base = '') {
  const root = base.replace(/\/$/, '');
  const ds = (name) => `${root}/api/datasets/${encodeURIComponent(name)}`;
  return {
    kind: 'server',
    async listDatasets(signal) {
      return normaliseDatasetList(await getJson(`${root}/api/datasets`, '/api/datasets', signal));
    },
    async loadManifest(name, signal) {
      return getJson(ds(name), `dataset '${name}' manifest`, signal);
    },
    tileRequest(name, key) {
      const time = key.time === undefined ? '' : `?time=${encodeURIComponent(key.time)}`;
      return {url: `${ds(name)}/tiles/${key.region}/${encodeURIComponent(key.quantity)}/${key.lod}${time}`};
    },
    geometryUrl(name) {
      return `${ds(name)}/geometry`;
    },
    /** The server's iso-surface as binary glTF (cfdtiles-serve makes it; a static host cannot). */
    isosurfaceUrl(name, {quantity, value, lod, time, colorBy}) {
      const q = new URLSearchParams({quantity, value: String(value), lod: String(lod)});
      if (time !== undefined && time !== null) q.set('time', time);
      if (colorBy) q.set('colorBy', colorBy);
      return `${ds(name)}/isosurface?${q}`;
    },
  };
}

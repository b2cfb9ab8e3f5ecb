// Web Worker: fetches one tile, decodes it and turns it into the bytes of its texture
// (gpu-tile.js), then transfers them, so the main thread only uploads.
//
// Messages in:  {type: 'fetch', req, url, range?, meta?, expected?: {shape, encoding}, plan, halo}
//               {type: 'cancel', req}         aborts the request
// Messages out: {type: 'fetching', req}       the HTTP request started
//               {type: 'tile', req, tile (toGpuTile's), netBytes, ms}
//               {type: 'error', req, error, permanent}
// One attempt per message: retries and their back-off belong to the tile cache (tile-cache.js),
// the one place that knows what the view still wants. Network errors, 5xx, 408 and 429 are
// transient; other 4xx and undecodable bytes are permanent (retrying cannot help). A cancelled
// request sends nothing.
import {decompress} from '../../node_modules/fzstd/esm/index.mjs';

import {decodeStored, parseTileHeaders} from './decode.js';
import {toGpuTile} from './gpu-tile.js';

const running = new Map();  // req -> AbortController

async function errorDetail(res) {
  try {
    const j = JSON.parse(await res.text());
    return [j.error, j.detail].filter(Boolean).join(': ');
  } catch {
    return '';
  }
}

/** The buffers of a GPU tile, each once, for the transfer list. */
function buffers(tile) {
  const list = [tile.texels.buffer];
  if (tile.cpu && tile.cpu.buffer !== tile.texels.buffer) list.push(tile.cpu.buffer);
  return list;
}

async function run(m) {
  const ctrl = new AbortController();
  running.set(m.req, ctrl);
  const {signal} = ctrl;
  const t0 = performance.now();
  const fail = (error, permanent) => {
    if (!signal.aborted) postMessage({type: 'error', req: m.req, error, permanent});
  };
  try {
    postMessage({type: 'fetching', req: m.req});
    let res;
    try {
      const headers = m.range ? {Range: `bytes=${m.range[0]}-${m.range[1]}`} : undefined;
      res = await fetch(m.url, {signal, headers});
    } catch (e) {
      return fail(`network error: ${e.message}`, false);
    }
    if (!(res.ok || (m.range && res.status === 206))) {
      const transient = res.status >= 500 || res.status === 408 || res.status === 429;
      const detail = await errorDetail(res);
      return fail(`HTTP ${res.status}${detail ? ` (${detail})` : ''}`, !transient);
    }
    let body;
    try {
      body = new Uint8Array(await res.arrayBuffer());
    } catch (e) {
      return fail(`reading the body: ${e.message}`, false);
    }
    let meta = m.meta;
    if (!meta) {
      const h = parseTileHeaders((name) => res.headers.get(name));
      if (!h.ok) return fail(h.error, true);
      meta = h.meta;
    }
    const r = decodeStored(body, meta, decompress, m.expected);
    if (!r.ok) return fail(`bad tile: ${r.error}`, true);
    const g = toGpuTile(r.stored, m.plan, m.halo);
    if (!g.ok) return fail(`bad tile: ${g.error}`, true);
    if (signal.aborted) return;
    postMessage({type: 'tile', req: m.req, tile: g.tile, netBytes: body.length, ms: performance.now() - t0},
                buffers(g.tile));
  } catch (e) {
    fail(`decode worker: ${e && e.message ? e.message : e}`, true);
  } finally {
    running.delete(m.req);
  }
}

self.onmessage = (ev) => {
  const m = ev.data;
  if (m.type === 'fetch') {
    run(m);
  } else if (m.type === 'cancel') {
    const c = running.get(m.req);
    if (c) c.abort();
  }
};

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
import {toGpuTile} from './gpu-tile.js';
import {fetchStored} from './tile-fetch.js';

const running = new Map();  // req -> AbortController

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
    const r = await fetchStored(m, signal);
    if (!r.ok) return fail(r.error, r.permanent);
    const g = toGpuTile(r.stored, m.plan, m.halo);
    if (!g.ok) return fail(`bad tile: ${g.error}`, true);
    if (signal.aborted) return;
    postMessage({type: 'tile', req: m.req, tile: g.tile, netBytes: r.netBytes, ms: performance.now() - t0},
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

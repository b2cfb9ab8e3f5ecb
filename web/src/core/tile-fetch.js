// One tile request of a worker: fetch (with its Range, if any), check the status, read the
// metadata (given by the source, or the X-Tile-* headers), decompress and unshuffle. Shared by
// the decode worker (texture bytes) and the analysis worker (values). Never throws.
//   {ok: true, stored, netBytes} | {ok: false, error, permanent}
// Network errors, 5xx, 408 and 429 are transient; other 4xx and undecodable bytes are permanent.
// A predicted tile (predict.js) is rebuilt from its parent and flags tiles, whose requests come
// with it (req.parent, req.flags) and which are fetched the same way; the stored elements of the
// tiles a worker decoded last stay in a small LRU, so a region's LoDs, asked for coarse first,
// fetch each ancestor once.
import {decompress} from '../../node_modules/fzstd/esm/index.mjs';

import {decodeStored, parseTileHeaders} from './decode.js';
import {unpredict} from './predict.js';

const RECENT_BYTES = 32 << 20;
const recent = new Map();  // request key -> stored (dense elements), in use order
let recentBytes = 0;
const keyOf = (req) => `${req.url}|${req.range ? req.range.join('-') : ''}`;

function remember(key, stored) {
  recent.set(key, stored);
  recentBytes += stored.bytes.byteLength;
  for (const [k, v] of recent) {
    if (recentBytes <= RECENT_BYTES) break;
    recent.delete(k);
    recentBytes -= v.bytes.byteLength;
  }
}

async function errorDetail(res) {
  try {
    const j = JSON.parse(await res.text());
    return [j.error, j.detail].filter(Boolean).join(': ');
  } catch {
    return '';
  }
}

/** The response's body, or {error, permanent}. */
async function get(req, signal, cache) {
  let res;
  try {
    const headers = req.range ? {Range: `bytes=${req.range[0]}-${req.range[1]}`} : undefined;
    res = await fetch(req.url, {signal, headers, cache});
  } catch (e) {
    return {error: `network error: ${e.message}`, permanent: false};
  }
  if (!(res.ok || (req.range && res.status === 206))) {
    const transient = res.status >= 500 || res.status === 408 || res.status === 429;
    const detail = await errorDetail(res);
    return {error: `HTTP ${res.status}${detail ? ` (${detail})` : ''}`, permanent: !transient};
  }
  try {
    return {res, body: new Uint8Array(await res.arrayBuffer())};
  } catch (e) {
    return {error: `reading the body: ${e.message}`, permanent: false};
  }
}

/**
 * req: {url, range?, meta?, expected?, lod?, halo?, parent?, flags?}; signal: an AbortSignal or
 * undefined. netBytes counts every frame fetched for it (its ancestors' too). The bytes are the
 * caller's own (a copy of what the LRU keeps), free to be transferred.
 */
export async function fetchStored(req, signal) {
  const r = await storedFor(req, signal, false);
  return r.ok ? {...r, stored: {...r.stored, bytes: r.stored.bytes.slice()}} : r;
}

// One fetch per tile at a time in this worker (a region's tiles share ancestors; Chromium holds
// a second request for a URL until the first is done with its cache entry, and was seen to stall
// both). A shared fetch is aborted when every request waiting on it was. A tile asked for itself
// always goes to the network (the browser's cache answers repeats); the LRU serves ancestors.
const pending = new Map();  // request key -> {promise, ctrl, waiters}

function storedFor(req, signal, ancestor) {
  const key = keyOf(req);
  const hit = ancestor ? recent.get(key) : undefined;
  if (hit) {
    recent.delete(key);
    recent.set(key, hit);
    return Promise.resolve({ok: true, stored: hit, netBytes: 0});
  }
  if (signal?.aborted) return Promise.resolve({ok: false, error: 'cancelled', permanent: false});
  let job = pending.get(key);
  if (!job) {
    const ctrl = new AbortController();
    job = {ctrl, waiters: 0};
    job.promise = load(req, key, ctrl.signal).finally(() => {
      if (pending.get(key) === job) pending.delete(key);
    });
    pending.set(key, job);
  }
  job.waiters += 1;
  return new Promise((resolve) => {
    let done = false;
    const cancelled = () => {
      if (done) return;
      done = true;
      if (--job.waiters === 0) {
        job.ctrl.abort();
        if (pending.get(key) === job) pending.delete(key);
      }
      resolve({ok: false, error: 'cancelled', permanent: false});
    };
    signal?.addEventListener('abort', cancelled, {once: true});
    job.promise.then((r) => {
      if (done) return;
      done = true;
      signal?.removeEventListener('abort', cancelled);
      job.waiters -= 1;
      resolve(take(r));
    });
  });
}

// The bytes a shared fetch moved are counted by its first taker only.
function take(r) {
  const netBytes = r.netBytes ?? 0;
  if (r.ok) r.netBytes = 0;
  return {...r, netBytes};
}

async function load(req, key, signal) {
  const r = await fetchFrame(req, signal);
  if (!r.ok || !r.stored.predicted) {
    if (r.ok) remember(key, r.stored);
    return r;
  }
  if (!req.parent || !req.flags) return {ok: false, error: 'bad tile: predicted, but no parent and flags tiles', permanent: true};
  const [parent, flags] = await Promise.all([storedFor(req.parent, signal, true), storedFor(req.flags, signal, true)]);
  if (!parent.ok) return {...parent, error: `its parent tile: ${parent.error}`};
  if (!flags.ok) return {...flags, error: `its flags tile: ${flags.error}`};
  const s = r.stored;
  if (parent.stored.encoding !== s.encoding) return {ok: false, error: 'bad tile: its parent has another encoding', permanent: true};
  const u = unpredict(s.bytes, flags.stored.bytes, parent.stored.bytes, req.lod, req.halo, s.shape[3], s.encoding);
  if (!u.ok) return {ok: false, error: `bad tile: ${u.error}`, permanent: true};
  const stored = {...s, bytes: u.bytes, predicted: false};
  remember(key, stored);
  return {ok: true, stored, netBytes: r.netBytes + parent.netBytes + flags.netBytes};
}

async function fetchFrame(req, signal) {
  let got = await get(req, signal, 'default');
  // Chromium's HTTP cache can answer a range it holds with a 206 and an empty body (seen with
  // several workers asking for ranges of one pack at once): ask the server again, uncached.
  if (!got.error && req.range && got.body.length !== req.range[1] - req.range[0] + 1)
    got = await get(req, signal, 'no-store');
  if (got.error) return {ok: false, error: got.error, permanent: got.permanent};
  const {res, body} = got;
  let meta = req.meta;
  if (!meta) {
    const h = parseTileHeaders((name) => res.headers.get(name));
    if (!h.ok) return {ok: false, error: h.error, permanent: true};
    meta = h.meta;
  }
  const r = decodeStored(body, meta, decompress, req.expected);
  if (!r.ok) return {ok: false, error: `bad tile: ${r.error}`, permanent: true};
  return {ok: true, stored: r.stored, netBytes: body.length};
}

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
  const r = await storedFor(req, signal);
  return r.ok ? {...r, stored: {...r.stored, bytes: r.stored.bytes.slice()}} : r;
}

async function storedFor(req, signal) {
  const key = keyOf(req);
  const hit = recent.get(key);
  if (hit) {
    recent.delete(key);
    recent.set(key, hit);
    return {ok: true, stored: hit, netBytes: 0};
  }
  const r = await fetchFrame(req, signal);
  if (!r.ok || !r.stored.predicted) {
    if (r.ok) remember(key, r.stored);
    return r;
  }
  if (!req.parent || !req.flags) return {ok: false, error: 'bad tile: predicted, but no parent and flags tiles', permanent: true};
  const parent = await storedFor(req.parent, signal);
  if (!parent.ok) return {...parent, error: `its parent tile: ${parent.error}`};
  const flags = await storedFor(req.flags, signal);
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

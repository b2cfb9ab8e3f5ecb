// One tile request of a worker: fetch (with its Range, if any), check the status, read the
// metadata (given by the source, or the X-Tile-* headers), decompress and unshuffle. Shared by
// the decode worker (texture bytes) and the analysis worker (values). Never throws.
//   {ok: true, stored, netBytes} | {ok: false, error, permanent}
// Network errors, 5xx, 408 and 429 are transient; other 4xx and undecodable bytes are permanent.
import {decompress} from '../../node_modules/fzstd/esm/index.mjs';

import {decodeStored, parseTileHeaders} from './decode.js';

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

/** req: {url, range?, meta?, expected?}; signal: an AbortSignal or undefined. */
export async function fetchStored(req, signal) {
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

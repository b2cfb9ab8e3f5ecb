// Web Worker: fetches tiles and decodes them off the main thread, then transfers the arrays.
//
// Messages in:  {type: 'config', retries, backoffMs}
//               {type: 'fetch', req, url, range?, meta?, expected?: {shape, encoding}}
//               {type: 'cancel', req}                 aborts the request (and any back-off wait)
//               {type: 'time-decode', req, frames: [{body, meta, expected?}], repeat, inner}
//                  timing hook of bench/web/decode-bench.mjs: decodes frames already in memory with
//                  the same decodeTile + fzstd as a fetch; `repeat` timed samples, each decoding all
//                  frames `inner` times (so a sample outlasts the coarse timer of the page);
//                  only the times come back, so the bench measures this decode and nothing else
// Messages out: {type: 'fetching', req, attempt}      the HTTP request (attempt n) started
//               {type: 'tile', req, tile: {data, shape, min, max, encoding}, netBytes, ms}
//               {type: 'error', req, error, permanent, attempts}
//               {type: 'timed', req, ms: [per sample, all frames once], values, error?}
// Network errors, 5xx, 408 and 429 are retried with exponential back-off; other 4xx and
// undecodable bytes are permanent (retrying cannot help). A cancelled request sends nothing.
import {decompress} from '../../node_modules/fzstd/esm/index.mjs';

import {decodeTile, parseTileHeaders} from './decode.js';

const config = {
  retries: 3,
  backoffMs: 300
};
const running = new Map();  // req -> AbortController

const sleep = (ms, signal) => new Promise((resolve) => {
  const t = setTimeout(resolve, ms);
  signal.addEventListener('abort', () => {
    clearTimeout(t);
    resolve();
  }, {once: true});
});

async function errorDetail(res) {
  try {
    const j = JSON.parse(await res.text());
    return [j.error, j.detail].filter(Boolean).join(': ');
  } catch {
    return '';
  }
}

async function run(m) {
  const ctrl = new AbortController();
  running.set(m.req, ctrl);
  const {signal} = ctrl;
  const t0 = performance.now();
  const fail = (error, permanent, attempts) => {
    if (!signal.aborted) postMessage({type: 'error', req: m.req, error, permanent, attempts});
  };
  try {
    for (let attempt = 1;; ++attempt) {
      if (signal.aborted) return;
      postMessage({type: 'fetching', req: m.req, attempt});
      const retry = attempt <= config.retries;
      let res;
      try {
        const headers = m.range ? {Range: `bytes=${m.range[0]}-${m.range[1]}`} : undefined;
        res = await fetch(m.url, {signal, headers});
      } catch (e) {
        if (signal.aborted) return;
        if (retry) {
          await sleep(config.backoffMs * 2 ** (attempt - 1), signal);
          continue;
        }
        return fail(`network error: ${e.message}`, false, attempt);
      }
      if (!(res.ok || (m.range && res.status === 206))) {
        const transient = res.status >= 500 || res.status === 408 || res.status === 429;
        const detail = await errorDetail(res);
        if (transient && retry) {
          await sleep(config.backoffMs * 2 ** (attempt - 1), signal);
          continue;
        }
        return fail(`HTTP ${res.status}${detail ? ` (${detail})` : ''}`, !transient, attempt);
      }
      let body;
      try {
        body = new Uint8Array(await res.arrayBuffer());
      } catch (e) {
        if (signal.aborted) return;
        if (retry) continue;
        return fail(`reading the body: ${e.message}`, false, attempt);
      }
      let meta = m.meta;
      if (!meta) {
        const h = parseTileHeaders((name) => res.headers.get(name));
        if (!h.ok) return fail(h.error, true, attempt);
        meta = h.meta;
      }
      const r = decodeTile(body, meta, decompress, m.expected);
      if (!r.ok) return fail(`bad tile: ${r.error}`, true, attempt);
      if (signal.aborted) return;
      postMessage(
          {type: 'tile', req: m.req, tile: r.tile, netBytes: body.length, ms: performance.now() - t0},
          [r.tile.data.buffer],
      );
      return;
    }
  } catch (e) {
    fail(`decode worker: ${e && e.message ? e.message : e}`, true, 0);
  } finally {
    running.delete(m.req);
  }
}

function timeDecode(m) {
  const ms = [];
  const inner = Math.max(1, m.inner | 0);
  let values = 0;
  for (let r = 0; r < Math.max(1, m.repeat | 0); ++r) {
    let n = 0;
    const t0 = performance.now();
    for (let k = 0; k < inner; ++k) {
      for (const f of m.frames) {
        const res = decodeTile(f.body, f.meta, decompress, f.expected ?? null);
        if (!res.ok) return postMessage({type: 'timed', req: m.req, ms, values, error: res.error});
        n += res.tile.data.length;
      }
    }
    ms.push((performance.now() - t0) / inner);
    values = n / inner;
  }
  postMessage({type: 'timed', req: m.req, ms, values});
}

self.onmessage = (ev) => {
  const m = ev.data;
  if (m.type === 'config') {
    if (Number.isInteger(m.retries) && m.retries >= 0) config.retries = m.retries;
    if (Number.isFinite(m.backoffMs) && m.backoffMs >= 0) config.backoffMs = m.backoffMs;
  } else if (m.type === 'fetch') {
    run(m);
  } else if (m.type === 'time-decode') {
    timeDecode(m);
  } else if (m.type === 'cancel') {
    const c = running.get(m.req);
    if (c) c.abort();
  }
};

// predict.js against the C++ encoder's rule (docs/dataset-format.md "Predicted tiles"): a dense
// tile made by hand, its stream made by the rule, rebuilt exactly; bad sizes are refused.
import assert from 'node:assert/strict';
import test from 'node:test';

import {unpredict} from '../../src/core/predict.js';

function makeTile(lod, halo, C, encoding) {
  const size = {f32: 4, f16: 2, q16: 2, q8: 1}[encoding];
  const n = 2 ** lod, N = n + 2 * halo, P = n / 2 + 2 * halo;
  const Arr = {4: Uint32Array, 2: Uint16Array, 1: Uint8Array}[size];
  const parent = new Arr(P * P * P * C).map((_, i) => (i * 2654435761) >>> 0);
  const flags = new Uint8Array(N * N * N);
  const dense = new Arr(N * N * N * C);
  const up = (a) => Math.floor((a - halo) / 2) + halo;
  const clamp = (a) => Math.min(Math.max(a, halo), halo + n - 1);
  const stream = [];
  const skip = encoding === 'f32' || encoding === 'f16';
  for (let k = 0; k < N; ++k)
    for (let j = 0; j < N; ++j)
      for (let i = 0; i < N; ++i) {
        const v = i + N * (j + N * k), p = up(i) + P * (up(j) + P * up(k));
        const edge = halo && (i === 0 || j === N - 1);
        flags[v] = edge ? 2 : (v % 3 === 0 ? 1 : 0);
        for (let c = 0; c < C; ++c) {
          if (flags[v] & 2) continue;
          dense[v * C + c] = flags[v] & 1 ? parent[p * C + c] : ((v * 7919 + c) >>> 0);
          if (!(skip && flags[v] & 1)) stream.push(dense[v * C + c] ^ parent[p * C + c]);
        }
      }
  for (let k = 0; k < N; ++k)
    for (let j = 0; j < N; ++j)
      for (let i = 0; i < N; ++i) {
        const v = i + N * (j + N * k);
        if (!(flags[v] & 2)) continue;
        const s = clamp(i) + N * (clamp(j) + N * clamp(k));
        for (let c = 0; c < C; ++c) dense[v * C + c] = dense[s * C + c];
      }
  const bytes = (a) => new Uint8Array(a.buffer, a.byteOffset, a.byteLength);
  return {flags, parent: bytes(parent), dense: bytes(dense), stream: bytes(Arr.from(stream))};
}

test('unpredict rebuilds the dense tile for every encoding, halo and component count', () => {
  for (const encoding of ['f32', 'f16', 'q16', 'q8'])
    for (const halo of [0, 1])
      for (const C of [1, 3]) {
        const t = makeTile(2, halo, C, encoding);
        const r = unpredict(t.stream, t.flags, t.parent, 2, halo, C, encoding);
        assert.ok(r.ok, r.error);
        assert.deepEqual(r.bytes, t.dense, `${encoding} halo ${halo} C ${C}`);
      }
});

test('unpredict refuses a stream, flags or parent of the wrong size, and u8 tiles', () => {
  const t = makeTile(2, 1, 1, 'f32');
  assert.match(unpredict(t.stream.slice(4), t.flags, t.parent, 2, 1, 1, 'f32').error, /predicted stream of/);
  assert.match(unpredict(t.stream, t.flags.slice(1), t.parent, 2, 1, 1, 'f32').error, /flags tile of/);
  assert.match(unpredict(t.stream, t.flags, t.parent.slice(4), 2, 1, 1, 'f32').error, /parent tile of/);
  assert.match(unpredict(t.stream, t.flags, t.parent, 2, 1, 1, 'u8').error, /cannot be predicted/);
  assert.match(unpredict(t.stream, t.flags, t.parent, 0, 1, 1, 'f32').error, /LoD 0/);
});

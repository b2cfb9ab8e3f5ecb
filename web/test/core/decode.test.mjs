// Tile decoding against zstd frames made by the real `zstd` CLI and arrays encoded by hand.
import {decompress} from 'fzstd';
import assert from 'node:assert/strict';
import {execFileSync} from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import {test} from 'node:test';

import {decodeTile, dequantise, parseTileHeaders, unshuffle, zstdContentSize} from '../../src/core/decode.js';

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'cfdt-decode-'));
process.on('exit', () => fs.rmSync(tmp, {recursive: true, force: true}));

let seq = 0;
/** One zstd frame of `bytes`, made by the zstd command-line tool (records the content size). */
function zstdFrame(bytes) {
  const f = path.join(tmp, `in${seq++}`);
  fs.writeFileSync(f, bytes);
  return new Uint8Array(execFileSync('zstd', ['-q', '-c', '-3', f]));
}

function shuffle(bytes, size) {
  const n = bytes.length / size;
  const out = new Uint8Array(bytes.length);
  for (let i = 0; i < n; ++i)
    for (let b = 0; b < size; ++b) out[b * n + i] = bytes[i * size + b];
  return out;
}

const le = (typed) => new Uint8Array(typed.buffer, typed.byteOffset, typed.byteLength);
const ramp = (n, f) => Float32Array.from({length: n}, (_, i) => f(i));

test('f32 with shuffle: zstd CLI frame round-trips exactly', () => {
  const N = 4;  // lod 1 + halo 1
  const values = ramp(N ** 3, (i) => Math.sin(i) * 1000 + i / 7);
  const frame = zstdFrame(shuffle(le(values), 4));
  const r = decodeTile(frame, {shape: [N, N, N, 1], encoding: 'f32', shuffle: true, min: -1000, max: 1000}, decompress);
  assert.ok(r.ok, r.error);
  assert.deepEqual(Array.from(r.tile.data), Array.from(values));
});

test('f32 vector tile keeps the interleaved component order', () => {
  const N = 3;
  const values = ramp(N ** 3 * 3, (i) => (i % 3) * 100 + Math.floor(i / 3));
  const frame = zstdFrame(le(values));
  const r = decodeTile(frame, {shape: [N, N, N, 3], encoding: 'f32', shuffle: false, min: 0, max: 300}, decompress);
  assert.ok(r.ok, r.error);
  assert.equal(r.tile.data[3 * 5 + 2], 200 + 5);  // voxel 5, component z
});

test('q16 and q8 dequantise with the tile min/max', () => {
  const N = 2;
  const min = -4;
  const max = 12;
  const q16 = Uint16Array.from([0, 65535, 32768, 1, 100, 65534, 7, 40000]);
  const r16 = decodeTile(
      zstdFrame(shuffle(le(q16), 2)), {shape: [N, N, N, 1], encoding: 'q16', shuffle: true, min, max}, decompress);
  assert.ok(r16.ok, r16.error);
  q16.forEach((q, i) => assert.ok(Math.abs(r16.tile.data[i] - (min + (q * (max - min)) / 65535)) < 1e-5));
  assert.equal(r16.tile.data[0], -4);
  assert.ok(Math.abs(r16.tile.data[1] - 12) < 1e-6);

  const q8 = Uint8Array.from([0, 255, 128, 1, 2, 3, 254, 77]);
  const r8 = decodeTile(zstdFrame(q8), {shape: [N, N, N, 1], encoding: 'q8', shuffle: false, min, max}, decompress);
  assert.ok(r8.ok, r8.error);
  q8.forEach((q, i) => assert.ok(Math.abs(r8.tile.data[i] - (min + (q * (max - min)) / 255)) < 1e-5));
});

test('q8 with max == min gives min everywhere (no division by the range)', () => {
  const out = dequantise(new Uint8Array(8), 'q8', 3.5, 3.5);
  assert.deepEqual(Array.from(out), new Array(8).fill(3.5));
});

test('f16 known bit patterns', () => {
  const h = Uint16Array.from([0x3c00, 0xc000, 0x3800, 0x7bff, 0x0001, 0x8000, 0x0400, 0x3555]);
  const r = decodeTile(zstdFrame(shuffle(le(h), 2)), {shape: [2, 2, 2, 1], encoding: 'f16', shuffle: true}, decompress);
  assert.ok(r.ok, r.error);
  const d = r.tile.data;
  assert.equal(d[0], 1);
  assert.equal(d[1], -2);
  assert.equal(d[2], 0.5);
  assert.equal(d[3], 65504);
  assert.equal(d[4], 2 ** -24);
  assert.ok(Object.is(d[5], -0));
  assert.equal(d[6], 2 ** -14);
  assert.ok(Math.abs(d[7] - 0.33325) < 1e-4);
});

test('u8 flags stay bytes', () => {
  const flags = Uint8Array.from({length: 27}, (_, i) => i % 4);
  const r = decodeTile(zstdFrame(flags), {shape: [3, 3, 3, 1], encoding: 'u8', shuffle: false}, decompress);
  assert.ok(r.ok, r.error);
  assert.ok(r.tile.data instanceof Uint8Array);
  assert.deepEqual(Array.from(r.tile.data), Array.from(flags));
});

test('unshuffle is the inverse of shuffle', () => {
  const src = Uint8Array.from({length: 24}, (_, i) => (i * 37) & 255);
  for (const size of [1, 2, 4]) assert.deepEqual(Array.from(unshuffle(shuffle(src, size), size)), Array.from(src));
});

test('bad input is reported, not thrown', () => {
  const good = zstdFrame(le(new Float32Array(8)));
  const meta = {shape: [2, 2, 2, 1], encoding: 'f32', shuffle: false};
  const cases = [
    [new Uint8Array([1, 2, 3, 4, 5, 6, 7]), meta, /bad magic/],
    [good.subarray(0, 4), meta, /too short/],
    [good, {...meta, shape: [3, 3, 3, 1]}, /holds 32 bytes, expected 108/],
    [good, {...meta, encoding: 'f64'}, /unknown encoding/],
    [good, {...meta, shape: [2, 2, 4, 1]}, /not cubic/],
    [good, {...meta, encoding: 'q8', shape: [2, 2, 2, 4]}, /needs the tile min\/max/],
  ];
  for (const [bytes, m, re] of cases) {
    const r = decodeTile(bytes, m, decompress);
    assert.equal(r.ok, false);
    assert.match(r.error, re);
  }
  // A corrupted block: same header (content size matches), garbage after it.
  const broken = good.slice();
  for (let i = 8; i < broken.length; ++i) broken[i] ^= 0x5a;
  const r = decodeTile(broken, meta, decompress);
  assert.equal(r.ok, false);
  // The manifest's expectation is checked too.
  const r2 = decodeTile(good, meta, decompress, {shape: [4, 4, 4, 1], encoding: 'f32'});
  assert.match(r2.error, /manifest says 4x4x4x1/);
});

test('zstdContentSize reads every field size', () => {
  for (const n of [0, 1, 255, 256, 65791, 65792, 1 << 20]) {
    const r = zstdContentSize(zstdFrame(new Uint8Array(n)));
    assert.ok(r.ok, r.error);
    assert.equal(r.size, n);
  }
});

test('parseTileHeaders', () => {
  const h = (o) => (name) => (name in o ? o[name] : null);
  const r = parseTileHeaders(h({
    'X-Tile-Shape': '34,34,34,3',
    'X-Tile-Encoding': 'q16',
    'X-Tile-Shuffle': '1',
    'X-Tile-Min': '-1.5',
    'X-Tile-Max': '2e3'
  }));
  assert.deepEqual(r.meta, {shape: [34, 34, 34, 3], encoding: 'q16', shuffle: true, predicted: false, min: -1.5, max: 2000});
  assert.match(parseTileHeaders(h({'X-Tile-Encoding': 'f32'})).error, /missing X-Tile-Shape/);
  assert.match(
      parseTileHeaders(h({'X-Tile-Shape': '3,3,3', 'X-Tile-Encoding': 'f32'})).error, /X-Tile-Shape: expected 4/);
  assert.match(
      parseTileHeaders(h({'X-Tile-Shape': '3,3,3,1', 'X-Tile-Encoding': 'f32', 'X-Tile-Shuffle': 'yes'})).error,
      /X-Tile-Shuffle/);
  assert.match(
      parseTileHeaders(h({'X-Tile-Shape': '3,3,3,1', 'X-Tile-Encoding': 'f32', 'X-Tile-Min': 'abc'})).error,
      /not numbers/);
});

test('decompress gets the frame only: fzstd 0.1.1 stringifies an output buffer (14x slower)', () => {
  const values = new Float32Array(4 * 4 * 4).map((_, i) => i * 0.5);
  const calls = [];
  const spy = (...a) => {
    calls.push(a.length);
    return decompress(...a);
  };
  const r = decodeTile(zstdFrame(le(values)), {shape: [4, 4, 4, 1], encoding: 'f32', shuffle: false}, spy);
  assert.ok(r.ok, r.error);
  assert.deepEqual(calls, [1]);
  assert.deepEqual(Array.from(r.tile.data), Array.from(values));
  // fzstd returns a view 12 bytes into its own buffer; flags (u8) must come back as a whole array.
  const flags = new Uint8Array(27).map((_, i) => i & 3);
  const f = decodeTile(zstdFrame(flags), {shape: [3, 3, 3, 1], encoding: 'u8', shuffle: false}, spy);
  assert.ok(f.ok, f.error);
  assert.equal(f.tile.data.byteOffset, 0);
  assert.equal(f.tile.data.buffer.byteLength, 27);
  assert.deepEqual(Array.from(f.tile.data), Array.from(flags));
});

test('dequantise gives the same values from aligned and unaligned bytes', () => {
  const f = new Float32Array([1.5, -2.25, 3e30, 1e-40, 0]);
  const h = new Uint16Array([0x3c00, 0xc000, 0x7bff, 0x0001, 0]);
  const q = new Uint16Array([0, 1, 32768, 65534, 65535]);
  for (const [enc, typed, min, max] of [
           ['f32', f, 0, 0], ['f16', h, 0, 0], ['q16', q, -1, 3], ['q8', new Uint8Array([0, 7, 255]), 2, 4]]) {
    const bytes = le(typed);
    const shifted = new Uint8Array(bytes.length + 1);
    shifted.set(bytes, 1);
    const a = dequantise(bytes, enc, min, max);
    const b = dequantise(shifted.subarray(1), enc, min, max);
    assert.ok(a instanceof Float32Array && b instanceof Float32Array);
    assert.deepEqual(Array.from(b), Array.from(a), enc);
    assert.equal(a.byteOffset, 0);
    assert.equal(a.buffer.byteLength, typed.length * 4, `${enc}: an array of its own (transferable)`);
  }
  assert.deepEqual(Array.from(dequantise(le(f), 'f32', 0, 0)), Array.from(f));
});

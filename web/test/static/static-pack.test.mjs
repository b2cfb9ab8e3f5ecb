// docker/nginx/static-pack.conf on loopback over a real dataset (cfdtiles-synth +
// cfdtiles-preprocess build): every tile's Range request into tiles.pack returns 206 with
// exactly the frame its tiles.idx entry names (parsed by the client's parseIndex, checked against
// the manifest); CORS headers and preflight; the manifest as JSON with revalidation.
// Skips (with the reason) when nginx or the binaries are missing.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import {after, before, describe, it} from 'node:test';

import {createStaticSource, parseIndex} from '../../src/core/static-source.js';
import {makeDataset, missingPrerequisites, WEB_DIR} from '../browser/launch.mjs';

import {missingNginx, startNginx} from './nginx.mjs';

const why = missingNginx() || missingPrerequisites(['cfdtiles-preprocess', 'cfdtiles-synth']);
if (why) console.log(`# nginx static-pack tests skipped: ${why}`);

describe('static-pack.conf: a dataset from nginx with Range requests', {skip: why || false, timeout: 120000}, () => {
  let ds;
  let nginx;
  let base;
  let index;
  let pack;
  let manifest;
  let series;  // a dataset of 3 times, beside the other

  before(async () => {
    ds = await makeDataset(
        {name: 'town', synth: ['--cells', '20,16,10', '--buildings', '2'], regionSize: 50, maxLod: 2});
    series = await makeDataset({
      name: 'series',
      synth: ['--cells', '20,16,10', '--times', '3'],
      regionSize: 50,
      maxLod: 2,
      build: ['--times', 'all'],
    });
    fs.renameSync(series.dir, path.join(ds.root, 'series'));
    nginx =
        await startNginx('static-pack.conf', {'/srv/cfdtiles/web': WEB_DIR, '/srv/cfdtiles/datasets/': `${ds.root}/`});
    base = `${nginx.url}datasets/town/`;
    index = parseIndex(fs.readFileSync(path.join(ds.dir, 'tiles.idx')));
    assert.ok(index.ok, index.error);
    pack = fs.readFileSync(path.join(ds.dir, 'tiles.pack'));
    manifest = JSON.parse(fs.readFileSync(path.join(ds.dir, 'manifest.json'), 'utf8'));
  });

  after(async () => {
    if (nginx) await nginx.close();
    if (ds) ds.cleanup();
    if (series) series.cleanup();
  });

  it('parses tiles.idx like PackReader: one entry per region x quantity x lod, frames inside the pack', () => {
    const q = manifest.quantities.length;
    assert.equal(index.entries.length, manifest.regions.length * q * (manifest.max_lod + 1));
    assert.equal(index.packBytes, pack.length);
    for (const r of manifest.regions) {
      manifest.quantities.forEach((quant, qi) => {
        for (let lod = 0; lod <= manifest.max_lod; ++lod) {
          const e = index.entries.find((x) => x.region === r.id && x.quantity === qi && x.lod === lod);
          assert.ok(e, `entry ${r.id}/${quant.name}/${lod}`);
          assert.equal(e.stored, r.tiles[quant.name].bytes[lod], 'stored size = manifest tiles bytes');
          assert.equal(e.encoding, quant.encoding);
        }
      });
    }
  });

  it('refuses damaged index bytes with a message, never throws', () => {
    const good = fs.readFileSync(path.join(ds.dir, 'tiles.idx'));
    const cut = parseIndex(good.subarray(0, good.length - 1));
    assert.equal(cut.ok, false);
    assert.match(cut.error, /bytes, expected/);
    const magic = Buffer.from(good);
    magic[0] = 0x58;
    assert.match(parseIndex(magic).error, /magic/);
    const swapped = Buffer.from(good);  // entries 0 and 1 swapped: keys no longer ascend
    good.copy(swapped, 64, 128, 192);
    good.copy(swapped, 128, 64, 128);
    assert.match(parseIndex(swapped).error, /ascend/);
    const enc = Buffer.from(good);
    enc[64 + 7] = 9;
    assert.match(parseIndex(enc).error, /encoding id 9/);
    assert.equal(parseIndex(new Uint8Array(10)).ok, false);
  });

  it('serves manifest.json as JSON and tiles.idx whole, with CORS and revalidation headers', async () => {
    const m = await fetch(`${base}manifest.json`);
    assert.equal(m.status, 200);
    assert.match(m.headers.get('content-type'), /^application\/json/);
    assert.equal(m.headers.get('access-control-allow-origin'), '*');
    assert.match(m.headers.get('access-control-expose-headers'), /Content-Range/);
    assert.equal(m.headers.get('cache-control'), 'no-cache');
    assert.deepEqual(await m.json(), manifest);
    const etag = m.headers.get('etag');
    assert.ok(etag, 'manifest ETag');
    const again = await fetch(`${base}manifest.json`, {headers: {'If-None-Match': etag}});
    assert.equal(again.status, 304);
    const idx = await fetch(`${base}tiles.idx`);
    assert.equal(idx.status, 200);
    assert.deepEqual(Buffer.from(await idx.arrayBuffer()), fs.readFileSync(path.join(ds.dir, 'tiles.idx')));
  });

  it('serves the web client, its ES modules as JavaScript', async () => {
    const page = await fetch(`${nginx.url}index.html`);
    assert.equal(page.status, 200);
    assert.match(page.headers.get('content-type'), /^text\/html/);
    for (const m of ['src/core/static-source.js', 'node_modules/fzstd/esm/index.mjs']) {
      const r = await fetch(`${nginx.url}${m}`);
      assert.equal(r.status, 200, m);
      assert.match(r.headers.get('content-type'), /javascript/, m);
    }
  });

  it('answers a CORS preflight for Range from another origin', async () => {
    const r = await fetch(`${base}tiles.pack`, {
      method: 'OPTIONS',
      headers: {
        Origin: 'http://viewer.example',
        'Access-Control-Request-Method': 'GET',
        'Access-Control-Request-Headers': 'range'
      },
    });
    assert.equal(r.status, 204);
    assert.equal(r.headers.get('access-control-allow-origin'), '*');
    assert.match(r.headers.get('access-control-allow-headers'), /Range/);
  });

  it('every tile request of the static source is a 206 with exactly the entry\'s frame', async () => {
    const src = createStaticSource(base);
    assert.deepEqual(await src.listDatasets(), [{name: 'town'}]);
    assert.deepEqual(await src.loadManifest('town'), manifest);
    for (const e of index.entries) {
      const q = manifest.quantities[e.quantity];
      const req = src.tileRequest('town', {region: e.region, quantity: q.name, lod: e.lod});
      assert.equal(req.url, `${base}tiles.pack`);
      assert.deepEqual(req.range, [e.offset, e.offset + e.stored - 1]);
      const n = (1 << e.lod) + 2 * manifest.halo;
      assert.deepEqual(req.meta, {
        shape: [n, n, n, q.kind === 'flags' ? 1 : q.components],
        encoding: e.encoding,
        shuffle: e.shuffle,
        predicted: e.predicted,
        min: e.min,
        max: e.max
      });
      const res = await fetch(req.url, {headers: {Range: `bytes=${req.range[0]}-${req.range[1]}`}});
      assert.equal(res.status, 206);
      assert.equal(res.headers.get('content-range'), `bytes ${e.offset}-${e.offset + e.stored - 1}/${pack.length}`);
      const body = Buffer.from(await res.arrayBuffer());
      assert.equal(body.length, e.stored);
      assert.ok(body.equals(pack.subarray(e.offset, e.offset + e.stored)), `bytes of ${e.region}/${q.name}/${e.lod}`);
      assert.equal(body.readUInt32LE(0), 0xfd2fb528, 'a zstd frame starts there');
    }
    assert.equal(src.geometryUrl('town', manifest), `${base}geometry.glb`);
    const glb = await fetch(src.geometryUrl('town', manifest));
    assert.equal(glb.status, 200);
    assert.equal(glb.headers.get('content-type'), 'model/gltf-binary');
  });

  it('a dataset of several times: each time\'s tile from its own index entry', async () => {
    const dir = path.join(ds.root, 'series');
    const m = JSON.parse(fs.readFileSync(path.join(dir, 'manifest.json'), 'utf8'));
    const idx = parseIndex(fs.readFileSync(path.join(dir, 'tiles.idx')));
    const seriesPack = fs.readFileSync(path.join(dir, 'tiles.pack'));
    assert.deepEqual(m.times, ['1', '2', '3']);
    const src = createStaticSource(`${nginx.url}datasets/series/`);
    assert.deepEqual(await src.loadManifest('series'), m);
    const r = m.regions[1];
    const frames = new Set();
    for (const [t, name] of m.times.entries()) {
      const e = idx.entries.find((x) => x.time === t && x.region === r.id && x.quantity === 0 && x.lod === 2);
      const req = src.tileRequest('series', {region: r.id, quantity: m.quantities[0].name, lod: 2, time: name});
      assert.deepEqual(req.range, [e.offset, e.offset + e.stored - 1], `time ${name}`);
      assert.equal(req.meta.min, e.min);
      const res = await fetch(req.url, {headers: {Range: `bytes=${req.range[0]}-${req.range[1]}`}});
      const body = Buffer.from(await res.arrayBuffer());
      assert.ok(body.equals(seriesPack.subarray(e.offset, e.offset + e.stored)));
      frames.add(body.toString('base64'));
    }
    assert.equal(frames.size, 3, 'three times, three different frames');
    // No time: the first; a time the dataset does not have: the request the worker reports as bad.
    assert.deepEqual(src.tileRequest('series', {region: r.id, quantity: m.quantities[0].name, lod: 2}).range,
                     src.tileRequest('series', {region: r.id, quantity: m.quantities[0].name, lod: 2, time: '1'}).range);
    assert.match(src.tileRequest('series', {region: r.id, quantity: m.quantities[0].name, lod: 2, time: '9'}).url, /#missing/);
  });

  it('names the file and the problem when the dataset is missing or damaged', async () => {
    const missing = createStaticSource(`${nginx.url}datasets/nothing/`);
    await assert.rejects(missing.loadManifest('nothing'), /dataset 'nothing' manifest: HTTP 404/);
    const bad = path.join(ds.root, 'bad');
    fs.mkdirSync(bad);
    fs.copyFileSync(path.join(ds.dir, 'manifest.json'), path.join(bad, 'manifest.json'));
    fs.writeFileSync(path.join(bad, 'tiles.idx'), fs.readFileSync(path.join(ds.dir, 'tiles.idx')).subarray(0, 100));
    await assert.rejects(
        createStaticSource(`${nginx.url}datasets/bad/`).loadManifest('bad'),
        /dataset 'bad' tiles.idx: 100 bytes, expected/);
    // An index that parses but disagrees with the manifest (one tile's size changed).
    const m = JSON.parse(fs.readFileSync(path.join(ds.dir, 'manifest.json'), 'utf8'));
    m.regions[0].tiles.p.bytes[1] += 1;
    fs.writeFileSync(path.join(bad, 'manifest.json'), JSON.stringify(m));
    fs.copyFileSync(path.join(ds.dir, 'tiles.idx'), path.join(bad, 'tiles.idx'));
    await assert.rejects(
        createStaticSource(`${nginx.url}datasets/bad/`).loadManifest('bad'),
        new RegExp(`tiles.idx: region ${m.regions[0].id} p lod 1: \\d+ bytes, manifest says`));
  });
});

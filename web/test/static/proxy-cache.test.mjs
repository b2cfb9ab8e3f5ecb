// docker/nginx/proxy-cache.conf on loopback in front of a real cfdtiles-serve: a tile's second
// fetch is a cache HIT that never reaches the server, with the server's ETag and bytes; the
// manifest (no-cache) is not stored and is revalidated with If-None-Match; a Range reaches the
// server and comes back as that range, cached apart from the whole tile.
// Skips (with the reason) when nginx or the binaries are missing.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import {after, before, describe, it} from 'node:test';

import {parseIndex} from '../../src/core/static-source.js';
import {makeDataset, missingPrerequisites, startServer} from '../browser/launch.mjs';

import {missingNginx, startNginx} from './nginx.mjs';

const why = missingNginx() || missingPrerequisites(['cfdtiles-serve', 'cfdtiles-preprocess', 'cfdtiles-synth']);
if (why) console.log(`# nginx proxy-cache tests skipped: ${why}`);

describe(
    'proxy-cache.conf: nginx caching proxy in front of cfdtiles-serve', {skip: why || false, timeout: 120000}, () => {
      let ds;
      let server;
      let nginx;
      let entries;
      let pack;
      let manifest;

      before(async () => {
        ds = await makeDataset({name: 'town', synth: ['--cells', '20,16,10'], regionSize: 50, maxLod: 2});
        server = await startServer({datasetDirs: {town: ds.dir}});
        const upstream = new URL(server.url).host;
        nginx = await startNginx(
            'proxy-cache.conf', {'cfdtiles:8080': upstream, '/var/cache/nginx/cfdtiles': '@PREFIX@/cache'});
        const idx = parseIndex(fs.readFileSync(path.join(ds.dir, 'tiles.idx')));
        assert.ok(idx.ok, idx.error);
        entries = idx.entries;
        pack = fs.readFileSync(path.join(ds.dir, 'tiles.pack'));
        manifest = JSON.parse(fs.readFileSync(path.join(ds.dir, 'manifest.json'), 'utf8'));
      });

      after(async () => {
        if (nginx) await nginx.close();
        if (server) await server.close();
        if (ds) ds.cleanup();
      });

      // The server writes its access log line after the response is on its way: wait (up to 2 s)
      // for the count expected, then report what is there.
      const upstreamHits = async (target, expected = 0) => {
        const count = () => server.accessLog().filter((t) => t === target).length;
        for (let k = 0; k < 100 && count() < expected; ++k) await new Promise((r) => setTimeout(r, 20));
        return count();
      };
      const tilePath = (e) => `/api/datasets/town/tiles/${e.region}/${manifest.quantities[e.quantity].name}/${e.lod}`;

      it('serves a tile from the cache the second time, same bytes and ETag as the server', async () => {
        const e = entries.find((x) => x.lod === 2 && x.quantity === 0);
        const target = tilePath(e);
        const direct = await fetch(`${server.url}${target.slice(1)}`);
        const first = await fetch(`${nginx.url}${target.slice(1)}`);
        assert.equal(first.status, 200);
        assert.equal(first.headers.get('x-cache-status'), 'MISS');
        const firstBody = Buffer.from(await first.arrayBuffer());
        const second = await fetch(`${nginx.url}${target.slice(1)}`);
        assert.equal(second.status, 200);
        assert.equal(second.headers.get('x-cache-status'), 'HIT');
        const secondBody = Buffer.from(await second.arrayBuffer());
        const frame = pack.subarray(e.offset, e.offset + e.stored);
        assert.ok(firstBody.equals(frame) && secondBody.equals(frame), 'the stored frame both times');
        assert.ok(Buffer.from(await direct.arrayBuffer()).equals(frame));
        assert.equal(second.headers.get('etag'), `"${e.xxh64}"`, 'ETag = XXH64 of the frame (index entry)');
        assert.equal(second.headers.get('etag'), direct.headers.get('etag'));
        for (const h of ['x-tile-shape', 'x-tile-encoding', 'x-tile-min', 'x-tile-max', 'cache-control'])
          assert.equal(second.headers.get(h), direct.headers.get(h), h);
        assert.equal(await upstreamHits(target, 2), 2, 'the server saw the direct fetch and the MISS only');
        const cond = await fetch(`${nginx.url}${target.slice(1)}`, {headers: {'If-None-Match': `"${e.xxh64}"`}});
        assert.equal(cond.status, 304);
        assert.equal(await upstreamHits(target, 2), 2, 'a conditional request is answered from the cache');
      });

      it('does not store the no-cache manifest and revalidates it with If-None-Match', async () => {
        const target = '/api/datasets/town';
        const before = await upstreamHits(target);
        const a = await fetch(`${nginx.url}api/datasets/town`);
        assert.equal(a.status, 200);
        assert.equal(a.headers.get('cache-control'), 'no-cache');
        assert.equal(a.headers.get('x-cache-status'), 'BYPASS');
        assert.deepEqual(await a.json(), manifest);
        const etag = a.headers.get('etag');
        assert.ok(etag);
        const b = await fetch(`${nginx.url}api/datasets/town`, {headers: {'If-None-Match': etag}});
        assert.equal(b.status, 304);
        assert.equal(b.headers.get('x-cache-status'), 'BYPASS');
        assert.equal(await upstreamHits(target, before + 2) - before, 2, 'both requests reached the server');
        const c = await fetch(`${nginx.url}api/datasets/town`, {headers: {'If-None-Match': '"0000000000000000"'}});
        assert.equal(c.status, 200, 'a stale ETag gets the manifest');
      });

      it('passes a Range through and caches the 206 apart from the whole tile', async () => {
        const e = entries.find((x) => x.lod === 1 && x.quantity === 0 && x.stored > 20);
        const target = tilePath(e);
        const range = {Range: 'bytes=4-11'};
        const r1 = await fetch(`${nginx.url}${target.slice(1)}`, {headers: range});
        assert.equal(r1.status, 206);
        assert.equal(r1.headers.get('content-range'), `bytes 4-11/${e.stored}`);
        assert.ok(Buffer.from(await r1.arrayBuffer()).equals(pack.subarray(e.offset + 4, e.offset + 12)));
        assert.equal(await upstreamHits(target, 1), 1, 'the range went to the server');
        const r2 = await fetch(`${nginx.url}${target.slice(1)}`, {headers: range});
        assert.equal(r2.status, 206);
        assert.equal(r2.headers.get('x-cache-status'), 'HIT');
        assert.ok(Buffer.from(await r2.arrayBuffer()).equals(pack.subarray(e.offset + 4, e.offset + 12)));
        const whole = await fetch(`${nginx.url}${target.slice(1)}`);
        assert.equal(whole.status, 200, 'a whole-tile request is not answered with the cached range');
        assert.ok(Buffer.from(await whole.arrayBuffer()).equals(pack.subarray(e.offset, e.offset + e.stored)));
        assert.equal(await upstreamHits(target, 2), 2);
      });

      it('passes the server\'s 404 for an unknown tile through', async () => {
        const r = await fetch(`${nginx.url}api/datasets/town/tiles/999999/p/0`);
        assert.equal(r.status, 404);
      });
    });

import assert from 'node:assert/strict';
import {describe, it} from 'node:test';

import {parseGLB} from '../../src/render/glb.js';

import {buildGLB} from './glb-builder.mjs';

const quad = {
  positions: [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0],
  indices: [0, 1, 2, 0, 2, 3]
};

describe('GLB parser', () => {
  it('reads positions and uint32 / uint16 indices', () => {
    for (const indexType of ['uint32', 'uint16']) {
      const r = parseGLB(buildGLB({...quad, indexType}));
      assert.equal(r.ok, true, r.error);
      assert.deepEqual([...r.positions], quad.positions);
      assert.deepEqual([...r.indices], quad.indices);
      assert.equal(r.triangles, 2);
    }
  });
  it('makes indices for non-indexed triangles', () => {
    const r = parseGLB(buildGLB({positions: quad.positions.slice(0, 9)}));
    assert.equal(r.ok, true, r.error);
    assert.deepEqual([...r.indices], [0, 1, 2]);
  });
  it('applies node translations', () => {
    const r = parseGLB(buildGLB({...quad, translation: [10, -5, 2.5]}));
    assert.equal(r.ok, true);
    assert.deepEqual([...r.positions.slice(0, 6)], [10, -5, 2.5, 11, -5, 2.5]);
  });
  it('reports bad input without throwing', () => {
    const good = buildGLB(quad);
    const cases = [
      [null, /not an ArrayBuffer/],
      [new ArrayBuffer(8), /too short/],
      [
        (() => {
          const b = good.slice(0);
          new DataView(b).setUint32(0, 0x12345678, true);
          return b;
        })(),
        /bad magic/
      ],
      [
        (() => {
          const b = good.slice(0);
          new DataView(b).setUint32(4, 1, true);
          return b;
        })(),
        /version 1/
      ],
      [good.slice(0, good.byteLength - 8), /header says/],
      [buildGLB({...quad, indices: [0, 1, 7]}), /index 7 out of range/],
      [buildGLB({...quad, indices: [0, 1]}), /multiple of 3/],
    ];
    for (const [input, re] of cases) {
      const r = parseGLB(input);
      assert.equal(r.ok, false);
      assert.match(r.error, re);
    }
  });
  it('never throws on truncated or corrupted bytes', () => {
    const good = new Uint8Array(buildGLB(quad));
    let seed = 12345;
    const rand = () => ((seed = (seed * 1103515245 + 12345) >>> 0) / 2 ** 32);
    for (let i = 0; i < 400; ++i) {
      const b = good.slice(0, i % 2 ? good.length : Math.floor(rand() * good.length));
      for (let k = 0; k < 4; ++k) b[Math.floor(rand() * b.length)] = Math.floor(rand() * 256);
      // Keep the header length consistent half the time so the chunk parser is reached.
      if (i % 3 === 0 && b.length >= 12) new DataView(b.buffer).setUint32(8, b.length, true);
      const r = parseGLB(b.buffer);
      assert.equal(typeof r.ok, 'boolean');
      if (!r.ok) assert.equal(typeof r.error, 'string');
    }
  });
});

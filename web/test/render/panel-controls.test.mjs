import assert from 'node:assert/strict';
import {describe, it} from 'node:test';

import {axisSlice, barbFilterFrom} from '../../src/render/panel-controls.js';

describe('panel helpers', () => {
  it('axis slices keep the side below the position (or above when flipped)', () => {
    const s = axisSlice('y', 12.5);
    assert.deepEqual(s, {normal: [0, 1, 0], d: -12.5});
    const keep = (p, sl) => sl.normal[0] * p[0] + sl.normal[1] * p[1] + sl.normal[2] * p[2] + sl.d <= 0;
    assert.equal(keep([0, 10, 0], s), true);
    assert.equal(keep([0, 13, 0], s), false);
    assert.equal(keep([0, 13, 0], axisSlice('y', 12.5, true)), true);
  });
  it('barb filters include only the switched-on ranges, ordered', () => {
    const ui =
        {xOn: true, xMin: 3, xMax: -1, yOn: false, yMin: 0, yMax: 1, zOn: false, magOn: true, magMin: 0, magMax: 2};
    assert.deepEqual(barbFilterFrom(ui), {x: [-1, 3], mag: [0, 2]});
  });
});

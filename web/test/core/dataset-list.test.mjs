// The server's dataset list: names or objects; datasets it lists as unavailable are not offered.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {normaliseDatasetList} from '../../src/core/source.js';

test('unavailable datasets are left out, the rest kept in order', () => {
  const warn = console.warn;
  const warned = [];
  console.warn = (m) => warned.push(m);
  try {
    const list = normaliseDatasetList([
      {name: 'a', status: 'ok'}, {name: 'bad', status: 'unavailable', error: 'x/tiles.pack: truncated'}, 'c',
    ]);
    assert.deepEqual(list.map((d) => d.name), ['a', 'c']);
    assert.equal(warned.length, 1);
    assert.match(warned[0], /bad.*tiles\.pack/);
  } finally {
    console.warn = warn;
  }
  assert.throws(() => normaliseDatasetList([{}]), /expected a name/);
  assert.throws(() => normaliseDatasetList({}), /expected a list/);
});

// Manifest validation: a good manifest passes; each kind of damage is reported with the path of
// the bad property.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {validateManifest, viewableQuantities} from '../../src/core/manifest.js';

import {makeManifest} from './fixtures.mjs';

const good = () => makeManifest({dims: [3, 2, 2], maxLod: 2, kinds: ['scalar', 'vector']});

test('a generated manifest is valid', () => {
  const r = validateManifest(good());
  assert.equal(r.ok, true, r.error);
  assert.deepEqual(viewableQuantities(r.manifest).map((q) => q.name), ['p', 'U1']);
});

const cases = [
  ['not an object', () => 42, 'manifest: expected an object'],
  [
    'format',
    (m) => {
      m.format = 'x';
    },
    'manifest.format: expected \'cfdtiles-dataset\''
  ],
  [
    'version',
    (m) => {
      m.version = 3;
    },
    'manifest.version: expected 1 or 2 (this client reads format versions 1 and 2), got 3'
  ],
  [
    'bounds',
    (m) => {
      m.bounds.min = [0, 0];
    },
    'manifest.bounds.min: expected 3 numbers'
  ],
  [
    'bounds order',
    (m) => {
      m.bounds.max[1] = -5;
    },
    'manifest.bounds.max: component 1 (-5) is below min (0)'
  ],
  [
    'origin',
    (m) => {
      m.origin = [0, 'a', 0];
    },
    'manifest.origin: expected 3 numbers'
  ],
  [
    'dims',
    (m) => {
      m.grid.dims = [3, 0, 2];
    },
    'manifest.grid.dims: expected 3 positive integers'
  ],
  [
    'region size',
    (m) => {
      m.grid.region_size = [1, -1, 1];
    },
    'manifest.grid.region_size: expected 3 positive numbers'
  ],
  [
    'max_lod',
    (m) => {
      m.max_lod = 16;
    },
    'manifest.max_lod: expected an integer in [0, 15]'
  ],
  [
    'halo',
    (m) => {
      m.halo = 2;
    },
    'manifest.halo: expected an integer in [0, 1]'
  ],
  [
    'no quantities',
    (m) => {
      m.quantities = [];
    },
    'manifest.quantities: expected at least one quantity'
  ],
  [
    'quantity kind',
    (m) => {
      m.quantities[0].kind = 'tensor';
    },
    'manifest.quantities[0].kind: expected one of scalar, vector, flags'
  ],
  [
    'components',
    (m) => {
      m.quantities[1].components = 1;
    },
    'manifest.quantities[1].components: expected 3 for kind vector'
  ],
  [
    'encoding',
    (m) => {
      m.quantities[0].encoding = 'f64';
    },
    'manifest.quantities[0].encoding: expected one of f32, f16, q16, q8, u8'
  ],
  [
    'u8 on a scalar',
    (m) => {
      m.quantities[0].encoding = 'u8';
    },
    'manifest.quantities[0].encoding: \'u8\' is only for flags'
  ],
  [
    'vector min',
    (m) => {
      m.quantities[1].min = [1, 2, 3];
    },
    'manifest.quantities[1].min: expected 4 numbers'
  ],
  [
    'duplicate',
    (m) => {
      m.quantities[1].name = 'p';
    },
    'manifest.quantities[1].name: duplicate name \'p\''
  ],
  [
    'flags not last',
    (m) => {
      m.quantities.reverse();
    },
    'manifest.quantities[0]: \'_flags\' must be the last quantity'
  ],
  [
    'region bounds',
    (m) => {
      m.regions[3].bounds.min = [1, 2];
    },
    'manifest.regions[3].bounds.min: expected 3 numbers'
  ],
  [
    'region id order',
    (m) => {
      m.regions[2].id = m.regions[1].id;
    },
    'manifest.regions[2].id: expected ascending ids (previous 1, got 1)'
  ],
  [
    'region id range',
    (m) => {
      m.regions[11].id = 12;
    },
    'manifest.regions[11].id: expected an integer in [0, 11]'
  ],
  [
    'index vs id',
    (m) => {
      m.regions[4].index = [0, 0, 0];
    },
    'manifest.regions[4].index: does not match id 4 (id = ix + iy*nx + iz*nx*ny)'
  ],
  [
    'index outside grid',
    (m) => {
      m.regions[4].index = [5, 0, 0];
    },
    'manifest.regions[4].index: component 0 outside the grid (0..2)'
  ],
  [
    'empty extent',
    (m) => {
      m.regions[0].bounds.max[2] = m.regions[0].bounds.min[2];
    },
    'manifest.regions[0].bounds: empty extent on axis 2'
  ],
  [
    'tiles missing',
    (m) => {
      delete m.regions[5].tiles.U1;
    },
    'manifest.regions[5].tiles.U1: missing'
  ],
  [
    'bytes length',
    (m) => {
      m.regions[5].tiles.p.bytes.pop();
    },
    'manifest.regions[5].tiles.p.bytes: expected 3 entries (max_lod+1), got 2'
  ],
  [
    'bytes value',
    (m) => {
      m.regions[5].tiles.p.bytes[1] = -1;
    },
    'manifest.regions[5].tiles.p.bytes[1]: expected an integer in [0, 9007199254740991]'
  ],
  [
    'min value',
    (m) => {
      m.regions[5].tiles.p.min[2] = null;
    },
    'manifest.regions[5].tiles.p.min[2]: expected a finite number'
  ],
  [
    'vector max',
    (m) => {
      m.regions[5].tiles.U1.max[0] = [1, 2, 3];
    },
    'manifest.regions[5].tiles.U1.max[0]: expected 4 numbers'
  ],
  [
    'min above max',
    (m) => {
      m.regions[5].tiles.p.min[1] = 1e6;
    },
    'manifest.regions[5].tiles.p.max[1]: below min (1000000 > 3)'
  ],
  [
    'flags inferred',
    (m) => {
      m.regions[1].tiles._flags.inferred = [1];
    },
    'manifest.regions[1].tiles._flags.inferred: expected 3 entries (max_lod+1), got 1'
  ],
  [
    'regions not array',
    (m) => {
      m.regions = {};
    },
    'manifest.regions: expected an array'
  ],
  [
    'empty_regions',
    (m) => {
      m.empty_regions = [99];
    },
    'manifest.empty_regions[0]: expected an integer in [0, 11]'
  ],
  [
    'geometry',
    (m) => {
      m.geometry = [{bytes: 3}];
    },
    'manifest.geometry[0].file: expected a non-empty string'
  ],
];

for (const [name, damage, message] of cases) {
  test(`rejects: ${name}`, () => {
    const m = good();
    const out = damage(m);
    const r = validateManifest(out === undefined ? m : out);
    assert.equal(r.ok, false);
    assert.equal(r.error, message);
  });
}

test('only flags is not viewable', () => {
  const m = good();
  m.quantities = [m.quantities[2]];
  assert.equal(validateManifest(m).error, 'manifest.quantities: expected at least one scalar or vector quantity');
});

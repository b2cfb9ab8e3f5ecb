import assert from 'node:assert/strict';
import {describe, it} from 'node:test';

import {cameraMatrices, invert, multiply} from '../../src/render/camera-math.js';

const apply = (m, p) => {
  const v = [0, 1, 2, 3].map((r) => m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r]);
  return [v[0] / v[3], v[1] / v[3], v[2] / v[3]];
};

describe('camera matrices', () => {
  const view = {position: [10, -20, 30], target: [1, 2, 3], up: [0, 0, 1], fov: 40, width: 800, height: 600};
  it('projects the target to the screen centre, in front of the camera', () => {
    const c = cameraMatrices(view, [0, 0, 0], 100);
    const ndc = apply(c.viewProj, view.target);
    assert.ok(Math.abs(ndc[0]) < 1e-12 && Math.abs(ndc[1]) < 1e-12);
    assert.ok(ndc[2] > -1 && ndc[2] < 1);
  });
  it('the inverse undoes the projection', () => {
    const c = cameraMatrices(view, [0, 0, 0], 100);
    const id = multiply(c.invViewProj, c.viewProj);
    for (let i = 0; i < 16; ++i) assert.ok(Math.abs(id[i] - (i % 5 === 0 ? 1 : 0)) < 1e-9, `${i}: ${id[i]}`);
    assert.equal(invert(new Array(16).fill(0)), null);
  });
  it('UTM-sized coordinates give the same float32 matrices as a local frame', () => {
    const utm = [431234.56, 5801234.78, 12.5];
    const shifted = {
      ...view,
      position: view.position.map((v, k) => v + utm[k]),
      target: view.target.map((v, k) => v + utm[k])
    };
    const a = Float32Array.from(cameraMatrices(view, [0, 0, 0], 100).viewProj);
    const b = Float32Array.from(cameraMatrices(shifted, utm, 100).viewProj);
    for (let i = 0; i < 16; ++i) assert.ok(Math.abs(a[i] - b[i]) <= 1e-6 * Math.max(1, Math.abs(a[i])), `${i}`);
    // Without the origin, float32 positions near 5.8e6 m would be rounded to 0.5 m.
    assert.notEqual(Math.fround(5801234.78 + 0.1) - Math.fround(5801234.78), Math.fround(0.1));
  });
  it('a scene of micrometre cells is not clipped: near and far follow the scene size', () => {
    for (const scale of [1e-9, 1e-6, 1e-3, 1, 1e3]) {
      const tiny = {...view, position: view.position.map((v) => v * scale), target: view.target.map((v) => v * scale)};
      const c = cameraMatrices(tiny, [0, 0, 0], 100 * scale);
      const d = Math.hypot(...tiny.position.map((v, k) => v - tiny.target[k]));
      assert.ok(c.near < 0.01 * d && c.far > d, `scale ${scale}: near ${c.near}, far ${c.far}, target at ${d}`);
      const ndc = apply(c.viewProj, tiny.target);
      assert.ok(ndc[2] > -1 && ndc[2] < 1, `scale ${scale}: target depth ${ndc[2]}`);
      // The same view at any scale has the same depth of the target (float32 after the division).
      assert.ok(Math.abs(ndc[2] - apply(cameraMatrices(view, [0, 0, 0], 100).viewProj, view.target)[2]) < 1e-9);
    }
    // Outside the scene's sphere the near plane sits half-way to it; inside, at 1e-4 of far.
    const c = cameraMatrices(view, [0, 0, 0], 10);
    const dist = Math.hypot(...view.position);
    assert.ok(Math.abs(c.far - (dist + 20)) < 1e-9 && Math.abs(c.near - 0.5 * (dist - 10)) < 1e-9);
    const inside = cameraMatrices(view, [0, 0, 0], 100);
    assert.equal(inside.near, inside.far * 1e-4);
  });
});

// Camera maths: orbit, look, pan, dolly, fly, fit and axis views, in doubles.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {Camera} from '../../src/core/camera.js';
import {boxInFrustum, frustumPlanes, pointInFrustum} from '../../src/core/frustum.js';
import {length, sub} from '../../src/core/vec3.js';

const close = (a, b, eps = 1e-9) =>
    a.forEach((v, k) => assert.ok(Math.abs(v - b[k]) <= eps * Math.max(1, Math.abs(b[k])), `${a} vs ${b}`));
const bounds = {
  min: [500000, 5700000, 0],
  max: [501000, 5701500, 300]
};  // UTM-sized

test('fit and reset see every corner of the study area', () => {
  const c = new Camera();
  for (const view of [() => c.reset(bounds), () => c.axisView(bounds, 'x', 1), () => c.axisView(bounds, 'z', -1)]) {
    view();
    const planes = frustumPlanes(c.toScheduler(800, 800));
    for (let k = 0; k < 8; ++k) {
      const p = [
        k & 1 ? bounds.max[0] : bounds.min[0], k & 2 ? bounds.max[1] : bounds.min[1],
        k & 4 ? bounds.max[2] : bounds.min[2]
      ];
      assert.ok(pointInFrustum(planes, p));
    }
    assert.ok(boxInFrustum(planes, bounds.min, bounds.max));
  }
});

test('axis views look along the axis; views along z have +y up', () => {
  const c = new Camera();
  c.axisView(bounds, 'x', 1);
  close(c.direction, [1, 0, 0]);
  assert.deepEqual(c.up, [0, 0, 1]);
  c.axisView(bounds, 'y', -1);
  close(c.direction, [0, -1, 0]);
  c.axisView(bounds, 'z', -1);
  close(c.direction, [0, 0, -1]);
  assert.deepEqual(c.up, [0, 1, 0]);
});

test('orbit keeps the distance to the target and clamps the elevation', () => {
  const c = new Camera();
  c.reset(bounds);
  const d = c.distance;
  const t = [...c.target];
  c.orbit(0.7, 0.2);
  assert.ok(Math.abs(c.distance - d) < 1e-6 * d);
  close(c.target, t);
  c.orbit(0, 10);  // far past the pole
  const el = Math.asin((c.position[2] - c.target[2]) / c.distance);
  assert.ok(el < Math.PI / 2 && el > 1.55, `elevation ${el}`);
  // From a top view, orbiting works and gives z-up back.
  c.axisView(bounds, 'z', -1);
  c.orbit(0.1, -0.3);
  assert.deepEqual(c.up, [0, 0, 1]);
  assert.ok(Number.isFinite(c.position[0]) && Math.abs(c.distance - length(sub(c.position, c.target))) < 1e-6);
});

test('look turns the view around the camera position', () => {
  const c = new Camera();
  c.set({position: [0, 0, 0], target: [10, 0, 0], up: [0, 0, 1]});
  c.look(Math.PI / 2, 0);
  close(c.position, [0, 0, 0]);
  close(c.direction, [0, -1, 0], 1e-12);
  c.look(0, 0.5);
  assert.ok(c.direction[2] > 0.47);
});

test('pan, dolly and fly', () => {
  const c = new Camera();
  c.set({position: [0, -100, 0], target: [0, 0, 0], fov: 90});
  c.pan(0.5, 0);  // half the view height (200 m at distance 100, fov 90) to the left
  close(c.target, [-100, 0, 0], 1e-9);
  close(c.position, [-100, -100, 0], 1e-9);
  c.dolly(0.5);
  assert.ok(Math.abs(c.distance - 50) < 1e-9);
  c.dolly(0);  // never through the target
  assert.ok(c.distance > 0);
  c.set({position: [0, -100, 0], target: [0, 0, 0]});
  c.fly(10, 5, 2);
  close(c.position, [5, -90, 2]);
  close(c.target, [5, 10, 2]);
});

test('set validates its input and leaves the camera unchanged on error', () => {
  const c = new Camera();
  const before = c.toView(1, 1);
  assert.equal(c.set({position: [0, 0]}), 'camera.position: expected 3 finite numbers');
  assert.equal(c.set({fov: 0}), 'camera.fov: expected degrees in (0, 180)');
  assert.equal(c.set({target: c.position}), 'camera.target: must differ from position');
  assert.equal(c.set({up: [0, 1, 0]}), 'camera.up: must not be parallel to the view direction');
  assert.deepEqual(c.toView(1, 1), before);
});

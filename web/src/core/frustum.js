// View frustum as inward-facing planes through the camera position, and the AABB test used by the
// scheduler for culling. No far plane: the LoD distance rules already bound how far tiles load.
import { cross, dot, normalize, sub } from './vec3.js';

/**
 * Orthonormal camera basis from a direction and an up hint.
 * Returns null when the direction is zero or parallel to up (no defined view).
 */
export function cameraBasis(direction, up) {
  const f = normalize(direction);
  if (f[0] === 0 && f[1] === 0 && f[2] === 0) return null;
  const r = cross(f, up);
  const rn = Math.hypot(r[0], r[1], r[2]);
  if (!(rn > 1e-12)) return null;
  const right = [r[0] / rn, r[1] / rn, r[2] / rn];
  const u = cross(right, f);
  return { forward: f, right, up: u };
}

/**
 * Planes of the view pyramid, each [nx, ny, nz] with the camera position as origin: a point p is
 * inside when n . (p - position) >= 0 for all five (left, right, bottom, top, near-through-eye).
 * margin widens the pyramid: tangents are multiplied by (1 + margin).
 * fov is the vertical field of view in degrees, aspect = width / height.
 */
export function frustumPlanes(camera, margin = 0) {
  const basis = cameraBasis(camera.direction, camera.up);
  if (!basis) return null;
  const { forward: f, right: r, up: u } = basis;
  const tv = Math.tan((camera.fov * Math.PI) / 360) * (1 + margin);
  const th = tv * camera.aspect;
  const plane = (a, b, s) => normalize([f[0] * a + b[0] * s, f[1] * a + b[1] * s, f[2] * a + b[2] * s]);
  return {
    origin: camera.position,
    normals: [plane(th, r, 1), plane(th, r, -1), plane(tv, u, 1), plane(tv, u, -1), f],
  };
}

/**
 * True when the box [min, max] may intersect the pyramid (conservative: a box near an edge of the
 * pyramid can pass while lying just outside, never the reverse).
 */
export function boxInFrustum(planes, min, max) {
  const o = planes.origin;
  for (const n of planes.normals) {
    // The box corner farthest along n ("p-vertex").
    const x = (n[0] >= 0 ? max[0] : min[0]) - o[0];
    const y = (n[1] >= 0 ? max[1] : min[1]) - o[1];
    const z = (n[2] >= 0 ? max[2] : min[2]) - o[2];
    if (n[0] * x + n[1] * y + n[2] * z < 0) return false;
  }
  return true;
}

/** Same test for a point (used by tests to check the box test from inside). */
export function pointInFrustum(planes, p) {
  const d = sub(p, planes.origin);
  return planes.normals.every((n) => dot(n, d) >= 0);
}

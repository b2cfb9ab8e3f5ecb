// View frustum as inward-facing planes through the camera position, and the AABB test used by the
// scheduler for culling. No far plane: the LoD distance rules already bound how far tiles load.
import {cross, dot, normalize, sub} from './vec3.js';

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
  return {forward: f, right, up: u};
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
  const {forward: f, right: r, up: u} = basis;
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

/**
 * Exact test of a box against the (infinite) view pyramid by separating axes: the pyramid's four
 * side normals, the box's three axes and the cross products of the box's edges with the
 * pyramid's four edge rays. The plane test above is conservative and lets through boxes near the
 * apex that only straddle the planes; near the camera those are the largest tiles, so the
 * scheduler runs this one there.
 * @param rays  the four edge directions of the pyramid (pyramidRays)
 */
export function boxInPyramidExact(apex, rays, normals, min, max) {
  const c = [(min[0] + max[0]) / 2 - apex[0], (min[1] + max[1]) / 2 - apex[1], (min[2] + max[2]) / 2 - apex[2]];
  const h = [(max[0] - min[0]) / 2, (max[1] - min[1]) / 2, (max[2] - min[2]) / 2];
  // Separated along n when the box lies entirely on the side of n where the pyramid is not.
  const separated = (n0, n1, n2) => {
    let anyPos = false;
    let anyNeg = false;
    for (const r of rays) {
      const p = r[0] * n0 + r[1] * n1 + r[2] * n2;
      if (p > 1e-12)
        anyPos = true;
      else if (p < -1e-12)
        anyNeg = true;
    }
    const cp = c[0] * n0 + c[1] * n1 + c[2] * n2;
    const rad = Math.abs(n0) * h[0] + Math.abs(n1) * h[1] + Math.abs(n2) * h[2];
    // pyramid projection: [anyNeg ? -inf : 0, anyPos ? +inf : 0] (apex at 0)
    if (!anyPos && cp - rad > 0) return true;
    if (!anyNeg && cp + rad < 0) return true;
    return false;
  };
  for (const n of normals)
    if (separated(n[0], n[1], n[2])) return false;
  for (let a = 0; a < 3; ++a)
    if (separated(a === 0 ? 1 : 0, a === 1 ? 1 : 0, a === 2 ? 1 : 0)) return false;
  for (let a = 0; a < 3; ++a) {
    for (const r of rays) {
      // e_a x r
      const n0 = a === 0 ? 0 : a === 1 ? r[2] : -r[1];
      const n1 = a === 0 ? -r[2] : a === 1 ? 0 : r[0];
      const n2 = a === 0 ? r[1] : a === 1 ? -r[0] : 0;
      if (Math.abs(n0) + Math.abs(n1) + Math.abs(n2) < 1e-12) continue;
      if (separated(n0, n1, n2)) return false;
    }
  }
  return true;
}

/** The four edge rays of the view pyramid (unit vectors), for boxInPyramidExact. */
export function pyramidRays(camera, margin = 0) {
  const basis = cameraBasis(camera.direction, camera.up);
  if (!basis) return null;
  const {forward: f, right: r, up: u} = basis;
  const tv = Math.tan((camera.fov * Math.PI) / 360) * (1 + margin);
  const th = tv * camera.aspect;
  const rays = [];
  for (const sx of [-1, 1]) {
    for (const sy of [-1, 1]) {
      rays.push(normalize([
        f[0] + r[0] * th * sx + u[0] * tv * sy, f[1] + r[1] * th * sx + u[1] * tv * sy,
        f[2] + r[2] * th * sx + u[2] * tv * sy
      ]));
    }
  }
  return rays;
}

// ---- Per-frame classification of region boxes -------------------------------------------------

/** How far inside the view a region is; each level includes the ones below it. */
export const OUT = 0;       // outside even the keep-alive pyramid: requests for it are cancelled
export const KEEP = 1;      // inside the keep-alive pyramid only: requests in flight go on
export const PREFETCH = 2;  // inside the widened (prefetch) pyramid: a coarse tile is fetched
export const VISIBLE = 3;   // inside the view

// Boxes closer than this many region extents get the exact pyramid test on top of the plane test
// (the plane test passes some boxes near the apex that are out of view; those are the finest,
// largest tiles).
const EXACT_RANGE = 3;

/** The four side planes and the near plane of a pyramid, flattened for the hot loop. */
function flatPlanes(camera, margin) {
  const p = frustumPlanes(camera, margin);
  const out = new Float64Array(15);
  if (p) p.normals.forEach((n, k) => out.set(n, k * 3));
  return out;
}

function boxPasses(P, R, i, px, py, pz) {
  for (let k = 0; k < 15; k += 3) {
    const nx = P[k];
    const ny = P[k + 1];
    const nz = P[k + 2];
    const x = (nx >= 0 ? R.maxx[i] : R.minx[i]) - px;
    const y = (ny >= 0 ? R.maxy[i] : R.miny[i]) - py;
    const z = (nz >= 0 ? R.maxz[i] : R.minz[i]) - pz;
    if (nx * x + ny * y + nz * z < 0) return false;
  }
  return true;
}

/**
 * The three nested pyramids of one frame: the view, the prefetch one (tangents widened by
 * prefetchMargin) and the keep-alive one, wider again, so camera jitter at the edge of the view
 * does not cancel and re-request the same tiles.
 */
export class ViewPyramids {
  constructor(camera, prefetchMargin) {
    this.camera = camera;
    this.margins = [2 * prefetchMargin + 0.1, prefetchMargin, 0];  // keep, prefetch, view
    this.planes = this.margins.map((m) => flatPlanes(camera, m));
    [this.px, this.py, this.pz] = camera.position;
    this.exact = null;  // built on first use
  }

  #exactIn(R, i, k) {
    if (!this.exact) {
      this.exact = this.margins.map((m) => {
        const p = frustumPlanes(this.camera, m);
        return {normals: p ? p.normals.slice(0, 4) : [], rays: pyramidRays(this.camera, m) ?? []};
      });
    }
    const x = this.exact[k];
    return boxInPyramidExact(
        this.camera.position, x.rays, x.normals, [R.minx[i], R.miny[i], R.minz[i]], [R.maxx[i], R.maxy[i], R.maxz[i]]);
  }

  /**
   * A block of regions (regions.js regionBlocks) against the pyramids: OUT when its box is outside
   * the keep-alive one, VISIBLE when it lies wholly inside the view, else -1 (test each region).
   */
  blockLevel(B, b) {
    const {px, py, pz} = this;
    if (!boxPasses(this.planes[0], B, b, px, py, pz)) return OUT;
    const P = this.planes[2];
    for (let k = 0; k < 15; k += 3) {
      // The corner least far along the normal must be inside too.
      const nx = P[k];
      const ny = P[k + 1];
      const nz = P[k + 2];
      const x = (nx >= 0 ? B.minx[b] : B.maxx[b]) - px;
      const y = (ny >= 0 ? B.miny[b] : B.maxy[b]) - py;
      const z = (nz >= 0 ? B.minz[b] : B.maxz[b]) - pz;
      if (nx * x + ny * y + nz * z < 0) return -1;
    }
    return VISIBLE;
  }

  /** OUT, KEEP, PREFETCH or VISIBLE for region i of prepared regions R; d = its centre distance. */
  classify(R, i, d) {
    let level = OUT;
    for (let k = 0; k < 3; ++k) {
      if (!boxPasses(this.planes[k], R, i, this.px, this.py, this.pz)) break;
      level = k + 1;
    }
    if (level === OUT || d >= EXACT_RANGE * R.ext[i]) return level;
    let exact = OUT;
    for (let k = 0; k < level; ++k) {
      if (!this.#exactIn(R, i, k)) break;
      exact = k + 1;
    }
    return exact;
  }
}

// The camera on the CPU, in double-precision world coordinates (the renderer subtracts the
// dataset origin before anything becomes float32). Orbit around a target, fly through the scene,
// fit the study area, and the ParaView-style axis views. "Up" is the data's z axis (OpenFOAM).
import {add, cross, dot, isVec3, length, normalize, scale, sub} from './vec3.js';

export const WORLD_UP = Object.freeze([0, 0, 1]);
const MAX_ELEVATION = (89.5 * Math.PI) / 180;

/** Rotates v around the unit axis k by angle a (Rodrigues). */
function rotate(v, k, a) {
  const c = Math.cos(a);
  const s = Math.sin(a);
  const kv = cross(k, v);
  const kd = dot(k, v) * (1 - c);
  return [v[0] * c + kv[0] * s + k[0] * kd, v[1] * c + kv[1] * s + k[1] * kd, v[2] * c + kv[2] * s + k[2] * kd];
}

export class Camera {
  constructor() {
    this.position = [0, -10, 0];
    this.target = [0, 0, 0];
    this.up = [...WORLD_UP];
    this.fov = 45;
    this.minDistance = 1e-3;
    this.aspect = 1;  // width / height of the view, kept current by the app (fit uses it)
  }

  /**
   * Sets any of {position, target, up, fov}. Returns null, or a message naming the bad field
   * (the camera is unchanged then).
   */
  set(v) {
    const next = {position: this.position, target: this.target, up: this.up, fov: this.fov, ...v};
    for (const f of ['position', 'target', 'up'])
      if (!isVec3(next[f])) return `camera.${f}: expected 3 finite numbers`;
    if (!(typeof next.fov === 'number' && next.fov > 0 && next.fov < 180))
      return 'camera.fov: expected degrees in (0, 180)';
    const dir = sub(next.target, next.position);
    if (!(length(dir) > 0)) return 'camera.target: must differ from position';
    if (length(cross(normalize(dir), normalize(next.up))) < 1e-9)
      return 'camera.up: must not be parallel to the view direction';
    this.position = [...next.position];
    this.target = [...next.target];
    this.up = [...next.up];
    this.fov = next.fov;
    return null;
  }

  get direction() {
    return normalize(sub(this.target, this.position));
  }

  get distance() {
    return length(sub(this.target, this.position));
  }

  #right() {
    return normalize(cross(this.direction, this.up));
  }

  /** Rotates the camera around the target: azimuth about world up, elevation about the right axis. */
  orbit(dAzimuth, dElevation) {
    const off = sub(this.position, this.target);
    const r = length(off);
    const horiz = Math.hypot(off[0], off[1]);
    let az = Math.atan2(off[1], off[0]) - dAzimuth;
    // From a top/bottom view (horizontal offset ~0) continue from the screen's current azimuth.
    if (horiz < 1e-9 * r) az = Math.atan2(-this.up[1], -this.up[0]) * Math.sign(off[2] || 1) - dAzimuth;
    let el = Math.asin(Math.max(-1, Math.min(1, off[2] / r))) + dElevation;
    el = Math.max(-MAX_ELEVATION, Math.min(MAX_ELEVATION, el));
    this.position =
        add(this.target, [r * Math.cos(el) * Math.cos(az), r * Math.cos(el) * Math.sin(az), r * Math.sin(el)]);
    this.up = [...WORLD_UP];
  }

  /** Turns the view in place (fly mode): the target moves around the camera position. */
  look(dAzimuth, dElevation) {
    const d = this.distance;
    let dir = rotate(this.direction, WORLD_UP, -dAzimuth);
    const el = Math.asin(Math.max(-1, Math.min(1, dir[2])));
    const next = Math.max(-MAX_ELEVATION, Math.min(MAX_ELEVATION, el + dElevation));
    const right = normalize(cross(dir, WORLD_UP));
    dir = rotate(dir, right, next - el);
    this.target = add(this.position, scale(dir, d));
    this.up = [...WORLD_UP];
  }

  /** Moves camera and target in the view plane; dx, dy in fractions of the view height. */
  pan(dx, dy) {
    const h = 2 * this.distance * Math.tan((this.fov * Math.PI) / 360);
    const right = this.#right();
    const up = cross(right, this.direction);
    const move = add(scale(right, -dx * h), scale(up, dy * h));
    this.position = add(this.position, move);
    this.target = add(this.target, move);
  }

  /** Moves toward (factor < 1) or away from (factor > 1) the target. */
  dolly(factor) {
    const d = Math.max(this.minDistance, this.distance * factor);
    this.position = sub(this.target, scale(this.direction, d));
  }

  /** Moves camera and target together: forward along the view, right, and up (world z). */
  fly(forward, right, upward) {
    const move = add(add(scale(this.direction, forward), scale(this.#right(), right)), scale(WORLD_UP, upward));
    this.position = add(this.position, move);
    this.target = add(this.target, move);
  }

  /** Looks at the centre of bounds from direction `from` (camera side), far enough to see all of it. */
  fit(bounds, from, up = WORLD_UP) {
    const c = scale(add(bounds.min, bounds.max), 0.5);
    const radius = 0.5 * length(sub(bounds.max, bounds.min)) || 1;
    const tv = Math.tan((this.fov * Math.PI) / 360);
    const half = Math.atan(tv * Math.min(1, this.aspect));  // the narrower of the two half-angles
    const d = (radius / Math.sin(half)) * 1.05;
    this.target = c;
    this.position = add(c, scale(normalize(from), d));
    this.up = [...up];
    this.minDistance = radius * 1e-4;
  }

  /** The default view: from the south-west, above the study area. */
  reset(bounds) {
    this.fit(bounds, [-1, -1.6, 0.9]);
  }

  /**
   * ParaView's "set view direction to +X" etc.: the camera looks along sign * axis. Views along z
   * have +y up on the screen, the others +z.
   */
  axisView(bounds, axis, sign) {
    const a = {x: 0, y: 1, z: 2}[axis];
    const look = [0, 0, 0];
    look[a] = sign;
    this.fit(bounds, scale(look, -1), a === 2 ? [0, 1, 0] : WORLD_UP);
  }

  /** What the renderer takes. */
  toView(width, height) {
    return {position: [...this.position], target: [...this.target], up: [...this.up], fov: this.fov, width, height};
  }

  /**
   * What the scheduler takes. width/height: the view in any unit (their ratio is the aspect);
   * heightPx: its height in CSS pixels, the unit of the screen-space error.
   */
  toScheduler(width, height, heightPx = height) {
    return {
      position: this.position,
      direction: this.direction,
      up: this.up,
      fov: this.fov,
      aspect: width / Math.max(1, height),
      heightPx: Math.max(1, heightPx),
    };
  }
}

// Front-to-back compositing (thesis eq. 3.5/3.6) with opacity correction for
// the step length. This is the JS reference of the loop in the ray-march
// shader; tests check it against closed forms and against the GPU result.
//
// Thesis eq. 3.6, A' = A + (1 - A) * a, is kept. For colour we accumulate
// premultiplied colour, C' = C + (1 - A) * a * c, which is eq. 3.5 written for
// front-to-back order (the thesis' form weights the accumulated colour by its
// own alpha, which only holds back-to-front).

/** Opacity of a sample covering length ds when `alpha` is defined per ds0. */
export function correctOpacity(alpha, ds, ds0) {
  if (alpha <= 0) return 0;
  if (alpha >= 1) return 1;
  return 1 - Math.pow(1 - alpha, ds / ds0);
}

/** One front-to-back step: acc = {r,g,b,a} premultiplied, colour [r,g,b], alpha. */
export function compositeStep(acc, colour, alpha) {
  const w = (1 - acc.a) * alpha;
  acc.r += w * colour[0];
  acc.g += w * colour[1];
  acc.b += w * colour[2];
  acc.a += w;
  return acc;
}

/**
 * Composites samples along a segment [t0, t1] with step ds, the first
 * breakpoint moved by jitter in [0,1) as the shader does; each sample is taken
 * at the middle of its sub-segment and its opacity corrected for that
 * sub-segment's length. sample(t) -> {colour:[r,g,b], alpha} | null (no contribution).
 * Stops early once opacity exceeds `cutoff`.
 */
export function compositeRay(t0, t1, ds, ds0, jitter, sample, cutoff = 0.995) {
  const acc = {r: 0, g: 0, b: 0, a: 0};
  let a = t0;
  let b = Math.min(t1, t0 + (jitter > 0 ? jitter : 1) * ds);
  while (a < t1 && acc.a < cutoff) {
    const s = sample(0.5 * (a + b));
    if (s) compositeStep(acc, s.colour, correctOpacity(s.alpha, b - a, ds0));
    a = b;
    b = Math.min(t1, a + ds);
  }
  return acc;
}

/** "Over" blend of a premultiplied source onto a destination (between boxes). */
export function over(src, dst) {
  const k = 1 - src.a;
  return {r: src.r + k * dst.r, g: src.g + k * dst.g, b: src.b + k * dst.b, a: src.a + k * dst.a};
}

// Ray-march shader for one region box (thesis 3.4.2, Fig. 3.22/3.23). The box
// is drawn with its back faces so rays also start correctly when the camera is
// inside it; the fragment shader intersects the view ray with the box, clips
// it by the slice plane and by the opaque depth (buildings), and marches the
// region's 3D texture with a step tied to the voxel size of the drawn LoD.
// Output is premultiplied colour, blended "over" what is behind (regions are
// drawn back to front). core/texcoord.js and compositing.js hold the JS references.
//
// Sampling: hardware LINEAR filtering, or, when the region's `_flags` tile is
// on the GPU (u_flagAware), a manual 8-tap trilinear that leaves out the
// inferred texels (flag bit 0: no cell centre, value copied from the parent
// LoD) and renormalises the weights of the measured ones; plain trilinear when
// none of the 8 is measured. Same rule as the accuracy tool's "trilinear"
// (preprocess/accuracy/src/sampler.cpp, docs/accuracy.md); JS reference:
// flagAwareTrilinear in core/texcoord.js. Costs 16 texelFetch per sample instead
// of one filtered fetch, so it is only on when the flags are loaded.

export const RAYMARCH_VS = `#version 300 es
precision highp float;
layout(location = 0) in vec3 a_unit;   // unit-cube corner in [0,1]^3
uniform mat4 u_viewProj;
uniform vec3 u_bmin, u_bmax;           // region bounds, origin-relative
out vec3 v_pos;
void main() {
  v_pos = u_bmin + a_unit * (u_bmax - u_bmin);
  gl_Position = u_viewProj * vec4(v_pos, 1.0);
}`;

export const RAYMARCH_FS = `#version 300 es
precision highp float;
precision highp sampler3D;
in vec3 v_pos;
out vec4 o_colour;
uniform sampler3D u_tex;      // normalised values, see u_valMin/u_valRange
uniform highp usampler3D u_flags;  // R8UI _flags tile (same shape), read when u_flagAware
uniform bool u_flagAware;
uniform int u_edge;           // texels per axis of the tile (halo included)
uniform sampler2D u_lut;      // 256x1 colormap
uniform sampler2D u_depth;    // depth of the opaque pass
uniform mat4 u_invViewProj;
uniform vec2 u_viewport;
uniform vec3 u_eye, u_bmin, u_bmax;
uniform float u_tcScale, u_tcOffset;  // halo mapping: tc = p * scale + offset
uniform vec3 u_texel;                  // 1 / texels per axis
uniform float u_valMin, u_valRange;
uniform int u_mode;                    // 0 iso-surface, 1 volume
uniform float u_iso;
uniform vec2 u_range;                  // colormap / transfer-function range [a, b]
uniform bool u_ramp;                   // opacity rises linearly over [a, b] (else flat)
uniform float u_opacity, u_ds0, u_step;
uniform int u_maxSteps;
uniform bool u_jitter;
uniform vec4 u_slice;                  // plane (a,b,c,d): keep a*x+b*y+c*z+d <= 0
uniform bool u_sliceOn;
uniform vec4 u_nanColour;

// Trilinear over the measured texels only (see the header); tc in texture space.
float flagAwareTexture(vec3 tc) {
  float last = float(u_edge - 1);
  vec3 t = clamp(tc * float(u_edge) - 0.5, vec3(0.0), vec3(last));
  vec3 lo = floor(t);
  vec3 f = t - lo;
  ivec3 i0 = ivec3(lo);
  ivec3 i1 = min(i0 + 1, ivec3(u_edge - 1));
  float plain = 0.0, measured = 0.0, wsum = 0.0;
  for (int c = 0; c < 8; ++c) {
    bvec3 hi = bvec3((c & 1) != 0, (c & 2) != 0, (c & 4) != 0);
    vec3 w3 = mix(1.0 - f, f, vec3(hi));
    float w = w3.x * w3.y * w3.z;
    if (w == 0.0) continue;  // as the C++ sampler: a zero-weight texel never contributes (NaN)
    ivec3 idx = ivec3(hi.x ? i1.x : i0.x, hi.y ? i1.y : i0.y, hi.z ? i1.z : i0.z);
    float v = texelFetch(u_tex, idx, 0).r;
    plain += w * v;
    if ((texelFetch(u_flags, idx, 0).r & 1u) == 0u) {
      measured += w * v;
      wsum += w;
    }
  }
  return wsum > 0.0 ? measured / wsum : plain;
}

float sampleValue(vec3 pos) {
  vec3 p = (pos - u_bmin) / (u_bmax - u_bmin);
  vec3 tc = p * u_tcScale + u_tcOffset;
  return u_valMin + (u_flagAware ? flagAwareTexture(tc) : texture(u_tex, tc).r) * u_valRange;
}

vec3 colormap(float v) {
  float t = clamp((v - u_range.x) / max(u_range.y - u_range.x, 1e-30), 0.0, 1.0);
  return texture(u_lut, vec2(t * (255.0 / 256.0) + 0.5 / 256.0, 0.5)).rgb;
}

float jitter() {
  uvec2 q = uvec2(gl_FragCoord.xy);
  uint h = q.x * 1973u + q.y * 9277u;
  h = (h << 13u) ^ h;
  h = h * (h * h * 15731u + 789221u) + 1376312589u;
  return max(float(h & 0x7fffffffu) / 2147483647.0, 1e-3);
}

bool isNaN(float v) { return !(v <= 0.0 || v >= 0.0); }

void main() {
  vec3 dir = normalize(v_pos - u_eye);
  // Axis-aligned views give exact zeros: nudge them so the slab test never computes 0 * inf.
  vec3 safe = mix(dir, vec3(1e-9), lessThan(abs(dir), vec3(1e-9)));
  vec3 inv = 1.0 / safe;
  vec3 t0 = (u_bmin - u_eye) * inv, t1 = (u_bmax - u_eye) * inv;
  vec3 tmin = min(t0, t1), tmax = max(t0, t1);
  float tNear = max(max(max(tmin.x, tmin.y), tmin.z), 0.0);
  float tFar = min(min(tmax.x, tmax.y), tmax.z);
  // Opaque geometry ends the ray.
  vec2 uv = gl_FragCoord.xy / u_viewport;
  float d = texture(u_depth, uv).r;
  if (d < 1.0) {
    vec4 w = u_invViewProj * vec4(uv * 2.0 - 1.0, d * 2.0 - 1.0, 1.0);
    tFar = min(tFar, dot(w.xyz / w.w - u_eye, dir));
  }
  if (u_sliceOn) {
    float s0 = dot(u_slice.xyz, u_eye) + u_slice.w, sd = dot(u_slice.xyz, dir);
    if (abs(sd) < 1e-12) {
      if (s0 > 0.0) discard;
    } else if (sd > 0.0) {
      tFar = min(tFar, -s0 / sd);
    } else {
      tNear = max(tNear, -s0 / sd);
    }
  }
  if (tFar <= tNear) discard;
  float first = u_jitter ? jitter() : 1.0;

  if (u_mode == 0) {
    // Iso-surface: first sign change of f - iso, bisection, gradient shading.
    float ta = tNear;
    float fa = sampleValue(u_eye + ta * dir) - u_iso;
    float tb = min(tFar, tNear + first * u_step);
    bool hit = false;
    for (int i = 0; i < u_maxSteps; ++i) {
      float fb = sampleValue(u_eye + tb * dir) - u_iso;
      if ((fa < 0.0) != (fb < 0.0) && !isNaN(fa) && !isNaN(fb)) { hit = true; break; }
      if (tb >= tFar) break;
      ta = tb;
      fa = fb;
      tb = min(tFar, tb + u_step);
    }
    if (!hit) discard;
    for (int i = 0; i < 8; ++i) {
      float tm = 0.5 * (ta + tb);
      float fm = sampleValue(u_eye + tm * dir) - u_iso;
      if ((fa < 0.0) == (fm < 0.0)) { ta = tm; fa = fm; } else { tb = tm; }
    }
    vec3 p = u_eye + 0.5 * (ta + tb) * dir;
    vec3 h = u_texel * (u_bmax - u_bmin) / u_tcScale;  // one texel in world units
    vec3 g = vec3(sampleValue(p + vec3(h.x, 0, 0)) - sampleValue(p - vec3(h.x, 0, 0)),
                  sampleValue(p + vec3(0, h.y, 0)) - sampleValue(p - vec3(0, h.y, 0)),
                  sampleValue(p + vec3(0, 0, h.z)) - sampleValue(p - vec3(0, 0, h.z))) / (2.0 * h);
    vec3 n = length(g) > 0.0 ? normalize(g) : -dir;
    if (dot(n, dir) > 0.0) n = -n;
    float diffuse = max(dot(n, -dir), 0.0);
    float spec = pow(max(dot(reflect(dir, n), -dir), 0.0), 32.0);
    vec3 c = colormap(u_iso) * (0.25 + 0.75 * diffuse) + 0.15 * spec;
    o_colour = vec4(c, 1.0);
    return;
  }

  // Volume rendering: front-to-back, eq. 3.5/3.6 in premultiplied form, opacity
  // corrected for each sub-segment's length, early termination.
  vec4 acc = vec4(0.0);
  float ta = tNear;
  float tb = min(tFar, tNear + first * u_step);
  for (int i = 0; i < u_maxSteps; ++i) {
    float v = sampleValue(u_eye + 0.5 * (ta + tb) * dir);
    vec3 c;
    float a = 0.0;
    if (isNaN(v)) {
      c = u_nanColour.rgb;
      a = u_opacity * u_nanColour.a;
    } else if (v >= u_range.x && v <= u_range.y) {
      c = colormap(v);
      float w = max(u_range.y - u_range.x, 1e-30);
      // Soft edges over the outer 3% of [a, b]: a hard in/out cut aliases into jitter noise.
      float e = 0.03 * w;
      float edge = smoothstep(u_range.x, u_range.x + e, v) * (1.0 - smoothstep(u_range.y - e, u_range.y, v));
      a = (u_ramp ? u_opacity * (v - u_range.x) / w : u_opacity) * edge;
    }
    if (a > 0.0) {
      a = 1.0 - pow(max(1.0 - a, 0.0), (tb - ta) / u_ds0);
      float w = (1.0 - acc.a) * a;
      acc += vec4(w * c, w);
      if (acc.a > 0.995) break;
    }
    if (tb >= tFar) break;
    ta = tb;
    tb = min(tFar, tb + u_step);
  }
  if (acc.a <= 0.0) discard;
  o_colour = acc;
}`;

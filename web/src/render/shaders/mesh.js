// Opaque geometry shaders: buildings (wall patches from the GLB, flat-shaded
// from screen-space derivatives so the GLB needs no normals), instanced barbs,
// and the full-screen copy of the opaque pass to the canvas.

export const BUILDING_VS = `#version 300 es
precision highp float;
layout(location = 0) in vec3 a_pos;
uniform mat4 u_viewProj;
uniform vec3 u_offset;   // geometry origin minus dataset origin
out vec3 v_pos;
void main() {
  v_pos = a_pos + u_offset;
  gl_Position = u_viewProj * vec4(v_pos, 1.0);
}`;

export const BUILDING_FS = `#version 300 es
precision highp float;
in vec3 v_pos;
out vec4 o_colour;
uniform vec3 u_eye;
uniform vec3 u_colour;
void main() {
  vec3 n = normalize(cross(dFdx(v_pos), dFdy(v_pos)));
  vec3 toEye = normalize(u_eye - v_pos);
  float l = abs(dot(n, toEye));
  float up = 0.5 + 0.5 * abs(n.z);   // roofs slightly brighter than walls
  o_colour = vec4(u_colour * (0.35 + 0.5 * l + 0.15 * up), 1.0);
}`;

export const BARB_VS = `#version 300 es
precision highp float;
layout(location = 0) in vec3 a_pos;      // arrow mesh along +x, length 1
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 i_centre;   // voxel centre, origin-relative
layout(location = 3) in vec3 i_vec;      // the voxel's vector
uniform mat4 u_viewProj;
uniform float u_scale;
uniform int u_colourMode;                 // 0 normalised xyz (thesis), 1 colormap of magnitude
uniform vec2 u_range;
uniform sampler2D u_lut;
out vec3 v_pos, v_normal, v_colour;
void main() {
  float mag = length(i_vec);
  vec3 d = mag > 0.0 ? i_vec / mag : vec3(1, 0, 0);
  vec3 helper = abs(d.z) < 0.9 ? vec3(0, 0, 1) : vec3(1, 0, 0);
  vec3 s = normalize(cross(d, helper));
  vec3 u = cross(s, d);
  mat3 basis = mat3(d, s, u);
  // Centred on the voxel centre: the arrow spans [-len/2, len/2] along d.
  float len = mag * u_scale;
  v_pos = i_centre + basis * ((a_pos - vec3(0.5, 0, 0)) * len);
  v_normal = basis * a_normal;
  if (u_colourMode == 0) {
    v_colour = abs(d);
  } else {
    float t = clamp((mag - u_range.x) / max(u_range.y - u_range.x, 1e-30), 0.0, 1.0);
    v_colour = texture(u_lut, vec2(t * (255.0 / 256.0) + 0.5 / 256.0, 0.5)).rgb;
  }
  gl_Position = u_viewProj * vec4(v_pos, 1.0);
}`;

export const BARB_FS = `#version 300 es
precision highp float;
in vec3 v_pos, v_normal, v_colour;
out vec4 o_colour;
uniform vec3 u_eye;
void main() {
  vec3 n = normalize(v_normal);
  float l = abs(dot(n, normalize(u_eye - v_pos)));
  o_colour = vec4(v_colour * (0.35 + 0.65 * l), 1.0);
}`;

export const COPY_VS = `#version 300 es
precision highp float;
out vec2 v_uv;
void main() {
  vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  v_uv = p * 0.5 + 0.5;
  gl_Position = vec4(p, 0.0, 1.0);
}`;

export const COPY_FS = `#version 300 es
precision highp float;
in vec2 v_uv;
out vec4 o_colour;
uniform sampler2D u_src;
void main() { o_colour = texture(u_src, v_uv); }`;

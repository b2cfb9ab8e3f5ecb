// The WebGL2 renderer of cfdtiles (thesis 3.4.2 "Rendering"). One frame:
//   1. opaque pass into an offscreen colour+depth target: buildings (GLB wall
//      patches) and, in barb mode, the instanced arrows, depth-tested;
//   2. the opaque colour is copied to the canvas;
//   3. iso/volume modes: each drawn region's box is ray-marched, boxes sorted
//      back to front and blended "over"; rays read the opaque depth texture so
//      buildings occlude the volume and vice versa.
// All GPU positions are float32 relative to manifest.origin; matrices are
// built in doubles on the CPU (camera-math.js), so UTM coordinates are exact.
//
//   const r = createRenderer(canvas, {manifest});
//   const texture = r.uploadTile(gpuTile); r.setGeometry(glb); r.render(view, drawList, params);
// r.caps says which texture formats it takes (core/gpu-tile.js texturePlan); the app interface
// is documented in app.js.

import {arrowMesh, BARB_STRIDE, generateBarbs} from './barbs.js';
import {dot, sub} from '../core/vec3.js';

import {cameraMatrices} from './camera-math.js';
import {colormapLUT} from './colormaps.js';
import {compileProgram, createRenderTarget} from './gl-util.js';
import {parseGLB} from './glb.js';
import {BARB_FS, BARB_VS, BUILDING_FS, BUILDING_VS, COPY_FS, COPY_VS} from './shaders/mesh.js';
import {RAYMARCH_FS, RAYMARCH_VS} from './shaders/raymarch.js';
import {haloTexcoordTransform, stepLength} from '../core/texcoord.js';
import {createTileStore} from './tile-store.js';

const DEFAULTS = {
  mode: 'iso',
  iso: null,
  range: null,
  colormap: 'viridis',
  opacity: 0.05,
  barbScale: 1,
  barbColor: 'magnitude',  // the legend's colours; 'xyz': the normalised direction
  barbFilter: {},
  showInferred: false,
  flagAware: true,  // with params.flags: ray-march with the flag-aware sampler where `_flags` is loaded
  // 'nearest': every sample is the value of the voxel it lies in (piecewise constant, like cell
  // data in a CFD post-processor; at LoDs whose voxels are as small as the cells it is the
  // cells' own values, docs/accuracy.md). 'linear': trilinear (flag-aware as above).
  interpolation: 'linear',
  slice: null,
  nanColor: [1, 0, 1, 1],
  transfer: 'flat',
  stepsPerVoxel: 2,
  jitter: true,
  opacityUnit: null,
  background: [0.12, 0.13, 0.15],
  buildingColor: [0.78, 0.78, 0.75],
};

/** [r,g,b(,a)] in [0,1] or '#rrggbb' -> [r,g,b,a]. */
export function parseColour(c, fallback = [1, 0, 1, 1]) {
  if (typeof c === 'string' && /^#[0-9a-f]{6}$/i.test(c)) {
    return [1, 3, 5].map((i) => parseInt(c.slice(i, i + 2), 16) / 255).concat(1);
  }
  if (Array.isArray(c) && c.length >= 3) return [c[0], c[1], c[2], c.length > 3 ? c[3] : 1];
  return fallback;
}

export function createRenderer(canvas, opts = {}) {
  const gl = canvas.getContext('webgl2', {
    antialias: false,
    alpha: false,
    depth: false,
    stencil: false,
    premultipliedAlpha: true,
    preserveDrawingBuffer: !!opts.preserveDrawingBuffer,
  });
  if (!gl) throw new Error('WebGL2 not available');
  // A lost context (GPU reset, driver update, too many contexts) invalidates every GPU object;
  // render() then does nothing and stats().contextLost tells the app to recreate the renderer.
  let contextLost = false;
  const onLost = (e) => {
    e.preventDefault();
    contextLost = true;
  };
  canvas.addEventListener('webglcontextlost', onLost);
  const manifest = opts.manifest || {};
  const origin = manifest.origin || [0, 0, 0];
  const store = createTileStore(gl, {preferFloat32: opts.textureFormat === 'r32f'});
  const sceneRadius = manifest.bounds ? 0.5 * Math.hypot(...sub(manifest.bounds.max, manifest.bounds.min)) : 1000;
  const regionSize = manifest.grid?.region_size;

  const progs = {
    ray: compileProgram(gl, RAYMARCH_VS, RAYMARCH_FS, 'ray-march shader'),
    building: compileProgram(gl, BUILDING_VS, BUILDING_FS, 'building shader'),
    barb: compileProgram(gl, BARB_VS, BARB_FS, 'barb shader'),
    copy: compileProgram(gl, COPY_VS, COPY_FS, 'copy shader'),
  };

  // Unit cube for the region boxes.
  const cubeVao = gl.createVertexArray();
  gl.bindVertexArray(cubeVao);
  const cubeVbo = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, cubeVbo);
  gl.bufferData(
      gl.ARRAY_BUFFER, new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1, 1, 1, 1]),
      gl.STATIC_DRAW);
  gl.enableVertexAttribArray(0);
  gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
  const cubeIbo = gl.createBuffer();
  gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, cubeIbo);
  gl.bufferData(
      gl.ELEMENT_ARRAY_BUFFER, new Uint16Array([
        0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5,
      ]),
      gl.STATIC_DRAW);
  gl.bindVertexArray(null);

  // Arrow mesh shared by every barb set.
  const arrow = arrowMesh();
  const arrowVbo = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, arrowVbo);
  gl.bufferData(gl.ARRAY_BUFFER, arrow, gl.STATIC_DRAW);
  const arrowVertices = arrow.length / 6;

  // Bound over a value texture's own LINEAR filtering for params.interpolation 'nearest'.
  const nearestSampler = gl.createSampler();
  gl.samplerParameteri(nearestSampler, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.samplerParameteri(nearestSampler, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  for (const w of [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T, gl.TEXTURE_WRAP_R])
    gl.samplerParameteri(nearestSampler, w, gl.CLAMP_TO_EDGE);

  // A 1x1x1 "measured" flags texture for regions drawn without flags: the flags sampler
  // must always see a complete R8UI texture, even where the shader does not read it.
  const noFlags = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_3D, noFlags);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  gl.texImage3D(gl.TEXTURE_3D, 0, gl.R8UI, 1, 1, 1, 0, gl.RED_INTEGER, gl.UNSIGNED_BYTE, new Uint8Array([0]));
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  gl.bindTexture(gl.TEXTURE_3D, null);

  // Colormap lookup texture.
  const lut = gl.createTexture();
  let lutName = null;
  function bindLut(name, unit) {
    gl.activeTexture(gl.TEXTURE0 + unit);
    gl.bindTexture(gl.TEXTURE_2D, lut);
    if (name !== lutName) {
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, 256, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE, colormapLUT(name));
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
      lutName = name;
    }
  }

  let target = null;
  let geometry = null;  // {vao, vbo, ibo, count, offset, bytes}
  // flagAware / nearest: regions ray-marched with the flag-aware / nearest sampler in the last frame
  let frame = {drawCalls: 0, barbs: 0, flagAware: 0, nearest: 0};
  let barbBytes = 0;
  const gpuTimer = {sync: null, start: 0, ms: 0};

  function barbSet(entry, flags, params, slice) {
    // A texture's uid is new for every upload: a new flags tile regenerates the barb set.
    const sig = JSON.stringify([params.barbFilter, params.showInferred, slice, flags ? flags.uid : 0]);
    if (entry.barbs && entry.barbs.sig === sig) return entry.barbs;
    if (entry.barbs) entry.barbs.dispose();
    const {instances, count} =
        generateBarbs({data: entry.cpu, shape: [entry.n, entry.n, entry.n, entry.c], halo: entry.halo}, {
          boundsMin: entry.boundsRel.min,
          boundsMax: entry.boundsRel.max,
          filter: params.barbFilter,
          flags: flags ? flags.cpu : null,
          showInferred: params.showInferred,
          slice,
        });
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    gl.bindBuffer(gl.ARRAY_BUFFER, arrowVbo);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 24, 0);
    gl.enableVertexAttribArray(1);
    gl.vertexAttribPointer(1, 3, gl.FLOAT, false, 24, 12);
    const vbo = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, vbo);
    gl.bufferData(gl.ARRAY_BUFFER, instances.length ? instances : new Float32Array(BARB_STRIDE), gl.STATIC_DRAW);
    for (const [loc, off] of [[2, 0], [3, 12]]) {
      gl.enableVertexAttribArray(loc);
      gl.vertexAttribPointer(loc, 3, gl.FLOAT, false, BARB_STRIDE * 4, off);
      gl.vertexAttribDivisor(loc, 1);
    }
    gl.bindVertexArray(null);
    const bytes = instances.byteLength;
    barbBytes += bytes;
    entry.barbs = {
      sig,
      vao,
      count,
      bytes,
      dispose() {
        gl.deleteVertexArray(vao);
        gl.deleteBuffer(vbo);
        barbBytes -= bytes;
      },
    };
    return entry.barbs;
  }

  function ensureTarget(w, h) {
    if (target && target.width === w && target.height === h) return;
    if (target) target.dispose();
    target = createRenderTarget(gl, w, h, opts.antialias === false ? 1 : 4);
  }

  function drawOpaque(cam, items, params, slice) {
    gl.bindFramebuffer(gl.FRAMEBUFFER, target.drawFbo);
    gl.viewport(0, 0, target.width, target.height);
    const bg = parseColour(params.background, DEFAULTS.background);
    gl.clearColor(bg[0], bg[1], bg[2], 1);
    gl.clearDepth(1);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LESS);
    gl.depthMask(true);
    gl.disable(gl.BLEND);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    const vp = new Float32Array(cam.viewProj);
    const eye = new Float32Array(cam.eye);
    if (geometry && geometry.count > 0) {
      gl.disable(gl.CULL_FACE);  // wall patches are not reliably closed or consistently wound
      progs.building.use();
      progs.building.m4('u_viewProj', vp);
      progs.building.f3('u_offset', geometry.offset);
      progs.building.f3('u_eye', eye);
      progs.building.f3('u_colour', parseColour(params.buildingColor, DEFAULTS.buildingColor).slice(0, 3));
      gl.bindVertexArray(geometry.vao);
      gl.drawElements(gl.TRIANGLES, geometry.count, gl.UNSIGNED_INT, 0);
      frame.drawCalls++;
    }
    if (params.mode === 'barbs') {
      gl.enable(gl.CULL_FACE);
      gl.cullFace(gl.BACK);
      progs.barb.use();
      progs.barb.m4('u_viewProj', vp);
      progs.barb.f3('u_eye', eye);
      progs.barb.f1('u_scale', params.barbScale);
      progs.barb.i1('u_colourMode', params.barbColor === 'magnitude' ? 1 : 0);
      progs.barb.f2('u_range', params.range || [0, 1]);
      bindLut(params.colormap, 0);
      progs.barb.i1('u_lut', 0);
      for (const {entry, flags} of items) {
        if (entry.c < 3) continue;
        const set = barbSet(entry, flags, params, slice);
        if (set.count === 0) continue;
        gl.bindVertexArray(set.vao);
        gl.drawArraysInstanced(gl.TRIANGLES, 0, arrowVertices, set.count);
        frame.drawCalls++;
        frame.barbs += set.count;
      }
    }
    gl.bindVertexArray(null);
    gl.disable(gl.CULL_FACE);
    target.resolve();
  }

  function copyToCanvas() {
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, target.width, target.height);
    gl.disable(gl.DEPTH_TEST);
    gl.disable(gl.BLEND);
    progs.copy.use();
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, target.colour);
    progs.copy.i1('u_src', 0);
    gl.bindVertexArray(null);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    frame.drawCalls++;
  }

  function drawVolumes(cam, items, params, slice) {
    const p = progs.ray;
    p.use();
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.ONE, gl.ONE_MINUS_SRC_ALPHA);  // premultiplied "over"
    gl.enable(gl.CULL_FACE);
    gl.cullFace(gl.FRONT);  // back faces: correct even with the camera inside a box
    p.m4('u_viewProj', new Float32Array(cam.viewProj));
    p.m4('u_invViewProj', new Float32Array(cam.invViewProj));
    p.f2('u_viewport', [target.width, target.height]);
    p.f3('u_eye', new Float32Array(cam.eye));
    p.i1('u_mode', params.mode === 'volume' ? 1 : 0);
    p.f1('u_iso', params.iso);
    p.f2('u_range', params.range);
    p.f1('u_opacity', Math.min(1, Math.max(0, params.opacity)));
    p.i1('u_jitter', params.jitter ? 1 : 0);
    p.i1('u_ramp', params.transfer === 'ramp' ? 1 : 0);
    p.f4('u_nanColour', parseColour(params.nanColor));
    p.i1('u_sliceOn', slice ? 1 : 0);
    p.f4('u_slice', slice ? [...slice.normal, slice.d] : [0, 0, 0, 0]);
    bindLut(params.colormap, 1);
    p.i1('u_lut', 1);
    gl.activeTexture(gl.TEXTURE2);
    gl.bindTexture(gl.TEXTURE_2D, target.depth);
    p.i1('u_depth', 2);
    p.i1('u_tex', 0);
    p.i1('u_flags', 3);
    const nearest = params.interpolation === 'nearest';
    gl.bindVertexArray(cubeVao);
    // Back to front by distance of the box centre (same-size grid boxes: exact order).
    const sorted = items
                       .map((it) => {
                         const b = it.entry.boundsRel;
                         const c = [0, 1, 2].map((k) => 0.5 * (b.min[k] + b.max[k]) - cam.eye[k]);
                         return {it, d: dot(c, c)};
                       })
                       .sort((a, b) => b.d - a.d);
    for (const {it} of sorted) {
      const e = it.entry;
      if (params.mode === 'iso' && !(params.iso >= e.lo && params.iso <= e.hi)) continue;
      const b = e.boundsRel;
      const ds = stepLength(b.min, b.max, e.lod, params.stepsPerVoxel);
      const diag = Math.hypot(...sub(b.max, b.min));
      const tc = haloTexcoordTransform(e.lod, e.halo);
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_3D, e.tex);
      gl.bindSampler(0, nearest ? nearestSampler : null);
      // Flag-aware sampling needs the region's flags tile at the same LoD and shape.
      // Only when asked for (params.flags): barbs mode loads flags tiles for its own filter, and
      // tiles stay resident after flags are turned off; neither should change the sampling.
      const flags =
          !nearest && params.flagAware && params.flags === true && it.flags && it.flags.flagsTexture && it.flags.n === e.n ?
          it.flags :
          null;
      gl.activeTexture(gl.TEXTURE3);
      gl.bindTexture(gl.TEXTURE_3D, flags ? flags.tex : noFlags);
      p.i1('u_flagAware', flags ? 1 : 0);
      p.i1('u_edge', e.n);
      if (flags) frame.flagAware++;
      if (nearest) frame.nearest++;
      p.f3('u_bmin', new Float32Array(b.min));
      p.f3('u_bmax', new Float32Array(b.max));
      p.f1('u_tcScale', tc.scale);
      p.f1('u_tcOffset', tc.offset);
      p.f3('u_texel', [1 / e.n, 1 / e.n, 1 / e.n]);
      p.f1('u_valMin', e.offset);
      p.f1('u_valRange', e.scale);
      p.f1('u_step', ds);
      p.f1('u_ds0', params.opacityUnit > 0 ? params.opacityUnit : (regionSize ? Math.min(...regionSize) / 32 : ds));
      p.i1('u_maxSteps', Math.ceil(diag / ds) + 2);
      gl.drawElements(gl.TRIANGLES, 36, gl.UNSIGNED_SHORT, 0);
      frame.drawCalls++;
    }
    gl.bindSampler(0, null);
    gl.bindVertexArray(null);
    gl.disable(gl.BLEND);
    gl.disable(gl.CULL_FACE);
  }

  function resolveParams(params) {
    const q = params.quantity && manifest.quantities?.find((x) => x.name === params.quantity);
    const p = {...DEFAULTS, ...params};
    if (!p.range) {
      // Vectors: magnitude from 0 to the largest magnitude (last of [x,y,z,mag]).
      if (Array.isArray(q?.max))
        p.range = [0, q.max[q.max.length - 1]];
      else
        p.range = q && Number.isFinite(q.min) && Number.isFinite(q.max) ? [q.min, q.max] : [0, 1];
    }
    if (p.iso === null || p.iso === undefined) p.iso = 0.5 * (p.range[0] + p.range[1]);
    return p;
  }

  return {
    caps: store.caps,
    /** tile: core/gpu-tile.js toGpuTile's; returns the texture (its record: uid, bytes, ...). */
    uploadTile(tile) {
      return store.upload(tile);
    },
    releaseTile(texture) {
      store.release(texture);
    },
    setGeometry(buffer) {
      const res = parseGLB(buffer);
      if (!res.ok) return {ok: false, error: `geometry: ${res.error}`};
      if (geometry) geometry.dispose();
      const vao = gl.createVertexArray();
      gl.bindVertexArray(vao);
      const vbo = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, vbo);
      gl.bufferData(gl.ARRAY_BUFFER, res.positions, gl.STATIC_DRAW);
      gl.enableVertexAttribArray(0);
      gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
      const ibo = gl.createBuffer();
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ibo);
      gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, res.indices, gl.STATIC_DRAW);
      gl.bindVertexArray(null);
      const geomOrigin = manifest.geometry?.[0]?.origin || origin;
      geometry = {
        vao,
        count: res.indices.length,
        offset: new Float32Array(sub(geomOrigin, origin)),
        bytes: res.positions.byteLength + res.indices.byteLength,
        dispose() {
          gl.deleteVertexArray(vao);
          gl.deleteBuffer(vbo);
          gl.deleteBuffer(ibo);
        },
      };
      return {ok: true, triangles: res.triangles};
    },
    render(view, drawList, params) {
      if (contextLost) return;
      frame = {drawCalls: 0, barbs: 0, flagAware: 0, nearest: 0};
      const p = resolveParams(params || {});
      const w = Math.max(1, Math.round(view.width)), h = Math.max(1, Math.round(view.height));
      if (canvas.width !== w) canvas.width = w;
      if (canvas.height !== h) canvas.height = h;
      ensureTarget(w, h);
      const cam = cameraMatrices(view, origin, sceneRadius);
      if (!cam.invViewProj) return;
      const slice = p.slice ? {normal: p.slice.normal, d: p.slice.d + dot(p.slice.normal, origin)} : null;
      const items = [];
      for (const d of drawList || []) {
        const entry = d.tile;
        if (!entry || !entry.tex || entry.flagsTexture) continue;
        entry.boundsRel = {min: sub(d.bounds.min, origin), max: sub(d.bounds.max, origin)};
        items.push({entry, flags: d.flags && d.flags.tex ? d.flags : null});
      }
      drawOpaque(cam, items, p, slice);
      copyToCanvas();
      if (p.mode === 'iso' || p.mode === 'volume') drawVolumes(cam, items.filter((i) => i.entry.tex), p, slice);
      if (!gpuTimer.sync) {
        gpuTimer.sync = gl.fenceSync(gl.SYNC_GPU_COMMANDS_COMPLETE, 0);
        gpuTimer.start = performance.now();
        gl.flush();
      }
    },
    /**
     * Milliseconds from the end of a render() call to the GPU finishing it, for the last frame
     * whose end has been seen (polled: as fine as the calls to this); 0 before any.
     */
    gpuFrameMs() {
      if (gpuTimer.sync && gl.getSyncParameter(gpuTimer.sync, gl.SYNC_STATUS) === gl.SIGNALED) {
        gpuTimer.ms = performance.now() - gpuTimer.start;
        gl.deleteSync(gpuTimer.sync);
        gpuTimer.sync = null;
      }
      return gpuTimer.ms;
    },
    stats() {
      return {
        gpuBytes: store.textureBytes + barbBytes + (geometry ? geometry.bytes : 0) + arrow.byteLength,
        textures: store.textureCount,
        drawCalls: frame.drawCalls,
        barbs: frame.barbs,
        flagAwareRegions: frame.flagAware,
        nearestRegions: frame.nearest,
        caps: store.caps,
        contextLost,
      };
    },
    /** RGBA8 pixels of the canvas (row 0 = bottom); call right after render(). */
    readPixels(x = 0, y = 0, w = canvas.width, h = canvas.height) {
      const out = new Uint8Array(w * h * 4);
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      gl.readPixels(x, y, w, h, gl.RGBA, gl.UNSIGNED_BYTE, out);
      return out;
    },
    /** Frees what the renderer owns; textures are released by their owner (releaseTile). */
    dispose() {
      canvas.removeEventListener('webglcontextlost', onLost);
      if (geometry) geometry.dispose();
      if (target) target.dispose();
      for (const p of Object.values(progs)) p.dispose();
      gl.deleteTexture(lut);
      gl.deleteTexture(noFlags);
      gl.deleteSampler(nearestSampler);
      gl.deleteBuffer(arrowVbo);
      gl.deleteBuffer(cubeVbo);
      gl.deleteBuffer(cubeIbo);
      gl.deleteVertexArray(cubeVao);
    },
  };
}

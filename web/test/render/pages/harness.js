// Page side of the renderer's shader tests: builds synthetic tiles from
// analytic fields, renders them with the real renderer and reports pixels.
// Node drives it through playwright (see ../browser/*.test.mjs).

import {sampleColormap} from '../../../src/render/colormaps.js';
import {createLegend, showRenderError} from '../../../src/render/legend.js';
import {createRenderer} from '../../../src/render/renderer.js';
import {buildGLB} from '../glb-builder.mjs';

import {uploadValues} from './upload-values.js';

let renderer = null;
let pixels = null;
const kept = new Map();
const textures = new Map();  // `${region}|${quantity}|${lod}` -> the renderer's texture
const keyOf = (k) => `${k.region}|${k.quantity}|${k.lod}`;

function put(key, tile) {
  const old = textures.get(keyOf(key));
  if (old) renderer.releaseTile(old);
  const t = uploadValues(renderer, tile, key.quantity === '_flags');
  textures.set(keyOf(key), t);
  return t.bytes;
}
const canvas = document.getElementById('c');

/** Tile of LoD `lod` with halo `halo` for region bounds [bmin,bmax], f(x,y,z) -> number | [x,y,z]. */
function fieldTile(lod, halo, bmin, bmax, f, components = 1) {
  const n = 2 ** lod, N = n + 2 * halo;
  const data = new Float32Array(N * N * N * components);
  const vs = [0, 1, 2].map((k) => (bmax[k] - bmin[k]) / n);
  let min = Infinity, max = -Infinity, o = 0;
  for (let k = 0; k < N; ++k) {
    for (let j = 0; j < N; ++j) {
      for (let i = 0; i < N; ++i) {
        // Halo voxels hold the neighbour's voxel value: the field at that voxel's centre.
        const p = [i, j, k].map((q, a) => bmin[a] + (q - halo + 0.5) * vs[a]);
        const v = f(...p);
        for (let c = 0; c < components; ++c) {
          const x = components === 1 ? v : v[c];
          data[o++] = x;
          if (x < min) min = x;
          if (x > max) max = x;
        }
      }
    }
  }
  return {data, shape: [N, N, N, components], halo, min, max};
}

window.harness = {
  setup(opts = {}) {
    try {
      if (renderer) {
        for (const t of textures.values()) renderer.releaseTile(t);
        renderer.dispose();
      }
      textures.clear();
      renderer = createRenderer(canvas, {
        manifest: opts.manifest || {origin: [0, 0, 0]},
        preserveDrawingBuffer: true,
        textureFormat: opts.textureFormat
      });
      return {ok: true};
    } catch (e) {
      showRenderError(document.body, e);
      return {ok: false, error: e.message};
    }
  },
  // field: JS source of a function (x,y,z) => value; compiled here so tests can pass it.
  upload(key, lod, halo, bounds, fieldSource, components = 1) {
    const f = new Function('x', 'y', 'z', `return (${fieldSource});`);
    return put(key, fieldTile(lod, halo, bounds.min, bounds.max, f, components));
  },
  uploadRaw(key, tile) {
    return put(key, tile);
  },
  setGeometry(spec) {
    return renderer.setGeometry(buildGLB(spec));
  },
  // drawList: [{region, lod, quantity, bounds}] of tiles uploaded above; a `_flags` tile of the
  // same region and LoD goes with each entry.
  render(view, drawList, params) {
    const list = (drawList || []).map((d) => ({
      tile: textures.get(keyOf({region: d.region, quantity: d.quantity ?? params?.quantity, lod: d.lod})) ?? null,
      flags: textures.get(keyOf({region: d.region, quantity: '_flags', lod: d.lod})) ?? null,
      bounds: d.bounds,
    }));
    renderer.render(view, list, params);
    pixels = renderer.readPixels();
    return renderer.stats();
  },
  // Pixel (x, y) with y = 0 at the top, as in screenshots.
  pixel(x, y) {
    const row = canvas.height - 1 - y, o = (row * canvas.width + x) * 4;
    return [pixels[o], pixels[o + 1], pixels[o + 2], pixels[o + 3]];
  },
  row(y) {
    return Array.from({length: canvas.width}, (_, x) => this.pixel(x, y));
  },
  // Number of pixels differing from `bg` by more than tol in any channel.
  countNot(bg, tol = 8) {
    let n = 0;
    for (let i = 0; i < pixels.length; i += 4) {
      if (Math.abs(pixels[i] - bg[0]) > tol || Math.abs(pixels[i + 1] - bg[1]) > tol ||
          Math.abs(pixels[i + 2] - bg[2]) > tol)
        ++n;
    }
    return n;
  },
  // Keeps the current pixels under `name`; meanDiff compares two kept images (RGB mean |a-b|).
  keep(name) {
    kept.set(name, pixels.slice());
  },
  meanDiff(a, b) {
    const x = kept.get(a), y = kept.get(b);
    let sum = 0;
    for (let i = 0; i < x.length; ++i)
      if (i % 4 !== 3) sum += Math.abs(x[i] - y[i]);
    return sum / (x.length * 0.75);
  },
  colormap: (name, t) => sampleColormap(name, t),
  stats: () => renderer.stats(),
  // Loses the WebGL context as a GPU reset would; resolves after the event.
  loseContext() {
    const ext = canvas.getContext('webgl2').getExtension('WEBGL_lose_context');
    if (!ext) return Promise.resolve(false);
    return new Promise((ok) => {
      canvas.addEventListener('webglcontextlost', () => setTimeout(() => ok(true), 0), {once: true});
      ext.loseContext();
    });
  },
  // Builds the renderer's panel folder in a real lil-gui against an app-like
  // state holder, sets controllers by name (as a user would) and returns the
  // resulting params after each step.
  async panel(manifest, steps) {
    const {default: GUI} = await import('/node_modules/lil-gui/dist/lil-gui.esm.js');
    const {renderControls} = await import('../../../src/render/panel-controls.js');
    const app = {params: {quantity: 'U'}, manifest};
    const api = {
      getState: () => ({params: {...app.params}, manifest: app.manifest}),
      setParams: (o) => Object.assign(app.params, o)
    };
    const gui = new GUI();
    renderControls(gui, api);
    const out = [];
    for (const [name, value] of steps) {
      const c = gui.controllersRecursive().find((x) => x._name === name);
      if (!c) throw new Error(`no controller "${name}"`);
      c.setValue(value);
      if (c._onFinishChange) c._callOnFinishChange();
      out.push(JSON.parse(JSON.stringify(app.params)));
    }
    gui.destroy();
    return out;
  },
  // Draws a legend into the page and returns its text parts.
  legend(opts) {
    const l = createLegend(document.body);
    l.update(opts);
    const el = l.element;
    const out = {
      title: el.querySelector('.cfd-legend-title').textContent,
      ticks: [...el.querySelectorAll('.cfd-legend-ticks span')].map((t) => t.textContent),
      nan: el.querySelector('.cfd-legend-nan').textContent
    };
    l.dispose();
    return out;
  },
  release(key) {
    const t = textures.get(keyOf(key));
    if (t) renderer.releaseTile(t);
    textures.delete(keyOf(key));
  },
};
window.harnessReady = true;

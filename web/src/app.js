// The app shell: picks a dataset, validates its manifest, owns the camera, runs the frame loop
// (scheduler -> loads -> renderer) and exposes everything as window.cfdtiles.
//
// Interface with the renderer (web/src/render/renderer.js, written separately):
//
//   import { createRenderer } from './render/renderer.js';
//   const r = createRenderer(canvas, { manifest });  // throws Error('WebGL2 not available') without WebGL2
//   r.caps                     // {norm16, float32}: the texture formats it takes (core/gpu-tile.js)
//   r.uploadTile(tile)         // tile: toGpuTile()'s texture bytes, made by the decode worker;
//                              // returns the texture {uid, bytes, ...}, which the tile cache keeps
//   r.releaseTile(texture)     // frees it
//   r.setGeometry(arrayBuffer) // GLB from /api/datasets/{ds}/geometry (absent: 404, skipped)
//   r.render(view, drawList, params)
//       view: {position, target, up (world coordinates, doubles), fov (vertical, degrees), width, height}
//       drawList: [{tile: texture, flags: texture of the region's `_flags` tile at that LoD | null,
//                   bounds: {min, max} (world)}], one entry per region (flags are loaded when params
//                 need them: barbs without inferred voxels, or params.flags)
//       params: {mode: 'iso'|'volume'|'barbs', quantity, iso, range: [a, b], colormap, opacity,
//                barbScale, barbFilter: {x, y, z, mag: [a, b]}, showInferred, slice, flags, ...}
//   r.stats() -> {gpuBytes, textures, drawCalls, barbs}
//   r.dispose()
//
// window.cfdtiles (scripts, tests, the panel): stats(), getState(), setCamera({position, target,
// up, fov}), setDataset(name), setQuantity(name), setMode(m), setIso(v), setRange(a, b),
// setBudget(gpuBytes, cpuBytes = gpuBytes / 2), setParams(obj) (render parameters, pixelError,
// barbSpacing, maxConcurrent), setStrategy('sse'|'finest'|'thesis'), setLods(kind, lods),
// setOverview(ratio), resetView(), axisView(axis, sign), setFlyMode(bool), ready().
// Calls made before the first dataset is open wait for it (they return a promise then).
// ready() resolves once nothing for the current view is queued, in flight or waiting to upload,
// the camera has been still for SETTLE_MS, the buildings are loaded, and the frame drawn after
// that is on the canvas: the same URL and camera then give the same pixels. Tiles that failed or
// cannot fit the budget do not hold it back. It rejects when the dataset or renderer failed.
import {Camera} from './core/camera.js';
import {defaultQuantity, validateManifest, viewableQuantities} from './core/manifest.js';
import {DEFAULT_BARB_SPACING, DEFAULT_PIXEL_ERROR, STRATEGIES} from './core/policy.js';
import {Session} from './core/session.js';
import {createServerSource} from './core/source.js';
import {createStaticSource} from './core/static-source.js';
import {attachControls} from './ui/controls.js';
import {createOverlay} from './ui/overlay.js';
import {createPanel} from './ui/panel.js';

const MB = 1 << 20;
const PROGRESS_MS = 250;
// While tiles arrive, a frame is drawn at most every PROGRESS_MS, or every PROGRESS_FRAMES times
// the GPU time of a frame where drawing is slow (thousands of regions on a software GPU), so that
// drawing the progress does not take the CPU the loading needs.
const PROGRESS_FRAMES = 8;
const panelHooks = [];
let panelInstance = null;

/**
 * Lets other modules (the renderer's UI) add controls: fn(gui, api) runs when the panel exists.
 */
export function addPanelControls(fn) {
  panelHooks.push(fn);
  if (panelInstance) fn(panelInstance.gui, window.cfdtiles);
}

/** Default display parameters for a quantity. */
function paramsFor(q, previous) {
  const vector = q.kind === 'vector';
  const range = vector ? [0, q.max[3]] : [q.min, q.max];
  const mode = vector ? 'barbs' : previous.mode === 'barbs' ? 'iso' : previous.mode;
  return {...previous, quantity: q.name, mode, range, iso: (range[0] + range[1]) / 2};
}

export async function startApp(
    {canvas, overlayRoot, panelContainer = null, source = null, query = location.search}) {
  const args = new URLSearchParams(query);
  // ?static=URL reads a dataset folder straight from a static host (Range requests into tiles.pack).
  source = source ?? (args.has('static') ? createStaticSource(args.get('static')) : createServerSource(''));
  const num = (name, fallback) => {
    const v = Number(args.get(name));
    return args.has(name) && Number.isFinite(v) && v >= 0 ? v : fallback;
  };
  const overlay = createOverlay(overlayRoot);
  const camera = new Camera();
  let renderMod = null;
  let renderer = null;
  let legend = null;
  let session = null;
  let datasets = [];
  let fatal = null;    // Error: renderer or dataset could not start
  let loading = null;  // promise of the dataset being opened
  let geometryLoading = null;  // promise of the buildings being loaded
  let version = 0;     // bumps on every change that can alter what should be drawn
  let renderedVersion = -1;
  let renderedSig = '';  // the tiles of the last frame drawn
  let lastRenderT = 0;
  let frameMs = 0;
  let frames = 0;
  let lastOverlay = 0;
  let waiters = [];
  let strategy = STRATEGIES.includes(args.get('strategy')) ? args.get('strategy') : 'sse';
  const budgetMB = Number(args.get('budget'));
  const budgets = {gpuBytes: (budgetMB > 0 ? budgetMB : 512) * MB, cpuBytes: (budgetMB > 0 ? budgetMB / 2 : 256) * MB};
  let maxConcurrent = 6;
  let params = {
    mode: 'iso',
    quantity: null,
    iso: null,
    range: null,
    colormap: 'viridis',
    opacity: 0.05,
    barbScale: 1,
    barbFilter: {},
    showInferred: false,
    slice: null,
    flags: false,
    pixelError: num('pixelError', 0) > 0 ? num('pixelError', 0) : DEFAULT_PIXEL_ERROR,
    barbSpacing: num('barbSpacing', 0) > 0 ? num('barbSpacing', 0) : DEFAULT_BARB_SPACING,
  };

  const changed = () => {
    version += 1;
  };
  const showError = (msg) => overlay.error(msg);

  const controls = attachControls(canvas, camera, {
    sceneSize: () => (session ? Math.hypot(...session.manifest.grid.region_size) * 2 : 100),
    onChange: changed,
    onKey: (k, shift) => {
      if (!session) return;
      if (k === 'r')
        api.resetView();
      else if (k === 'x' || k === 'y' || k === 'z')
        api.axisView(k, shift ? -1 : 1);
      else if (k === 'f')
        changed();
    },
  });

  function viewSize() {
    const dpr = Math.min(2, window.devicePixelRatio || 1);
    return {
      width: Math.max(1, Math.round(canvas.clientWidth * dpr)),
      height: Math.max(1, Math.round(canvas.clientHeight * dpr))
    };
  }

  function settle(err) {
    const list = waiters;
    waiters = [];
    for (const w of list) (err ? w.reject(err) : w.resolve(api.stats()));
  }

  async function openDataset(name) {
    const raw = await source.loadManifest(name);
    const v = validateManifest(raw);
    if (!v.ok) throw new Error(`dataset '${name}': ${v.error}`);
    const manifest = v.manifest;
    if (session) session.dispose();
    session = null;
    if (renderer) renderer.dispose();
    renderer = renderMod.createRenderer(canvas, {manifest});
    session = new Session({
      name,
      manifest,
      source,
      onChange: pump,
      renderer,
      budgets,
      maxConcurrent,
      strategy,
      // The first back-off after a failed request (doubling, capped); tests shorten it.
      retryBaseMs: num('retryAfter', 500),
    });
    const qs = viewableQuantities(manifest);
    const want = args.get('quantity');
    params = paramsFor(qs.find((q) => q.name === want) ?? defaultQuantity(manifest), params);
    const mode = args.get('mode');
    if (mode === 'iso' || mode === 'volume' || mode === 'barbs') params.mode = mode;
    camera.aspect = viewSize().width / viewSize().height;
    camera.reset(manifest.bounds);
    changed();
    geometryLoading = manifest.geometry && manifest.geometry.length ? loadGeometry(name, manifest) : null;
    syncPanel();
  }

  async function loadGeometry(name, manifest) {
    try {
      const res = await fetch(source.geometryUrl(name, manifest));
      if (res.status === 404) return;
      if (!res.ok) throw new Error(`HTTP ${res.status}`);
      const buf = await res.arrayBuffer();
      if (!session || session.name !== name) return;
      const r = renderer.setGeometry(buf);
      if (r && r.ok === false) throw new Error(r.error);
      changed();
    } catch (e) {
      showError(`buildings not shown: ${e.message}`);
    } finally {
      if (session && session.name === name) geometryLoading = null;
    }
  }

  // One loading step: the scheduler's answer applied (cancel, evict, fetch, upload).
  function loadStep(t, opts) {
    const {width, height} = viewSize();
    camera.aspect = width / height;
    return session.step(camera.toScheduler(width, height, canvas.clientHeight), params, t, opts);
  }

  // Loading does not wait for the next animation frame: when a tile arrives (or fails), the
  // scheduler runs at once and starts the next requests. Where drawing is slow (thousands of
  // regions, a software GPU), frames are far apart and would otherwise cap the request rate.
  let pumpQueued = false;
  function pump() {
    if (pumpQueued) return;
    pumpQueued = true;
    setTimeout(() => {
      pumpQueued = false;
      if (session && !fatal) loadStep(performance.now(), {draw: false});
    }, 0);
  }

  function frame(t) {
    requestAnimationFrame(frame);
    if (!session || fatal) return;
    const {width, height} = viewSize();
    const out = loadStep(t);
    const versionNow = version;
    // A camera or setting change renders at once; tiles arriving render at most every
    // PROGRESS_MS (and once loading is complete), so a burst of arrivals does not cost a frame each.
    const tilesChanged = out.signature !== renderedSig;
    const progressMs = Math.max(PROGRESS_MS, PROGRESS_FRAMES * (renderer.gpuFrameMs?.() ?? 0));
    if (versionNow !== renderedVersion || (tilesChanged && (out.complete || t - lastRenderT >= progressMs))) {
      const t0 = performance.now();
      try {
        renderer.render(camera.toView(width, height), out.draw, params);
      } catch (e) {
        fatal = new Error(`render failed: ${e.message}`);
        showError(fatal.message);
        settle(fatal);
        return;
      }
      frameMs = performance.now() - t0;
      frames += 1;
      renderedSig = out.signature;
      lastRenderT = t;
      renderedVersion = versionNow;
    }
    // The frame on the canvas is the final one for this view: resolve ready().
    if (out.complete && !geometryLoading && renderedVersion === version && renderedSig === out.signature &&
        waiters.length) {
      const ready = waiters.filter((w) => w.version <= renderedVersion);
      waiters = waiters.filter((w) => w.version > renderedVersion);
      for (const w of ready) w.resolve(api.stats());
    }
    if (t - lastOverlay > 250) {
      lastOverlay = t;
      overlay.update(api.stats());
      if (legend) {
        const q = session.manifest.quantities.find((x) => x.name === params.quantity);
        legend.update({
          name: params.mode === 'barbs' ? `|${q.name}|` : q.name,
          units: q.units || '',
          min: params.range[0],
          max: params.range[1],
          colormap: params.colormap
        });
      }
      if (session.workerError) showError(`decode worker: ${session.workerError}`);
    }
  }

  function syncPanel() {
    if (panelInstance) panelInstance.sync(api.getState());
  }

  const need = () => {
    if (!session) throw new Error('no dataset loaded');
    return session;
  };

  const api = {
    stats() {
      const base = session ? session.stats() : {dataset: null};
      return {
        ...base,
        quantity: params.quantity,
        mode: params.mode,
        frameMs,
        frames,
        renderer: renderer ? renderer.stats() : null,
        error: fatal ? fatal.message : null,
      };
    },
    getState() {
      const s = session;
      const q = s && s.manifest.quantities.find((x) => x.name === params.quantity);
      return {
        datasets: datasets.map((d) => d.name),
        dataset: s ? s.name : null,
        quantities: s ? viewableQuantities(s.manifest).map((x) => x.name) : [],
        params: {...params},
        strategy,
        budgets: {...budgets},
        maxConcurrent,
        flyMode: controls.flyMode,
        camera: camera.toView(viewSize().width, viewSize().height),
        lods: s ? {scalar: s.policies.scalar.lods, vector: s.policies.vector.lods} : null,
        overview: s ? s.policies.scalar.overview : 0,
        valueRange: q ? (q.kind === 'vector' ? [0, q.max[3]] : [q.min, q.max]) : null,
        manifest: s ? s.manifest : null,
      };
    },
    setCamera(v) {
      const err = camera.set(v);
      if (err) throw new Error(err);
      changed();
    },
    async setDataset(name) {
      if (!datasets.some((d) => d.name === name)) throw new Error(`unknown dataset '${name}'`);
      if (!renderMod) throw fatal ?? new Error('renderer not loaded');
      loading = openDataset(name);
      try {
        await loading;
        showError('');
      } catch (e) {
        showError(e.message);
        throw e;
      } finally {
        loading = null;
      }
    },
    setQuantity(name) {
      const q = viewableQuantities(need().manifest).find((x) => x.name === name);
      if (!q) throw new Error(`unknown quantity '${name}'`);
      params = paramsFor(q, params);
      changed();
      syncPanel();
    },
    setMode(m) {
      if (m !== 'iso' && m !== 'volume' && m !== 'barbs')
        throw new Error(`mode: expected 'iso', 'volume' or 'barbs', got '${m}'`);
      params = {...params, mode: m};
      changed();
      syncPanel();
    },
    setIso(v) {
      if (!Number.isFinite(v)) throw new Error('iso: expected a finite number');
      params = {...params, iso: v};
      changed();
      syncPanel();
    },
    setRange(a, b) {
      if (!Number.isFinite(a) || !Number.isFinite(b) || a > b) throw new Error('range: expected finite a <= b');
      params = {...params, range: [a, b]};
      changed();
      syncPanel();
    },
    setBudget(gpuBytes, cpuBytes = gpuBytes / 2) {
      if (!(gpuBytes > 0) || !(cpuBytes > 0)) throw new Error('budget: expected positive byte counts');
      budgets.gpuBytes = gpuBytes;
      budgets.cpuBytes = cpuBytes;
      if (session) session.setBudgets(budgets);
      changed();
      syncPanel();
    },
    setParams(obj) {
      const {maxConcurrent: mc, quantity, mode, iso, range, ...rest} = obj || {};
      for (const f of ['pixelError', 'barbSpacing']) {
        if (rest[f] !== undefined && !(Number.isFinite(rest[f]) && rest[f] > 0))
          throw new Error(`${f}: expected a positive number of pixels`);
      }
      // The fields the loader depends on go through their checked setters.
      if (quantity !== undefined) api.setQuantity(quantity);
      if (mode !== undefined) api.setMode(mode);
      if (iso !== undefined) api.setIso(iso);
      if (range !== undefined) {
        if (!Array.isArray(range) || range.length !== 2) throw new Error('range: expected [a, b]');
        api.setRange(range[0], range[1]);
      }
      if (mc !== undefined) {
        if (!(Number.isInteger(mc) && mc >= 1)) throw new Error('maxConcurrent: expected an integer >= 1');
        maxConcurrent = mc;
        if (session) session.maxConcurrent = mc;
      }
      params = {...params, ...rest};
      changed();
      syncPanel();
    },
    setStrategy(s) {
      if (!STRATEGIES.includes(s)) throw new Error(`strategy: expected one of ${STRATEGIES.join(', ')}`);
      strategy = s;
      if (session) session.setStrategy(s);
      changed();
      syncPanel();
    },
    setLods(kind, lods) {
      const err = need().setLods(kind, lods);
      if (!err) changed();
      return err;
    },
    /** Overview distance (ratio of the region size; 0 = the thesis rules only). */
    setOverview(ratio) {
      const err = need().setOverview(ratio);
      if (err) throw new Error(err);
      changed();
      syncPanel();
    },
    resetView() {
      camera.reset(need().manifest.bounds);
      changed();
    },
    axisView(axis, sign) {
      camera.axisView(need().manifest.bounds, axis, sign);
      changed();
    },
    setFlyMode(v) {
      controls.flyMode = v;
      syncPanel();
    },
    showError,
    ready() {
      if (fatal) return Promise.reject(fatal);
      return new Promise((resolve, reject) => {
        const w = {version, resolve, reject};
        if (loading) loading.catch((e) => reject(e));
        waiters.push(w);
      });
    },
  };
  // Until the first dataset is open, calls wait for it instead of failing on a missing session
  // or dataset list (a script may call as soon as window.cfdtiles exists).
  let started = false;
  let markStarted;
  const startup = new Promise((resolve) => {
    markStarted = () => {
      started = true;
      resolve();
    };
  });
  const direct = {...api};
  for (const k of Object.keys(api)) {
    if (k === 'stats' || k === 'getState' || k === 'showError') continue;
    const fn = api[k];
    api[k] = (...a) => (started ? fn(...a) : startup.then(() => fn(...a)));
  }
  window.cfdtiles = api;

  // The renderer is a separate module: if it cannot load, say so on screen.
  try {
    renderMod = await import('./render/renderer.js');
  } catch (e) {
    fatal = new Error(`renderer module failed to load: ${e.message}`);
  }
  try {
    if (renderMod) {
      const {createLegend} = await import('./render/legend.js');
      legend = createLegend(overlayRoot.querySelector('.cfd-legend-slot') ?? overlayRoot);
    }
  } catch {
    legend = null;  // the legend is optional
  }
  if (renderMod) {
    // The renderer's own controls (barb filters, slice, transfer function, ray quality).
    try {
      addPanelControls((await import('./render/panel-controls.js')).renderControls);
    } catch (e) {
      showError(`renderer controls unavailable: ${e.message}`);
    }
  }
  try {
    const colormaps = renderMod ? Object.keys((await import('./render/colormaps.js')).COLORMAPS) : ['viridis'];
    panelInstance = createPanel(api, {colormaps, container: panelContainer});
    // Where the panel would cover much of the view, it starts closed (its title bar opens it).
    if (window.innerWidth < 1200 || window.innerHeight < 700) panelInstance.gui.close();
    for (const fn of panelHooks) fn(panelInstance.gui, api);
  } catch (e) {
    showError(`control panel unavailable: ${e.message}`);
  }

  try {
    datasets = await source.listDatasets();
  } catch (e) {
    fatal = fatal ?? e;
  }
  if (!fatal && datasets.length === 0) fatal = new Error('the server has no datasets');
  if (!fatal) {
    const want = args.get('dataset');
    const pick = datasets.find((d) => d.name === want) ?? datasets[0];
    try {
      await direct.setDataset(pick.name);
    } catch (e) {
      fatal = e;
    }
  }
  markStarted();
  if (fatal) {
    showError(fatal.message);
    if (renderMod === null || /WebGL2/.test(fatal.message)) {
import('./render/legend.js').then((m) => m.showRenderError(overlayRoot, fatal)).catch(() => {});
    }
    settle(fatal);
  }
  syncPanel();
  requestAnimationFrame(frame);
  return api;
}

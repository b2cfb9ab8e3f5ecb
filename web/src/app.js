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
// barbSpacing, rangePerTime, maxConcurrent), setStrategy('sse'|'finest'|'thesis'), setLods(kind,
// lods), setOverview(ratio), setTime(name), stepTime(delta), play(), pause(), setSpeed(steps/s),
// resetView(), axisView(axis, sign), setFlyMode(bool), ready() (methods in api.js).
// Calls made before the first dataset is open wait for it (they return a promise then).
// ready() resolves once nothing for the current view is queued, in flight or waiting to upload,
// the camera has been still for SETTLE_MS, the buildings are loaded, and the frame drawn after
// that is on the canvas: the same URL and camera then give the same pixels. Tiles that failed or
// cannot fit the budget do not hold it back. It rejects when the dataset or renderer failed.
import {createApi, paramsFor} from './api.js';
import {Analysis} from './core/analysis.js';
import {Camera} from './core/camera.js';
import {defaultQuantity, validateManifest, viewableQuantities} from './core/manifest.js';
import {Playback} from './core/playback.js';
import {DEFAULT_BARB_SPACING, DEFAULT_PIXEL_ERROR, STRATEGIES} from './core/policy.js';
import {Session} from './core/session.js';
import {createServerSource} from './core/source.js';
import {createStaticSource} from './core/static-source.js';
import {attachControls} from './ui/controls.js';
import {createOverlay} from './ui/overlay.js';
import {createAnalysisUi} from './ui/analysis-panel.js';
import {createPanel} from './ui/panel.js';
import {attachUrlState, hashToView} from './ui/url-state.js';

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
  const budgetMB = Number(args.get('budget'));
  // The state the API (api.js) and the frame loop share.
  const st = {
    camera: new Camera(),
    renderMod: null,
    renderer: null,
    session: null,
    analysis: null,
    playback: null,
    datasets: [],
    fatal: null,    // Error: renderer or dataset could not start
    loading: null,  // promise of the dataset being opened
    version: 0,     // bumps on every change that can alter what should be drawn
    waiters: [],    // ready() calls: {version, resolve, reject}
    frameMs: 0,
    frames: 0,
    strategy: STRATEGIES.includes(args.get('strategy')) ? args.get('strategy') : 'sse',
    budgets: {gpuBytes: (budgetMB > 0 ? budgetMB : 512) * MB, cpuBytes: (budgetMB > 0 ? budgetMB / 2 : 256) * MB},
    maxConcurrent: 6,
    params: {
      mode: 'iso',
      quantity: null,
      iso: null,
      range: null,
      rangePerTime: false,
      colormap: 'viridis',
      opacity: 0.05,
      barbScale: 1,
      barbFilter: {},
      showInferred: false,
      slice: null,
      flags: false,
      pixelError: num('pixelError', 0) > 0 ? num('pixelError', 0) : DEFAULT_PIXEL_ERROR,
      barbSpacing: num('barbSpacing', 0) > 0 ? num('barbSpacing', 0) : DEFAULT_BARB_SPACING,
    },
    changed: () => {
      st.version += 1;
    },
    showError: (msg) => overlay.error(msg),
    syncPanel: () => {
      if (panelInstance) panelInstance.sync(api.getState());
    },
    viewSize,
    cssSize: () => ({width: Math.max(1, canvas.clientWidth), height: Math.max(1, canvas.clientHeight)}),
    openDataset,
    showTime,
    screenshot,
    legendInfo,
  };
  let legend = null;
  let geometryLoading = null;  // promise of the buildings being loaded
  let renderedVersion = -1;
  let renderedSig = '';  // the tiles of the last frame drawn
  let lastRenderT = 0;
  let lastOverlay = 0;
  let lastDraw = [];  // the draw list of the frame on the canvas
  let analysisUi = null;

  st.controls = attachControls(canvas, st.camera, {
    sceneSize: () => (st.session ? Math.hypot(...st.session.manifest.grid.region_size) * 2 : 100),
    onChange: st.changed,
    onClick: (x, y) => analysisUi?.click(x, y),
    onKey: (k, shift) => {
      if (!st.session) return;
      if (k === 'r')
        api.resetView();
      else if (k === 'x' || k === 'y' || k === 'z')
        api.axisView(k, shift ? -1 : 1);
      else if (k === 'f')
        st.changed();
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
    const list = st.waiters;
    st.waiters = [];
    for (const w of list) (err ? w.reject(err) : w.resolve(api.stats()));
  }

  async function openDataset(name) {
    const raw = await source.loadManifest(name);
    const v = validateManifest(raw);
    if (!v.ok) throw new Error(`dataset '${name}': ${v.error}`);
    const manifest = v.manifest;
    if (st.session) st.session.dispose();
    if (st.analysis) st.analysis.dispose();
    st.session = null;
    if (st.renderer) st.renderer.dispose();
    st.renderer = st.renderMod.createRenderer(canvas, {manifest});
    const session = new Session({
      name,
      manifest,
      source,
      onChange: pump,
      renderer: st.renderer,
      budgets: st.budgets,
      maxConcurrent: st.maxConcurrent,
      strategy: st.strategy,
      // The first back-off after a failed request (doubling, capped); tests shorten it.
      retryBaseMs: num('retryAfter', 500),
    });
    const first = session.times.indexOf(args.get('time'));
    session.setTime(Math.max(0, first));
    st.session = session;
    st.analysis = new Analysis(session);
    st.playback = new Playback(session.times.length, session.time);
    const qs = viewableQuantities(manifest);
    const want = args.get('quantity');
    st.params = paramsFor(qs.find((q) => q.name === want) ?? defaultQuantity(manifest), st.params, session.time);
    const mode = args.get('mode');
    if (mode === 'iso' || mode === 'volume' || mode === 'barbs') st.params.mode = mode;
    st.camera.aspect = viewSize().width / viewSize().height;
    st.camera.reset(manifest.bounds);
    st.changed();
    geometryLoading = manifest.geometry && manifest.geometry.length ? loadGeometry(name, manifest) : null;
    st.syncPanel();
  }

  async function loadGeometry(name, manifest) {
    try {
      const res = await fetch(source.geometryUrl(name, manifest));
      if (res.status === 404) return;
      if (!res.ok) throw new Error(`HTTP ${res.status}`);
      const buf = await res.arrayBuffer();
      if (!st.session || st.session.name !== name) return;
      const r = st.renderer.setGeometry(buf);
      if (r && r.ok === false) throw new Error(r.error);
      st.changed();
    } catch (e) {
      st.showError(`buildings not shown: ${e.message}`);
    } finally {
      if (st.session && st.session.name === name) geometryLoading = null;
    }
  }

  /** Shows time index t (the API, the panel and playback); the colour range follows if per time. */
  function showTime(t) {
    st.session.setTime(t);
    st.playback.seek(t);
    if (st.params.rangePerTime) {
      const q = st.session.manifest.quantities.find((x) => x.name === st.params.quantity);
      st.params = {...paramsFor(q, st.params, t), iso: st.params.iso};
    }
    st.changed();
    st.syncPanel();
  }

  /** What the legend shows for the current params. */
  function legendInfo() {
    const q = st.session.manifest.quantities.find((x) => x.name === st.params.quantity);
    return {
      name: st.params.mode === 'barbs' || q.kind === 'vector' ? `|${q.name}|` : q.name,
      units: q.units || '',
      min: st.params.range[0],
      max: st.params.range[1],
      colormap: st.params.colormap,
    };
  }

  /**
   * The picture as a PNG Blob: the frame drawn again and copied at once (the drawing buffer is
   * not kept), with the legend, without the panel and the overlays.
   */
  function screenshot() {
    const {width, height} = viewSize();
    st.renderer.render(st.camera.toView(width, height), lastDraw, st.params);
    const out = document.createElement('canvas');
    out.width = canvas.width;
    out.height = canvas.height;
    const ctx = out.getContext('2d');
    ctx.drawImage(canvas, 0, 0);
    const dpr = canvas.width / Math.max(1, canvas.clientWidth);
    ctx.scale(dpr, dpr);
    st.legendModule?.drawLegend(ctx, legendInfo(), canvas.clientWidth, canvas.clientHeight);
    return new Promise((resolve, reject) =>
      out.toBlob((b) => (b ? resolve(b) : reject(new Error('screenshot: the canvas could not be encoded'))), 'image/png'));
  }

  // One loading step: the scheduler's answer applied (cancel, evict, fetch, upload).
  function loadStep(t, opts) {
    const {width, height} = viewSize();
    st.camera.aspect = width / height;
    st.session.setAhead(st.playback.ahead);
    return st.session.step(st.camera.toScheduler(width, height, canvas.clientHeight), st.params, t, opts);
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
      if (st.session && !st.fatal) loadStep(performance.now(), {draw: false});
    }, 0);
  }

  function frame(t) {
    requestAnimationFrame(frame);
    if (!st.session || st.fatal) return;
    const {width, height} = viewSize();
    let out = loadStep(t);
    const step = st.playback.tick(t, out.aheadReady);
    if (step >= 0) {
      showTime(step);
      out = loadStep(t);
    }
    const versionNow = st.version;
    // A camera or setting change renders at once; tiles arriving render at most every
    // PROGRESS_MS (and once loading is complete), so a burst of arrivals does not cost a frame each.
    const tilesChanged = out.signature !== renderedSig;
    const progressMs = Math.max(PROGRESS_MS, PROGRESS_FRAMES * (st.renderer.gpuFrameMs?.() ?? 0));
    if (versionNow !== renderedVersion || (tilesChanged && (out.complete || t - lastRenderT >= progressMs))) {
      const t0 = performance.now();
      try {
        st.renderer.render(st.camera.toView(width, height), out.draw, st.params);
      } catch (e) {
        st.fatal = new Error(`render failed: ${e.message}`);
        st.showError(st.fatal.message);
        settle(st.fatal);
        return;
      }
      st.frameMs = performance.now() - t0;
      st.frames += 1;
      lastDraw = out.draw;
      renderedSig = out.signature;
      lastRenderT = t;
      renderedVersion = versionNow;
    }
    // The frame on the canvas is the final one for this view: resolve ready().
    if (out.complete && !geometryLoading && renderedVersion === st.version && renderedSig === out.signature &&
        st.waiters.length) {
      const ready = st.waiters.filter((w) => w.version <= renderedVersion);
      st.waiters = st.waiters.filter((w) => w.version > renderedVersion);
      for (const w of ready) w.resolve(api.stats());
    }
    if (t - lastOverlay > 250) {
      lastOverlay = t;
      overlay.update(api.stats());
      if (legend) legend.update(legendInfo());
      if (st.session.workerError) st.showError(`decode worker: ${st.session.workerError}`);
    }
  }

  const api = createApi(st);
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
    st.renderMod = await import('./render/renderer.js');
  } catch (e) {
    st.fatal = new Error(`renderer module failed to load: ${e.message}`);
  }
  try {
    if (st.renderMod) {
      st.legendModule = await import('./render/legend.js');
      legend = st.legendModule.createLegend(overlayRoot.querySelector('.cfd-legend-slot') ?? overlayRoot);
    }
  } catch {
    legend = null;  // the legend is optional
  }
  if (st.renderMod) {
    // The renderer's own controls (barb filters, slice, transfer function, ray quality).
    try {
      addPanelControls((await import('./render/panel-controls.js')).renderControls);
    } catch (e) {
      st.showError(`renderer controls unavailable: ${e.message}`);
    }
  }
  try {
    const colormaps = st.renderMod ? Object.keys((await import('./render/colormaps.js')).COLORMAPS) : ['viridis'];
    panelInstance = createPanel(api, {colormaps, container: panelContainer});
    // Where the panel would cover much of the view, it starts closed (its title bar opens it).
    if (window.innerWidth < 1200 || window.innerHeight < 700) panelInstance.gui.close();
    for (const fn of panelHooks) fn(panelInstance.gui, api);
    analysisUi = createAnalysisUi(api, {root: overlayRoot, gui: panelInstance.gui});
  } catch (e) {
    st.showError(`control panel unavailable: ${e.message}`);
  }

  try {
    st.datasets = await source.listDatasets();
  } catch (e) {
    st.fatal = st.fatal ?? e;
  }
  if (!st.fatal && st.datasets.length === 0) st.fatal = new Error('the server has no datasets');
  if (!st.fatal) {
    const want = hashToView(location.hash).dataset ?? args.get('dataset');
    const pick = st.datasets.find((d) => d.name === want) ?? st.datasets[0];
    try {
      await direct.setDataset(pick.name);
    } catch (e) {
      st.fatal = e;
    }
  }
  markStarted();
  if (st.fatal) {
    const fatal = st.fatal;
    st.showError(fatal.message);
    if (st.renderMod === null || /WebGL2/.test(fatal.message)) {
      import('./render/legend.js').then((m) => m.showRenderError(overlayRoot, fatal)).catch(() => {});
    }
    settle(fatal);
  }
  st.syncPanel();
  requestAnimationFrame(frame);
  if (!st.fatal) await attachUrlState(api).start();
  return api;
}

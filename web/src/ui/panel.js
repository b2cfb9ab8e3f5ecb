// The control panel (lil-gui): dataset, quantity, mode, iso value, range, opacity, colormap,
// LoD ratios, budgets, views. It edits the app only through the window.cfdtiles API, so what the
// panel can do, a script can do too. Other modules add controls with app.js's addPanelControls().
import GUI from 'lil-gui';

import {STRATEGIES} from '../core/policy.js';

const MB = 1 << 20;

export function createPanel(api, {colormaps, container}) {
  const gui = new GUI({title: 'cfdtiles', container, width: 300});
  const ui = {
    dataset: '',
    quantity: '',
    mode: 'iso',
    iso: 0,
    rangeMin: 0,
    rangeMax: 1,
    opacity: 0.05,
    colormap: colormaps[0] || 'viridis',
    showInferred: false,
    barbScale: 1,
    strategy: 'sse',
    pixelError: 1.5,
    barbSpacing: 16,
    gpuMB: 512,
    cpuMB: 256,
    maxConcurrent: 6,
    overview: 0,
    flyMode: false,
    time: '',
    speed: 5,
    rangePerTime: false,
  };
  const ctl = {};
  const data = gui.addFolder('Data');
  ctl.dataset = data.add(ui, 'dataset', []).name('dataset').onChange((v) => api.setDataset(v));
  ctl.quantity = data.add(ui, 'quantity', []).name('quantity').onChange((v) => api.setQuantity(v));
  ctl.mode = data.add(ui, 'mode', ['iso', 'volume', 'barbs']).name('mode').onChange((v) => api.setMode(v));

  // Time series: shown only for a dataset of several times.
  const timeFolder = gui.addFolder('Time');
  ctl.time = timeFolder.add(ui, 'time', []).name('time').onChange((v) => api.setTime(v));
  const player = {
    play: () => (api.getState().playing ? api.pause() : api.play()),
    back: () => api.stepTime(-1),
    forward: () => api.stepTime(1),
  };
  ctl.play = timeFolder.add(player, 'play').name('play / pause');
  timeFolder.add(player, 'back').name('step back');
  timeFolder.add(player, 'forward').name('step forward');
  ctl.speed = timeFolder.add(ui, 'speed', 0.5, 30, 0.5).name('steps per second').onFinishChange((v) => api.setSpeed(v));
  ctl.rangePerTime = timeFolder.add(ui, 'rangePerTime').name('colour range per time').onChange((v) => api.setParams({
    rangePerTime: v
  }));
  timeFolder.hide();

  const display = gui.addFolder('Display');
  ctl.iso = display.add(ui, 'iso').name('iso value').onChange((v) => api.setIso(v));
  ctl.rangeMin = display.add(ui, 'rangeMin').name('range from').onChange(() => api.setRange(ui.rangeMin, ui.rangeMax));
  ctl.rangeMax = display.add(ui, 'rangeMax').name('range to').onChange(() => api.setRange(ui.rangeMin, ui.rangeMax));
  ctl.opacity = display.add(ui, 'opacity', 0, 1, 0.005).name('opacity').onChange((v) => api.setParams({opacity: v}));
  ctl.colormap = display.add(ui, 'colormap', colormaps).name('colormap').onChange((v) => api.setParams({colormap: v}));
  ctl.barbScale =
      display.add(ui, 'barbScale', 0.05, 10, 0.05).name('barb scale').onChange((v) => api.setParams({barbScale: v}));
  ctl.showInferred =
      display.add(ui, 'showInferred').name('show inferred voxels').onChange((v) => api.setParams({showInferred: v}));

  const loading = gui.addFolder('Loading');
  ctl.strategy = loading.add(ui, 'strategy', [...STRATEGIES]).name('strategy').onChange((v) => api.setStrategy(v));
  ctl.pixelError = loading.add(ui, 'pixelError', 0.25, 16, 0.25)
                       .name('pixel error (sse)')
                       .onFinishChange((v) => api.setParams({pixelError: v}));
  ctl.barbSpacing = loading.add(ui, 'barbSpacing', 4, 128, 1)
                        .name('barb spacing px (sse)')
                        .onFinishChange((v) => api.setParams({barbSpacing: v}));
  ctl.gpuMB = loading.add(ui, 'gpuMB', 16, 8192, 16)
                  .name('GPU budget (MB)')
                  .onFinishChange(() => api.setBudget(ui.gpuMB * MB, ui.cpuMB * MB));
  ctl.cpuMB = loading.add(ui, 'cpuMB', 16, 8192, 16)
                  .name('CPU budget (MB)')
                  .onFinishChange(() => api.setBudget(ui.gpuMB * MB, ui.cpuMB * MB));
  ctl.maxConcurrent =
      loading.add(ui, 'maxConcurrent', 1, 32, 1).name('parallel requests').onFinishChange((v) => api.setParams({
        maxConcurrent: v
      }));
  ctl.overview =
      loading.add(ui, 'overview', 0, 200, 1).name('thesis overview (× size, 0 off)').onFinishChange((v) => api.setOverview(v));
  let lodFolder = loading.addFolder('thesis LoD ratios (× region size)');
  lodFolder.close();

  const view = gui.addFolder('View');
  const actions = {
    reset: () => api.resetView(),
    px: () => api.axisView('x', 1),
    nx: () => api.axisView('x', -1),
    py: () => api.axisView('y', 1),
    ny: () => api.axisView('y', -1),
    pz: () => api.axisView('z', 1),
    nz: () => api.axisView('z', -1),
  };
  view.add(actions, 'reset').name('reset view (R)');
  for (const [k, label] of [['px', '+X'], ['nx', '−X'], ['py', '+Y'], ['ny', '−Y'], ['pz', '+Z'], ['nz', '−Z']]) {
    view.add(actions, k).name(`look along ${label}`);
  }
  ctl.flyMode = view.add(ui, 'flyMode').name('fly mode (F): drag looks around').onChange((v) => api.setFlyMode(v));

  function rebuildLods(state) {
    lodFolder.destroy();
    lodFolder = loading.addFolder('thesis LoD ratios (× region size)');
    lodFolder.close();
    const kind = state.mode === 'barbs' ? 'vector' : 'scalar';
    const lods = state.lods[kind].map((r) => ({...r}));
    const second = kind === 'vector' ? 'render' : 'swap';
    lods.forEach((r, l) => {
      const f = lodFolder.addFolder(`LoD ${l}`);
      f.close();
      const apply = () => {
        const err = api.setLods(kind, lods);
        if (err) api.showError(err);
      };
      f.add(r, 'load', 0.1, 50, 0.1).onFinishChange(apply);
      f.add(r, second, second === 'swap' ? 1 : 0.1, second === 'swap' ? 100 : 50, 0.1)
          .name(second === 'swap' ? 'swap height %' : 'render')
          .onFinishChange(apply);
      f.add(r, 'unload', 0.1, 60, 0.1).onFinishChange(apply);
    });
  }

  let lodSig = '';
  /** Brings the panel in line with the app state (after a dataset loads or a script changed it). */
  function sync(state) {
    if (state.datasets.join('\n') !== ctl.dataset._cfdNames) {
      ctl.dataset = ctl.dataset.options(state.datasets).onChange((v) => api.setDataset(v));
      ctl.dataset._cfdNames = state.datasets.join('\n');
    }
    if (state.times.join('\n') !== ctl.time._cfdNames) {
      ctl.time = ctl.time.options(state.times).onChange((v) => api.setTime(v));
      ctl.time._cfdNames = state.times.join('\n');
      if (state.times.length > 1)
        timeFolder.show();
      else
        timeFolder.hide();
    }
    if (state.quantities.join('\n') !== ctl.quantity._cfdNames) {
      ctl.quantity = ctl.quantity.options(state.quantities).onChange((v) => api.setQuantity(v));
      ctl.quantity._cfdNames = state.quantities.join('\n');
    }
    const p = state.params;
    Object.assign(ui, {
      dataset: state.dataset ?? '',
      quantity: p.quantity ?? '',
      mode: p.mode,
      iso: p.iso ?? 0,
      rangeMin: p.range ? p.range[0] : 0,
      rangeMax: p.range ? p.range[1] : 1,
      opacity: p.opacity,
      colormap: p.colormap,
      showInferred: !!p.showInferred,
      barbScale: p.barbScale,
      strategy: state.strategy,
      pixelError: p.pixelError,
      barbSpacing: p.barbSpacing,
      gpuMB: Math.round(state.budgets.gpuBytes / MB),
      cpuMB: Math.round(state.budgets.cpuBytes / MB),
      maxConcurrent: state.maxConcurrent,
      overview: state.overview,
      flyMode: state.flyMode,
      time: state.time ?? '',
      speed: state.speed ?? ui.speed,
      rangePerTime: !!p.rangePerTime,
    });
    ctl.play.name(state.playing ? 'pause' : 'play');
    if (state.valueRange) {
      const [lo, hi] = state.valueRange;
      const step = (hi - lo) / 1000 || 0.001;
      for (const c of [ctl.iso, ctl.rangeMin, ctl.rangeMax]) c.min(lo).max(hi).step(step);
    }
    const sig = JSON.stringify([state.mode, state.params.mode, state.lods]);
    if (state.lods && sig !== lodSig) {
      lodSig = sig;
      rebuildLods({...state, mode: p.mode});
    }
    gui.controllersRecursive().forEach((c) => c.updateDisplay());
  }

  return {gui, sync};
}

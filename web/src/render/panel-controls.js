// Renderer controls for the app's lil-gui panel: barb colour and filters
// (thesis Fig. 4.12), the slice plane, the volume transfer function, ray-march
// quality and the NaN colour. Registered by the app with
//   addPanelControls(renderControls)      (web/src/app.js)
// It talks to the app only through its public API (api.getState(),
// api.setParams()), like the rest of the panel.

const AXES = {
  x: [1, 0, 0],
  y: [0, 1, 0],
  z: [0, 0, 1]
};

/** Slice parameter for an axis-aligned plane at `position`; keeps the side below it (or above with flip). */
export function axisSlice(axis, position, flip = false) {
  const s = flip ? -1 : 1;
  const normal = AXES[axis].map((v) => v * s);
  return {normal, d: -s * position};
}

/** barbFilter from the UI's on/off switches and bounds; a switched-off range is left out. */
export function barbFilterFrom(ui) {
  const f = {};
  for (const k of ['x', 'y', 'z', 'mag']) {
    if (ui[`${k}On`]) f[k] = [Math.min(ui[`${k}Min`], ui[`${k}Max`]), Math.max(ui[`${k}Min`], ui[`${k}Max`])];
  }
  return f;
}

export function renderControls(gui, api) {
  const state = () => api.getState();
  const p0 = state().params || {};
  const ui = {
    barbColor: p0.barbColor || 'magnitude',
    transfer: p0.transfer || 'flat',
    interpolation: p0.interpolation || 'linear',
    stepsPerVoxel: p0.stepsPerVoxel || 2,
    nanColor: '#ff00ff',
    sliceOn: false,
    sliceAxis: 'z',
    slicePos: 0,
    sliceFlip: false,
    xOn: false,
    xMin: -10,
    xMax: 10,
    yOn: false,
    yMin: -10,
    yMax: 10,
    zOn: false,
    zMin: -10,
    zMax: 10,
    magOn: false,
    magMin: 0,
    magMax: 10,
  };
  const folder = gui.addFolder('Rendering');
  folder.add(ui, 'transfer', ['flat', 'ramp']).name('volume opacity').onChange((v) => api.setParams({transfer: v}));
  // nearest: each voxel's own value (blocks, like cell data); linear: trilinear between voxels.
  folder.add(ui, 'interpolation', ['linear', 'nearest']).name('interpolation').onChange((v) => api.setParams({
    interpolation: v
  }));
  folder.add(ui, 'stepsPerVoxel', 0.5, 8, 0.5).name('ray steps / voxel').onFinishChange((v) => api.setParams({
    stepsPerVoxel: v
  }));
  folder.addColor(ui, 'nanColor').name('NaN colour').onChange((v) => api.setParams({nanColor: v}));
  folder.add(ui, 'barbColor', ['xyz', 'magnitude']).name('barb colour').onChange((v) => api.setParams({barbColor: v}));

  const filters = folder.addFolder('Barb filters');
  const pushFilter = () => api.setParams({barbFilter: barbFilterFrom(ui)});
  const seedRange = (k) => {  // start a newly enabled range at the quantity's own range
    const q = state().manifest?.quantities?.find((x) => x.name === state().params?.quantity);
    if (!q || !Array.isArray(q.min)) return;
    const i = {x: 0, y: 1, z: 2, mag: 3}[k];
    ui[`${k}Min`] = q.min[i];
    ui[`${k}Max`] = q.max[i];
    filters.controllersRecursive().forEach((c) => c.updateDisplay());
  };
  for (const [k, label] of [['x', 'x'], ['y', 'y'], ['z', 'z'], ['mag', '|U|']]) {
    filters.add(ui, `${k}On`).name(`filter ${label}`).onChange((on) => {
      if (on) seedRange(k);
      pushFilter();
    });
    filters.add(ui, `${k}Min`).name(`${label} from`).onFinishChange(pushFilter);
    filters.add(ui, `${k}Max`).name(`${label} to`).onFinishChange(pushFilter);
  }
  filters.close();

  const slice = folder.addFolder('Slice');
  const pushSlice = () =>
      api.setParams({slice: ui.sliceOn ? axisSlice(ui.sliceAxis, ui.slicePos, ui.sliceFlip) : null});
  const centre = () => {  // a newly enabled slice starts through the middle of the data
    const b = state().manifest?.bounds;
    const i = {x: 0, y: 1, z: 2}[ui.sliceAxis];
    if (b) ui.slicePos = 0.5 * (b.min[i] + b.max[i]);
    slice.controllersRecursive().forEach((c) => c.updateDisplay());
  };
  slice.add(ui, 'sliceOn').name('clip by plane').onChange((on) => {
    if (on) centre();
    pushSlice();
  });
  slice.add(ui, 'sliceAxis', ['x', 'y', 'z']).name('axis').onChange(() => {
    centre();
    pushSlice();
  });
  slice.add(ui, 'slicePos').name('position').onFinishChange(pushSlice);
  slice.add(ui, 'sliceFlip').name('keep the other side').onChange(pushSlice);
  slice.close();
  return folder;
}

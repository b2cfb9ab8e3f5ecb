// window.cfdtiles: what scripts, tests and the panel call (README "window.cfdtiles"). Every
// method works on the app's shared state `st` (app.js): it checks its arguments, changes the
// state and calls st.changed() when what should be drawn changes. No DOM here.
import {pixelRay} from './core/analysis.js';
import {rangeAt, timesOf, viewableQuantities} from './core/manifest.js';
import {STRATEGIES} from './core/policy.js';

/** Default display parameters for a quantity at time index t. */
export function paramsFor(q, previous, t = 0) {
  const vector = q.kind === 'vector';
  // The colour range is the quantity's over all times, unless asked per time.
  const range = previous.rangePerTime ? rangeAt(q, t) : vector ? [0, q.max[3]] : [q.min, q.max];
  const mode = vector ? 'barbs' : previous.mode === 'barbs' ? 'iso' : previous.mode;
  return {...previous, quantity: q.name, mode, range, iso: (range[0] + range[1]) / 2};
}

const isPoint = (p) => Array.isArray(p) && p.length === 3 && p.every(Number.isFinite);

export function createApi(st) {
  const need = () => {
    if (!st.session) throw new Error('no dataset loaded');
    return st.session;
  };
  const touched = () => {
    st.changed();
    st.syncPanel();
  };
  const quantity = () => st.session.manifest.quantities.find((x) => x.name === st.params.quantity);

  const api = {
    stats() {
      const s = st.session;
      const base = s ? s.stats() : {dataset: null};
      const p = st.playback;
      return {
        ...base,
        quantity: st.params.quantity,
        mode: st.params.mode,
        playback: p ? {playing: p.playing, speed: p.speed, steps: p.steps, stalls: p.stalls} : null,
        frameMs: st.frameMs,
        frames: st.frames,
        renderer: st.renderer ? st.renderer.stats() : null,
        error: st.fatal ? st.fatal.message : null,
      };
    },
    getState() {
      const s = st.session;
      const q = s && quantity();
      const view = st.viewSize();
      return {
        datasets: st.datasets.map((d) => d.name),
        dataset: s ? s.name : null,
        quantities: s ? viewableQuantities(s.manifest).map((x) => x.name) : [],
        params: {...st.params},
        strategy: st.strategy,
        budgets: {...st.budgets},
        maxConcurrent: st.maxConcurrent,
        flyMode: st.controls.flyMode,
        camera: st.camera.toView(view.width, view.height),
        times: s ? [...s.times] : [],
        time: s ? s.times[s.time] : null,
        playing: !!(st.playback && st.playback.playing),
        speed: st.playback ? st.playback.speed : null,
        lods: s ? {scalar: s.policies.scalar.lods, vector: s.policies.vector.lods} : null,
        overview: s ? s.policies.scalar.overview : 0,
        valueRange: q ? (q.kind === 'vector' ? [0, q.max[3]] : [q.min, q.max]) : null,
        manifest: s ? s.manifest : null,
      };
    },
    setCamera(v) {
      const err = st.camera.set(v);
      if (err) throw new Error(err);
      st.changed();
    },
    async setDataset(name) {
      if (!st.datasets.some((d) => d.name === name)) throw new Error(`unknown dataset '${name}'`);
      if (!st.renderMod) throw st.fatal ?? new Error('renderer not loaded');
      st.loading = st.openDataset(name);
      try {
        await st.loading;
        st.showError('');
      } catch (e) {
        st.showError(e.message);
        throw e;
      } finally {
        st.loading = null;
      }
    },
    setQuantity(name) {
      const q = viewableQuantities(need().manifest).find((x) => x.name === name);
      if (!q) throw new Error(`unknown quantity '${name}'`);
      st.params = paramsFor(q, st.params, st.session.time);
      touched();
    },
    setMode(m) {
      if (m !== 'iso' && m !== 'volume' && m !== 'barbs')
        throw new Error(`mode: expected 'iso', 'volume' or 'barbs', got '${m}'`);
      st.params = {...st.params, mode: m};
      touched();
    },
    setIso(v) {
      if (!Number.isFinite(v)) throw new Error('iso: expected a finite number');
      st.params = {...st.params, iso: v};
      touched();
    },
    setRange(a, b) {
      if (!Number.isFinite(a) || !Number.isFinite(b) || a > b) throw new Error('range: expected finite a <= b');
      st.params = {...st.params, range: [a, b]};
      touched();
    },
    setBudget(gpuBytes, cpuBytes = gpuBytes / 2) {
      if (!(gpuBytes > 0) || !(cpuBytes > 0)) throw new Error('budget: expected positive byte counts');
      st.budgets.gpuBytes = gpuBytes;
      st.budgets.cpuBytes = cpuBytes;
      if (st.session) st.session.setBudgets(st.budgets);
      touched();
    },
    setParams(obj) {
      const {maxConcurrent: mc, quantity: qname, mode, iso, range, rangePerTime, ...rest} = obj || {};
      for (const f of ['pixelError', 'barbSpacing']) {
        if (rest[f] !== undefined && !(Number.isFinite(rest[f]) && rest[f] > 0))
          throw new Error(`${f}: expected a positive number of pixels`);
      }
      // The fields the loader depends on go through their checked setters.
      if (qname !== undefined) api.setQuantity(qname);
      if (mode !== undefined) api.setMode(mode);
      if (rangePerTime !== undefined) {
        st.params = {...st.params, rangePerTime: !!rangePerTime};
        if (st.session) st.params = paramsFor(quantity(), st.params, st.session.time);
      }
      if (iso !== undefined) api.setIso(iso);
      if (range !== undefined) {
        if (!Array.isArray(range) || range.length !== 2) throw new Error('range: expected [a, b]');
        api.setRange(range[0], range[1]);
      }
      if (mc !== undefined) {
        if (!(Number.isInteger(mc) && mc >= 1)) throw new Error('maxConcurrent: expected an integer >= 1');
        st.maxConcurrent = mc;
        if (st.session) st.session.maxConcurrent = mc;
      }
      st.params = {...st.params, ...rest};
      touched();
    },
    setStrategy(s) {
      if (!STRATEGIES.includes(s)) throw new Error(`strategy: expected one of ${STRATEGIES.join(', ')}`);
      st.strategy = s;
      if (st.session) st.session.setStrategy(s);
      touched();
    },
    setLods(kind, lods) {
      const err = need().setLods(kind, lods);
      if (!err) st.changed();
      return err;
    },
    /** Overview distance (ratio of the region size; 0 = the thesis rules only). */
    setOverview(ratio) {
      const err = need().setOverview(ratio);
      if (err) throw new Error(err);
      touched();
    },
    /** Shows the time named `name` (one of getState().times). */
    setTime(name) {
      const s = need();
      const t = s.times.indexOf(String(name));
      if (t < 0) throw new Error(`unknown time '${name}'; times: ${timesOf(s.manifest).join(' ')}`);
      st.showTime(t);
    },
    /** Steps the time by delta (wrapping), as the step buttons do. */
    stepTime(delta = 1) {
      const s = need();
      st.showTime((((s.time + Math.trunc(delta)) % s.times.length) + s.times.length) % s.times.length);
    },
    play() {
      need();
      st.playback.play(performance.now());
      touched();
    },
    pause() {
      need();
      st.playback.pause();
      st.session.setAhead(-1);
      touched();
    },
    /** Playback speed in time steps per second. */
    setSpeed(v) {
      const err = need() && st.playback.setSpeed(v);
      if (err) throw new Error(err);
      touched();
    },
    /**
     * The value under CSS pixel (x, y) of the view: {position, value, quantity, units, lod,
     * region, inferred}, or null off the data (a promise).
     */
    probe(x, y) {
      need();
      const {width, height} = st.cssSize();
      const ray = pixelRay(st.camera.toView(width, height), width, height, x, y);
      return ray ? st.analysis.probe(ray, st.params) : Promise.resolve(null);
    },
    /** n values along the segment a -> b (world): {positions, values, lods} (a promise). */
    sampleLine(a, b, n = 200) {
      need();
      if (!isPoint(a) || !isPoint(b)) throw new Error('sampleLine: expected two points [x, y, z]');
      if (!(Number.isInteger(n) && n >= 2 && n <= 100000)) throw new Error('sampleLine: n in [2, 100000]');
      return st.analysis.sampleLine(a, b, n, st.params);
    },
    /** Counts of the drawn measured voxels in `bins` bins over the quantity's range: {edges, counts}. */
    histogram(bins = 64) {
      need();
      if (!(Number.isInteger(bins) && bins >= 1 && bins <= 4096)) throw new Error('histogram: bins in [1, 4096]');
      const q = quantity();
      return st.analysis.histogram(bins, st.params, q.kind === 'vector' ? [0, q.max[3]] : [q.min, q.max]);
    },
    /**
     * What "download iso-surface" asks the server for: the current quantity (a vector: its
     * magnitude), iso value and time, at the LoD most drawn regions have (ties: the finer;
     * nothing drawn: the coarsest). {url, lod, quantity, value, time}; url null when the
     * source cannot make iso-surfaces (a static host).
     */
    isosurfaceRequest(lod) {
      const s = need();
      if (lod === undefined) {
        const byLod = s.stats().drawnByLod;
        lod = 0;
        for (let l = 1; l < byLod.length; l++) if (byLod[l] >= byLod[lod] && byLod[l] > 0) lod = l;
      }
      if (!(Number.isInteger(lod) && lod >= 0 && lod <= s.manifest.max_lod))
        throw new Error(`isosurface: lod in 0..${s.manifest.max_lod}`);
      const ask = {quantity: st.params.quantity, value: st.params.iso, lod, time: s.times[s.time]};
      const url = s.source.isosurfaceUrl ? s.source.isosurfaceUrl(s.name, ask) : null;
      return {...ask, url};
    },
    /** The iso-surface of isosurfaceRequest(lod) as a model/gltf-binary Blob (a promise). */
    async isosurface(lod) {
      const ask = api.isosurfaceRequest(lod);
      if (!ask.url) throw new Error('isosurface: this data source (a static host) cannot make iso-surfaces; use cfdtiles-serve');
      const res = await fetch(ask.url);
      if (!res.ok) {
        let detail = res.statusText;
        try {
          detail = (await res.json()).detail || detail;
        } catch {
          // not JSON: keep the status text
        }
        throw new Error(`isosurface: ${res.status} ${detail}`);
      }
      return res.blob();
    },
    /** The picture with its legend as a PNG Blob (a promise). */
    screenshot() {
      need();
      return st.screenshot();
    },
    resetView() {
      st.camera.reset(need().manifest.bounds);
      st.changed();
    },
    axisView(axis, sign) {
      st.camera.axisView(need().manifest.bounds, axis, sign);
      st.changed();
    },
    setFlyMode(v) {
      st.controls.flyMode = v;
      st.syncPanel();
    },
    showError: (msg) => st.showError(msg),
    ready() {
      if (st.fatal) return Promise.reject(st.fatal);
      return new Promise((resolve, reject) => {
        const w = {version: st.version, resolve, reject};
        if (st.loading) st.loading.catch((e) => reject(e));
        st.waiters.push(w);
      });
    },
  };
  return api;
}

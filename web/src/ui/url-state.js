// The view in the page URL's hash, so a view can be sent to a colleague and Back/Forward step
// through the views: dataset, quantity, mode, time, iso value, colour range, colour map,
// interpolation, strategy and the camera (position, target, up, fov). Numbers are written in
// JavaScript's shortest round-trip form, so a camera at UTM coordinates comes back to the bit.
// A view is pushed to the history once it has been the same for SETTLED_MS (one entry per camera
// move, not per frame); opening a URL, or Back/Forward, applies its view.
//   #dataset=wind&quantity=p&mode=iso&time=0.02&iso=25&range=-10,40&colormap=viridis&
//    interpolation=linear&strategy=sse&camera=px,py,pz,tx,ty,tz,ux,uy,uz,fov

const SETTLED_MS = 400;
const POLL_MS = 100;

/** The view of getState() as a hash string (without '#'). */
export function viewToHash(state) {
  if (!state.dataset) return '';
  const p = state.params;
  const c = state.camera;
  const h = new URLSearchParams();
  h.set('dataset', state.dataset);
  h.set('quantity', p.quantity);
  h.set('mode', p.mode);
  if (state.times.length > 1) h.set('time', state.time);
  if (Number.isFinite(p.iso)) h.set('iso', String(p.iso));
  if (p.range) h.set('range', p.range.map(String).join(','));
  h.set('colormap', p.colormap);
  h.set('interpolation', p.interpolation ?? 'linear');
  h.set('strategy', state.strategy);
  h.set('camera', [...c.position, ...c.target, ...c.up, c.fov].map(String).join(','));
  return h.toString();
}

const numbers = (s, n) => {
  if (typeof s !== 'string') return null;
  const v = s.split(',').map(Number);
  return v.length === n && v.every(Number.isFinite) ? v : null;
};

/** The view a hash holds (only what it holds, checked): {dataset, quantity, mode, ..., camera}. */
export function hashToView(hash) {
  const h = new URLSearchParams(hash.replace(/^#/, ''));
  const v = {};
  for (const k of ['dataset', 'quantity', 'mode', 'time', 'colormap', 'interpolation', 'strategy'])
    if (h.has(k)) v[k] = h.get(k);
  if (h.has('iso') && Number.isFinite(Number(h.get('iso')))) v.iso = Number(h.get('iso'));
  const range = numbers(h.get('range'), 2);
  if (range && range[0] <= range[1]) v.range = range;
  const cam = numbers(h.get('camera'), 10);
  if (cam) v.camera = {position: cam.slice(0, 3), target: cam.slice(3, 6), up: cam.slice(6, 9), fov: cam[9]};
  return v;
}

/**
 * Applies a view to the app through its API, what the current dataset allows; returns the
 * errors met (a bad entry is left out, the rest applied).
 */
export async function applyView(api, v) {
  const errors = [];
  const tryDo = async (what, fn) => {
    try {
      await fn();
    } catch (e) {
      errors.push(`${what}: ${e.message}`);
    }
  };
  if (v.dataset && v.dataset !== api.getState().dataset) await tryDo('dataset', () => api.setDataset(v.dataset));
  if (v.quantity) await tryDo('quantity', () => api.setQuantity(v.quantity));
  if (v.mode) await tryDo('mode', () => api.setMode(v.mode));
  if (v.time !== undefined) await tryDo('time', () => api.setTime(v.time));
  const params = {};
  if (v.iso !== undefined) params.iso = v.iso;
  if (v.range) params.range = v.range;
  if (v.colormap) params.colormap = v.colormap;
  if (v.interpolation === 'linear' || v.interpolation === 'nearest') params.interpolation = v.interpolation;
  await tryDo('params', () => api.setParams(params));
  if (v.strategy) await tryDo('strategy', () => api.setStrategy(v.strategy));
  if (v.camera) await tryDo('camera', () => api.setCamera(v.camera));
  return errors;
}

/**
 * Keeps the page URL's hash and the view in step. win: the window (location, history, events).
 * Returns {stop()}.
 */
export function attachUrlState(api, win = window) {
  let written = win.location.hash.replace(/^#/, '');
  let seen = '';
  let seenSince = 0;
  let applying = false;
  const timer = win.setInterval(() => {
    if (applying) return;
    const now = win.performance.now();
    const hash = viewToHash(api.getState());
    if (hash !== seen) {
      seen = hash;
      seenSince = now;
      return;
    }
    if (hash && hash !== written && now - seenSince >= SETTLED_MS) {
      // The first view of a page replaces its entry; later ones are new entries.
      if (written === '') win.history.replaceState(null, '', `#${hash}`);
      else win.history.pushState(null, '', `#${hash}`);
      written = hash;
    }
  }, POLL_MS);
  const onPop = async () => {
    const hash = win.location.hash.replace(/^#/, '');
    if (hash === written) return;
    applying = true;
    try {
      const errors = await applyView(api, hashToView(hash));
      if (errors.length) api.showError(`view from the URL: ${errors.join('; ')}`);
    } finally {
      // The view as the app now has it, in this module's own spelling of it: the same entry.
      written = viewToHash(api.getState()) || hash;
      if (written !== hash) win.history.replaceState(null, '', `#${written}`);
      seen = '';
      applying = false;
    }
  };
  win.addEventListener('popstate', onPop);
  win.addEventListener('hashchange', onPop);
  return {
    /** Applies the hash the page was opened with (after the first dataset is open). */
    async start() {
      if (!written) return;
      written = '';  // so that onPop applies it
      await onPop();
    },
    stop() {
      win.clearInterval(timer);
      win.removeEventListener('popstate', onPop);
      win.removeEventListener('hashchange', onPop);
    },
  };
}

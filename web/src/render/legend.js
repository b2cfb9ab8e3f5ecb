// Colour legend: nice tick values (Heckbert's "nice numbers" labelling) and a
// small DOM widget with the colour bar, ticks, field name, units and the NaN
// swatch. The widget only needs a document; the tick maths is pure.

import {cssColour, sampleColormap} from './colormaps.js';

/**
 * About n "nice" tick values (1, 2 or 5 times a power of ten apart) inside
 * [min, max], ascending: of the nice steps near (max - min) / n, the one whose
 * tick count inside the range is closest to n (ties: the smaller step).
 * Degenerate ranges give the single value; non-finite ones none.
 */
export function legendTicks(min, max, n = 5) {
  if (!Number.isFinite(min) || !Number.isFinite(max)) return [];
  if (max < min) [min, max] = [max, min];
  if (max === min) return [min];
  n = Math.max(2, Math.round(n));
  const base = 10 ** Math.floor(Math.log10((max - min) / n));
  const inside = (step) => Math.floor(max / step + 1e-9) - Math.ceil(min / step - 1e-9) + 1;
  let best = null;
  for (const m of [1, 2, 5, 10, 20, 50]) {
    const step = m * base;
    const score = Math.abs(inside(step) - n);
    if (!best || score < best.score) best = {step, score};
  }
  const {step} = best;
  const ticks = [];
  for (let i = Math.ceil(min / step - 1e-9); i <= Math.floor(max / step + 1e-9); ++i) {
    ticks.push(i === 0 ? 0 : Number((i * step).toPrecision(12)));
  }
  return ticks;
}

/**
 * Labels for a set of ticks, formatted alike: fixed decimals as many as the
 * step needs, or exponent notation (with digits down to the step) when the
 * values are very large or very small.
 */
export function formatTicks(values) {
  if (values.length === 0) return [];
  const step = values.length > 1 ? Math.abs(values[1] - values[0]) : Math.abs(values[0]) || 1;
  const maxAbs = Math.max(...values.map(Math.abs));
  const stepExp = Math.floor(Math.log10(step) + 1e-9);
  if (maxAbs >= 1e6 || (maxAbs > 0 && maxAbs < 1e-3)) {
    const digits = Math.max(0, Math.min(15, Math.floor(Math.log10(maxAbs) + 1e-9) - stepExp));
    return values.map((v) => (v === 0 ? '0' : v.toExponential(digits)));
  }
  const decimals = Math.max(0, Math.min(15, -stepExp));
  return values.map((v) => (v === 0 ? '0' : v.toFixed(decimals)));
}

const SUPERSCRIPT = {
  '-': '⁻',
  '0': '⁰',
  '1': '¹',
  '2': '²',
  '3': '³',
  '4': '⁴',
  '5': '⁵',
  '6': '⁶',
  '7': '⁷',
  '8': '⁸',
  '9': '⁹'
};

/** Manifest units ("m^2 s^-2") written with superscripts ("m² s⁻²"). */
export function prettyUnits(units) {
  return String(units).replace(/\^(-?\d+)/g, (_, e) => [...e].map((c) => SUPERSCRIPT[c]).join(''));
}

/**
 * Creates the legend inside `parent`. update({name, units, min, max, colormap,
 * nanColor, ticks}) redraws it. Returns {element, update, dispose}.
 */
export function createLegend(parent, doc = parent.ownerDocument) {
  const el = doc.createElement('div');
  el.className = 'cfd-legend';
  el.style.cssText = 'font:12px sans-serif;color:#eee;background:rgba(20,20,24,0.75);padding:6px 8px;' +
      'border-radius:4px;display:inline-block;min-width:220px;user-select:none';
  const title = doc.createElement('div');
  title.className = 'cfd-legend-title';
  title.style.cssText = 'margin-bottom:4px;font-weight:bold';
  const bar = doc.createElement('canvas');
  bar.width = 256;
  bar.height = 14;
  bar.style.cssText = 'width:100%;height:14px;display:block';
  const ticks = doc.createElement('div');
  ticks.className = 'cfd-legend-ticks';
  ticks.style.cssText = 'position:relative;height:16px;margin-top:2px';
  const nan = doc.createElement('div');
  nan.className = 'cfd-legend-nan';
  nan.style.cssText = 'margin-top:4px';
  el.append(title, bar, ticks, nan);
  parent.appendChild(el);

  let last = null;
  function update({name = '', units = '', min = 0, max = 1, colormap = 'viridis', nanColor = [1, 0, 1], n = 5}) {
    const sig = JSON.stringify([name, units, min, max, colormap, nanColor, n]);
    if (sig === last) return;  // callers may update every frame; redraw only on change
    last = sig;
    title.textContent = units ? `${name} [${prettyUnits(units)}]` : name;
    const ctx = bar.getContext('2d');
    if (ctx) {
      for (let x = 0; x < bar.width; ++x) {
        ctx.fillStyle = cssColour(sampleColormap(colormap, x / (bar.width - 1)));
        ctx.fillRect(x, 0, 1, bar.height);
      }
    }
    ticks.replaceChildren();
    const values = legendTicks(min, max, n);
    const labels = formatTicks(values);
    values.forEach((v, i) => {
      const t = doc.createElement('span');
      const f = max > min ? (v - min) / (max - min) : 0.5;
      t.style.cssText = `position:absolute;left:${(100 * f).toFixed(2)}%;transform:translateX(-50%);white-space:nowrap`;
      t.textContent = labels[i];
      ticks.appendChild(t);
    });
    const swatch = doc.createElement('span');
    swatch.style.cssText = `display:inline-block;width:10px;height:10px;margin-right:4px;vertical-align:middle;` +
        `background:${cssColour(Array.isArray(nanColor) ? nanColor.slice(0, 3) : [1, 0, 1])}`;
    nan.replaceChildren(swatch, doc.createTextNode('NaN / no data'));
  }
  return {element: el, update, dispose: () => el.remove()};
}

/**
 * Draws the legend (title, colour bar, ticks, NaN swatch) onto a 2D canvas context with its
 * lower right corner at (right, bottom), as the DOM widget shows it: for saved pictures.
 */
export function drawLegend(ctx, {name = '', units = '', min = 0, max = 1, colormap = 'viridis', nanColor = [1, 0, 1], n = 5},
                           right, bottom) {
  const w = 240;
  const h = 74;
  const x = right - w - 8;
  const y = bottom - h - 8;
  ctx.save();
  ctx.fillStyle = 'rgba(20,20,24,0.75)';
  ctx.fillRect(x, y, w, h);
  ctx.fillStyle = '#eee';
  ctx.font = 'bold 12px sans-serif';
  ctx.textBaseline = 'top';
  ctx.fillText(units ? `${name} [${prettyUnits(units)}]` : name, x + 8, y + 6);
  const barW = w - 16;
  for (let k = 0; k < barW; ++k) {
    ctx.fillStyle = cssColour(sampleColormap(colormap, k / (barW - 1)));
    ctx.fillRect(x + 8 + k, y + 24, 1, 14);
  }
  ctx.fillStyle = '#eee';
  ctx.font = '12px sans-serif';
  ctx.textAlign = 'center';
  const values = legendTicks(min, max, n);
  formatTicks(values).forEach((label, i) => {
    const f = max > min ? (values[i] - min) / (max - min) : 0.5;
    ctx.fillText(label, x + 8 + f * barW, y + 41);
  });
  ctx.textAlign = 'left';
  ctx.fillStyle = cssColour(Array.isArray(nanColor) ? nanColor.slice(0, 3) : [1, 0, 1]);
  ctx.fillRect(x + 8, y + 58, 10, 10);
  ctx.fillStyle = '#eee';
  ctx.fillText('NaN / no data', x + 22, y + 57);
  ctx.restore();
}

/** Replaces `parent`'s content with a clear message when rendering cannot start. */
export function showRenderError(parent, error, doc = parent.ownerDocument) {
  const box = doc.createElement('div');
  box.className = 'cfd-render-error';
  box.setAttribute('role', 'alert');
  box.style.cssText = 'font:16px sans-serif;color:#fff;background:#602;padding:24px;margin:24px;border-radius:6px';
  const msg = String(error && error.message ? error.message : error);
  box.textContent = msg.includes('WebGL2') ?
      `This viewer needs WebGL2, which this browser or GPU does not provide (${msg}). ` +
          'Try a current Chrome, Firefox or Safari, and check that hardware acceleration is enabled.' :
      `The renderer could not start: ${msg}`;
  parent.replaceChildren(box);
  return box;
}

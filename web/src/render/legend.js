// Colour legend: nice tick values (Heckbert's "nice numbers" labelling) and a
// small DOM widget with the colour bar, ticks, field name, units and the NaN
// swatch. The widget only needs a document; the tick maths is pure.

import {cssColour, sampleColormap} from './colormaps.js';

function niceNumber(x, round) {
  const e = Math.floor(Math.log10(x));
  const f = x / 10 ** e;
  let nf;
  if (round) nf = f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10;
  else nf = f <= 1 ? 1 : f <= 2 ? 2 : f <= 5 ? 5 : 10;
  return nf * 10 ** e;
}

/**
 * About n "nice" tick values (multiples of 1, 2 or 5 times a power of ten)
 * inside [min, max], ascending. Degenerate ranges give the single value.
 */
export function legendTicks(min, max, n = 5) {
  if (!Number.isFinite(min) || !Number.isFinite(max)) return [];
  if (max < min) [min, max] = [max, min];
  if (max === min) return [min];
  const step = niceNumber(niceNumber(max - min, false) / Math.max(1, n - 1), true);
  const first = Math.ceil(min / step - 1e-9) * step;
  const ticks = [];
  for (let v = first; v <= max + step * 1e-9; v += step) {
    ticks.push(Math.abs(v) < step * 1e-9 ? 0 : Number(v.toPrecision(12)));
  }
  return ticks;
}

/** Label for a tick: as many decimals as the tick step needs, exponent form for extremes. */
export function formatTick(v, step) {
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e5 || a < 1e-3) return v.toExponential(Math.max(0, Math.min(6, -Math.floor(Math.log10(step / a)))));
  const decimals = Math.max(0, Math.min(10, -Math.floor(Math.log10(step) + 1e-9)));
  return v.toFixed(decimals);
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

  function update({name = '', units = '', min = 0, max = 1, colormap = 'viridis', nanColor = [1, 0, 1], n = 5}) {
    title.textContent = units ? `${name} [${units}]` : name;
    const ctx = bar.getContext('2d');
    if (ctx) {
      for (let x = 0; x < bar.width; ++x) {
        ctx.fillStyle = cssColour(sampleColormap(colormap, x / (bar.width - 1)));
        ctx.fillRect(x, 0, 1, bar.height);
      }
    }
    ticks.replaceChildren();
    const values = legendTicks(min, max, n);
    const step = values.length > 1 ? values[1] - values[0] : Math.abs(max) || 1;
    for (const v of values) {
      const t = doc.createElement('span');
      const f = max > min ? (v - min) / (max - min) : 0.5;
      t.style.cssText = `position:absolute;left:${(100 * f).toFixed(2)}%;transform:translateX(-50%);white-space:nowrap`;
      t.textContent = formatTick(v, step);
      ticks.appendChild(t);
    }
    const swatch = doc.createElement('span');
    swatch.style.cssText = `display:inline-block;width:10px;height:10px;margin-right:4px;vertical-align:middle;` +
        `background:${cssColour(Array.isArray(nanColor) ? nanColor.slice(0, 3) : [1, 0, 1])}`;
    nan.replaceChildren(swatch, doc.createTextNode('NaN / no data'));
  }
  return {element: el, update, dispose: () => el.remove()};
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

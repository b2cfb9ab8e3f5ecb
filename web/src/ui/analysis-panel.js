// The analysis tools in the page: a panel folder (the click tool, the histogram, saving the
// picture) and a results box over the view. Probe: a click reads the value under the cursor.
// Line: two clicks, then the values along the segment as a plot (distance, value with units, the
// LoD used along the way) with a CSV download. Histogram: the drawn measured voxels over the
// quantity's range, the colour range shaded; dragging across it sets the colour range. The
// picture as PNG, and the server's iso-surface of the current quantity, iso value, time and
// drawn LoD as binary glTF. Everything goes through window.cfdtiles (api), so a script can do
// the same.

const SVG = 'http://www.w3.org/2000/svg';
const W = 320;
const H = 150;
const PAD = {l: 48, r: 8, t: 8, b: 34};

const fmt = (v) => (Number.isFinite(v) ? Number(v.toPrecision(6)).toString() : 'n/a');

function svgEl(name, attrs = {}, text = null) {
  const e = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (text !== null) e.textContent = text;
  return e;
}

function download(name, blob) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

const fileStem = (state) => [state.dataset, state.params.quantity, state.time].filter(Boolean).join('-').replace(/[^\w.-]+/g, '_');

/** The line plot: values against the distance along the segment, the LoDs as a band below. */
function linePlot(line, units) {
  const svg = svgEl('svg', {width: W, height: H, class: 'cfd-line-plot'});
  const d = line.positions.map((p) => Math.hypot(...[0, 1, 2].map((a) => p[a] - line.positions[0][a])));
  const finite = line.values.filter(Number.isFinite);
  const lo = finite.length ? Math.min(...finite) : 0;
  const hi = finite.length ? Math.max(...finite) : 1;
  const x = (v) => PAD.l + ((W - PAD.l - PAD.r) * v) / Math.max(d[d.length - 1], 1e-300);
  const y = (v) => H - PAD.b - ((H - PAD.t - PAD.b) * (v - lo)) / (hi > lo ? hi - lo : 1);
  let path = '';
  line.values.forEach((v, k) => {
    if (!Number.isFinite(v)) return;
    path += `${path && Number.isFinite(line.values[k - 1]) ? 'L' : 'M'}${x(d[k]).toFixed(1)},${y(v).toFixed(1)}`;
  });
  svg.append(
      svgEl('rect', {x: PAD.l, y: PAD.t, width: W - PAD.l - PAD.r, height: H - PAD.t - PAD.b, fill: 'none', stroke: '#888'}),
      svgEl('path', {d: path, fill: 'none', stroke: '#7fd', 'stroke-width': 1.5}),
      svgEl('text', {x: PAD.l - 4, y: PAD.t + 10, 'text-anchor': 'end', fill: '#ddd', 'font-size': 10}, fmt(hi)),
      svgEl('text', {x: PAD.l - 4, y: H - PAD.b, 'text-anchor': 'end', fill: '#ddd', 'font-size': 10}, fmt(lo)),
      svgEl('text', {x: 10, y: (H - PAD.b) / 2, fill: '#ddd', 'font-size': 10, transform: `rotate(-90 10 ${(H - PAD.b) / 2})`,
                     'text-anchor': 'middle'}, units || 'value'),
      svgEl('text', {x: W - PAD.r, y: H - 4, 'text-anchor': 'end', fill: '#ddd', 'font-size': 10}, `${fmt(d[d.length - 1])} m`),
      svgEl('text', {x: PAD.l, y: H - 4, fill: '#ddd', 'font-size': 10}, 'distance'));
  // The LoD drawn along the way: one short bar per point, its height the LoD.
  const maxLod = Math.max(1, ...line.lods.filter((l) => l !== null));
  line.lods.forEach((l, k) => {
    if (l === null) return;
    const h = 2 + (8 * l) / maxLod;
    svg.append(svgEl('rect', {x: x(d[k]) - 0.5, y: H - PAD.b + 14 - h, width: 1, height: h, fill: '#aaa'}));
  });
  svg.append(svgEl('text', {x: W / 2, y: H - PAD.b + 12, 'text-anchor': 'middle', fill: '#aaa', 'font-size': 9},
                   `LoD ${Math.min(...line.lods.filter((l) => l !== null))}–${maxLod} along the line`));
  return svg;
}

function csvOf(line) {
  const rows = ['distance,x,y,z,value,lod'];
  line.positions.forEach((p, k) => {
    const dist = Math.hypot(...[0, 1, 2].map((a) => p[a] - line.positions[0][a]));
    rows.push([dist, ...p, line.values[k], line.lods[k] ?? ''].join(','));
  });
  return `${rows.join('\n')}\n`;
}

/** The histogram with the colour range shaded; a drag across it sets the colour range. */
function histogramPlot(api, h, range) {
  const svg = svgEl('svg', {width: W, height: H, class: 'cfd-histogram'});
  const bins = h.counts.length;
  const top = Math.max(1, ...h.counts);
  const lo = h.edges[0];
  const hi = h.edges[bins];
  const x = (v) => PAD.l + ((W - PAD.l - PAD.r) * (v - lo)) / (hi > lo ? hi - lo : 1);
  const vOf = (px) => lo + ((px - PAD.l) / (W - PAD.l - PAD.r)) * (hi - lo);
  const shade = svgEl('rect', {x: x(range[0]), y: PAD.t, width: Math.max(0, x(range[1]) - x(range[0])),
                               height: H - PAD.t - PAD.b, fill: 'rgba(120,200,255,0.18)'});
  svg.append(shade);
  h.counts.forEach((c, k) => {
    const bh = ((H - PAD.t - PAD.b) * Math.log1p(c)) / Math.log1p(top);  // log scale: tails stay visible
    svg.append(svgEl('rect', {x: x(h.edges[k]), y: H - PAD.b - bh, width: Math.max(0.5, x(h.edges[k + 1]) - x(h.edges[k]) - 0.5),
                              height: bh, fill: '#9bd'}));
  });
  svg.append(svgEl('text', {x: PAD.l, y: H - PAD.b + 12, fill: '#ddd', 'font-size': 10}, fmt(lo)),
             svgEl('text', {x: W - PAD.r, y: H - PAD.b + 12, 'text-anchor': 'end', fill: '#ddd', 'font-size': 10}, fmt(hi)),
             svgEl('text', {x: W / 2, y: H - 4, 'text-anchor': 'middle', fill: '#aaa', 'font-size': 9},
                   'measured voxels drawn (log scale); drag to set the colour range'));
  let from = null;
  const at = (ev) => {
    const r = svg.getBoundingClientRect();
    return Math.min(hi, Math.max(lo, vOf(ev.clientX - r.left)));
  };
  svg.addEventListener('pointerdown', (ev) => {
    from = at(ev);
    svg.setPointerCapture?.(ev.pointerId);
  });
  svg.addEventListener('pointermove', (ev) => {
    if (from === null) return;
    const a = Math.min(from, at(ev));
    const b = Math.max(from, at(ev));
    shade.setAttribute('x', x(a));
    shade.setAttribute('width', Math.max(0, x(b) - x(a)));
  });
  svg.addEventListener('pointerup', (ev) => {
    if (from === null) return;
    const a = Math.min(from, at(ev));
    const b = Math.max(from, at(ev));
    from = null;
    if (b > a) api.setRange(a, b);
  });
  return svg;
}

/**
 * root: the overlay element; gui: the lil-gui panel. Returns {click(x, y)} for the view's
 * clicks (CSS pixels).
 */
export function createAnalysisUi(api, {root, gui}) {
  const box = document.createElement('div');
  box.className = 'cfd-analysis';
  box.hidden = true;
  root.appendChild(box);
  const ui = {tool: 'orbit (no tool)'};
  let lineStart = null;
  const show = (...children) => {
    const close = document.createElement('button');
    close.textContent = '×';
    close.className = 'cfd-analysis-close';
    close.onclick = () => {
      box.hidden = true;
    };
    box.replaceChildren(close, ...children);
    box.hidden = false;
  };
  const text = (t) => {
    const p = document.createElement('div');
    p.style.whiteSpace = 'pre';
    p.textContent = t;
    return p;
  };
  const failed = (e) => show(text(`analysis: ${e.message}`));

  const folder = gui.addFolder('Analysis');
  folder.add(ui, 'tool', ['orbit (no tool)', 'probe', 'line']).name('click in the view').onChange(() => {
    lineStart = null;
  });
  folder.add({histogram: () => api.histogram(64).then((h) => {
    const s = api.getState();
    show(text(`histogram of ${s.params.quantity}`), histogramPlot(api, h, s.params.range));
  }).catch(failed)}, 'histogram').name('histogram');
  folder.add({save: () => api.screenshot().then((b) => download(`${fileStem(api.getState())}.png`, b)).catch(failed)}, 'save')
      .name('save picture (PNG)');
  folder.add({iso: () => Promise.resolve().then(async () => {
    const ask = api.isosurfaceRequest();
    const glb = await api.isosurface(ask.lod);
    download(`${fileStem(api.getState())}-iso${ask.value}-lod${ask.lod}.glb`, glb);
  }).catch(failed)}, 'iso').name('download iso-surface (glTF)');

  const describe = (hit) => `${hit.quantity} = ${fmt(hit.value)} ${hit.units}\n` +
      `at x ${hit.position[0]}\n   y ${hit.position[1]}\n   z ${hit.position[2]}\n` +
      `region ${hit.region}, LoD ${hit.lod}, ${hit.inferred ? 'inferred (no cell centre in this voxel)' : 'measured'}`;

  return {
    async click(x, y) {
      if (ui.tool === 'orbit (no tool)') return;
      try {
        const hit = await api.probe(x, y);
        if (ui.tool === 'probe') {
          show(text(hit ? describe(hit) : 'nothing drawn under the cursor'));
          return;
        }
        if (!hit) return show(text('line: click on the data'));
        if (!lineStart) {
          lineStart = hit.position;
          return show(text(`line from ${lineStart.map(fmt).join(', ')}\nclick the other end`));
        }
        const line = await api.sampleLine(lineStart, hit.position, 200);
        lineStart = null;
        const s = api.getState();
        const q = s.manifest.quantities.find((v) => v.name === s.params.quantity);
        const link = document.createElement('a');
        link.textContent = 'download CSV';
        link.href = '#';
        link.onclick = (ev) => {
          ev.preventDefault();
          download(`${fileStem(s)}-line.csv`, new Blob([csvOf(line)], {type: 'text/csv'}));
        };
        show(text(`${s.params.quantity} along the line`), linePlot(line, q.units), link);
      } catch (e) {
        failed(e);
      }
    },
  };
}

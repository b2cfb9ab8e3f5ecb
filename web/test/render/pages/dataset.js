// Renders a whole dataset served by cfdtiles-serve (same origin, /api/...) at
// one LoD with the real renderer, for screenshots (../screenshots.mjs). It
// reads everything from the query string:
//   ds, quantity, mode (iso|volume|barbs), lod, iso, range=a,b, opacity, transfer,
//   colormap, barbScale, barbColor, mag=a,b (barb magnitude filter),
//   cam=x,y,z,tx,ty,tz (world), fov, w, h, label, jitter=0, nogeometry, nolegend, readback
// and sets window.viewDone = {stats, regions} (or viewError) when finished.
// With readback the drawing buffer is kept and window.cfdRenderer exposed, so
// tests can read pixels.

import {createLegend, showRenderError} from '../../../src/render/legend.js';
import {createRenderer} from '../../../src/render/renderer.js';

import {uploadValues} from './upload-values.js';

const q = new URLSearchParams(location.search);
const nums = (s) => (s ? s.split(',').map(Number) : null);

async function fetchOk(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status} ${await r.text()}`);
  return r;
}

async function fetchTile(ds, region, quantity, lod) {
  const r = await fetchOk(`/api/datasets/${ds}/tiles/${region}/${encodeURIComponent(quantity)}/${lod}?format=raw`);
  const shape = r.headers.get('X-Tile-Shape').split(',').map(Number);
  const dtype = r.headers.get('X-Tile-Dtype');
  const buf = await r.arrayBuffer();
  const data = dtype === 'uint8' ? new Uint8Array(buf) : new Float32Array(buf);
  return {data, shape, min: Number(r.headers.get('X-Tile-Min')), max: Number(r.headers.get('X-Tile-Max'))};
}

async function main() {
  const ds = q.get('ds');
  const manifest = await (await fetchOk(`/api/datasets/${ds}`)).json();
  const quantity = q.get('quantity') || manifest.quantities[0].name;
  const qinfo = manifest.quantities.find((x) => x.name === quantity);
  if (!qinfo) throw new Error(`quantity ${quantity} not in the manifest`);
  const mode = q.get('mode') || 'iso';
  const lod = Math.min(Number(q.get('lod') ?? manifest.max_lod), manifest.max_lod);
  const w = Number(q.get('w') || 1280), h = Number(q.get('h') || 720);
  const canvas = document.getElementById('c');
  const r = createRenderer(canvas, {manifest, preserveDrawingBuffer: q.has('readback')});
  if (q.has('readback')) window.cfdRenderer = r;
  if (manifest.geometry?.length && !q.has('nogeometry')) {
    const res = r.setGeometry(await (await fetchOk(`/api/datasets/${ds}/geometry`)).arrayBuffer());
    if (!res.ok) throw new Error(res.error);
  }
  const drawList = [];
  await Promise.all(manifest.regions.map(async (reg) => {
    const tile = uploadValues(r, {...(await fetchTile(ds, reg.id, quantity, lod)), halo: manifest.halo});
    const flags = mode === 'barbs' ?
        uploadValues(r, {...(await fetchTile(ds, reg.id, '_flags', lod)), halo: manifest.halo}, true) :
        null;
    drawList.push({tile, flags, bounds: reg.bounds});
  }));
  const isVector = Array.isArray(qinfo.max);
  const range = nums(q.get('range')) || (isVector ? [0, qinfo.max[3]] : [qinfo.min, qinfo.max]);
  const params = {
    mode,
    quantity,
    range,
    iso: q.has('iso') ? Number(q.get('iso')) : 0.5 * (range[0] + range[1]),
    colormap: q.get('colormap') || 'viridis',
    opacity: Number(q.get('opacity') || 0.05),
    transfer: q.get('transfer') || 'flat',
    jitter: q.get('jitter') !== '0',
    barbScale: Number(q.get('barbScale') || 1),
    barbColor: q.get('barbColor') || 'xyz',
    barbFilter: q.has('mag') ? {mag: nums(q.get('mag'))} : {},
  };
  const b = manifest.bounds;
  const c = nums(q.get('cam')) || [
    b.min[0] - 0.4 * (b.max[0] - b.min[0]),
    b.min[1] - 0.6 * (b.max[1] - b.min[1]),
    b.max[2] + (b.max[2] - b.min[2]),
    0.5 * (b.min[0] + b.max[0]),
    0.5 * (b.min[1] + b.max[1]),
    b.min[2],
  ];
  canvas.style.width = `${w}px`;
  canvas.style.height = `${h}px`;
  r.render(
      {
        position: c.slice(0, 3),
        target: c.slice(3, 6),
        up: [0, 0, 1],
        fov: Number(q.get('fov') || 45),
        width: w,
        height: h
      },
      drawList, params);
  const legend = createLegend(document.getElementById('legend'));
  legend.update({
    name: isVector ? `|${quantity}|` : quantity,
    units: qinfo.units,
    min: range[0],
    max: range[1],
    colormap: params.colormap
  });
  if ((mode === 'barbs' && params.barbColor === 'xyz') || q.has('nolegend')) legend.element.style.display = 'none';
  const label = q.get('label');
  document.getElementById('label').textContent = label ? `${label} · LoD ${lod} · ${drawList.length} regions` : '';
  r.readPixels(0, 0, 1, 1);  // waits for the GPU, so a screenshot taken now shows the finished frame
  window.viewDone = {stats: r.stats(), regions: drawList.length};
}

main().catch((e) => {
  showRenderError(document.body, e);
  window.viewError = e.message;
});

// Colormaps as control points (position in [0,1], sRGB in [0,1]) and a 256-entry
// lookup table that the shaders sample through a 256x1 texture.
//   viridis  : matplotlib's, the 9 evenly spaced stops of viridis(9).
//   coolwarm : Moreland's "cool to warm" diverging map, his 33-entry table.
//   fast     : ParaView's "Fast" preset (Samsel/Moreland), its RGB points.
// Between stops we interpolate linearly in sRGB; with 9-33 stops the error
// against the originals is below one 8-bit step for viridis/coolwarm.

const hex = (s) => [1, 3, 5].map((i) => parseInt(s.slice(i, i + 2), 16) / 255);
const even = (colours) => colours.map((c, i) => [i / (colours.length - 1), ...c]);

const VIRIDIS =
    even(['#440154', '#472d7b', '#3b528b', '#2c728e', '#21908c', '#27ad81', '#5dc863', '#aadc32', '#fde725'].map(hex));

const COOLWARM = even([
  [59, 76, 192],   [68, 90, 204],   [77, 104, 215],  [87, 117, 225],  [98, 130, 234],  [108, 142, 241], [119, 154, 247],
  [130, 165, 251], [141, 176, 254], [152, 185, 255], [163, 194, 255], [174, 201, 253], [184, 208, 249], [194, 213, 244],
  [204, 217, 238], [213, 219, 230], [221, 221, 221], [229, 216, 209], [236, 211, 197], [241, 204, 185], [245, 196, 173],
  [247, 187, 160], [247, 177, 148], [247, 166, 135], [244, 154, 123], [241, 141, 111], [236, 127, 99],  [229, 112, 88],
  [222, 96, 77],   [213, 80, 66],   [203, 62, 56],   [192, 40, 47],   [180, 4, 38],
].map((c) => c.map((v) => v / 255)));

const FAST = [
  [0, 0.0564, 0.0564, 0.47],
  [0.17159223942480895, 0.243, 0.46035, 0.81],
  [0.2984914818394138, 0.3568143826543521, 0.7450246485363142, 0.954367702893722],
  [0.4321287371255907, 0.6882, 0.93, 0.91791],
  [0.5, 0.8994959551205902, 0.944646394975174, 0.7686567142818399],
  [0.5882260353170073, 0.957107977357604, 0.8338185108985666, 0.5089156299842102],
  [0.7061412605695164, 0.9275207599610714, 0.6214389091739178, 0.31535705838676426],
  [0.8476395308725272, 0.8, 0.352, 0.16],
  [1, 0.59, 0.0767, 0.119475],
];

export const COLORMAPS = Object.freeze({viridis: VIRIDIS, coolwarm: COOLWARM, fast: FAST});

/** Colour [r,g,b] in [0,1] of colormap `name` at t (clamped to [0,1]). */
export function sampleColormap(name, t) {
  const stops = COLORMAPS[name];
  if (!stops) throw new Error(`unknown colormap "${name}" (known: ${Object.keys(COLORMAPS).join(', ')})`);
  if (!(t > 0)) t = 0;  // also maps NaN to the low end; callers colour NaN separately
  if (t > 1) t = 1;
  let i = 1;
  while (i < stops.length - 1 && stops[i][0] < t) ++i;
  const a = stops[i - 1];
  const b = stops[i];
  const f = b[0] > a[0] ? (t - a[0]) / (b[0] - a[0]) : 0;
  return [1, 2, 3].map((k) => a[k] + f * (b[k] - a[k]));
}

/** 256 RGBA8 entries of a colormap, for the shaders' lookup texture. */
export function colormapLUT(name, size = 256) {
  const out = new Uint8Array(size * 4);
  for (let i = 0; i < size; ++i) {
    const c = sampleColormap(name, i / (size - 1));
    out[4 * i] = Math.round(c[0] * 255);
    out[4 * i + 1] = Math.round(c[1] * 255);
    out[4 * i + 2] = Math.round(c[2] * 255);
    out[4 * i + 3] = 255;
  }
  return out;
}

/** CSS colour string of [r,g,b] in [0,1]. */
export function cssColour(c) {
  return `rgb(${c.map((v) => Math.round(Math.min(1, Math.max(0, v)) * 255)).join(',')})`;
}

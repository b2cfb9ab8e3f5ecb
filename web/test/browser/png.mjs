// Minimal PNG reader for the browser tests' screenshot comparisons: 8-bit RGB or RGBA,
// non-interlaced (what Chromium's screenshots are), via node:zlib. Anything else is refused with
// a message, so a comparison never runs on misread pixels.
import zlib from 'node:zlib';

const SIGNATURE = Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]);

/** @returns {{width, height, data: Uint8Array}} RGBA pixels, row 0 at the top. */
export function decodePng(buf) {
  if (buf.length < 8 || !buf.subarray(0, 8).equals(SIGNATURE)) throw new Error('png: bad signature');
  let at = 8;
  let width = 0, height = 0, channels = 0;
  const idat = [];
  while (at + 8 <= buf.length) {
    const len = buf.readUInt32BE(at);
    const type = buf.toString('latin1', at + 4, at + 8);
    const body = buf.subarray(at + 8, at + 8 + len);
    if (type === 'IHDR') {
      width = body.readUInt32BE(0);
      height = body.readUInt32BE(4);
      const [depth, colour, , , interlace] = body.subarray(8, 13);
      if (depth !== 8 || (colour !== 2 && colour !== 6) || interlace !== 0)
        throw new Error(`png: unsupported (bit depth ${depth}, colour type ${colour}, interlace ${interlace})`);
      channels = colour === 6 ? 4 : 3;
    } else if (type === 'IDAT') {
      idat.push(body);
    } else if (type === 'IEND') {
      break;
    }
    at += 12 + len;
  }
  if (!channels) throw new Error('png: no IHDR');
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  if (raw.length !== height * (stride + 1)) throw new Error('png: image data has the wrong size');
  const px = new Uint8Array(height * stride);
  for (let y = 0; y < height; ++y) {
    const filter = raw[y * (stride + 1)];
    const src = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    const row = y * stride;
    for (let i = 0; i < stride; ++i) {
      const a = i >= channels ? px[row + i - channels] : 0;
      const b = y > 0 ? px[row - stride + i] : 0;
      const c = y > 0 && i >= channels ? px[row - stride + i - channels] : 0;
      let v;
      if (filter === 0)
        v = 0;
      else if (filter === 1)
        v = a;
      else if (filter === 2)
        v = b;
      else if (filter === 3)
        v = (a + b) >> 1;
      else if (filter === 4) {
        const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
        v = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      } else {
        throw new Error(`png: bad filter ${filter} in row ${y}`);
      }
      px[row + i] = (src[i] + v) & 255;
    }
  }
  if (channels === 4) return {width, height, data: px};
  const rgba = new Uint8Array(width * height * 4);
  for (let i = 0, j = 0; i < px.length; i += 3, j += 4) {
    rgba[j] = px[i];
    rgba[j + 1] = px[i + 1];
    rgba[j + 2] = px[i + 2];
    rgba[j + 3] = 255;
  }
  return {width, height, data: rgba};
}

/**
 * Per-pixel difference of two images of the same size: the largest channel difference of each
 * pixel. Returns {max, mean, over(t): number of pixels whose difference exceeds t}.
 */
export function compareImages(a, b) {
  if (a.width !== b.width || a.height !== b.height)
    throw new Error(`images differ in size: ${a.width}x${a.height} vs ${b.width}x${b.height}`);
  const n = a.width * a.height;
  const d = new Uint8Array(n);
  let max = 0, sum = 0;
  for (let p = 0; p < n; ++p) {
    let m = 0;
    for (let c = 0; c < 3; ++c) m = Math.max(m, Math.abs(a.data[4 * p + c] - b.data[4 * p + c]));
    d[p] = m;
    sum += m;
    if (m > max) max = m;
  }
  return {
    max,
    mean: sum / n,
    pixels: n,
    over(t) {
      let k = 0;
      for (let p = 0; p < n; ++p)
        if (d[p] > t) ++k;
      return k;
    },
  };
}

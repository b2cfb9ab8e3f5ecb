// The module worker of decode-bench.mjs: times the client's decode worker's own work (zstd,
// unshuffle, the texture bytes of gpu-tile.js) on frames already in memory, so nothing else is
// measured. The bench loads it as a Blob with these imports made absolute on the server's origin.
//   in:  {req, frames: [{body, meta, expected, plan, halo}], repeat, inner}
//   out: {req, ms: [per sample, all frames once], values, textureBytes, error?}
import {decompress} from '/node_modules/fzstd/esm/index.mjs';
import {decodeStored} from '/src/core/decode.js';
import {toGpuTile} from '/src/core/gpu-tile.js';

self.onmessage = (ev) => {
  const m = ev.data;
  const ms = [];
  const inner = Math.max(1, m.inner | 0);
  let values = 0;
  let textureBytes = 0;
  for (let r = 0; r < Math.max(1, m.repeat | 0); ++r) {
    let n = 0;
    let tb = 0;
    const t0 = performance.now();
    for (let k = 0; k < inner; ++k) {
      for (const f of m.frames) {
        const d = decodeStored(f.body, f.meta, decompress, f.expected);
        if (!d.ok) return postMessage({req: m.req, ms, values, error: d.error});
        const g = toGpuTile(d.stored, f.plan, f.halo);
        if (!g.ok) return postMessage({req: m.req, ms, values, error: g.error});
        n += d.stored.shape.reduce((a, b) => a * b, 1);
        tb += g.tile.texels.byteLength;
      }
    }
    ms.push((performance.now() - t0) / inner);
    values = n / inner;
    textureBytes = tb / inner;
  }
  postMessage({req: m.req, ms, values, textureBytes});
};

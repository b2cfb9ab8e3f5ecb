// Test pages hold tiles as plain values (analytic fields, `?format=raw` downloads); the renderer
// takes texture bytes. This turns values into those bytes with the client's own conversion
// (core/gpu-tile.js, as the decode worker does) and uploads them.
import {texturePlan, toGpuTile} from '../../../src/core/gpu-tile.js';

/**
 * tile: {data: Float32Array (Uint8Array for flags), shape: [N,N,N,C], halo, min, max}
 * flags: whether it is a `_flags` tile. Returns the renderer's texture.
 */
export function uploadValues(renderer, tile, flags = false) {
  const c = tile.shape[3];
  const quantity = flags ? {kind: 'flags', encoding: 'u8', components: 1} :
                           {kind: c > 1 ? 'vector' : 'scalar', encoding: 'f32', components: c};
  const data = flags ? Uint8Array.from(tile.data) : Float32Array.from(tile.data);
  const stored = {
    bytes: new Uint8Array(data.buffer),
    shape: tile.shape,
    min: tile.min,
    max: tile.max,
    encoding: quantity.encoding,
  };
  const r = toGpuTile(stored, texturePlan(quantity, renderer.caps), tile.halo || 0);
  if (!r.ok) throw new Error(r.error);
  return renderer.uploadTile(r.tile);
}

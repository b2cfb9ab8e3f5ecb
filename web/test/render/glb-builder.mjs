// Builds small binary glTF 2.0 files for tests (node and the browser page):
// one triangle mesh from positions (+ optional indices), optionally under a
// node with a translation, written exactly as the spec lays GLB out.

export function buildGLB({positions, indices = null, translation = null, indexType = 'uint32'}) {
  const pos = new Float32Array(positions);
  const IndexArray = indexType === 'uint16' ? Uint16Array : Uint32Array;
  const idx = indices ? new IndexArray(indices) : null;
  const pad4 = (n) => (n + 3) & ~3;
  const posBytes = pos.byteLength;
  const idxOffset = pad4(posBytes);
  const binLength = pad4(idxOffset + (idx ? idx.byteLength : 0));
  const min = [0, 1, 2].map((k) => Math.min(...pos.filter((_, i) => i % 3 === k)));
  const max = [0, 1, 2].map((k) => Math.max(...pos.filter((_, i) => i % 3 === k)));
  const doc = {
    asset: {version: '2.0', generator: 'cfdtiles render tests'},
    scene: 0,
    scenes: [{nodes: [0]}],
    nodes: [translation ? {mesh: 0, translation} : {mesh: 0}],
    buffers: [{byteLength: binLength}],
    bufferViews: [{buffer: 0, byteOffset: 0, byteLength: posBytes, target: 34962}],
    accessors: [{bufferView: 0, componentType: 5126, count: pos.length / 3, type: 'VEC3', min, max}],
    meshes: [{primitives: [{attributes: {POSITION: 0}, mode: 4}]}],
  };
  if (idx) {
    doc.bufferViews.push({buffer: 0, byteOffset: idxOffset, byteLength: idx.byteLength, target: 34963});
    doc.accessors.push(
        {bufferView: 1, componentType: indexType === 'uint16' ? 5123 : 5125, count: idx.length, type: 'SCALAR'});
    doc.meshes[0].primitives[0].indices = 1;
  }
  let json = new TextEncoder().encode(JSON.stringify(doc));
  const jsonLength = pad4(json.length);
  const total = 12 + 8 + jsonLength + 8 + binLength;
  const out = new ArrayBuffer(total);
  const dv = new DataView(out);
  const bytes = new Uint8Array(out);
  dv.setUint32(0, 0x46546c67, true);
  dv.setUint32(4, 2, true);
  dv.setUint32(8, total, true);
  dv.setUint32(12, jsonLength, true);
  dv.setUint32(16, 0x4e4f534a, true);
  bytes.set(json, 20);
  bytes.fill(0x20, 20 + json.length, 20 + jsonLength);  // JSON chunk is space-padded
  const binStart = 20 + jsonLength;
  dv.setUint32(binStart, binLength, true);
  dv.setUint32(binStart + 4, 0x004e4942, true);
  bytes.set(new Uint8Array(pos.buffer), binStart + 8);
  if (idx) bytes.set(new Uint8Array(idx.buffer), binStart + 8 + idxOffset);
  return out;
}

// A small binary glTF 2.0 (GLB) reader for the wall-patch geometry: enough of
// the format for triangle meshes (POSITION, optional indices, node transforms).
// The bytes come from the network, so it never throws: it returns
// {ok: true, positions: Float32Array, indices: Uint32Array, triangles} or
// {ok: false, error: "what is wrong"}.

const MAGIC = 0x46546c67;       // "glTF"
const CHUNK_JSON = 0x4e4f534a;  // "JSON"
const CHUNK_BIN = 0x004e4942;   // "BIN\0"
const COMPONENT = {
  5121: [Uint8Array, 1],
  5123: [Uint16Array, 2],
  5125: [Uint32Array, 4],
  5126: [Float32Array, 4]
};
const TYPE_SIZE = {
  SCALAR: 1,
  VEC2: 2,
  VEC3: 3,
  VEC4: 4
};

const fail = (error) => ({ok: false, error});

function splitChunks(buffer) {
  if (!(buffer instanceof ArrayBuffer)) return fail('geometry is not an ArrayBuffer');
  if (buffer.byteLength < 20) return fail(`GLB too short (${buffer.byteLength} bytes)`);
  const dv = new DataView(buffer);
  if (dv.getUint32(0, true) !== MAGIC) return fail('not a GLB file (bad magic)');
  if (dv.getUint32(4, true) !== 2) return fail(`unsupported glTF version ${dv.getUint32(4, true)}`);
  const total = dv.getUint32(8, true);
  if (total > buffer.byteLength) return fail(`GLB header says ${total} bytes, file has ${buffer.byteLength}`);
  let json = null;
  let bin = null;
  for (let off = 12; off + 8 <= total;) {
    const len = dv.getUint32(off, true);
    const type = dv.getUint32(off + 4, true);
    if (off + 8 + len > total) return fail(`GLB chunk at byte ${off} runs past the end`);
    if (type === CHUNK_JSON && !json)
      json = new Uint8Array(buffer, off + 8, len);
    else if (type === CHUNK_BIN && !bin)
      bin = new Uint8Array(buffer, off + 8, len);
    off += 8 + len + ((4 - (len % 4)) % 4);
  }
  if (!json) return fail('GLB has no JSON chunk');
  let doc;
  try {
    doc = JSON.parse(new TextDecoder().decode(json));
  } catch (e) {
    return fail(`GLB JSON chunk does not parse: ${e.message}`);
  }
  return {ok: true, doc, bin};
}

// Reads accessor `index` as a typed array copy (handles byteStride).
function readAccessor(doc, bin, index) {
  const acc = doc.accessors?.[index];
  if (!acc) return fail(`accessor ${index} missing`);
  const comp = COMPONENT[acc.componentType];
  const width = TYPE_SIZE[acc.type];
  if (!comp || !width) return fail(`accessor ${index}: unsupported type ${acc.type}/${acc.componentType}`);
  const view = doc.bufferViews?.[acc.bufferView];
  if (!view) return fail(`accessor ${index}: bufferView ${acc.bufferView} missing`);
  if ((view.buffer ?? 0) !== 0 || !bin) return fail(`accessor ${index}: data not in the GLB binary chunk`);
  const [Ctor, size] = comp;
  const count = acc.count >>> 0;
  const stride = view.byteStride || width * size;
  const start = (view.byteOffset || 0) + (acc.byteOffset || 0);
  const need = count > 0 ? start + (count - 1) * stride + width * size : start;
  if (need > (view.byteOffset || 0) + view.byteLength || need > bin.byteLength) {
    return fail(`accessor ${index}: ${count} elements run past the binary chunk`);
  }
  const out = new Ctor(count * width);
  const dv = new DataView(bin.buffer, bin.byteOffset, bin.byteLength);
  const get = {
    1: (o) => dv.getUint8(o),
    2: (o) => dv.getUint16(o, true),
    4: Ctor === Float32Array ? (o) => dv.getFloat32(o, true) : (o) => dv.getUint32(o, true)
  }[size];
  for (let i = 0; i < count; ++i) {
    for (let k = 0; k < width; ++k) out[i * width + k] = get(start + i * stride + k * size);
  }
  return {ok: true, data: out, width};
}

function nodeMatrix(node) {
  if (Array.isArray(node.matrix) && node.matrix.length === 16) return node.matrix.map(Number);
  const [tx, ty, tz] = node.translation || [0, 0, 0];
  const [qx, qy, qz, qw] = node.rotation || [0, 0, 0, 1];
  const [sx, sy, sz] = node.scale || [1, 1, 1];
  return [
    (1 - 2 * (qy * qy + qz * qz)) * sx,
    2 * (qx * qy + qz * qw) * sx,
    2 * (qx * qz - qy * qw) * sx,
    0,
    2 * (qx * qy - qz * qw) * sy,
    (1 - 2 * (qx * qx + qz * qz)) * sy,
    2 * (qy * qz + qx * qw) * sy,
    0,
    2 * (qx * qz + qy * qw) * sz,
    2 * (qy * qz - qx * qw) * sz,
    (1 - 2 * (qx * qx + qy * qy)) * sz,
    0,
    tx,
    ty,
    tz,
    1,
  ];
}

const mul4 = (a, b) => Array.from({length: 16}, (_, i) => {
  const c = i >> 2, r = i & 3;
  return a[r] * b[c * 4] + a[4 + r] * b[c * 4 + 1] + a[8 + r] * b[c * 4 + 2] + a[12 + r] * b[c * 4 + 3];
});

/** Parses a GLB; all triangle primitives of the default scene are merged. */
export function parseGLB(buffer) {
  const split = splitChunks(buffer);
  if (!split.ok) return split;
  const {doc, bin} = split;
  // Mesh instances: through the scene's node tree if there is one, else every mesh once.
  const instances = [];
  const identity = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  const scene = doc.scenes?.[doc.scene ?? 0];
  if (scene && Array.isArray(doc.nodes)) {
    const visit = (ni, parent, depth) => {
      const node = doc.nodes[ni];
      if (!node || depth > 64) return;
      const m = mul4(parent, nodeMatrix(node));
      if (node.mesh !== undefined) instances.push([node.mesh, m]);
      for (const c of node.children || []) visit(c, m, depth + 1);
    };
    for (const n of scene.nodes || []) visit(n, identity, 0);
  } else {
    (doc.meshes || []).forEach((_, i) => instances.push([i, identity]));
  }
  const posParts = [];
  const idxParts = [];
  let vertexBase = 0;
  for (const [mi, m] of instances) {
    const mesh = doc.meshes?.[mi];
    if (!mesh) return fail(`mesh ${mi} missing`);
    for (const prim of mesh.primitives || []) {
      if ((prim.mode ?? 4) !== 4) continue;  // triangles only; walls are triangles
      const pos = readAccessor(doc, bin, prim.attributes?.POSITION);
      if (!pos.ok) return pos;
      if (pos.width !== 3 || !(pos.data instanceof Float32Array)) return fail('POSITION is not float32 VEC3');
      const n = pos.data.length / 3;
      const p = new Float32Array(pos.data.length);
      for (let i = 0; i < n; ++i) {
        const x = pos.data[3 * i], y = pos.data[3 * i + 1], z = pos.data[3 * i + 2];
        p[3 * i] = m[0] * x + m[4] * y + m[8] * z + m[12];
        p[3 * i + 1] = m[1] * x + m[5] * y + m[9] * z + m[13];
        p[3 * i + 2] = m[2] * x + m[6] * y + m[10] * z + m[14];
      }
      let idx;
      if (prim.indices !== undefined) {
        const ia = readAccessor(doc, bin, prim.indices);
        if (!ia.ok) return ia;
        if (ia.data instanceof Float32Array) return fail('indices are float');
        idx = new Uint32Array(ia.data.length);
        for (let i = 0; i < idx.length; ++i) {
          if (ia.data[i] >= n) return fail(`index ${ia.data[i]} out of range (${n} vertices)`);
          idx[i] = ia.data[i] + vertexBase;
        }
      } else {
        idx = Uint32Array.from({length: n}, (_, i) => i + vertexBase);
      }
      if (idx.length % 3 !== 0) return fail(`triangle primitive has ${idx.length} indices (not a multiple of 3)`);
      posParts.push(p);
      idxParts.push(idx);
      vertexBase += n;
    }
  }
  const positions = new Float32Array(vertexBase * 3);
  let o = 0;
  for (const p of posParts) positions.set(p, o), (o += p.length);
  const indices = new Uint32Array(idxParts.reduce((s, a) => s + a.length, 0));
  o = 0;
  for (const a of idxParts) indices.set(a, o), (o += a.length);
  return {ok: true, positions, indices, triangles: indices.length / 3};
}

"""The binary parts of a dataset (docs/dataset-format.md): tiles.pack and tiles.idx headers,
the 64-byte index entries, and a stored frame decoded to the array `?format=raw` sends.

Decoders of untrusted bytes raise DatasetError saying which check failed."""
import struct
from typing import NamedTuple

import numpy as np
import zstandard

from .errors import DatasetError
from .xxh64 import xxh64

PACK_MAGIC = b"CFDTPACK"
INDEX_MAGIC = b"CFDTIDX1"
VERSIONS = (1, 2)  # 2 added predicted tiles (entry flag PREDICTED)
HEADER_BYTES = 64
ENTRY_BYTES = 64
SHUFFLED = 1
PREDICTED = 2
INFERRED, CLAMPED = 1, 2  # `_flags` bits
MAX_LOD = 9
# The largest tile the format allows: (2^9 + 2)^3 voxels of a float32 3-vector.
MAX_RAW_BYTES = 514**3 * 3 * 4

# id -> (name, stored dtype, quantisation levels); the format's encoding table, in id order.
ENCODINGS = {0: ("f32", "<f4", None), 1: ("f16", "<f2", None), 2: ("q16", "<u2", 65535.0),
             3: ("q8", "u1", 255.0), 4: ("u8", "u1", None)}
ENCODING_IDS = {name: i for i, (name, _, _) in ENCODINGS.items()}


def itemsize(encoding):
    """Bytes of one stored element of an encoding id."""
    return np.dtype(ENCODINGS[encoding][1]).itemsize


class Entry(NamedTuple):
    region: int
    quantity: int
    lod: int
    encoding: int
    time: int
    flags: int
    offset: int
    stored: int
    raw: int
    hash: int
    min: float
    max: float

    def key(self):
        return (self.time, self.region, self.quantity, self.lod)


_ENTRY = struct.Struct("<IHBBIIQQQQdd")
_PACK_HEADER = struct.Struct("<8sIIQQ32s")
_INDEX_HEADER = struct.Struct("<8sIIQQQ24s")
assert _ENTRY.size == ENTRY_BYTES and _PACK_HEADER.size == HEADER_BYTES and _INDEX_HEADER.size == HEADER_BYTES


def parse_pack_header(data, what):
    """(tile count, file size) of a tiles.pack header."""
    if len(data) < HEADER_BYTES:
        raise DatasetError(f"{what}: {len(data)} bytes, shorter than the 64-byte header")
    magic, version, reserved0, tiles, size, reserved = _PACK_HEADER.unpack_from(data)
    if magic != PACK_MAGIC:
        raise DatasetError(f"{what}: not a cfdtiles pack (magic {magic!r})")
    if version not in VERSIONS:
        raise DatasetError(f"{what}: format version {version}, this reader knows {VERSIONS}")
    if reserved0 or any(reserved):
        raise DatasetError(f"{what}: reserved header bytes are not 0")
    if size == 0:
        raise DatasetError(f"{what}: unfinished (the header has no file size: an interrupted build)")
    return tiles, size


def parse_index_header(data, what):
    """(entry count, pack size, entries hash) of a tiles.idx header."""
    if len(data) < HEADER_BYTES:
        raise DatasetError(f"{what}: {len(data)} bytes, shorter than the 64-byte header")
    magic, version, entry_size, count, pack_size, entries_hash, reserved = _INDEX_HEADER.unpack_from(data)
    if magic != INDEX_MAGIC:
        raise DatasetError(f"{what}: not a cfdtiles index (magic {magic!r})")
    if version not in VERSIONS:
        raise DatasetError(f"{what}: format version {version}, this reader knows {VERSIONS}")
    if entry_size != ENTRY_BYTES:
        raise DatasetError(f"{what}: entry size {entry_size}, expected {ENTRY_BYTES}")
    if any(reserved):
        raise DatasetError(f"{what}: reserved header bytes are not 0")
    return count, pack_size, entries_hash


def parse_entry(data, offset, what, pack_size):
    """One index entry, checked on its own (encoding, lod, flags, frame inside the pack, sizes)."""
    e = Entry(*_ENTRY.unpack_from(data, offset))
    if e.encoding not in ENCODINGS:
        raise DatasetError(f"{what}: entry {e.key()} has unknown encoding {e.encoding}")
    if e.lod > MAX_LOD:
        raise DatasetError(f"{what}: entry {e.key()} has lod {e.lod} > {MAX_LOD}")
    if e.flags & ~(SHUFFLED | PREDICTED):
        raise DatasetError(f"{what}: entry {e.key()} has unknown flag bits {e.flags:#x}")
    if e.flags & PREDICTED and (e.lod == 0 or ENCODINGS[e.encoding][0] == "u8"):
        raise DatasetError(f"{what}: entry {e.key()} is predicted, but only value tiles of LoD >= 1 can be")
    if e.stored == 0 or e.offset < HEADER_BYTES or e.offset + e.stored > pack_size:
        raise DatasetError(f"{what}: entry {e.key()} frame [{e.offset}, +{e.stored}) is not inside the pack")
    if e.raw % itemsize(e.encoding) or e.raw > MAX_RAW_BYTES:
        raise DatasetError(f"{what}: entry {e.key()} raw size {e.raw} is not a tile of its encoding")
    if not (e.min <= e.max):
        raise DatasetError(f"{what}: entry {e.key()} has min {e.min} > max {e.max}")
    return e


def decompress(frame, encoding, shuffled, raw_size, what, expected_hash=None):
    """The stored zstd frame's elements (the stored dtype, unshuffled): a tile, or a predicted stream."""
    if expected_hash is not None and xxh64(frame) != expected_hash:
        raise DatasetError(f"{what}: the stored bytes do not match their checksum (XXH64)")
    try:
        content = zstandard.frame_content_size(bytes(frame[:18]))
        if content < 0:
            raise DatasetError(f"{what}: the zstd frame does not record its content size")
        if raw_size is not None and content != raw_size:
            raise DatasetError(f"{what}: the frame holds {content} bytes, the index says {raw_size}")
        if content > MAX_RAW_BYTES:
            raise DatasetError(f"{what}: the frame holds {content} bytes, more than any tile")
        d = zstandard.ZstdDecompressor().decompressobj()
        raw = d.decompress(frame)
        if d.unused_data:
            raise DatasetError(f"{what}: {len(d.unused_data)} bytes after the zstd frame")
    except zstandard.ZstdError as err:
        raise DatasetError(f"{what}: not a zstd frame ({err})") from None
    if len(raw) != content:
        raise DatasetError(f"{what}: zstd output is {len(raw)} bytes, expected {content}")
    dt = np.dtype(ENCODINGS[encoding][1])
    if len(raw) % dt.itemsize:
        raise DatasetError(f"{what}: {len(raw)} bytes are not whole {dt.itemsize}-byte elements")
    if shuffled:
        # Planes of byte 0 of every element, then byte 1, ...: back to whole elements.
        planes = np.frombuffer(raw, np.uint8).reshape(dt.itemsize, -1)
        raw = np.ascontiguousarray(planes.T).tobytes()
    return np.frombuffer(raw, dt)


def _parents(side, halo):
    """Per tile index along an axis, its parent voxel's index in the parent tile (floor division)."""
    return (np.arange(side) - halo) // 2 + halo


def unpredict(stream, flags, parent, lod, halo, components, encoding, what):
    """A predicted tile's dense elements (docs/dataset-format.md "Predicted tiles")."""
    n = 1 << lod
    side, pside = n + 2 * halo, n // 2 + 2 * halo
    dt = np.dtype(ENCODINGS[encoding][1])
    skip = ENCODINGS[encoding][0] in ("f32", "f16")
    f = np.asarray(flags, np.uint8).reshape(-1)
    if f.size != side ** 3:
        raise DatasetError(f"{what}: its flags tile has {f.size} voxels, the tile {side ** 3}")
    if parent.size != pside ** 3 * components:
        raise DatasetError(f"{what}: its parent tile has {parent.size} elements, expected {pside ** 3 * components}")
    clamped = (f & CLAMPED) != 0
    from_parent = ~clamped & ((f & INFERRED) != 0) if skip else np.zeros_like(clamped)
    stored = ~clamped & ~from_parent
    if stream.size != int(stored.sum()) * components:
        raise DatasetError(f"{what}: the predicted stream holds {stream.size} elements, its flags say "
                           f"{int(stored.sum()) * components}")
    p = _parents(side, halo)
    pz, py, px = np.meshgrid(p, p, p, indexing="ij")
    pidx = (px + pside * (py + pside * pz)).reshape(-1)
    uint = np.dtype(f"<u{dt.itemsize}")
    par = parent.view(uint).reshape(-1, components)
    out = np.empty((side ** 3, components), uint)
    out[from_parent] = par[pidx[from_parent]]
    out[stored] = stream.view(uint).reshape(-1, components) ^ par[pidx[stored]]
    c = np.clip(np.arange(side), halo, halo + n - 1)
    cz, cy, cx = np.meshgrid(c, c, c, indexing="ij")
    own = (cx + side * (cy + side * cz)).reshape(-1)
    out[clamped] = out[own[clamped]]
    return out.reshape(-1).view(dt)


def dequantise(elements, encoding, tmin, tmax, what):
    """Stored elements as values: float32 for values, uint8 for `_flags` (u8)."""
    name, _, levels = ENCODINGS[encoding]
    if name == "f32":
        return elements.astype("<f4", copy=True)
    if name == "f16":
        return elements.astype("<f4")
    if levels is not None:
        if not (np.isfinite(tmin) and np.isfinite(tmax) and tmin <= tmax):
            raise DatasetError(f"{what}: a quantised tile needs a finite range, got [{tmin}, {tmax}]")
        step = (tmax - tmin) / levels
        # In double, then rounded once to float32, as the C++ decoder does.
        return (tmin + elements.astype(np.float64) * step).astype("<f4")
    return elements.astype(np.uint8, copy=True)

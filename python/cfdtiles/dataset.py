"""Dataset: a manifest, a source of frames, decoded tiles kept in a small LRU, and sampling."""
from collections import OrderedDict
from typing import NamedTuple, Optional

import numpy as np

from . import format as fmt
from .errors import DatasetError
from .grid import Grid
from .sources import open_source

INTERPOLATIONS = ("nearest", "linear", "flag-aware")
INFERRED_BIT = 1


class Quantity(NamedTuple):
    name: str
    kind: str  # "scalar", "vector", "flags"
    components: int
    encoding: str
    units: str
    min: object  # over all times; a vector's is [x, y, z, magnitude]
    max: object
    index: int  # position in the manifest's quantities (what the tiles.idx entries hold)


class Region(NamedTuple):
    id: int
    index: tuple
    min: np.ndarray
    max: np.ndarray
    cells: int


def open(url_or_dir, cache_bytes=256 << 20):
    """A Dataset from a server's `/api/datasets/NAME` URL, a static host's dataset URL, or a directory."""
    return Dataset(open_source(url_or_dir), cache_bytes)


class Dataset:
    """One cfdtiles dataset. `quantities` (name -> Quantity, `_flags` left out), `times` (names),
    `regions` (id -> Region, non-empty ones), `grid`, `max_lod`, `halo`, `manifest` (the JSON)."""

    def __init__(self, source, cache_bytes=256 << 20):
        self._source = source
        m = source.manifest
        if m.get("format") != "cfdtiles-dataset" or m.get("version") not in fmt.VERSIONS:
            raise DatasetError(f"{source.what}: not a cfdtiles dataset of versions {fmt.VERSIONS}")
        self.manifest = m
        self.times = list(m["times"])
        self.max_lod = int(m["max_lod"])
        self.halo = int(m["halo"])
        g = m["grid"]
        self.grid = Grid(m["bounds"]["min"], m["bounds"]["max"], g["dims"], g["region_size"], g["requested_size"])
        self._all = OrderedDict()
        for i, q in enumerate(m["quantities"]):
            self._all[q["name"]] = Quantity(q["name"], q["kind"], int(q["components"]), q["encoding"],
                                            q.get("units", ""), q.get("min"), q.get("max"), i)
        self.quantities = OrderedDict((k, v) for k, v in self._all.items() if v.kind != "flags")
        self._flags_index = len(m["quantities"]) - 1
        self._names = [q["name"] for q in m["quantities"]]
        self._elements = OrderedDict()  # the stored elements of recent tiles: predicted tiles' parents
        self.regions = OrderedDict()
        for r in m["regions"]:
            b = r["bounds"]
            self.regions[int(r["id"])] = Region(int(r["id"]), tuple(r["index"]), np.asarray(b["min"], np.float64),
                                                np.asarray(b["max"], np.float64), int(r["cells"]))
        self._cache = OrderedDict()
        self._cache_bytes = 0
        self._cache_cap = int(cache_bytes)

    def __repr__(self):
        return (f"Dataset({self._source.what!r}: {len(self.regions)} regions, LoD 0-{self.max_lod}, "
                f"quantities {list(self.quantities)}, {len(self.times)} time(s))")

    def _time_index(self, time):
        if time is None:
            return 0
        name = str(time)
        try:
            return self.times.index(name)
        except ValueError:
            raise DatasetError(f"{self._source.what}: no time {name!r}; times: {' '.join(self.times)}") from None

    def _quantity(self, name):
        q = self._all.get(name)
        if q is None:
            raise DatasetError(f"{self._source.what}: no quantity {name!r}; it has {', '.join(self.quantities)}")
        return q

    def tile(self, region, quantity, lod, time=None):
        """Tile (region, quantity, lod) at `time` (a name of `times`; None: the first), halo included:
        float32 of shape (z, y, x) for a scalar, (z, y, x, c) for a vector, uint8 for `_flags`.
        Its bytes are those of the server's `?format=raw`."""
        q = self._quantity(quantity)
        t = self._time_index(time)
        region, lod = int(region), int(lod)
        if region not in self.regions:
            raise DatasetError(f"{self._source.what}: region {region} has no tiles (empty or outside the grid)")
        if not 0 <= lod <= self.max_lod:
            raise DatasetError(f"{self._source.what}: lod {lod} is not in 0..{self.max_lod}")
        key = (t, region, q.index, lod)
        hit = self._cache.get(key)
        if hit is not None:
            self._cache.move_to_end(key)
            return hit
        what = f"{self._source.what}: tile (time {self.times[t]}, region {region}, {q.name}, lod {lod})"
        elements, enc, tmin, tmax = self._stored(key, what)
        values = fmt.dequantise(elements, enc, tmin, tmax, what)
        n = (1 << lod) + 2 * self.halo
        if values.size != n * n * n * q.components:
            raise DatasetError(f"{what}: {values.size} values, a tile of this shape holds {n**3 * q.components}")
        arr = values.reshape((n, n, n, q.components) if q.components > 1 else (n, n, n))
        arr.flags.writeable = False
        self._cache[key] = arr
        self._cache_bytes += arr.nbytes
        while self._cache_bytes > self._cache_cap and len(self._cache) > 1:
            _, old = self._cache.popitem(last=False)
            self._cache_bytes -= old.nbytes
        return arr

    def _stored(self, key, what):
        """(dense stored elements, encoding id, min, max) of a tile; a predicted one is rebuilt from
        its parent tile and its flags tile (docs/dataset-format.md "Predicted tiles")."""
        hit = self._elements.get(key)
        if hit is not None:
            self._elements.move_to_end(key)
            return hit
        t, region, qi, lod = key
        frame, enc, shuffled, tmin, tmax, raw, digest, predicted = self._source.frame(
            key, self.times[t], self._names[qi])
        elements = fmt.decompress(frame, enc, shuffled, raw, what, digest)
        if predicted:
            parent, penc, _, _ = self._stored((t, region, qi, lod - 1), what + " (its parent)")
            flags, _, _, _ = self._stored((t, region, self._flags_index, lod), what + " (its flags)")
            if penc != enc:
                raise DatasetError(f"{what}: its parent tile has another encoding")
            comps = int(self.manifest["quantities"][qi]["components"])
            elements = fmt.unpredict(elements, flags, parent, lod, self.halo, comps, enc, what)
        out = (elements, enc, tmin, tmax)
        self._elements[key] = out
        while len(self._elements) > 4 * (self.max_lod + 1):
            self._elements.popitem(last=False)
        return out

    def sample(self, points, quantity, lod=None, time=None, interpolation="linear"):
        """Values of `quantity` at an (n, 3) array of points: float64 (n,) for a scalar, (n, c) for a
        vector; NaN outside the study area and in empty regions. `lod=None` samples each region's
        finest LoD. `interpolation`: 'nearest' (the voxel the builder binned the point into),
        'linear' (trilinear with the halo, as a GPU LINEAR sampler) or 'flag-aware' (trilinear
        leaving out inferred voxels, weights renormalised). The rules are the accuracy tool's."""
        if interpolation not in INTERPOLATIONS:
            raise DatasetError(f"interpolation must be one of {', '.join(INTERPOLATIONS)}, got {interpolation!r}")
        q = self._quantity(quantity)
        if q.kind == "flags":
            raise DatasetError("sample() takes a value quantity, not _flags")
        p = np.asarray(points, dtype=np.float64)
        if p.ndim != 2 or p.shape[1] != 3:
            raise DatasetError(f"points must be an (n, 3) array, got shape {p.shape}")
        lod = self.max_lod if lod is None else int(lod)
        if not 0 <= lod <= self.max_lod:
            raise DatasetError(f"{self._source.what}: lod {lod} is not in 0..{self.max_lod}")
        self._time_index(time)
        c = q.components
        out = np.full((len(p), c), np.nan)
        inside = self.grid.contains(p)
        regions = np.full(len(p), -1, dtype=np.int64)
        regions[inside] = self.grid.region_of(p[inside])
        for r in np.unique(regions[regions >= 0]):
            if int(r) not in self.regions:
                continue
            sel = np.nonzero(regions == r)[0]
            values = self.tile(int(r), quantity, lod, time).reshape(-1, c)
            flags = None
            if interpolation == "flag-aware" and "_flags" in self._all:
                flags = self.tile(int(r), "_flags", lod, time).reshape(-1)
            out[sel] = self._sample_region(int(r), lod, p[sel], values, flags, interpolation)
        return out[:, 0] if c == 1 else out

    def _sample_region(self, region, lod, p, values, flags, interpolation):
        h = self.halo
        n = (1 << lod) + 2 * h
        lo_box, hi_box = self.grid.region_box(np.int64(region))
        nearest = self.grid.voxel_of(region, lod, p) + h
        if interpolation == "nearest":
            return values[(nearest[:, 2] * n + nearest[:, 1]) * n + nearest[:, 0]].astype(np.float64)
        length = hi_box - lo_box
        flat = ~(length > 0)
        with np.errstate(invalid="ignore", divide="ignore"):
            u = np.clip((p - lo_box) / np.where(flat, 1.0, length), 0.0, 1.0)
        t = np.clip(h + u * float(1 << lod) - 0.5, 0.0, float(n - 1))
        f = np.floor(t)
        lo = f.astype(np.int64)
        hi = np.minimum(lo + 1, n - 1)
        frac = t - f
        # An axis of zero length (2D case): the nearest voxel, weight 0 on `hi`.
        lo = np.where(flat, nearest, lo)
        hi = np.where(flat, nearest, hi)
        frac = np.where(flat, 0.0, frac)
        offsets, weights = [], []
        for corner in range(8):
            idx = [hi[:, d] if (corner >> d) & 1 else lo[:, d] for d in range(3)]
            w = np.ones(len(p))
            for d in range(3):
                w = w * (frac[:, d] if (corner >> d) & 1 else 1.0 - frac[:, d])
            offsets.append((idx[2] * n + idx[1]) * n + idx[0])
            weights.append(w)
        offsets, weights = np.stack(offsets, 1), np.stack(weights, 1)
        if flags is not None:
            measured = (flags[offsets] & INFERRED_BIT) == 0
            total = np.where(measured, weights, 0.0).sum(axis=1)
            use = total > 0  # no measured texel with weight: plain trilinear
            weights = np.where(use[:, None], np.where(measured, weights, 0.0) / np.where(use, total, 1.0)[:, None],
                               weights)
        vals = values[offsets].astype(np.float64)  # (n, 8, c)
        # Zero-weight corners add nothing, even where their value is odd.
        contrib = np.where((weights != 0)[:, :, None], weights[:, :, None] * vals, 0.0)
        return contrib.sum(axis=1)

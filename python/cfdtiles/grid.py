"""The region grid (docs/dataset-format.md "Region grid and LoDs"), vectorised over points.

An exact port of shared/src/grid.cpp: the same boundaries (edge()), the same coordinate
tolerance and the same rule (the last slab i with x >= edge(i) - tol; ties go up), so a point
lands in the region and voxel the builder binned it into, at any offset."""
import numpy as np

COORDINATE_ULPS = 32.0
_EPS = np.finfo(np.float64).eps


def coordinate_tolerance(lo, hi):
    return COORDINATE_ULPS * _EPS * np.maximum(np.abs(lo), np.abs(hi))


def edge(lo, hi, n, i):
    """Boundary i (0..n) of n slabs of [lo, hi]; exactly lo and hi at the ends."""
    i = np.asarray(i, dtype=np.int64)
    e = lo + (hi - lo) * i.astype(np.float64) / np.float64(n)
    return np.where(i <= 0, lo, np.where(i >= n, hi, e))


def locate(x, lo, hi, n, tol):
    """Slab of each x among n slabs of [lo, hi] (arrays broadcast), clamped to [0, n); NaN: 0."""
    x, lo, hi, tol = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in (x, lo, hi, tol)))
    n = np.broadcast_to(np.asarray(n, dtype=np.int64), x.shape)
    length = hi - lo
    live = (n > 1) & (length > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = (x - lo + tol) / np.where(live, length, 1.0) * n.astype(np.float64)
        first = np.where(t >= n, n - 1, np.floor(np.where(t >= 0, t, 0.0)))
    i = np.where(live & (t >= 0), first, 0).astype(np.int64)
    i = np.clip(i, 0, np.maximum(n - 1, 0))
    # The division may be off by one ulp at a boundary: settle against the exact edges.
    while True:
        up = live & (i < n - 1) & (x >= edge(lo, hi, n, i + 1) - tol)
        if not up.any():
            break
        i = i + up
    while True:
        down = live & (i > 0) & (x < edge(lo, hi, n, i) - tol)
        if not down.any():
            break
        i = i - down
    return i


class Grid:
    """The study area cut into regions: `bounds_min`, `bounds_max`, `dims` (nx, ny, nz), `region_size`."""

    def __init__(self, bounds_min, bounds_max, dims, region_size, requested_size):
        self.bounds_min = np.asarray(bounds_min, dtype=np.float64)
        self.bounds_max = np.asarray(bounds_max, dtype=np.float64)
        self.dims = np.asarray(dims, dtype=np.int64)
        self.region_size = np.asarray(region_size, dtype=np.float64)
        self.requested_size = float(requested_size)
        self.tolerance = coordinate_tolerance(self.bounds_min, self.bounds_max)

    def __repr__(self):
        return (f"Grid(dims={self.dims.tolist()}, region_size={self.region_size.tolist()}, "
                f"bounds=({self.bounds_min.tolist()}, {self.bounds_max.tolist()}))")

    @property
    def count(self):
        return int(np.prod(self.dims))

    def region_index(self, region):
        """(ix, iy, iz) of region ids (any shape; last axis of the result is xyz)."""
        r = np.asarray(region, dtype=np.int64)
        nx, ny = self.dims[0], self.dims[1]
        return np.stack([r % nx, (r // nx) % ny, r // (nx * ny)], axis=-1)

    def region_of(self, points):
        """Region id of each point of an (n, 3) array, clamped into the grid."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        i = locate(p, self.bounds_min, self.bounds_max, self.dims, self.tolerance)
        return i[:, 0] + i[:, 1] * self.dims[0] + i[:, 2] * self.dims[0] * self.dims[1]

    def region_box(self, region):
        """(min, max) corners of the regions, each of shape (..., 3)."""
        idx = self.region_index(region)
        lo = edge(self.bounds_min, self.bounds_max, self.dims, idx)
        hi = edge(self.bounds_min, self.bounds_max, self.dims, idx + 1)
        return lo, hi

    def voxel_of(self, region, lod, points):
        """Region-local voxel (ix, iy, iz) at `lod` of points inside the given regions."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        lo, hi = self.region_box(np.broadcast_to(np.asarray(region), (len(p),)))
        return locate(p, lo, hi, np.int64(1) << int(lod), self.tolerance)

    def contains(self, points):
        """Whether each point lies in the bounds (the accuracy tool's rule: no tolerance; NaN: False)."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        return np.all((p >= self.bounds_min) & (p <= self.bounds_max), axis=1)

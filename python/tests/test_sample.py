"""Dataset.sample() equals the C++ accuracy tool's samplers (`cfdtiles-preprocess sample`) at the
same points: random ones, points on region and voxel boundaries (the ties the builder breaks
upwards), the bounds themselves and points outside, at a UTM-sized offset, for every
interpolation, several LoDs and times, from a directory and from a server."""
import numpy as np
import pytest

import cfdtiles
from conftest import run, tool


def cpp_sample(directory, quantity, points, lod, time, interpolation):
    args = [tool("cfdtiles-preprocess"), "sample", directory, "--quantity", quantity,
            "--interpolation", interpolation]
    if lod is not None:
        args += ["--lod", str(lod)]
    if time is not None:
        args += ["--time", time]
    text = "\n".join(" ".join(repr(float(c)) for c in p) for p in points) + "\n"
    out = run(*args, input=text)
    return np.array([[float(v) for v in line.split()] for line in out.splitlines()])


def probe_points(ds, n=400, seed=3):
    rng = np.random.default_rng(seed)
    lo, hi = ds.grid.bounds_min, ds.grid.bounds_max
    pts = [rng.uniform(lo, hi, (n, 3))]
    # Region boundaries and the voxel faces of LoD 1 and the finest LoD on them, on each axis.
    k = rng.integers(0, 1 << ds.max_lod, (n, 3))
    region = rng.integers(0, ds.grid.dims, (n, 3))
    corner_lo = lo + region * ds.grid.region_size
    for lod in (1, ds.max_lod):
        face = corner_lo + (k % (1 << lod)) * ds.grid.region_size / (1 << lod)
        mixed = np.where(rng.random((n, 3)) < 0.5, face, rng.uniform(lo, hi, (n, 3)))
        pts.append(np.clip(mixed, lo, hi))
    # Just below a region boundary, within the coordinate tolerance: the builder counts such a
    # point as on the boundary and puts it in the upper region (ties go up).
    from cfdtiles.grid import edge
    i = rng.integers(1, np.maximum(ds.grid.dims, 2), (n, 3))
    tol = 32 * np.finfo(float).eps * np.maximum(np.abs(lo), np.abs(hi))  # docs/dataset-format.md
    near = edge(lo, hi, ds.grid.dims, i) - 0.5 * tol
    pts.append(np.clip(np.where(rng.random((n, 3)) < 0.5, near, rng.uniform(lo, hi, (n, 3))), lo, hi))
    pts.append(np.array([lo, hi, (lo + hi) / 2, lo - 1, hi + 1]))
    return np.concatenate(pts)


CASES = [("f32", "p", None, "2"), ("f32", "U", 1, None), ("utm", "p", None, None), ("utm", "U", 2, None),
         ("q8", "p", 3, None), ("q16", "U", 0, None)]


@pytest.mark.parametrize("interpolation", ["nearest", "linear", "flag-aware"])
@pytest.mark.parametrize("name,quantity,lod,time", CASES)
def test_sample_equals_the_cpp_samplers(name, quantity, lod, time, interpolation, datasets, server):
    directory = datasets[name]
    for ds in (cfdtiles.open(directory), cfdtiles.open(f"{server}/api/datasets/{name}")):
        pts = probe_points(ds)
        got = ds.sample(pts, quantity, lod=lod, time=time, interpolation=interpolation)
        want = cpp_sample(directory, quantity, pts, lod, time, interpolation)
        got = got.reshape(len(pts), -1)
        assert got.shape == want.shape
        assert np.array_equal(np.isnan(got), np.isnan(want)), "NaN where the C++ sampler has none, or back"
        ok = ~np.isnan(want)
        assert ok.all(axis=1).sum() > 0.8 * len(pts)  # most points are inside and have values
        scale = np.abs(want[ok]).max()
        np.testing.assert_allclose(got[ok], want[ok], rtol=1e-6, atol=1e-9 * scale)


def test_nearest_at_the_finest_lod_is_the_voxel_the_point_is_binned_into(datasets):
    ds = cfdtiles.open(datasets["utm"])
    rid = list(ds.regions)[len(ds.regions) // 2]
    lo, hi = ds.grid.region_box(rid)
    n = 1 << ds.max_lod
    # Voxel centres of one region: each must give exactly that voxel of the tile (halo 1).
    idx = np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), -1).reshape(-1, 3)
    centres = lo + (idx + 0.5) * (hi - lo) / n
    got = ds.sample(centres, "p", interpolation="nearest")
    tile = ds.tile(rid, "p", ds.max_lod)
    h = ds.halo
    want = tile[idx[:, 2] + h, idx[:, 1] + h, idx[:, 0] + h].astype(np.float64)
    assert np.array_equal(got, want)


def test_a_nan_point_gives_nan_and_the_cli_refuses_it(datasets):
    ds = cfdtiles.open(datasets["f32"])
    mid = (ds.grid.bounds_min + ds.grid.bounds_max) / 2
    got = ds.sample([[np.nan, mid[1], mid[2]], mid], "p")
    assert np.isnan(got[0]) and np.isfinite(got[1])
    import subprocess
    r = subprocess.run([tool("cfdtiles-preprocess"), "sample", datasets["f32"], "--quantity", "p"],
                       input="nan 1 2\n", capture_output=True, text=True)
    assert r.returncode == 2 and "not a finite number" in r.stderr

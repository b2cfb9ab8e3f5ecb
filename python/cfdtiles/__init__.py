"""Read cfdtiles datasets from Python: tiles as numpy arrays and values at points.

    import cfdtiles
    ds = cfdtiles.open("http://localhost:8080/api/datasets/wind")   # or a static URL, or a directory
    ds.quantities, ds.times, ds.regions, ds.grid
    p = ds.tile(region=12, quantity="p", lod=3)                     # (z, y, x) float32, halo included
    v = ds.sample([[10.0, 20.0, 5.0]], "U", interpolation="linear")  # (n, 3) float64

The sampling rules are those of `cfdtiles-preprocess sample` / `accuracy` (the builder's own
binning of a point into its region and voxel, then nearest, trilinear with the halo, or
flag-aware trilinear); the tiles are byte for byte what the server's `?format=raw` sends.
"""
from .dataset import Dataset, Grid, Quantity, Region, open
from .errors import DatasetError

__all__ = ["open", "Dataset", "Grid", "Quantity", "Region", "DatasetError"]

"""Dataset.tile() from a directory, a server and a static host equals the server's ?format=raw
byte for byte, for every tile of datasets of every encoding, and the metadata matches."""
import json
import urllib.request

import numpy as np
import pytest

import cfdtiles
from cfdtiles.xxh64 import _xxh64_py, xxh64


def raw_tile(server, name, region, quantity, lod, time):
    url = f"{server}/api/datasets/{name}/tiles/{region}/{quantity}/{lod}?format=raw&time={time}"
    with urllib.request.urlopen(url) as r:
        return r.read(), r.headers["X-Tile-Shape"]


def all_keys(ds):
    for t in ds.times:
        for r in ds.regions:
            for q in list(ds.quantities) + ["_flags"]:
                for lod in range(ds.max_lod + 1):
                    yield t, r, q, lod


@pytest.mark.parametrize("name", ["f32", "q16", "q8", "f16", "utm"])
def test_every_tile_equals_format_raw_from_directory_server_and_static_host(name, datasets, server, static_host):
    sources = {
        "directory": cfdtiles.open(datasets[name]),
        "server": cfdtiles.open(f"{server}/api/datasets/{name}"),
        "static": cfdtiles.open(f"{static_host}/{name}"),
    }
    checked = 0
    for t, r, q, lod in all_keys(sources["directory"]):
        want, shape = raw_tile(server, name, r, q, lod, t)
        for kind, ds in sources.items():
            a = ds.tile(r, q, lod, time=t)
            assert a.tobytes() == want, f"{kind}: tile {t}/{r}/{q}/{lod} differs from ?format=raw"
            z, y, x, c = (int(v) for v in shape.split(","))
            assert a.shape == ((z, y, x) if c == 1 else (z, y, x, c))
        checked += 1
    assert checked >= 24 * 3 * 3


def test_metadata_follows_the_manifest(datasets):
    ds = cfdtiles.open(datasets["f32"])
    m = json.load(open(f"{datasets['f32']}/manifest.json"))
    assert ds.times == m["times"] == ["1", "2"]
    assert list(ds.quantities) == [q["name"] for q in m["quantities"] if q["kind"] != "flags"]
    assert ds.quantities["U"].components == 3 and ds.quantities["p"].kind == "scalar"
    assert list(ds.regions) == [r["id"] for r in m["regions"]]
    assert ds.grid.dims.tolist() == m["grid"]["dims"]
    for r in m["regions"]:
        lo, hi = ds.grid.region_box(r["id"])
        assert lo.tolist() == r["bounds"]["min"] and hi.tolist() == r["bounds"]["max"]
    # Each time is its own tile: the second time's p differs from the first's.
    rid = next(iter(ds.regions))
    assert not np.array_equal(ds.tile(rid, "p", 2, time="1"), ds.tile(rid, "p", 2, time="2"))
    assert np.array_equal(ds.tile(rid, "p", 2), ds.tile(rid, "p", 2, time="1"))


def test_bad_requests_name_what_is_wrong(datasets, server):
    for ds in (cfdtiles.open(datasets["q8"]), cfdtiles.open(f"{server}/api/datasets/q8")):
        rid = next(iter(ds.regions))
        with pytest.raises(cfdtiles.DatasetError, match="no time '7'"):
            ds.tile(rid, "p", 0, time="7")
        with pytest.raises(cfdtiles.DatasetError, match="no quantity 'T'"):
            ds.tile(rid, "T", 0)
        with pytest.raises(cfdtiles.DatasetError, match="lod 9 is not in 0..3"):
            ds.tile(rid, "p", 9)
        with pytest.raises(cfdtiles.DatasetError, match="region 99999 has no tiles"):
            ds.tile(99999, "p", 0)
        with pytest.raises(cfdtiles.DatasetError, match="interpolation"):
            ds.sample([[0, 0, 0]], "p", interpolation="cubic")
        with pytest.raises(cfdtiles.DatasetError, match=r"\(n, 3\)"):
            ds.sample([0, 0, 0], "p")
    with pytest.raises(cfdtiles.DatasetError, match="HTTP 404"):
        cfdtiles.open(f"{server}/api/datasets/nosuch")
    with pytest.raises(cfdtiles.DatasetError, match="manifest.json: no such file"):
        cfdtiles.open("/nonexistent/dataset")


def test_xxh64_matches_the_reference_vectors_and_the_index():
    assert _xxh64_py(b"") == 0xEF46DB3751D8E999
    assert _xxh64_py(b"a") == 0xD24EC4F1A98C6E5B
    assert _xxh64_py(b"abc") == 0x44BC2CF5AD770999
    data = bytes(range(256)) * 5
    for n in (0, 1, 3, 4, 7, 8, 31, 32, 33, 63, 64, 100, 1280):
        assert xxh64(data[:n]) == _xxh64_py(data[:n])

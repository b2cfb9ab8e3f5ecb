"""Damaged datasets are refused with a DatasetError naming the file and the check, never a
wrong array or another exception."""
import os
import shutil

import pytest

import cfdtiles


@pytest.fixture()
def copy(datasets, tmp_path):
    def make(name="f32"):
        d = tmp_path / name
        shutil.copytree(datasets[name], d)
        return d
    return make


def flip(path, offset):
    with open(path, "r+b") as f:
        f.seek(offset)
        b = f.read(1)
        f.seek(offset)
        f.write(bytes([b[0] ^ 0x40]))


def test_truncated_pack_is_refused(copy):
    d = copy()
    size = os.path.getsize(d / "tiles.pack")
    os.truncate(d / "tiles.pack", size - 10)
    with pytest.raises(cfdtiles.DatasetError, match=r"tiles.pack: header says \d+ bytes, the file has"):
        cfdtiles.open(d)


def test_damaged_index_entry_fails_its_checksum(copy):
    d = copy()
    flip(d / "tiles.idx", 64 + 64 * 3 + 20)
    with pytest.raises(cfdtiles.DatasetError, match="tiles.idx: the entries do not match their checksum"):
        cfdtiles.open(d)


def test_wrong_magic_is_named(copy):
    d = copy()
    flip(d / "tiles.pack", 0)
    with pytest.raises(cfdtiles.DatasetError, match="not a cfdtiles pack"):
        cfdtiles.open(d)


def test_a_damaged_frame_fails_for_that_tile_only(copy):
    d = copy()
    ds = cfdtiles.open(d)
    rid = next(iter(ds.regions))
    e = ds._source.entry((0, rid, ds.quantities["p"].index, 3))
    flip(d / "tiles.pack", e.offset + e.stored // 2)
    ds = cfdtiles.open(d)
    with pytest.raises(cfdtiles.DatasetError, match=r"tile \(time 1, region \d+, p, lod 3\).*checksum"):
        ds.tile(rid, "p", 3)
    assert ds.tile(rid, "p", 2).shape == (6, 6, 6)  # its neighbours still read

"""Where a dataset's bytes come from: a local directory (tiles.pack and tiles.idx read
directly), a cfdtiles server (`/api/datasets/NAME`), or any static HTTP host of the dataset
directory (Range requests on tiles.idx and tiles.pack, as the web client's static mode).

Each source gives the manifest (parsed JSON) and, for a tile key, the stored frame with what
decoding needs: (frame bytes, encoding id, shuffled, min, max, raw size or None, XXH64 or None,
predicted)."""
import json
import os
import urllib.error
import urllib.parse
import urllib.request

from . import format as fmt
from .errors import DatasetError
from .xxh64 import xxh64

TIMEOUT_S = 60


class _Dense:
    """The dense index (docs/dataset-format.md "Static hosting"): the position of a key."""

    def __init__(self, manifest):
        self.positions = {r["id"]: s for s, r in enumerate(manifest["regions"])}
        self.R = len(manifest["regions"])
        self.Q = len(manifest["quantities"])
        self.L1 = int(manifest["max_lod"]) + 1
        self.count = self.R * self.Q * self.L1 * len(manifest["times"])

    def position(self, time, region, quantity, lod):
        return ((time * self.R + self.positions[region]) * self.Q + quantity) * self.L1 + lod


def _check_entry(entry, key, what):
    if entry.key() != key:
        raise DatasetError(f"{what}: the entry at the position of {key} holds {entry.key()} (the index is not dense)")


class DirectorySource:
    def __init__(self, path):
        self.path = os.fspath(path)
        self.what = self.path
        mpath = os.path.join(self.path, "manifest.json")
        try:
            with open(mpath, "rb") as f:
                self.manifest = json.load(f)
        except FileNotFoundError:
            raise DatasetError(f"{mpath}: no such file (not a cfdtiles dataset directory)") from None
        except (OSError, ValueError) as err:
            raise DatasetError(f"{mpath}: {err}") from None
        self._dense = _Dense(self.manifest)
        pack_path = os.path.join(self.path, self.manifest["pack"]["file"])
        idx_path = os.path.join(self.path, self.manifest["index"]["file"])
        try:
            self._pack = open(pack_path, "rb")
            with open(idx_path, "rb") as f:
                index = f.read()
        except OSError as err:
            raise DatasetError(f"{err.filename}: {err.strerror}") from None
        pack_size = os.fstat(self._pack.fileno()).st_size
        tiles, size = fmt.parse_pack_header(os.pread(self._pack.fileno(), fmt.HEADER_BYTES, 0), pack_path)
        if size != pack_size:
            raise DatasetError(f"{pack_path}: header says {size} bytes, the file has {pack_size}")
        count, idx_pack_size, entries_hash = fmt.parse_index_header(index, idx_path)
        if len(index) != fmt.HEADER_BYTES + fmt.ENTRY_BYTES * count:
            raise DatasetError(f"{idx_path}: {len(index)} bytes for {count} entries")
        if idx_pack_size != pack_size or count != tiles:
            raise DatasetError(f"{idx_path}: does not belong to {pack_path} (pack size or tile count differ)")
        if count != self._dense.count:
            raise DatasetError(f"{idx_path}: {count} entries, the manifest asks for {self._dense.count}")
        if xxh64(memoryview(index)[fmt.HEADER_BYTES:]) != entries_hash:
            raise DatasetError(f"{idx_path}: the entries do not match their checksum (XXH64)")
        self._index = index
        self._pack_size = pack_size
        self._idx_path = idx_path
        self.what = pack_path

    def entry(self, key):
        k = self._dense.position(*key)
        e = fmt.parse_entry(self._index, fmt.HEADER_BYTES + fmt.ENTRY_BYTES * k, self._idx_path, self._pack_size)
        _check_entry(e, key, self._idx_path)
        return e

    def frame(self, key, time_name, quantity_name):
        e = self.entry(key)
        data = os.pread(self._pack.fileno(), e.stored, e.offset)
        if len(data) != e.stored:
            raise DatasetError(f"{self.what}: short read of the frame at offset {e.offset}")
        return data, e.encoding, bool(e.flags & fmt.SHUFFLED), e.min, e.max, e.raw, e.hash, bool(e.flags & fmt.PREDICTED)

    def close(self):
        self._pack.close()


def _get(url, headers=None):
    req = urllib.request.Request(url, headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=TIMEOUT_S) as r:
            return r.status, dict(r.headers.items()), r.read()
    except urllib.error.HTTPError as err:
        body = err.read()
        detail = body.decode("utf-8", "replace")
        try:
            detail = json.loads(body).get("detail", detail)
        except ValueError:
            pass
        raise DatasetError(f"{url}: HTTP {err.code}: {detail}") from None
    except (urllib.error.URLError, OSError) as err:
        raise DatasetError(f"{url}: {getattr(err, 'reason', err)}") from None


def _json(url):
    _, _, body = _get(url)
    try:
        return json.loads(body)
    except ValueError as err:
        raise DatasetError(f"{url}: not JSON ({err})") from None


class ServerSource:
    """A cfdtiles-serve dataset URL, http://HOST/api/datasets/NAME."""

    def __init__(self, url):
        self.url = url.rstrip("/")
        self.what = self.url
        self.manifest = _json(self.url)

    def frame(self, key, time_name, quantity_name):
        time, region, quantity, lod = key
        q = urllib.parse.quote(quantity_name, safe="")
        url = f"{self.url}/tiles/{region}/{q}/{lod}?time={urllib.parse.quote(time_name, safe='')}"
        _, h, body = _get(url)
        h = {k.lower(): v for k, v in h.items()}
        try:
            encoding = fmt.ENCODING_IDS[h["x-tile-encoding"]]
            shuffled = h["x-tile-shuffle"] == "1"
            predicted = h.get("x-tile-predicted", "0") == "1"
            tmin, tmax = float(h["x-tile-min"]), float(h["x-tile-max"])
            shape = [int(x) for x in h["x-tile-shape"].split(",")]
            etag = int(h["etag"].strip('"'), 16)
        except (KeyError, ValueError) as err:
            raise DatasetError(f"{url}: missing or bad tile header ({err})") from None
        # A predicted tile's stream has no size the headers give: its flags check it.
        raw = None if predicted else shape[0] * shape[1] * shape[2] * shape[3] * fmt.itemsize(encoding)
        return body, encoding, shuffled, tmin, tmax, raw, etag, predicted


class StaticSource:
    """A dataset directory on any HTTP server that answers Range requests."""

    def __init__(self, url):
        self.url = url.rstrip("/")
        self.manifest = _json(self.url + "/manifest.json")
        self._dense = _Dense(self.manifest)
        self._idx_url = f"{self.url}/{self.manifest['index']['file']}"
        self._pack_url = f"{self.url}/{self.manifest['pack']['file']}"
        self.what = self._pack_url
        count, self._pack_size, _ = fmt.parse_index_header(self._range(self._idx_url, 0, fmt.HEADER_BYTES),
                                                           self._idx_url)
        if count != self._dense.count:
            raise DatasetError(f"{self._idx_url}: {count} entries, the manifest asks for {self._dense.count}")
        self._entries = {}

    def _range(self, url, start, length):
        status, _, body = _get(url, {"Range": f"bytes={start}-{start + length - 1}"})
        if status != 206:
            raise DatasetError(f"{url}: the server answered {status} to a Range request (it must support Range)")
        if len(body) != length:
            raise DatasetError(f"{url}: {len(body)} bytes for a Range of {length}")
        return body

    def entry(self, key):
        e = self._entries.get(key)
        if e is None:
            k = self._dense.position(*key)
            data = self._range(self._idx_url, fmt.HEADER_BYTES + fmt.ENTRY_BYTES * k, fmt.ENTRY_BYTES)
            e = fmt.parse_entry(data, 0, self._idx_url, self._pack_size)
            _check_entry(e, key, self._idx_url)
            self._entries[key] = e
        return e

    def frame(self, key, time_name, quantity_name):
        e = self.entry(key)
        data = self._range(self._pack_url, e.offset, e.stored)
        return data, e.encoding, bool(e.flags & fmt.SHUFFLED), e.min, e.max, e.raw, e.hash, bool(e.flags & fmt.PREDICTED)


def open_source(url_or_dir):
    s = os.fspath(url_or_dir)
    if s.startswith(("http://", "https://")):
        path = urllib.parse.urlparse(s).path
        if "/api/datasets/" in path:
            return ServerSource(s)
        return StaticSource(s)
    return DirectorySource(s)

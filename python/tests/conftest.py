"""Fixtures: datasets built in the test by the real tools (cfdtiles-synth, cfdtiles-preprocess),
a real cfdtiles-serve on loopback, and nginx serving the directories as a static host.

Binaries come from $CFDTILES_BIN_DIR (default: the repository's build/bin)."""
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
BIN = os.path.abspath(os.environ.get("CFDTILES_BIN_DIR", os.path.join(HERE, "../../build/bin")))
NGINX = os.environ.get("CFDTILES_NGINX", "/usr/sbin/nginx")


def tool(name):
    path = os.path.join(BIN, name)
    if not os.access(path, os.X_OK):
        pytest.fail(f"{path} is missing: build the project first (scripts/setup.sh), or set CFDTILES_BIN_DIR")
    return path


def run(*args, input=None):
    r = subprocess.run(args, input=input, capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError(f"{' '.join(args)} exited {r.returncode}: {r.stderr}")
    return r.stdout


def make_dataset(root, name, synth, build):
    case = os.path.join(root, name + "-case")
    out = os.path.join(root, name)
    run(tool("cfdtiles-synth"), case, "-q", *synth)
    run(tool("cfdtiles-preprocess"), "build", case, out, "--quiet", *build)
    return out


# name -> (cfdtiles-synth arguments, build arguments): every encoding, times, a UTM-sized offset
# with a refined box (sparse regions, inferred voxels), and a flat (2D) case.
DATASETS = {
    "f32": (["--cells", "20,16,10", "--times", "2"], ["--region-size", "50", "--max-lod", "3", "--times", "all"]),
    "q16": (["--cells", "20,16,10"], ["--region-size", "50", "--max-lod", "3", "--encoding", "q16", "--shuffle"]),
    "q8": (["--cells", "20,16,10", "--buildings", "3"], ["--region-size", "60", "--max-lod", "3", "--encoding", "q8"]),
    "f16": (["--cells", "20,16,10"], ["--region-size", "50", "--max-lod", "2", "--encoding", "f16", "--shuffle"]),
    "utm": (["--cells", "24,20,8", "--offset", "5e5,5.7e6,10", "--refine-box", "40,40,0,120,100,40"],
            ["--region-size", "40", "--max-lod", "4"]),
}


@pytest.fixture(scope="session")
def datasets():
    root = tempfile.mkdtemp(prefix="cfdtiles-py-")
    os.chmod(root, 0o755)  # nginx's workers run as another user
    out = {name: make_dataset(root, name, s, b) for name, (s, b) in DATASETS.items()}
    yield out
    shutil.rmtree(root, ignore_errors=True)


@pytest.fixture(scope="session")
def server(datasets):
    args = [tool("cfdtiles-serve"), "--bind", "127.0.0.1", "--port", "0", "--threads", "2"]
    for name, d in datasets.items():
        args += ["--data", f"{name}={d}"]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    url = None
    deadline = time.time() + 20
    while time.time() < deadline:
        line = proc.stdout.readline()
        m = re.search(r"listening on (http://[^\s/]+/)", line or "")
        if m:
            url = m.group(1)
            break
        if proc.poll() is not None:
            break
    if url is None:
        proc.kill()
        raise AssertionError(f"cfdtiles-serve did not start: {proc.stderr.read()}")
    yield url.rstrip("/")
    proc.terminate()
    proc.wait(10)


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def static_host(datasets):
    """nginx serving the dataset directories (Range requests, as any static host)."""
    if not os.access(NGINX, os.X_OK):
        pytest.skip(f"no nginx at {NGINX} (apt-get install nginx-light)")
    prefix = tempfile.mkdtemp(prefix="cfdtiles-py-nginx-")
    root = os.path.dirname(next(iter(datasets.values())))
    port = _free_port()
    conf = os.path.join(prefix, "nginx.conf")
    with open(conf, "w") as f:
        f.write(f"""daemon off; worker_processes 1; pid {prefix}/nginx.pid; error_log {prefix}/error.log;
events {{ worker_connections 64; }}
http {{ access_log off; client_body_temp_path {prefix}/body; proxy_temp_path {prefix}/proxy;
  fastcgi_temp_path {prefix}/fcgi; uwsgi_temp_path {prefix}/uwsgi; scgi_temp_path {prefix}/scgi;
  server {{ listen 127.0.0.1:{port}; root {root}; }} }}
""")
    proc = subprocess.Popen([NGINX, "-p", prefix, "-c", conf], stderr=subprocess.PIPE)
    deadline = time.time() + 10
    while time.time() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), 0.2).close()
            break
        except OSError:
            if proc.poll() is not None:
                raise AssertionError(f"nginx exited: {proc.stderr.read().decode()}")
            time.sleep(0.05)
    yield f"http://127.0.0.1:{port}"
    proc.terminate()
    proc.wait(10)
    shutil.rmtree(prefix, ignore_errors=True)

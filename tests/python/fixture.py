"""The tests' fixture: one run of tests/python/fixture.yaml by the cmpflow binary (a ten-
demonstration dataset and primitives.Reconstruct of its weights) in a temporary directory, made
once per test process, and readers of the cache entries that hold the nodes' stream outputs.

The binary is $CMPFLOW_BIN (CTest passes $<TARGET_FILE:cmpflow>), else the one
cmpflow.runs.find_binary finds.
"""

import os
import shutil
import struct
import subprocess
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
GRAPH = os.path.join(HERE, "fixture.yaml")
# What fixture.yaml makes: the counts of its splits, the phase samples, the kernels.
SPLITS = {"train": 6, "val": 2, "test": 2}
SAMPLES = 30
KERNELS = 15

try:
    import h5py  # noqa: F401
    HAVE_H5PY = True
except ImportError:
    HAVE_H5PY = False

# The message CTest's SKIP_REGULAR_EXPRESSION matches (tests/python/CMakeLists.txt).
NO_H5PY = "h5py is not installed (Debian: apt-get install python3-h5py): test skipped"


def requires_h5py(cls):
    return unittest.skipUnless(HAVE_H5PY, NO_H5PY)(cls)


def binary():
    path = os.environ.get("CMPFLOW_BIN")
    if path:
        return path
    from cmpflow import runs
    return runs.find_binary()


_made = {}


def run_dir():
    """The fixture's run directory (made on first use; removed at exit)."""
    if "run" not in _made:
        tmp = tempfile.mkdtemp(prefix="cmpflow-python-test-")
        import atexit
        atexit.register(shutil.rmtree, tmp, True)
        out, cache = os.path.join(tmp, "run"), os.path.join(tmp, "cache")
        cmd = [binary(), "run", GRAPH, "--threads", "2", "--quiet", "--out", out,
               "--cache", cache]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            raise RuntimeError("fixture run failed (exit %d): %s\n%s%s"
                               % (p.returncode, " ".join(cmd), p.stdout, p.stderr))
        _made.update(run=out, cache=cache, tmp=tmp)
    return _made["run"]


def dataset_path():
    return os.path.join(run_dir(), "cubes_5000", "python-fixture.h5")


def cache_dir():
    """The fixture run's cache directory."""
    run_dir()
    return _made["cache"]


def scratch(name):
    """A path in the fixture's temporary directory."""
    run_dir()
    return os.path.join(_made["tmp"], name)


# ---- the cache entries of the fixture's nodes (framework/src/cache.cpp: out_<i>.bin is, for a
# stream port, a uint64 packet count then each packet's archive; archive_eigen.hpp: a matrix is
# rows, cols as uint64 then column-major doubles; motion_types.cpp: each value starts with its
# layout version as int32). ----

def entry_dir(node):
    """The cache entry of ``node`` in the fixture's run, by the key its manifest records."""
    import yaml
    with open(os.path.join(run_dir(), "manifest.yaml")) as f:
        key = yaml.safe_load(f)["nodes"][node]["key"]
    return os.path.join(_made["cache"], key[:2], key)


class _Reader:
    def __init__(self, data, what):
        self.data, self.pos, self.what = data, 0, what

    def take(self, fmt):
        n = struct.calcsize(fmt)
        if self.pos + n > len(self.data):
            raise ValueError("%s: truncated at byte %d" % (self.what, self.pos))
        v = struct.unpack_from(fmt, self.data, self.pos)
        self.pos += n
        return v if len(v) > 1 else v[0]

    def version(self, expected, type_name):
        v = self.take("<i")
        if v != expected:
            raise ValueError("%s: %s layout version %d, this reader knows %d (update "
                             "tests/python/fixture.py with motion_types.cpp)"
                             % (self.what, type_name, v, expected))

    def matrix(self):
        rows, cols = self.take("<QQ")
        n = rows * cols
        a = np.frombuffer(self.data, dtype="<f8", count=n, offset=self.pos)
        self.pos += 8 * n
        return a.reshape((rows, cols), order="F")


def _packets(node, port_index):
    path = os.path.join(entry_dir(node), "out_%d.bin" % port_index)
    with open(path, "rb") as f:
        r = _Reader(f.read(), path)
    return r, r.take("<Q")


def cached_trajectories(node):
    """The Trajectory packets of ``node``'s output 0: (phase, positions, times) per tick."""
    r, n = _packets(node, 0)
    out = []
    for _ in range(n):
        r.version(2, "Trajectory")
        out.append((r.matrix()[:, 0], r.matrix(), r.matrix().reshape(-1)))
    return out


def cached_weights(node):
    """The Weights packets of ``node``'s output 0: dicts of w and the basis."""
    r, n = _packets(node, 0)
    out = []
    for _ in range(n):
        r.version(3, "Weights")
        w = r.matrix()[:, 0]
        kernels, width, dims, space, stiffness, damping, mjr = (
            r.take("<i"), r.take("<d"), r.take("<i"), r.take("<i"), r.take("<d"), r.take("<d"),
            r.take("<i"))
        out.append(dict(w=w, kernels=kernels, width=width, dims=dims,
                        space=("position", "force")[space], stiffness=stiffness,
                        damping=damping, min_jerk_reference=bool(mjr)))
    return out

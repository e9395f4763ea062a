"""Run directories of ``cmpflow run`` (docs/framework.md, "Run directory"), and running the CLI.

    r = cmpflow.run("graphs/examples/numbers.yaml", set={"count": 50}, threads=2)
    r.status, r.manifest["seed"], r.graph["nodes"]["range"]["params"]
    r.timings.records()                  # node, type, status, seconds, ticks
    r.tables["report/table_1.csv"].array()  # every CSV a node wrote, as a numpy structured array

A run directory holds ``manifest.yaml``, ``graph.yaml`` (the resolved graph), ``log.txt``,
``timings.csv`` and one folder of artifacts per node; every ``.csv`` in it is a table (eval's
report tables, training curves, per-demonstration CLL, ...). Tables are read without pandas: a
column whose fields are all integers is int64, all numbers (an empty field is NaN) float64, else
text.
"""

import builtins
import csv
import os
import shutil
import subprocess

import numpy as np

from .errors import BinaryNotFound, RunDirError, RunError

__all__ = ["open", "run", "find_binary", "Run", "Table", "read_table"]

_PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))
# python/cmpflow -> the source tree, whose build/ holds the binary (run.sh's default build dir).
_SOURCE_DIR = os.path.dirname(os.path.dirname(_PACKAGE_DIR))


def _yaml():
    try:
        import yaml
    except ImportError:
        raise RunDirError("reading a run directory needs PyYAML, which is not installed (Debian: "
                          "apt-get install python3-yaml)") from None
    return yaml


# ---- tables ----

def _parse_int(s):
    try:
        return int(s)
    except ValueError:
        return None


def _parse_float(s):
    try:
        return float(s)
    except ValueError:
        return None


class Table:
    """A CSV table: ``columns`` (names in order) and ``rows`` (tuples of int, float or str, one
    type per column, ``types``)."""

    def __init__(self, path, columns, rows, types):
        self.path = path
        self.columns = tuple(columns)
        self.rows = rows
        self.types = tuple(types)

    def __len__(self):
        return len(self.rows)

    def __repr__(self):
        return "Table(%r, %d rows, columns=%r)" % (self.path, len(self.rows), self.columns)

    def records(self):
        """The rows as dicts, column name -> value."""
        return [dict(zip(self.columns, r)) for r in self.rows]

    def column(self, name):
        """One column as a numpy array (int64, float64 or str)."""
        if name not in self.columns:
            raise KeyError("table %s has no column '%s'; it has: %s"
                           % (self.path, name, ", ".join(self.columns)))
        i = self.columns.index(name)
        return np.array([r[i] for r in self.rows], dtype=self._dtype(i))

    def _dtype(self, i):
        t = self.types[i]
        if t is int:
            return np.int64
        if t is float:
            return np.float64
        return "U%d" % max([1] + [len(r[i]) for r in self.rows])

    def array(self):
        """The table as a numpy structured array, one field per column."""
        if len(set(self.columns)) != len(self.columns):
            dup = sorted({c for c in self.columns if self.columns.count(c) > 1})
            raise RunDirError("table %s has duplicate columns (%s): use records() or rows"
                              % (self.path, ", ".join(dup)))
        dtype = [(c, self._dtype(i)) for i, c in enumerate(self.columns)]
        return np.array([tuple(r) for r in self.rows], dtype=dtype)


def read_table(path):
    """Reads one CSV table (the format of cmpflow's tables: a header row, then records; fields
    with commas or quotes quoted)."""
    path = os.fspath(path)
    try:
        with builtins.open(path, newline="", encoding="utf-8") as f:
            lines = list(csv.reader(f))
    except OSError as e:
        raise RunDirError("cannot read table %s: %s" % (path, e.strerror)) from None
    except (csv.Error, UnicodeDecodeError) as e:
        raise RunDirError("table %s is not a readable CSV file: %s" % (path, e)) from None
    if not lines:
        raise RunDirError("table %s is empty (not even a header row)" % path)
    columns, raw = lines[0], lines[1:]
    for n, r in enumerate(raw, start=2):
        if len(r) != len(columns):
            raise RunDirError("table %s:%d has %d fields, its header has %d"
                              % (path, n, len(r), len(columns)))
    types, cols = [], []
    for i in range(len(columns)):
        fields = [r[i] for r in raw]
        ints = [_parse_int(s) for s in fields]
        if fields and all(v is not None for v in ints):
            types.append(int)
            cols.append(ints)
            continue
        floats = [float("nan") if s == "" else _parse_float(s) for s in fields]
        if fields and all(v is not None for v in floats) and any(s != "" for s in fields):
            types.append(float)
            cols.append(floats)
            continue
        types.append(str)
        cols.append(fields)
    rows = [tuple(c[j] for c in cols) for j in range(len(raw))]
    return Table(path, columns, rows, types)


# ---- run directories ----

class _Tables(dict):
    """Every CSV of a run directory by its path in it, each read (and checked) when first asked
    for: one malformed file, e.g. written by an older build, does not keep the others from being
    read. Compares equal to a dict of the same keys once read."""

    def __init__(self, paths):
        super().__init__((key, None) for key in paths)
        self._paths = paths

    def __getitem__(self, key):
        value = super().__getitem__(key)
        if value is None:
            value = read_table(self._paths[key])
            super().__setitem__(key, value)
        return value

    def get(self, key, default=None):
        return self[key] if key in self else default

    def values(self):
        return [self[k] for k in self]

    def items(self):
        return [(k, self[k]) for k in self]

    def __eq__(self, other):
        return dict(self.items()) == other

    __hash__ = None


class Run:
    """An opened run directory. ``manifest`` and ``graph`` are the parsed YAML files; ``tables``
    maps each CSV's path relative to the directory (``"cll/merged.csv"``) to its Table;
    ``timings`` is timings.csv."""

    cache = None  # the run's cache directory, when known (cmpflow.run, runs.open(cache=))

    def __init__(self, path):
        self.path = os.path.abspath(os.fspath(path))
        if not os.path.isdir(self.path):
            raise RunDirError("run directory %s does not exist" % self.path)
        manifest = os.path.join(self.path, "manifest.yaml")
        if not os.path.isfile(manifest):
            raise RunDirError("%s is not a run directory (it has no manifest.yaml)" % self.path)
        self.manifest = self._load_yaml("manifest.yaml")
        if not isinstance(self.manifest, dict) or "nodes" not in self.manifest:
            raise RunDirError("%s is not a cmpflow run manifest (no 'nodes' map)" % manifest)
        self.graph = self._load_yaml("graph.yaml")
        self.timings = self._need_table("timings.csv")
        found = {}
        for root, dirs, files in os.walk(self.path):
            dirs.sort()
            for name in sorted(files):
                rel = os.path.relpath(os.path.join(root, name), self.path)
                if name.endswith(".csv") and rel != "timings.csv":
                    found[rel.replace(os.sep, "/")] = os.path.join(root, name)
        self.tables = _Tables(found)

    def _load_yaml(self, name):
        path = os.path.join(self.path, name)
        if not os.path.isfile(path):
            raise RunDirError("run directory %s has no %s (an interrupted or older run?)"
                              % (self.path, name))
        yaml = _yaml()
        try:
            with builtins.open(path, encoding="utf-8") as f:
                return yaml.safe_load(f)
        except yaml.YAMLError as e:
            raise RunDirError("%s is not valid YAML: %s" % (path, e)) from None

    def _need_table(self, name):
        path = os.path.join(self.path, name)
        if not os.path.isfile(path):
            raise RunDirError("run directory %s has no %s (an interrupted or older run?)"
                              % (self.path, name))
        return read_table(path)

    def __repr__(self):
        return "Run(%r, graph %r, status %r)" % (self.path, self.name, self.status)

    @property
    def name(self):
        return self.manifest.get("graph")

    @property
    def status(self):
        """``ok`` or what the manifest says went wrong (its ``status``)."""
        return self.manifest.get("status")

    @property
    def nodes(self):
        """The manifest's per-node map: type, seed, status, key, seconds."""
        return self.manifest["nodes"]

    @property
    def log(self):
        """log.txt's text."""
        with builtins.open(os.path.join(self.path, "log.txt"), encoding="utf-8", errors="replace") as f:
            return f.read()

    def table(self, name):
        """One table by its path relative to the run directory, with or without ``.csv``
        (``"cll/merged"``); a name that is not there lists those that are."""
        key = name if name.endswith(".csv") else name + ".csv"
        if key not in self.tables:
            raise KeyError("run directory %s has no table '%s'; it has: %s"
                           % (self.path, key, ", ".join(sorted(self.tables)) or "none"))
        return self.tables[key]

    def artifacts(self, node):
        """The files node ``node`` wrote into the run directory (paths, sorted)."""
        if node not in self.nodes:
            raise KeyError("run %s has no node '%s'; it has: %s"
                           % (self.path, node, ", ".join(self.nodes)))
        d = os.path.join(self.path, node)
        if not os.path.isdir(d):
            return []
        return sorted(os.path.join(root, f) for root, _, files in os.walk(d) for f in files)


    def cache_dirs(self):
        """Where this run's cache may be, in the order ``files`` looks: the cache the run was
        started with (``cmpflow.run`` records it), $CMPFLOW_CACHE_DIR, ``.cache`` two levels up
        (a default run directory is runs/<graph>/<time>/, its cache runs/.cache), and
        runs/.cache under the current directory."""
        dirs = [self.cache] if getattr(self, "cache", None) else []
        if os.environ.get("CMPFLOW_CACHE_DIR"):
            dirs.append(os.environ["CMPFLOW_CACHE_DIR"])
        dirs.append(os.path.join(os.path.dirname(os.path.dirname(self.path)), ".cache"))
        dirs.append(os.path.abspath(os.path.join("runs", ".cache")))
        return dirs

    def files(self, node, cache=None):
        """The files of node ``node``'s outputs and artifacts: those it wrote into the run
        directory, or, for a node the run restored from the cache (whose files are not copied
        into the run directory), the files its cache entry holds (``cache``: the cache directory,
        else ``cache_dirs()``)."""
        mine = self.artifacts(node)
        info = self.nodes[node]
        if info.get("status") != "restored":
            return mine
        key = info.get("key")
        dirs = [os.fspath(cache)] if cache is not None else self.cache_dirs()
        for d in dirs:
            entry = os.path.join(d, key[:2], key)
            if os.path.isfile(os.path.join(entry, "meta.yaml")):
                attached = sorted(os.path.join(root, f) for root, _, fs in os.walk(entry)
                                  for f in fs if os.path.dirname(os.path.join(root, f)) != entry)
                return mine + attached
        raise RunDirError("node '%s' of run %s was restored from the cache (key %s), whose entry is "
                          "in none of %s; pass cache= (the run's --cache)"
                          % (node, self.path, key, ", ".join(dirs)))

    def dataset(self, node, cache=None):
        """The dataset file a ``scene.BuildDataset`` node made (also when restored from the
        cache), opened with ``cmpflow.datasets.open``."""
        h5 = [f for f in self.files(node, cache) if f.endswith(".h5")]
        if len(h5) != 1:
            raise RunDirError("node '%s' of run %s has %d .h5 files (%s), expected one dataset"
                              % (node, self.path, len(h5), ", ".join(h5) or "none"))
        from . import datasets
        return datasets.open(h5[0])


def open(run_dir, cache=None):  # noqa: A001 - the module's reader
    """Opens a run directory: manifest, resolved graph, every table, timings. ``cache`` (the
    run's --cache) is where ``files`` and ``dataset`` find what a restored node made."""
    r = Run(run_dir)
    r.cache = os.fspath(cache) if cache is not None else None
    return r


# ---- running the CLI ----

def find_binary(binary=None):
    """The cmpflow binary: ``binary`` if given, else $CMPFLOW_BIN, else the build tree's
    (``build/bin/cmpflow`` of the source tree this package is in, or $CMPFLOW_BUILD_DIR's),
    else ``cmpflow`` on PATH. Raises BinaryNotFound listing what was tried."""
    tried = []
    candidates = []
    if binary is not None:
        candidates.append(("the binary argument", os.fspath(binary)))
    elif os.environ.get("CMPFLOW_BIN"):
        candidates.append(("$CMPFLOW_BIN", os.environ["CMPFLOW_BIN"]))
    else:
        build = os.environ.get("CMPFLOW_BUILD_DIR", "build")
        candidates.append(("the build tree",
                           os.path.join(_SOURCE_DIR, build, "bin", "cmpflow")))
        on_path = shutil.which("cmpflow")
        candidates.append(("PATH", on_path or "cmpflow"))
    for where, path in candidates:
        if path and os.path.isfile(path) and os.access(path, os.X_OK):
            return path
        tried.append("%s (%s)" % (path, where))
    raise BinaryNotFound("no cmpflow binary found; tried: %s. Build it (./run.sh build), or pass "
                         "binary= or set $CMPFLOW_BIN" % "; ".join(tried))


def _set_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_set_value(x) for x in v) + "]"
    return str(v)


def command(graph, set=None, threads=None, out=None, binary=None, seed=None,  # noqa: A002
            cache=None, no_cache=False, rerun=(), plugin_path=(), quiet=True):
    """The argument list ``run`` executes."""
    cmd = [find_binary(binary), "run", os.fspath(graph)]
    for k, v in (set or {}).items():
        cmd += ["--set", "%s=%s" % (k, _set_value(v))]
    if seed is not None:
        cmd += ["--seed", str(int(seed))]
    if threads is not None:
        cmd += ["--threads", str(int(threads))]
    if out is not None:
        cmd += ["--out", os.fspath(out)]
    if cache is not None:
        cmd += ["--cache", os.fspath(cache)]
    if no_cache:
        cmd.append("--no-cache")
    for r in rerun:
        cmd += ["--rerun", r]
    for p in plugin_path:
        cmd += ["--plugin-path", os.fspath(p)]
    if quiet:
        cmd.append("--quiet")
    return cmd


def run(graph, set=None, threads=None, out=None, binary=None, seed=None,  # noqa: A002
        cache=None, no_cache=False, rerun=(), plugin_path=(), quiet=True, cwd=None,
        timeout=None):
    """Runs ``cmpflow run GRAPH`` with ``--set k=v`` for each item of ``set`` (values: numbers,
    strings, booleans, lists), ``--threads``, ``--out``, ``--seed``, ``--cache``, ``--no-cache``,
    ``--rerun`` and ``--plugin-path`` when given, and returns the run directory, opened (``Run``).

    Without ``out`` the CLI picks ``runs/<graph name>/<UTC time>/`` under ``cwd`` (default: the
    current directory), as does its cache (``runs/.cache``). A non-zero exit raises RunError with
    the CLI's stderr (and ``run_dir``, the directory of a run that started, else None).
    """
    cmd = command(graph, set=set, threads=threads, out=out, binary=binary, seed=seed, cache=cache,
                  no_cache=no_cache, rerun=rerun, plugin_path=plugin_path, quiet=quiet)
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, timeout=timeout)
    except subprocess.TimeoutExpired as e:
        out = e.stdout or ""
        if isinstance(out, bytes):  # TimeoutExpired keeps bytes even with text=True
            out = out.decode("utf-8", "replace")
        raise RunError(cmd, None, out, "timed out after %s s (the process was killed)"
                       % timeout) from None
    run_dir = None
    for line in p.stdout.splitlines():
        if line.startswith("run directory: "):
            run_dir = line[len("run directory: "):]
    if run_dir is not None and cwd is not None:
        run_dir = os.path.join(cwd, run_dir)
    if p.returncode != 0:
        raise RunError(cmd, p.returncode, p.stdout, p.stderr, run_dir)
    if run_dir is None:
        raise RunError(cmd, p.returncode, p.stdout,
                       "the command said no 'run directory: ...' line")
    if cache is None:
        cache = os.environ.get("CMPFLOW_CACHE_DIR") or os.path.join("runs", ".cache")
    cache = os.path.join(cwd or os.getcwd(), os.fspath(cache))  # unchanged when absolute
    return open(run_dir, cache=cache)

"""Dataset files of ``scene.BuildDataset`` (docs/datasets.md, format version 1) as numpy arrays.

    ds = cmpflow.datasets.open("cubes-1000.h5")     # checked: HDF5, format, version, splits
    ds.splits, ds.counts, ds.class_names, ds.camera  # the root's attributes and datasets
    train = ds["train"]                              # one split, read whole: images, tasks, ...
    train.weights_position.values, train.weights_position.basis()

The checks are the C++ reader's (``cmpflow::common::read_split``), with the same messages: a
missing file, a file that is not HDF5, a foreign HDF5 file, another ``format_version``, a missing
split (the message lists those present), a missing array or one of the wrong shape raise
``cmpflow.DatasetError`` naming the file and what to do.
"""

import os
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import numpy as np

from .errors import DatasetError
from . import primitives

try:
    import h5py
except ImportError:  # reported when a dataset is opened, not on import
    h5py = None

__all__ = ["FORMAT", "FORMAT_VERSION", "open", "Dataset", "Split", "Weights", "Scenes", "Camera",
           "Table"]

FORMAT = "cmpflow-dataset"
FORMAT_VERSION = 1

#: The columns of ``scenes/objects`` (its ``columns`` attribute), docs/datasets.md.
OBJECT_COLUMNS = ("scene", "id", "class", "shape", "size_x", "size_y", "size_z", "x", "y", "z",
                  "yaw", "r", "g", "b", "mass")


@dataclass
class Camera:
    """The dataset's pinhole camera: intrinsics in pixels (integer pixel coordinates at pixel
    centres), pose in Baxter's base frame (columns of ``rotation``: the camera's x right, y down,
    z along the optical axis)."""
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    rotation: np.ndarray  # 3 x 3
    position: np.ndarray  # 3 (m)

    @property
    def matrix(self):
        """The 3 x 3 intrinsic matrix K."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


@dataclass
class Table:
    """The table of every scene: centre (x, y), size (x, y), top z (m), RGB colour in [0, 1]."""
    centre: np.ndarray
    size: np.ndarray
    top_z: float
    colour: np.ndarray


@dataclass
class Weights:
    """One split's RBF weights of one space: ``values`` N x W (dimension-major,
    ``w[d * kernels + k]``) and the basis and formulation they were fitted with."""
    values: np.ndarray
    space: str  # "position" or "force"
    kernels: int
    width: float
    dims: int
    stiffness: float
    damping: float
    min_jerk_reference: bool

    def basis(self):
        """The ``cmpflow.primitives.RbfBasis`` these weights are over."""
        return primitives.RbfBasis(self.kernels, self.width, self.dims)

    def reconstruct(self, samples=100, duration=0.0):
        """The paths of position-space weights (``cmpflow.primitives.reconstruct``): N x T x D."""
        return primitives.reconstruct(self, samples=samples, duration=duration)


@dataclass
class Scenes:
    """The scenes of a split: ``objects`` M x 15 (columns ``OBJECT_COLUMNS``), the rows of scene i
    ``object_start[i]:object_start[i + 1]``, each scene's seed and rejected candidates."""
    objects: np.ndarray
    columns: Tuple[str, ...]
    object_start: np.ndarray
    seed: np.ndarray
    rejected: np.ndarray

    def objects_of(self, i):
        """The object rows of scene ``i``."""
        return self.objects[self.object_start[i]:self.object_start[i + 1]]

    def column(self, name):
        """One column of ``objects`` by name (e.g. ``"class"``)."""
        if name not in self.columns:
            raise KeyError("scenes/objects has no column '%s'; it has: %s"
                           % (name, ", ".join(self.columns)))
        return self.objects[:, self.columns.index(name)]


@dataclass
class Split:
    """One split group, read whole. N demonstrations of T phase samples, H x W images."""
    name: str
    count: int
    images: np.ndarray          # N x H x W x 3 uint8, RGB
    masks: np.ndarray           # N x H x W uint8, 1 on the target's visible pixels
    tasks: np.ndarray           # N int32, target class index
    phase: np.ndarray           # T float64
    trajectories: np.ndarray    # N x T x 3 float64, base frame (m)
    goals: np.ndarray           # N x 3 float64
    bboxes: np.ndarray          # N x 4 float64: u0, v0, u1, v1 (pixels, inclusive)
    scenes: Scenes
    weights_position: Optional[Weights] = None  # when the graph fitted them
    weights_force: Optional[Weights] = None

    def __len__(self):
        return self.count


@dataclass
class Dataset:
    """A dataset file's root: what every split shares. ``ds[name]`` (or ``ds.split(name)``)
    reads one split."""
    path: str
    format_version: int
    object_set: str
    num_classes: int
    splits: Tuple[str, ...]
    counts: Dict[str, int]
    samples: int
    camera: Camera
    table: Table
    start: np.ndarray
    class_names: List[str]
    class_labels: List[str]
    info: Dict[str, str] = field(default_factory=dict)

    def split(self, name):
        if name not in self.splits:
            raise DatasetError("dataset %s has no split '%s'; it has: %s"
                               % (self.path, name, ", ".join(self.splits)))
        with _File(self.path) as f:
            return f.guarded(lambda: _read_split(f, self, name))

    def __getitem__(self, name):
        return self.split(name)

    def __iter__(self):
        """The splits in file order, each read whole."""
        return (self.split(name) for name in self.splits)


class _File:
    """An h5py file opened for reading with the dataset's error messages."""

    def __init__(self, path):
        self.path = path

    def fail(self, what):
        return DatasetError("dataset %s: %s" % (self.path, what))

    def __enter__(self):
        if h5py is None:
            raise DatasetError("reading dataset %s needs h5py, which is not installed "
                               "(Debian: apt-get install python3-h5py)" % self.path)
        if not os.path.exists(self.path):
            raise DatasetError("dataset %s does not exist; build it with scene.BuildDataset"
                               % self.path)
        if os.path.isdir(self.path):
            raise DatasetError("dataset %s is a directory, not an HDF5 file" % self.path)
        if not h5py.is_hdf5(self.path):
            raise DatasetError("dataset %s is not an HDF5 file (truncated or foreign?)"
                               % self.path)
        try:
            self.file = h5py.File(self.path, "r")
        except OSError as e:
            raise DatasetError("dataset %s cannot be opened (truncated?): %s"
                               % (self.path, e)) from None
        return self

    def guarded(self, read):
        """``read()``, with h5py's errors on a damaged file turned into a DatasetError."""
        try:
            return read()
        except (OSError, KeyError, RuntimeError) as e:
            raise self.fail("HDF5 error while reading: %s (truncated or corrupt file?)"
                            % e) from None

    def __exit__(self, *exc):
        self.file.close()
        return False


def _attr(f, obj, name, where="the root"):
    if name not in obj.attrs:
        raise f.fail("%s has no attribute '%s' (docs/datasets.md lists the layout)"
                     % (where, name))
    return obj.attrs[name]


def _string(f, obj, name, where="the root"):
    v = _attr(f, obj, name, where)
    if isinstance(v, bytes):
        v = v.decode("utf-8")
    if not isinstance(v, str):
        raise f.fail("attribute '%s' of %s is %r, expected a string" % (name, where, v))
    return v


def _int(f, obj, name, where="the root"):
    v = _attr(f, obj, name, where)
    a = np.asarray(v)
    x = a.reshape(-1)[0] if a.size == 1 else None
    if a.shape not in ((), (1,)) or not np.issubdtype(a.dtype, np.number) or \
            not np.isfinite(x) or float(x) != int(x):
        raise f.fail("attribute '%s' of %s is %r, expected an integer" % (name, where, v))
    return int(x)


def _float(f, obj, name, where="the root"):
    a = np.asarray(_attr(f, obj, name, where))
    if a.shape not in ((), (1,)) or not np.issubdtype(a.dtype, np.number):
        raise f.fail("attribute '%s' of %s is %r, expected a number" % (name, where, a))
    return float(a.reshape(-1)[0])


def _floats(f, obj, name, n, where="the root"):
    a = np.asarray(_attr(f, obj, name, where))
    if a.shape != (n,) or not np.issubdtype(a.dtype, np.number):
        raise f.fail("attribute '%s' of %s has shape %s, expected %d numbers"
                     % (name, where, a.shape, n))
    return a.astype(np.float64)


def _strings(f, name):
    if name not in f.file or not isinstance(f.file[name], h5py.Dataset):
        raise f.fail("has no dataset '/%s' (docs/datasets.md lists the layout)" % name)
    return [s.decode("utf-8") if isinstance(s, bytes) else str(s) for s in f.file[name][()]]


def open(path):  # noqa: A001 - the module's reader, as h5py.File / builtins.open
    """Opens a dataset file and checks it (HDF5, ``format`` = cmpflow-dataset, ``format_version``
    1, every listed split present); returns a ``Dataset``. Splits are read on ``ds[name]``."""
    path = os.fspath(path)
    with _File(path) as f:
        return f.guarded(lambda: _read_root(f, path))


def _read_root(f, path):
    root = f.file
    fmt = _string(f, root, "format") if "format" in root.attrs else None
    if fmt != FORMAT:
        raise f.fail("is not a cmpflow dataset (no format = '%s' attribute)" % FORMAT)
    version = _int(f, root, "format_version")
    if version != FORMAT_VERSION:
        raise f.fail("has format version %d, this reader (cmpflow.datasets) reads version %d; "
                     "rebuild the dataset with this build, or use the cmpflow Python package "
                     "of the build that wrote it" % (version, FORMAT_VERSION))
    splits = tuple(s for s in _string(f, root, "splits").split(",") if s)
    counts = {}
    for s in splits:
        if s not in root or not isinstance(root[s], h5py.Group):
            present = [k for k in root.keys() if isinstance(root[k], h5py.Group)]
            raise f.fail("lists split '%s' in its 'splits' attribute but has no group '/%s'; "
                         "groups present: %s" % (s, s, ", ".join(present) or "none"))
        counts[s] = _int(f, root[s], "count", "split '%s'" % s)
    intr = _floats(f, root, "camera_intrinsics", 6)
    camera = Camera(int(intr[0]), int(intr[1]), intr[2], intr[3], intr[4], intr[5],
                    _floats(f, root, "camera_rotation", 9).reshape(3, 3),
                    _floats(f, root, "camera_position", 3))
    t = _floats(f, root, "table", 8)
    info = {k[len("info_"):]: _string(f, root, k) for k in root.attrs if k.startswith("info_")}
    ds = Dataset(path=path, format_version=version,
                 object_set=_string(f, root, "object_set"),
                 num_classes=_int(f, root, "num_classes"), splits=splits, counts=counts,
                 samples=_int(f, root, "samples"), camera=camera,
                 table=Table(t[0:2], t[2:4], float(t[4]), t[5:8]),
                 start=_floats(f, root, "start", 3),
                 class_names=_strings(f, "class_names"),
                 class_labels=_strings(f, "class_labels"), info=info)
    if len(ds.class_names) != ds.num_classes or len(ds.class_labels) != ds.num_classes:
        raise f.fail("has %d class names and %d class labels for num_classes = %d"
                     % (len(ds.class_names), len(ds.class_labels), ds.num_classes))
    return ds


def _array(f, group, name, shape, dtype, split):
    """``group[name]`` read whole, checked against ``shape`` (None: any size on that axis) and
    ``dtype``."""
    where = "split '%s'" % split
    if name not in group or not isinstance(group[name], h5py.Dataset):
        raise f.fail("%s has no array '%s' (docs/datasets.md lists the layout)" % (where, name))
    d = group[name]
    ok = len(d.shape) == len(shape) and all(e is None or e == g for e, g in zip(shape, d.shape))
    if not ok:
        want = " x ".join("?" if e is None else str(e) for e in shape) or "a scalar"
        raise f.fail("%s: '%s' is %s, expected %s" % (
            where, name, " x ".join(str(g) for g in d.shape) or "a scalar", want))
    if d.dtype != np.dtype(dtype):
        raise f.fail("%s: '%s' is of type %s, expected %s" % (where, name, d.dtype,
                                                              np.dtype(dtype)))
    return d[()]


def _weights(f, group, name, n, split):
    if name not in group:
        return None
    values = _array(f, group, name, (n, None), np.float64, split)
    d = group[name]
    where = "'%s' of split '%s'" % (name, split)
    w = Weights(values=values, space=_string(f, d, "space", where),
                kernels=_int(f, d, "kernels", where), width=_float(f, d, "width", where),
                dims=_int(f, d, "dims", where), stiffness=_float(f, d, "stiffness", where),
                damping=_float(f, d, "damping", where),
                min_jerk_reference=bool(_int(f, d, "min_jerk_reference", where)))
    if values.shape[1] != w.kernels * w.dims:
        raise f.fail("%s has %d columns for %d kernels x %d dims" % (where, values.shape[1],
                                                                    w.kernels, w.dims))
    if w.space not in ("position", "force"):
        raise f.fail("%s has space '%s', expected position or force" % (where, w.space))
    return w


def _read_split(f, ds, name):
    g = f.file[name]
    n, t = ds.counts[name], ds.samples
    images = _array(f, g, "images", (n, None, None, 3), np.uint8, name)
    h, w = images.shape[1:3]
    sc = g["scenes"] if "scenes" in g and isinstance(g["scenes"], h5py.Group) else None
    if sc is None:
        raise f.fail("split '%s' has no group 'scenes' (docs/datasets.md lists the layout)" % name)
    objects = _array(f, sc, "objects", (None, len(OBJECT_COLUMNS)), np.float64, name)
    columns = tuple(_string(f, sc["objects"], "columns", "scenes/objects of split '%s'" % name)
                    .split(","))
    scenes = Scenes(objects=objects, columns=columns,
                    object_start=_array(f, sc, "object_start", (n + 1,), np.int64, name),
                    seed=_array(f, sc, "seed", (n,), np.uint64, name),
                    rejected=_array(f, sc, "rejected", (n,), np.int32, name))
    return Split(name=name, count=n, images=images,
                 masks=_array(f, g, "masks", (n, h, w), np.uint8, name),
                 tasks=_array(f, g, "tasks", (n,), np.int32, name),
                 phase=_array(f, g, "phase", (t,), np.float64, name),
                 trajectories=_array(f, g, "trajectories", (n, t, 3), np.float64, name),
                 goals=_array(f, g, "goals", (n, 3), np.float64, name),
                 bboxes=_array(f, g, "bboxes", (n, 4), np.float64, name),
                 scenes=scenes,
                 weights_position=_weights(f, g, "weights_position", n, name),
                 weights_force=_weights(f, g, "weights_force", n, name))

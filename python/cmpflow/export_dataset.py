"""A dataset file as NumPy arrays, for tools that do not read HDF5.

    python3 -m cmpflow.export_dataset cubes-1000.h5 --out DIR [--compressed]

writes, for each split, ``DIR/<split>.npz`` with the split's arrays under their dataset names
(docs/datasets.md): ``images`` (once per demonstration, N x H x W x 3 uint8), ``masks``, ``tasks``,
``phase``, ``trajectories``, ``goals``, ``bboxes``, ``weights_position`` and ``weights_force``
(when the file has them), ``scenes_objects``, ``scenes_object_start``, ``scenes_seed``,
``scenes_rejected``; and ``DIR/dataset.json`` with what is not an array: the root's attributes
(camera, table, start, classes, splits and counts, provenance) and each split's weight bases.
Every file is written to a temporary name and renamed, so a failed export leaves no partial file.
"""

import argparse
import json
import os
import sys
import tempfile

import numpy as np

from . import datasets
from .errors import Error

__all__ = ["export", "main", "FORMAT", "FORMAT_VERSION"]

FORMAT = "cmpflow-dataset-npz"
FORMAT_VERSION = 1

_ARRAYS = ("images", "masks", "tasks", "phase", "trajectories", "goals", "bboxes")


def _basis(w):
    return None if w is None else {
        "space": w.space, "kernels": w.kernels, "width": w.width, "dims": w.dims,
        "stiffness": w.stiffness, "damping": w.damping,
        "min_jerk_reference": w.min_jerk_reference}


def _split_arrays(s):
    arrays = {k: getattr(s, k) for k in _ARRAYS}
    for k in ("weights_position", "weights_force"):
        if getattr(s, k) is not None:
            arrays[k] = getattr(s, k).values
    arrays.update(scenes_objects=s.scenes.objects, scenes_object_start=s.scenes.object_start,
                  scenes_seed=s.scenes.seed, scenes_rejected=s.scenes.rejected)
    return arrays


def _write_atomic(path, write):
    """``write(file)`` into a temporary file beside ``path``, then renamed onto it."""
    fd, tmp = tempfile.mkstemp(prefix=os.path.basename(path) + ".tmp.",
                               dir=os.path.dirname(path))
    try:
        os.fchmod(fd, 0o644)  # mkstemp's 0600 would make the export private
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def export(path, out, compressed=False):
    """Exports dataset file ``path`` into directory ``out`` (made if missing); returns the paths
    written, ``dataset.json`` last. Raises cmpflow.DatasetError for a bad dataset file."""
    ds = datasets.open(path)
    out = os.fspath(out)
    if os.path.exists(out) and not os.path.isdir(out):
        raise Error("export: --out %s exists and is not a directory" % out)
    os.makedirs(out, exist_ok=True)
    save = np.savez_compressed if compressed else np.savez
    meta = {
        "format": FORMAT, "format_version": FORMAT_VERSION,
        "source": os.path.abspath(ds.path), "source_format_version": ds.format_version,
        "object_set": ds.object_set, "num_classes": ds.num_classes,
        "class_names": ds.class_names, "class_labels": ds.class_labels,
        "splits": list(ds.splits), "samples": ds.samples,
        "camera": {"width": ds.camera.width, "height": ds.camera.height, "fx": ds.camera.fx,
                   "fy": ds.camera.fy, "cx": ds.camera.cx, "cy": ds.camera.cy,
                   "rotation": ds.camera.rotation.tolist(),
                   "position": ds.camera.position.tolist()},
        "table": {"centre": ds.table.centre.tolist(), "size": ds.table.size.tolist(),
                  "top_z": ds.table.top_z, "colour": ds.table.colour.tolist()},
        "start": ds.start.tolist(), "info": ds.info,
        "scenes_objects_columns": list(datasets.OBJECT_COLUMNS),
        "split_contents": {},
    }
    written = []
    for s in ds:
        arrays = _split_arrays(s)
        target = os.path.join(out, s.name + ".npz")
        _write_atomic(target, lambda f, a=arrays: save(f, **a))
        written.append(target)
        meta["split_contents"][s.name] = {
            "file": s.name + ".npz", "count": s.count, "arrays": sorted(arrays),
            "weights_position": _basis(s.weights_position),
            "weights_force": _basis(s.weights_force)}
    target = os.path.join(out, "dataset.json")
    text = json.dumps(meta, indent=2, sort_keys=False) + "\n"
    _write_atomic(target, lambda f: f.write(text.encode("utf-8")))
    written.append(target)
    return written


def main(argv=None):
    p = argparse.ArgumentParser(
        prog="python3 -m cmpflow.export_dataset",
        description="Write each split of a cmpflow dataset file as a .npz of NumPy arrays, plus "
                    "dataset.json (docs/python.md).")
    p.add_argument("file", help="the dataset .h5 file (scene.BuildDataset)")
    p.add_argument("--out", required=True, help="the output directory (made if missing)")
    p.add_argument("--compressed", action="store_true",
                   help="np.savez_compressed instead of np.savez")
    a = p.parse_args(argv)
    try:
        written = export(a.file, a.out, compressed=a.compressed)
    except Error as e:
        print("export_dataset: error: %s" % e, file=sys.stderr)
        return 1
    except OSError as e:
        print("export_dataset: error: cannot write into %s: %s" % (a.out, e), file=sys.stderr)
        return 1
    for w in written:
        print("wrote %s" % w)
    return 0


if __name__ == "__main__":
    sys.exit(main())

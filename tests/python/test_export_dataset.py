"""python3 -m cmpflow.export_dataset on the fixture's dataset: every .npz array read back by numpy
equal to the HDF5 content (raw h5py), dataset.json's fields against the file's attributes, and
the command's errors; the C++ `cmpflow export dataset FILE --format npz` (common.ExportDataset):
the same arrays as the Python export, a valid zip, its errors."""

import json
import os
import subprocess
import sys
import unittest

import numpy as np

import fixture

if fixture.HAVE_H5PY:
    import h5py

# HDF5 dataset of each npz array, relative to the split group.
H5_NAMES = {"images": "images", "masks": "masks", "tasks": "tasks", "phase": "phase",
            "trajectories": "trajectories", "goals": "goals", "bboxes": "bboxes",
            "weights_position": "weights_position", "weights_force": "weights_force",
            "scenes_objects": "scenes/objects", "scenes_object_start": "scenes/object_start",
            "scenes_seed": "scenes/seed", "scenes_rejected": "scenes/rejected"}


def export(*args):
    return subprocess.run([sys.executable, "-m", "cmpflow.export_dataset", *args],
                          capture_output=True, text=True)


@fixture.requires_h5py
class Export(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.out = fixture.scratch("npz")
        cls.p = export(fixture.dataset_path(), "--out", cls.out)

    def test_writes_one_npz_per_split_and_the_json(self):
        self.assertEqual(self.p.returncode, 0, self.p.stderr)
        self.assertEqual(sorted(os.listdir(self.out)),
                         ["dataset.json", "test.npz", "train.npz", "val.npz"])
        self.assertEqual(self.p.stdout.splitlines()[-1],
                         "wrote %s" % os.path.join(self.out, "dataset.json"))

    def test_arrays_equal_the_hdf5_content(self):
        with h5py.File(fixture.dataset_path(), "r") as f:
            for name, n in fixture.SPLITS.items():
                with np.load(os.path.join(self.out, name + ".npz")) as z:
                    self.assertEqual(sorted(z.files), sorted(H5_NAMES))
                    for key, h5_name in H5_NAMES.items():
                        raw = f[name][h5_name][()]
                        a = z[key]
                        with self.subTest(split=name, array=key):
                            self.assertEqual((a.dtype, a.shape), (raw.dtype, raw.shape))
                            np.testing.assert_array_equal(a, raw)
                    self.assertEqual(z["images"].shape, (n, 32, 32, 3))  # once per demonstration

    def test_json(self):
        with open(os.path.join(self.out, "dataset.json")) as j:
            meta = json.load(j)
        with h5py.File(fixture.dataset_path(), "r") as f:
            self.assertEqual((meta["format"], meta["format_version"]),
                             ("cmpflow-dataset-npz", 1))
            self.assertEqual(meta["source"], os.path.abspath(fixture.dataset_path()))
            self.assertEqual(meta["splits"], ["train", "val", "test"])
            self.assertEqual(meta["class_names"], list(f["class_names"].asstr()[()]))
            self.assertEqual(meta["samples"], f.attrs["samples"])
            intr = f.attrs["camera_intrinsics"]
            c = meta["camera"]
            self.assertEqual([c["width"], c["height"], c["fx"], c["fy"], c["cx"], c["cy"]],
                             list(intr))
            self.assertEqual(np.ravel(c["rotation"]).tolist(), list(f.attrs["camera_rotation"]))
            self.assertEqual(meta["table"]["top_z"], f.attrs["table"][4])
            for name, n in fixture.SPLITS.items():
                s = meta["split_contents"][name]
                self.assertEqual((s["file"], s["count"]), (name + ".npz", n))
                for key in ("weights_position", "weights_force"):
                    attrs = f[name][key].attrs
                    self.assertEqual(s[key]["space"], attrs["space"])
                    self.assertEqual(s[key]["kernels"], attrs["kernels"])
                    self.assertEqual(s[key]["stiffness"], attrs["stiffness"])
                    self.assertEqual(s[key]["min_jerk_reference"],
                                     bool(attrs["min_jerk_reference"]))

    def test_compressed_is_the_same_arrays(self):
        out = fixture.scratch("npz-compressed")
        p = export(fixture.dataset_path(), "--out", out, "--compressed")
        self.assertEqual(p.returncode, 0, p.stderr)
        with np.load(os.path.join(out, "train.npz")) as a, \
                np.load(os.path.join(self.out, "train.npz")) as b:
            for k in H5_NAMES:
                np.testing.assert_array_equal(a[k], b[k])
        self.assertLess(os.path.getsize(os.path.join(out, "train.npz")),
                        os.path.getsize(os.path.join(self.out, "train.npz")))

    def test_failed_write_keeps_the_old_files_and_leaves_no_temporary(self):
        from unittest import mock
        from cmpflow import export_dataset
        out = fixture.scratch("npz-full-disk")
        export_dataset.export(fixture.dataset_path(), out)
        before = {n: open(os.path.join(out, n), "rb").read() for n in os.listdir(out)}

        def full_disk(f, **arrays):
            f.write(b"half an archive")
            raise OSError(28, "No space left on device")

        with mock.patch.object(export_dataset.np, "savez", full_disk):
            with self.assertRaises(OSError):
                export_dataset.export(fixture.dataset_path(), out)
        self.assertEqual({n: open(os.path.join(out, n), "rb").read() for n in os.listdir(out)},
                         before)

    def test_bad_dataset_exits_1_and_writes_nothing(self):
        bad = fixture.scratch("export-bad.h5")
        with open(bad, "w") as f:
            f.write("text\n")
        out = fixture.scratch("npz-bad")
        p = export(bad, "--out", out)
        self.assertEqual(p.returncode, 1)
        self.assertEqual(p.stderr.strip(),
                         "export_dataset: error: dataset %s is not an HDF5 file (truncated or "
                         "foreign?)" % bad)
        self.assertFalse(os.path.exists(out))

    def test_usage(self):
        p = export(fixture.dataset_path())
        self.assertEqual(p.returncode, 2)
        self.assertIn("the following arguments are required: --out", p.stderr)
        p = export(fixture.dataset_path(), "--out", fixture.dataset_path())
        self.assertEqual(p.returncode, 1)
        self.assertIn("exists and is not a directory", p.stderr)


def cxx_export(*args):
    return subprocess.run([fixture.binary(), "export", "dataset", *args], capture_output=True,
                          text=True)


@fixture.requires_h5py
class CxxExport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.py_out = fixture.scratch("npz-python")
        cls.out = fixture.scratch("npz-cxx")
        export(fixture.dataset_path(), "--out", cls.py_out)
        cls.p = cxx_export(fixture.dataset_path(), "--format", "npz", "--out", cls.out)

    def test_same_arrays_as_the_python_export(self):
        self.assertEqual(self.p.returncode, 0, self.p.stderr)
        self.assertEqual(sorted(os.listdir(self.out)), sorted(os.listdir(self.py_out)))
        for name in fixture.SPLITS:
            path = os.path.join(self.out, name + ".npz")
            import zipfile
            with zipfile.ZipFile(path) as z:
                self.assertIsNone(z.testzip())  # every member's CRC right
            with np.load(path) as c, np.load(os.path.join(self.py_out, name + ".npz")) as p:
                self.assertEqual(sorted(c.files), sorted(p.files))
                for key in p.files:
                    with self.subTest(split=name, array=key):
                        self.assertEqual((c[key].dtype, c[key].shape), (p[key].dtype, p[key].shape))
                        np.testing.assert_array_equal(c[key], p[key])

    def test_json(self):
        with open(os.path.join(self.out, "dataset.json")) as j:
            meta = json.load(j)
        self.assertEqual(meta["format"], "cmpflow-dataset-npz")
        self.assertEqual({k: v["count"] for k, v in meta["split_contents"].items()},
                         fixture.SPLITS)
        basis = meta["split_contents"]["train"]["weights_position"]
        self.assertEqual((basis["space"], basis["kernels"]), ("position", fixture.KERNELS))

    def test_errors(self):
        bad = fixture.scratch("export-bad-cxx.h5")
        with open(bad, "w") as f:
            f.write("text\n")
        out = fixture.scratch("npz-bad-cxx")
        p = cxx_export(bad, "--format", "npz", "--out", out)
        self.assertEqual(p.returncode, 1, p.stderr)
        self.assertIn("dataset %s is not an HDF5 file" % bad, p.stderr)
        self.assertFalse(os.path.exists(out))
        p = cxx_export(fixture.dataset_path(), "--format", "csv", "--out", out)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("csv", p.stderr)
        p = cxx_export(fixture.dataset_path(), "--out", fixture.dataset_path())
        self.assertEqual(p.returncode, 1)
        self.assertIn("is a file, not a directory", p.stderr)
        p = cxx_export(os.path.join(fixture.scratch("nowhere"), "x.h5"), "--out", out)
        self.assertEqual(p.returncode, 1)
        self.assertIn("does not exist", p.stderr)


if __name__ == "__main__":
    unittest.main()

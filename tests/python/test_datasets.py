"""cmpflow.datasets on the dataset the C++ binary writes (tests/python/fixture.yaml): every array
against raw h5py and the documented layout (docs/datasets.md), the weights against the FitWeights
node's own output, and each bad file's message."""

import os
import shutil
import unittest

import numpy as np

import fixture
import cmpflow
from cmpflow import datasets

if fixture.HAVE_H5PY:
    import h5py


@fixture.requires_h5py
class DatasetContents(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.path = fixture.dataset_path()
        cls.ds = datasets.open(cls.path)
        cls.raw = h5py.File(cls.path, "r")

    @classmethod
    def tearDownClass(cls):
        cls.raw.close()

    def test_root(self):
        ds = self.ds
        self.assertEqual(ds.path, self.path)
        self.assertEqual(ds.format_version, 1)
        self.assertEqual(ds.object_set, "cubes")
        self.assertEqual(ds.splits, ("train", "val", "test"))
        self.assertEqual(ds.counts, fixture.SPLITS)
        self.assertEqual(ds.samples, fixture.SAMPLES)
        self.assertEqual(ds.num_classes, 9)
        # The cubes' classes are their digits (plugins/scene/objects).
        self.assertEqual(ds.class_names, [str(i) for i in range(1, 10)])
        self.assertEqual(ds.class_labels, [str(i) for i in range(1, 10)])
        self.assertEqual(ds.info["generator"], "cmpflow scene.BuildDataset v1")
        np.testing.assert_array_equal(ds.start, self.raw.attrs["start"])

    def test_camera_and_table(self):
        cam, raw = self.ds.camera, self.raw.attrs
        self.assertEqual((cam.width, cam.height), (32, 32))
        np.testing.assert_array_equal([cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy],
                                      raw["camera_intrinsics"])
        self.assertEqual(cam.rotation.shape, (3, 3))
        np.testing.assert_array_equal(cam.rotation.reshape(-1), raw["camera_rotation"])
        np.testing.assert_allclose(cam.rotation @ cam.rotation.T, np.eye(3), atol=1e-12)
        np.testing.assert_array_equal(cam.position, raw["camera_position"])
        self.assertEqual(cam.matrix[0, 2], cam.cx)
        t = raw["table"]
        np.testing.assert_array_equal(self.ds.table.centre, t[0:2])
        np.testing.assert_array_equal(self.ds.table.size, t[2:4])
        self.assertEqual(self.ds.table.top_z, t[4])
        np.testing.assert_array_equal(self.ds.table.colour, t[5:8])

    def test_splits_match_raw_h5py_and_layout(self):
        for name, n in fixture.SPLITS.items():
            with self.subTest(split=name):
                s, g = self.ds[name], self.raw[name]
                self.assertEqual((s.name, s.count, len(s)), (name, n, n))
                expected = {
                    "images": ((n, 32, 32, 3), np.uint8), "masks": ((n, 32, 32), np.uint8),
                    "tasks": ((n,), np.int32), "phase": ((fixture.SAMPLES,), np.float64),
                    "trajectories": ((n, fixture.SAMPLES, 3), np.float64),
                    "goals": ((n, 3), np.float64), "bboxes": ((n, 4), np.float64)}
                for key, (shape, dtype) in expected.items():
                    a = getattr(s, key)
                    self.assertEqual((a.shape, a.dtype), (shape, np.dtype(dtype)), key)
                    np.testing.assert_array_equal(a, g[key][()], err_msg=key)
                np.testing.assert_array_equal(s.scenes.objects, g["scenes/objects"][()])
                np.testing.assert_array_equal(s.scenes.object_start,
                                              g["scenes/object_start"][()])
                np.testing.assert_array_equal(s.scenes.seed, g["scenes/seed"][()])
                self.assertEqual(s.scenes.seed.dtype, np.uint64)
                self.assertEqual(s.scenes.columns, datasets.OBJECT_COLUMNS)

    def test_documented_relations(self):
        visible = 0
        for name in fixture.SPLITS:
            s = self.ds[name]
            with self.subTest(split=name):
                np.testing.assert_array_equal(s.phase, np.linspace(0, 1, fixture.SAMPLES))
                # The goal is the trajectory's last point.
                np.testing.assert_allclose(s.goals, s.trajectories[:, -1], atol=1e-12)
                self.assertTrue(np.all((s.tasks >= 0) & (s.tasks < self.ds.num_classes)))
                self.assertEqual(set(np.unique(s.masks)) - {0, 1}, set())
                for i in range(s.count):
                    # The box is inclusive and tight around the mask (a hidden target's is
                    # the one pixel it projects to: u0 = u1, v0 = v1).
                    v, u = np.nonzero(s.masks[i])
                    if len(u):
                        np.testing.assert_array_equal(s.bboxes[i], [u.min(), v.min(), u.max(),
                                                                    v.max()])
                        visible += 1
                    else:
                        self.assertEqual(tuple(s.bboxes[i, 0:2]), tuple(s.bboxes[i, 2:4]))
                    # Scene i's rows, and the target's class among them.
                    rows = s.scenes.objects_of(i)
                    self.assertTrue(np.all(rows[:, 0] == rows[0, 0]))
                    self.assertIn(s.tasks[i], s.scenes.column("class")[
                        s.scenes.object_start[i]:s.scenes.object_start[i + 1]])
                self.assertEqual(s.scenes.object_start[-1], len(s.scenes.objects))
        self.assertGreater(visible, sum(fixture.SPLITS.values()) // 2)

    def test_weights_equal_the_fit_nodes_outputs(self):
        # The dataset's rows are the fit nodes' ticks in order: train, then val, then test.
        for key, node, space in (("weights_position", "cubes_5000_fit_position", "position"),
                                 ("weights_force", "cubes_5000_fit_force", "force")):
            cached = fixture.cached_weights(node)
            self.assertEqual(len(cached), sum(fixture.SPLITS.values()))
            first = 0
            for name, n in fixture.SPLITS.items():
                w = getattr(self.ds[name], key)
                with self.subTest(weights=key, split=name):
                    self.assertEqual(w.values.shape, (n, fixture.KERNELS * 3))
                    self.assertEqual(w.values.dtype, np.float64)
                    self.assertEqual((w.space, w.kernels, w.dims, w.width),
                                     (space, fixture.KERNELS, 3, 1.5))
                    for i in range(n):
                        c = cached[first + i]
                        np.testing.assert_array_equal(w.values[i], c["w"])
                        self.assertEqual((w.space, w.kernels, w.width, w.dims, w.stiffness,
                                          w.damping, w.min_jerk_reference),
                                         (c["space"], c["kernels"], c["width"], c["dims"],
                                          c["stiffness"], c["damping"],
                                          c["min_jerk_reference"]))
                first += n
        wf = self.ds["train"].weights_force
        self.assertEqual((wf.stiffness, wf.damping, wf.min_jerk_reference), (64.0, 24.0, True))

    def test_iterates_splits_in_file_order(self):
        self.assertEqual([s.name for s in self.ds], ["train", "val", "test"])


@fixture.requires_h5py
class BadFiles(unittest.TestCase):
    """Each bad file gives a cmpflow.DatasetError naming the file and what is wrong."""

    def copy(self, name):
        path = fixture.scratch(name)
        shutil.copyfile(fixture.dataset_path(), path)
        return path

    def assert_error(self, path, *fragments):
        with self.assertRaises(cmpflow.DatasetError) as cm:
            ds = datasets.open(path)
            for name in ds.splits:
                ds[name]
        message = str(cm.exception)
        self.assertIn(str(path), message)
        for f in fragments:
            self.assertIn(f, message)
        return message

    def test_missing_file(self):
        self.assert_error(fixture.scratch("nowhere.h5"), "does not exist",
                          "build it with scene.BuildDataset")

    def test_not_hdf5(self):
        path = fixture.scratch("text.h5")
        with open(path, "w") as f:
            f.write("not a dataset\n")
        self.assert_error(path, "is not an HDF5 file")

    def test_truncated(self):
        path = self.copy("truncated.h5")
        with open(path, "r+b") as f:
            f.truncate(os.path.getsize(path) // 2)
        self.assert_error(path, "truncated")

    def test_foreign_hdf5(self):
        path = fixture.scratch("foreign.h5")
        with h5py.File(path, "w") as f:
            f["x"] = np.arange(3)
        self.assert_error(path, "is not a cmpflow dataset", "format = 'cmpflow-dataset'")

    def test_other_version(self):
        path = self.copy("version2.h5")
        with h5py.File(path, "r+") as f:
            f.attrs["format_version"] = np.int64(2)
        self.assert_error(path, "has format version 2", "reads version 1")

    def test_missing_split(self):
        ds = datasets.open(fixture.dataset_path())
        with self.assertRaises(cmpflow.DatasetError) as cm:
            ds["validation"]
        self.assertEqual(str(cm.exception), "dataset %s has no split 'validation'; it has: "
                         "train, val, test" % fixture.dataset_path())

    def test_listed_split_without_group(self):
        path = self.copy("nosplit.h5")
        with h5py.File(path, "r+") as f:
            del f["val"]
        self.assert_error(path, "lists split 'val'", "groups present: test, train")

    def test_missing_array(self):
        path = self.copy("notasks.h5")
        with h5py.File(path, "r+") as f:
            del f["train/tasks"]
        self.assert_error(path, "split 'train' has no array 'tasks'")

    def test_wrong_shape(self):
        path = self.copy("shape.h5")
        with h5py.File(path, "r+") as f:
            del f["test/goals"]
            f["test/goals"] = np.zeros((2, 2))
        self.assert_error(path, "split 'test': 'goals' is 2 x 2, expected 2 x 3")

    def test_wrong_type(self):
        path = self.copy("dtype.h5")
        with h5py.File(path, "r+") as f:
            del f["val/tasks"]
            f["val/tasks"] = np.zeros(2, dtype=np.float32)
        self.assert_error(path, "split 'val': 'tasks' is of type float32, expected int32")

    def test_weights_of_wrong_width(self):
        path = self.copy("weights.h5")
        with h5py.File(path, "r+") as f:
            attrs = dict(f["train/weights_position"].attrs)
            del f["train/weights_position"]
            f["train/weights_position"] = np.zeros((6, 44))
            f["train/weights_position"].attrs.update(attrs)
        self.assert_error(path, "has 44 columns for 15 kernels x 3 dims")


if __name__ == "__main__":
    unittest.main()

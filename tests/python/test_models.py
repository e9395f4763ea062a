"""cmpflow.models against the C++ networks: every model kind and config the stock graphs use
(tests/python/models.yaml, trained for one epoch at toy size), exported by `cmpflow export
model`, loaded by cmpflow.models.load, and run on the same images (the dataset's val and test
splits, at the network's size) and the same noise as the C++ Predictor of the learning nodes
(tests/learning/model_reference.cpp, $CMPFLOW_MODEL_REFERENCE): equal to 1e-5. Then the export's
errors (the CLI's and the Python reader's)."""

import json
import os
import shutil
import subprocess
import tempfile
import unittest

import numpy as np

from fixture import HERE, binary, requires_h5py

try:
    import torch
    HAVE_TORCH = True
except ImportError:
    HAVE_TORCH = False

GRAPH = os.path.join(HERE, "models.yaml")
MODELS = ["cmp", "cmp_n01_nosas", "cmp_late", "cmp_16", "nn", "ln", "perception"]
TOLERANCE = 1e-5
SAMPLES = 3


def read_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def reference_binary():
    path = os.environ.get("CMPFLOW_MODEL_REFERENCE")
    if path:
        return path
    return os.path.join(os.path.dirname(binary()), "model_reference")


@requires_h5py
@unittest.skipUnless(HAVE_TORCH, "python3-torch is not installed: test skipped")
class ModelsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import cmpflow
        cls.tmp = tempfile.mkdtemp(prefix="cmpflow-models-test-")
        cls.cache = os.path.join(cls.tmp, "cache")
        cls.made = cmpflow.run(GRAPH, threads=2, out=os.path.join(cls.tmp, "run"), cache=cls.cache,
                              binary=binary())
        ds = cls.made.dataset("cubes_5000")
        val, test = ds["val"], ds["test"]
        cls.images = np.concatenate([val.images, test.images])
        cls.tasks = np.concatenate([val.tasks, test.tasks]).astype(np.int64)
        cls.exports = {m: cls.export(os.path.join(cls.made.path, m), m) for m in MODELS}
        cls.figures = {}

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, True)
        if cls.figures:
            print("\nlargest |C++ - Python|: " + ", ".join(
                "%s %.2g" % kv for kv in sorted(cls.figures.items())))

    @classmethod
    def export(cls, source, name, *extra):
        out = os.path.join(cls.tmp, "export-" + name)
        p = subprocess.run([binary(), "export", "model", source, "--out", out] + list(extra),
                           capture_output=True, text=True)
        if p.returncode != 0:
            raise AssertionError("cmpflow export model %s failed:\n%s" % (source, p.stderr))
        return out

    def cxx(self, name, images, tasks, noise):
        d = tempfile.mkdtemp(dir=self.tmp)
        n, h, w, _ = images.shape
        np.ascontiguousarray(images).tofile(os.path.join(d, "images"))
        noise_arg = "mean"
        if noise is not None:
            noise_arg = os.path.join(d, "noise")
            np.ascontiguousarray(noise, dtype=np.float32).tofile(noise_arg)
        out = os.path.join(d, "out")
        checkpoint = read_json(os.path.join(self.exports[name], "model.json"))["source"]
        p = subprocess.run([reference_binary(), checkpoint, os.path.join(d, "images"), str(n),
                            str(h), str(w), ",".join(str(t) for t in tasks), str(SAMPLES),
                            noise_arg, out], capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        rows, cols = (int(x) for x in p.stdout.split())
        return np.fromfile(out, dtype=np.float64).reshape(rows, cols)

    def check(self, name, python, cxx):
        self.assertEqual(python.shape, cxx.shape)
        diff = float(np.abs(python - cxx).max())
        self.figures[name] = max(diff, self.figures.get(name, 0.0))
        self.assertLess(diff, TOLERANCE, name)
        self.assertGreater(float(np.abs(cxx).max()), 1e-3, "the numbers compared are not all zero")

    def test_cmp_samples_equal_cpp(self):
        from cmpflow import models
        rng = np.random.RandomState(7)
        for name in ("cmp", "cmp_n01_nosas", "cmp_late"):
            with self.subTest(model=name):
                m = models.load(self.exports[name])
                self.assertIsInstance(m, torch.nn.Module)
                eps = rng.standard_normal((len(self.images) * SAMPLES, m.latent)).astype(np.float32)
                self.check(name, m.sample(self.images, self.tasks, SAMPLES, eps=eps),
                           self.cxx(name, self.images, self.tasks, eps))
                self.check(name + " (mean)", m.sample(self.images, self.tasks, SAMPLES, mean=True),
                           self.cxx(name, self.images, self.tasks, None))
                # z itself: the prior's mean + sigma eps, made by hand, is the same sample.
                x = m.preprocess(self.images)
                h = m.embedding(x, m.onehot(self.tasks, len(self.images)))
                pm, plv = m.prior(h.repeat_interleave(SAMPLES, 0))
                z = (pm + (0.5 * plv).exp() * torch.from_numpy(eps)).detach().numpy()
                np.testing.assert_allclose(m.sample(self.images, self.tasks, SAMPLES, z=z),
                                           m.sample(self.images, self.tasks, SAMPLES, eps=eps),
                                           atol=1e-6)

    def test_resized_images_equal_cpp(self):
        # A 16-px network on the dataset's 32-px images: Python resizes with python3-opencv's
        # INTER_AREA, the C++ Predictor with OpenCV's; then the same network.
        from cmpflow import models
        try:
            import cv2  # noqa: F401
        except ImportError:
            self.skipTest("python3-opencv is not installed")
        m = models.load(self.exports["cmp_16"])
        self.assertEqual((m.width, self.images.shape[2]), (16, 32))
        eps = np.random.RandomState(3).standard_normal(
            (len(self.images) * SAMPLES, m.latent)).astype(np.float32)
        self.check("cmp_16 (resized)", m.sample(self.images, self.tasks, SAMPLES, eps=eps),
                   self.cxx("cmp_16", self.images, self.tasks, eps))

    def test_nn_equal_cpp(self):
        from cmpflow import models
        m = models.load(self.exports["nn"])
        self.check("nn", m.sample(self.images, self.tasks, SAMPLES),
                   self.cxx("nn", self.images, self.tasks, None))

    def test_ln_equal_cpp(self):
        from cmpflow import models
        m = models.load(self.exports["ln"])
        self.check("ln", m.localize(self.images, self.tasks),
                   self.cxx("ln", self.images, self.tasks, None))
        self.assertEqual(len(m.grasp_heights()), m.num_classes)

    def test_perception_equal_cpp(self):
        from cmpflow import models
        m = models.load(self.exports["perception"])
        self.assertIsInstance(m, models.PerceptionNet)
        self.check("perception", m.readout(self.images, self.tasks),
                   self.cxx("perception", self.images, self.tasks, None))

    def test_export_files(self):
        meta = read_json(os.path.join(self.exports["cmp"], "model.json"))
        self.assertEqual(meta["format"], "cmpflow-model-export")
        self.assertEqual(meta["net"]["latent"], 3)
        self.assertEqual(meta["config"]["basis_kernels"], "15")
        tensors = torch.load(os.path.join(self.exports["cmp"], "model.pt"))
        self.assertEqual(sorted(tensors), sorted(meta["tensors"]))
        self.assertIn("embedding.sas.log_temperature", tensors)
        self.assertIn("w_metric_inv", tensors)
        nosas = read_json(os.path.join(self.exports["cmp_n01_nosas"], "model.json"))
        self.assertFalse(nosas["net"]["spatial_softmax"])
        self.assertFalse(nosas["net"]["learned_prior"])

    def test_export_from_cache_entry(self):
        # The graph again on its cache: every model restored, so RUN_DIR/NODE is its cache entry.
        import cmpflow
        again = cmpflow.run(GRAPH, threads=2, out=os.path.join(self.tmp, "again"),
                            cache=self.cache, binary=binary())
        self.assertEqual(again.nodes["cmp"]["status"], "restored")
        out = self.export(os.path.join(again.path, "cmp"), "cached", "--cache", self.cache)
        with open(os.path.join(out, "model.pt"), "rb") as a, \
                open(os.path.join(self.exports["cmp"], "model.pt"), "rb") as b:
            self.assertEqual(a.read(), b.read())

    def cli_error(self, source, *extra, code=1):
        p = subprocess.run([binary(), "export", "model", source] + list(extra),
                           capture_output=True, text=True)
        self.assertEqual(p.returncode, code, p.stdout + p.stderr)
        return p.stderr

    def test_cli_errors(self):
        out = ["--out", os.path.join(self.tmp, "bad")]
        self.assertIn("has no node 'cpm'", self.cli_error(os.path.join(self.made.path, "cpm"), *out))
        self.assertIn("holds no model",
                      self.cli_error(os.path.join(self.made.path, "cubes_5000"), *out))
        junk = os.path.join(self.tmp, "junk.pt")
        with open(junk, "wb") as f:
            f.write(b"not a checkpoint")
        self.assertIn("is truncated or not a torch archive", self.cli_error(junk, *out))
        a_file = os.path.join(self.tmp, "a-file")
        open(a_file, "w").close()
        self.assertIn("is a file, not a directory",
                      self.cli_error(os.path.join(self.made.path, "cmp"), "--out", a_file))
        self.assertIn("cannot write into " + a_file,
                      self.cli_error(os.path.join(self.made.path, "cmp"), "--out",
                                     os.path.join(a_file, "sub")))
        self.assertIn("needs --out", self.cli_error(os.path.join(self.made.path, "cmp"), code=2))
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "bad")))

    def corrupted(self, name):
        d = os.path.join(self.tmp, "corrupt-" + name)
        shutil.copytree(self.exports["nn"], d)
        return d

    def test_corrupted_exports(self):
        from cmpflow import ModelError, models
        d = self.corrupted("truncated")
        pt = os.path.join(d, "model.pt")
        with open(pt, "rb") as f:
            data = f.read()
        with open(pt, "wb") as f:
            f.write(data[: len(data) // 2])
        with self.assertRaisesRegex(ModelError, "model.pt is truncated or not a torch file"):
            models.load(d)
        d = self.corrupted("version")
        meta = read_json(os.path.join(d, "model.json"))
        meta["version"] = 2
        with open(os.path.join(d, "model.json"), "w") as f:
            json.dump(meta, f)
        with self.assertRaisesRegex(ModelError, "has export version 2, this reader reads version 1"):
            models.load(d)
        d = self.corrupted("json")
        with open(os.path.join(d, "model.json"), "w") as f:
            f.write("{not json")
        with self.assertRaisesRegex(ModelError, "model.json is not valid JSON"):
            models.load(d)
        d = self.corrupted("shape")
        tensors = torch.load(os.path.join(d, "model.pt"))
        tensors["out.bias"] = torch.zeros(3)
        torch.save(tensors, os.path.join(d, "model.pt"))
        with self.assertRaisesRegex(ModelError, "tensor 'out.bias' has shape \\[3\\]"):
            models.load(d)
        with self.assertRaisesRegex(ModelError, "does not exist"):
            models.load(os.path.join(self.tmp, "nowhere"))


if __name__ == "__main__":
    unittest.main()

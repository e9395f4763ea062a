"""cmpflow.runs and cmpflow.run: the numbers example run through the CLI and its run directory
read back; the fixture's run directory (manifest, resolved graph, timings, the CSV tables its NN
training and CLL wrote) against what the run did; the CLI's failures as exceptions with its
stderr; bad run directories and tables."""

import os
import shutil
import unittest

import numpy as np

import fixture
import cmpflow
from cmpflow import runs

SOURCE = os.path.dirname(os.path.dirname(fixture.HERE))
NUMBERS = os.path.join(SOURCE, "graphs", "examples", "numbers.yaml")


class RunNumbers(unittest.TestCase):
    """cmpflow.run on graphs/examples/numbers.yaml, noise off, so every number is known."""

    @classmethod
    def setUpClass(cls):
        cls.out = fixture.scratch("numbers")
        cls.r = cmpflow.run(NUMBERS, set={"count": 50, "noise": 0.0}, threads=2, out=cls.out,
                              cache=fixture.scratch("numbers-cache"), binary=fixture.binary())

    def test_returns_the_opened_run_directory(self):
        r = self.r
        self.assertIsInstance(r, runs.Run)
        self.assertEqual(r.path, os.path.abspath(self.out))
        self.assertEqual((r.name, r.status), ("numbers", "ok"))
        self.assertEqual(r.manifest["args"], {"count": 50, "noise": 0.0})
        self.assertEqual(r.manifest["threads"], 2)
        self.assertEqual(r.manifest["command"],
                         "cmpflow run %s --set count=50 --set noise=0.0" % NUMBERS)
        self.assertEqual(list(r.nodes), ["range", "square", "summary", "report"])
        self.assertEqual(r.nodes["square"]["type"], "examples.Power")
        self.assertEqual(len(r.nodes["summary"]["key"]), 64)

    def test_resolved_graph(self):
        g = self.r.graph
        self.assertEqual(g["name"], "numbers")
        # The overrides are resolved into every param.
        self.assertEqual(g["nodes"]["range"]["params"],
                         {"count": 50, "start": 0.0, "step": 0.001, "noise": 0.0})
        self.assertEqual(g["nodes"]["square"]["inputs"], {"x": "range.x"})

    def test_timings(self):
        t = self.r.timings
        self.assertEqual(t.columns, ("node", "type", "status", "seconds", "ticks"))
        a = t.array()
        self.assertEqual(a.dtype["ticks"], np.int64)
        self.assertEqual(a.dtype["seconds"], np.float64)
        self.assertEqual(list(a["node"]), ["range", "square", "summary", "report"])
        self.assertEqual(list(a["ticks"]), [50, 50, 50, -1])
        self.assertTrue(np.all(a["seconds"] >= 0))
        self.assertEqual({r["status"] for r in t.records()}, {"ran"})

    def test_artifacts(self):
        files = self.r.artifacts("report")
        self.assertEqual([os.path.basename(f) for f in files], ["report.md"])
        with open(files[0]) as f:
            text = f.read()
        # mean of (0.001 i)^2 for i < 50 = 40425e-6 / 50.
        self.assertIn("| 50 | %.7g |" % (sum((0.001 * i) ** 2 for i in range(50)) / 50), text)
        self.assertEqual(self.r.artifacts("summary"), [])
        with self.assertRaises(KeyError) as cm:
            self.r.artifacts("sumary")
        self.assertIn("has no node 'sumary'; it has: range, square, summary, report",
                      str(cm.exception))
        self.assertEqual(self.r.tables, {})

    def test_reopened(self):
        again = runs.open(self.out)
        self.assertEqual(again.manifest, self.r.manifest)
        self.assertIn("[report] wrote %s" % os.path.join(self.out, "report", "report.md"),
                      again.log)


class CliErrors(unittest.TestCase):
    def test_invalid_graph_argument(self):
        with self.assertRaises(cmpflow.RunError) as cm:
            cmpflow.run(NUMBERS, set={"cout": 50}, out=fixture.scratch("bad-arg"),
                        binary=fixture.binary())
        e = cm.exception
        self.assertEqual(e.returncode, 2)
        self.assertIn("the graph has no argument 'cout' (did you mean 'count'?)", e.stderr)
        self.assertIn("did you mean 'count'?", str(e))
        self.assertIn("bad usage or an invalid graph", str(e))
        self.assertIsNone(e.run_dir)

    def test_failing_run(self):
        # train + val + test = 11 for 10 demonstrations: BuildDataset fails when it closes.
        with self.assertRaises(cmpflow.RunError) as cm:
            cmpflow.run(fixture.GRAPH, set={"cubes_5000.train": 7}, threads=2,
                        out=fixture.scratch("failing"), cache=fixture.scratch("failing-cache"),
                        binary=fixture.binary())
        e = cm.exception
        self.assertEqual(e.returncode, 1)
        self.assertIn("got 10 demonstrations, but train + val + test = 11", e.stderr)
        self.assertIn("the run failed (exit 1)", str(e))
        self.assertEqual(e.run_dir, fixture.scratch("failing"))
        failed = runs.open(e.run_dir)
        self.assertNotEqual(failed.status, "ok")
        self.assertEqual(failed.nodes["cubes_5000"]["status"], "failed")

    def test_timeout(self):
        with self.assertRaises(cmpflow.RunError) as cm:
            cmpflow.run(NUMBERS, set={"count": 10000000}, out=fixture.scratch("slow"),
                        cache=fixture.scratch("slow-cache"), binary=fixture.binary(),
                        timeout=0.5)
        self.assertIsNone(cm.exception.returncode)
        self.assertIn("it did not finish", str(cm.exception))
        self.assertIn("timed out after 0.5 s", cm.exception.stderr)

    def test_binary_not_found(self):
        missing = fixture.scratch("no-such-cmpflow")
        with self.assertRaises(cmpflow.BinaryNotFound) as cm:
            cmpflow.run(NUMBERS, binary=missing)
        self.assertIn(missing + " (the binary argument)", str(cm.exception))
        saved = os.environ.get("CMPFLOW_BIN")
        os.environ["CMPFLOW_BIN"] = missing
        try:
            with self.assertRaises(cmpflow.BinaryNotFound) as cm:
                runs.find_binary()
            self.assertIn(missing + " ($CMPFLOW_BIN)", str(cm.exception))
        finally:
            if saved is None:
                del os.environ["CMPFLOW_BIN"]
            else:
                os.environ["CMPFLOW_BIN"] = saved

    def test_set_values(self):
        cmd = runs.command("g.yaml", set={"a": 0.1, "b": True, "c": [1, 2.5], "d": "x y"},
                           threads=3, seed=7, binary=fixture.binary(), no_cache=True,
                           rerun=["n"])
        self.assertEqual(cmd[1:], ["run", "g.yaml", "--set", "a=0.1", "--set", "b=true",
                                   "--set", "c=[1, 2.5]", "--set", "d=x y", "--seed", "7",
                                   "--threads", "3", "--no-cache", "--rerun", "n", "--quiet"])


@fixture.requires_h5py
class FixtureRunDirectory(unittest.TestCase):
    """The fixture's run: its tables against the dataset and each other."""

    @classmethod
    def setUpClass(cls):
        cls.r = runs.open(fixture.run_dir())
        cls.ds = cmpflow.datasets.open(fixture.dataset_path())

    def test_manifest_and_graph(self):
        r = self.r
        self.assertEqual((r.name, r.status, r.manifest["seed"]), ("python-fixture", "ok", 22))
        self.assertEqual(set(r.nodes), set(r.graph["nodes"]))
        self.assertEqual(r.graph["nodes"]["reconstruct"]["params"],
                         {"samples": 30, "duration": 2.0})
        self.assertEqual(r.graph["nodes"]["cubes_5000_scenes"]["params"]["image_size"], 32)
        self.assertEqual(list(r.timings.column("node")), list(r.nodes))
        self.assertEqual(dict(zip(r.timings.column("node"), r.timings.column("ticks")))
                         ["reconstruct"], 10)

    def test_every_table(self):
        self.assertEqual(sorted(self.r.tables),
                         ["nn/curves.csv", "nn_cll/cll.csv", "nn_cll/cll_per_demo.csv"])
        with self.assertRaises(KeyError) as cm:
            self.r.table("nn/curve")
        self.assertIn("has no table 'nn/curve.csv'; it has: nn/curves.csv, nn_cll/cll.csv",
                      str(cm.exception))

    def test_cll_tables_against_the_dataset(self):
        per_demo = self.r.table("nn_cll/cll_per_demo").array()
        self.assertEqual(per_demo.dtype.names, ("index", "task", "cll"))
        self.assertEqual((per_demo.dtype["task"], per_demo.dtype["cll"]),
                         (np.dtype(np.int64), np.dtype(np.float64)))
        test = self.ds["test"]
        np.testing.assert_array_equal(per_demo["index"], np.arange(test.count))
        np.testing.assert_array_equal(per_demo["task"], test.tasks)
        [row] = self.r.table("nn_cll/cll").records()
        self.assertEqual((row["model"], row["split"], row["n"], row["W"]),
                         ("NN (fixture)", "test", test.count, test.weights_position.values.shape[1]))
        # The summary row is the per-demonstration column's mean and standard error.
        cll = per_demo["cll"]
        self.assertAlmostEqual(row["CLL per demonstration"], cll.mean(), places=4)
        self.assertAlmostEqual(row["CLL per demonstration stderr"],
                               cll.std(ddof=1) / np.sqrt(len(cll)), places=4)
        self.assertAlmostEqual(row["CLL per dim"], cll.mean() / row["W"], places=5)

    def test_restored_nodes_files_come_from_the_cache(self):
        # The fixture again, same cache: the dataset is restored, not copied into the run.
        again = cmpflow.run(fixture.GRAPH, threads=2, out=fixture.scratch("again"),
                            cache=fixture.cache_dir(), binary=fixture.binary())
        self.assertEqual(again.nodes["cubes_5000"]["status"], "restored")
        self.assertEqual(again.nodes["cubes_5000"]["key"], self.r.nodes["cubes_5000"]["key"])
        self.assertEqual(again.artifacts("cubes_5000"), [])
        self.assertEqual(again.tables, {})  # restored nodes write no artifacts
        [h5] = [f for f in again.files("cubes_5000") if f.endswith(".h5")]
        self.assertTrue(h5.startswith(fixture.cache_dir() + os.sep), h5)
        ds = again.dataset("cubes_5000")
        np.testing.assert_array_equal(ds["train"].images, self.ds["train"].images)
        np.testing.assert_array_equal(ds["test"].weights_force.values,
                                      self.ds["test"].weights_force.values)
        # The run that made it has it in its own directory.
        self.assertEqual(self.r.dataset("cubes_5000").path, fixture.dataset_path())
        # Opened without its cache, the message says where it looked and what to pass.
        with self.assertRaises(cmpflow.RunDirError) as cm:
            runs.open(again.path).files("cubes_5000")
        self.assertIn("node 'cubes_5000' of run %s was restored from the cache" % again.path,
                      str(cm.exception))
        self.assertIn("pass cache=", str(cm.exception))
        self.assertEqual(runs.open(again.path, cache=fixture.cache_dir()).files("cubes_5000"),
                         again.files("cubes_5000"))

    def test_curves(self):
        [row] = self.r.table("nn/curves.csv").records()
        self.assertEqual(row["epoch"], 1)
        self.assertTrue(np.isfinite(row["train_loss"]) and row["train_loss"] > 0)


class BadRunDirectories(unittest.TestCase):
    def test_missing(self):
        path = fixture.scratch("no-run")
        with self.assertRaises(cmpflow.RunDirError) as cm:
            runs.open(path)
        self.assertEqual(str(cm.exception), "run directory %s does not exist" % path)

    def test_not_a_run_directory(self):
        path = fixture.scratch("empty-dir")
        os.makedirs(path, exist_ok=True)
        with self.assertRaises(cmpflow.RunDirError) as cm:
            runs.open(path)
        self.assertIn("is not a run directory (it has no manifest.yaml)", str(cm.exception))

    def copy_run(self, name):
        path = fixture.scratch(name)
        shutil.copytree(fixture.run_dir(), path)
        return path

    def test_bad_manifest(self):
        path = self.copy_run("bad-manifest")
        with open(os.path.join(path, "manifest.yaml"), "w") as f:
            f.write("nodes: [unclosed\n")
        with self.assertRaises(cmpflow.RunDirError) as cm:
            runs.open(path)
        self.assertIn(os.path.join(path, "manifest.yaml") + " is not valid YAML", str(cm.exception))

    def test_missing_graph(self):
        path = self.copy_run("no-graph")
        os.remove(os.path.join(path, "graph.yaml"))
        with self.assertRaises(cmpflow.RunDirError) as cm:
            runs.open(path)
        self.assertIn("has no graph.yaml", str(cm.exception))

    def test_ragged_table(self):
        path = self.copy_run("ragged")
        with open(os.path.join(path, "nn_cll", "cll_per_demo.csv"), "a") as f:
            f.write("2,3\n")
        # The directory opens (a table is read when asked for: one bad file, e.g. from an older
        # build, does not hide the others); the bad table is an error that says where.
        r = runs.open(path)
        self.assertIn("nn_cll/cll_per_demo.csv", r.tables)
        with self.assertRaises(cmpflow.RunDirError) as cm:
            r.tables["nn_cll/cll_per_demo.csv"]
        self.assertIn("cll_per_demo.csv:4 has 2 fields, its header has 3", str(cm.exception))
        others = [k for k in r.tables if k != "nn_cll/cll_per_demo.csv"]
        for k in others:
            r.tables[k].array()


class Tables(unittest.TestCase):
    def test_types_quotes_and_missing_stderr(self):
        # As plugins/common/report's Table writes: quoted text, %.17g numbers, empty stderr.
        path = fixture.scratch("table.csv")
        with open(path, "w") as f:
            f.write('model,n,CLL,CLL stderr\n'
                    '"CMP, z ~ N(0, I)",8,-0.89611929787529843,0.070899278248110084\n'
                    'NN,8,1e-3,\n'
                    '"say ""hi""",-2,inf,nan\n')
        t = runs.read_table(path)
        self.assertEqual(t.types, (str, int, float, float))
        a = t.array()
        self.assertEqual(list(a["model"]), ["CMP, z ~ N(0, I)", "NN", 'say "hi"'])
        np.testing.assert_array_equal(a["n"], [8, 8, -2])
        self.assertEqual(a["CLL"][0], -0.89611929787529843)
        self.assertEqual(a["CLL"][2], np.inf)
        self.assertTrue(np.isnan(a["CLL stderr"][1]) and np.isnan(a["CLL stderr"][2]))
        self.assertEqual(t.records()[1], {"model": "NN", "n": 8, "CLL": 0.001,
                                          "CLL stderr": t.records()[1]["CLL stderr"]})


if __name__ == "__main__":
    unittest.main()

"""tools/table2_replicates.py on three fake run directories of graphs/table2-ablation.yaml (the
files a finished run writes: manifest.yaml, graph.yaml, timings.csv, table2/merged.csv as
eval.MergeTables writes it) with known success rates: the means, the spread between trainings,
the differences and their verdicts; runs that are not replicates of one graph, or the same
replicate twice, refused with the run named; the command line's output and --out."""

import importlib.util
import io
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest
from contextlib import redirect_stderr, redirect_stdout

HERE = os.path.dirname(os.path.abspath(__file__))
TOOL = os.path.join(os.path.dirname(os.path.dirname(HERE)), "tools", "table2_replicates.py")

_spec = importlib.util.spec_from_file_location("table2_replicates", TOOL)
tool = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tool)

ARGS = {"episodes": 300, "epochs": 30, "train": 5000, "objects": "cubes"}
# success % per replicate: CMP 76, 78, 80 (sd 2); CMP − LN 60, 57, 54 (sd 3); NN 40, 41, 42
# (sd 1); CMP − SAS − LN 38, 42, 40 (sd 2).
SUCCESS = {
    "NN": [40.0, 41.0, 42.0],
    "CMP − SAS − LN": [38.0, 42.0, 40.0],
    "CMP − LN": [60.0, 57.0, 54.0],
    "CMP": [76.0, 78.0, 80.0],
}


def binomial_se(p, n=300):
    return 100 * math.sqrt(p / 100 * (1 - p / 100) / n)


def make_run(path, replicate, index, seed=2024, args=None, graph="table2-ablation",
             status="ok", table_node="table2"):
    """A run directory as `cmpflow run graphs/table2-ablation.yaml --set replicate=k` leaves it;
    `index` picks each model's success % from SUCCESS. YAML written as JSON (a subset of it)."""
    os.makedirs(path)
    a = dict(ARGS if args is None else args)
    a["replicate"] = replicate
    nodes = {"table2": {"type": "eval.MergeTables", "seed": 1, "status": "ran", "key": "ab" * 32},
             "comparison": {"type": "eval.PaperComparison", "seed": 2, "status": "ran",
                            "key": "cd" * 32}}
    manifest = {"graph": graph, "seed": seed, "status": status, "args": a, "nodes": nodes,
                "command": "cmpflow run graphs/table2-ablation.yaml --set replicate=%d"
                % replicate}
    with open(os.path.join(path, "manifest.yaml"), "w", encoding="utf-8") as f:
        json.dump(manifest, f, ensure_ascii=False)
    with open(os.path.join(path, "graph.yaml"), "w", encoding="utf-8") as f:
        json.dump({"cmpflow": 1, "name": graph, "seed": seed, "args": a, "nodes": {}}, f)
    with open(os.path.join(path, "timings.csv"), "w", encoding="utf-8") as f:
        f.write("node,type,status,seconds,ticks\ntable2,eval.MergeTables,ran,0.01,-1\n")
    if table_node is None:
        return
    os.makedirs(os.path.join(path, table_node))
    name = {"table2": "merged.csv", "comparison": "comparison.csv"}[table_node]
    lines = ["model,episodes,success %,success % stderr,unfeasible %,unfeasible % stderr,"
             "wrong %,wrong % stderr"]
    for model, values in SUCCESS.items():
        p = values[index]
        lines.append("%s,300,%.17g,%.17g,10,1.7320508075688772,%.17g,2" % (
            model, p, binomial_se(p), 90 - p))
    with open(os.path.join(path, table_node, name), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")


class Table2Replicates(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="cmpflow-table2-replicates-")
        self.addCleanup(shutil.rmtree, self.tmp, True)
        # Given out of order: the result is sorted by replicate.
        self.dirs = []
        for rep, index in [(3, 2), (1, 0), (2, 1)]:
            d = os.path.join(self.tmp, "rep%d" % rep)
            make_run(d, rep, index)
            self.dirs.append(d)

    def error(self, dirs, pairs=None):
        with self.assertRaises(tool.ReplicateError) as cm:
            tool.aggregate(dirs, pairs)
        return str(cm.exception)

    def test_means_spread_and_binomial_errors(self):
        r = tool.aggregate(self.dirs)
        self.assertEqual(r["replicates"], [1, 2, 3])
        rows = {row["model"]: row for row in r["rows"]}
        self.assertEqual([row["model"] for row in r["rows"]], list(SUCCESS))
        self.assertEqual(rows["CMP"]["runs"], [76.0, 78.0, 80.0])
        self.assertAlmostEqual(rows["CMP"]["mean"], 78.0, places=12)
        self.assertAlmostEqual(rows["CMP"]["sd"], 2.0, places=12)
        self.assertAlmostEqual(rows["CMP − LN"]["mean"], 57.0, places=12)
        self.assertAlmostEqual(rows["CMP − LN"]["sd"], 3.0, places=12)
        self.assertAlmostEqual(rows["NN"]["sd"], 1.0, places=12)
        self.assertAlmostEqual(rows["CMP"]["binomial_se"],
                               sum(binomial_se(p) for p in SUCCESS["CMP"]) / 3, places=12)

    def test_differences_and_verdicts_in_the_papers_order(self):
        r = tool.aggregate(self.dirs)
        pairs = [(p["a"], p["b"]) for p in r["pairs"]]
        self.assertEqual(pairs, [("CMP", "CMP − LN"), ("CMP − LN", "NN"),
                                 ("NN", "CMP − SAS − LN")])
        cmp_ln, ln_nn, nn_sas = r["pairs"]
        # 78 − 57 = 21 points, SE sqrt(4/3 + 9/3) = 2.0817: holds.
        self.assertAlmostEqual(cmp_ln["difference"], 21.0, places=12)
        self.assertAlmostEqual(cmp_ln["se"], math.sqrt(13 / 3), places=12)
        self.assertTrue(cmp_ln["holds"])
        # 57 − 41 = 16, SE sqrt(9/3 + 1/3): holds.
        self.assertAlmostEqual(ln_nn["se"], math.sqrt(10 / 3), places=12)
        self.assertTrue(ln_nn["holds"])
        # 41 − 40 = 1, SE sqrt(1/3 + 4/3) = 1.29: 1 < 2.58, does not hold.
        self.assertAlmostEqual(nn_sas["difference"], 1.0, places=12)
        self.assertAlmostEqual(nn_sas["se"], math.sqrt(5 / 3), places=12)
        self.assertFalse(nn_sas["holds"])

    def test_pairs_given_and_a_claim_the_other_way(self):
        r = tool.aggregate(self.dirs, [("NN", "CMP")])
        self.assertEqual(len(r["pairs"]), 1)
        self.assertAlmostEqual(r["pairs"][0]["difference"], -37.0, places=12)
        self.assertFalse(r["pairs"][0]["holds"])
        self.assertIn("--pair names 'CMP-LN', which is no row of Table 2 (rows: NN, CMP − SAS − "
                      "LN, CMP − LN, CMP)", self.error(self.dirs, [("CMP", "CMP-LN")]))

    def test_markdown_and_the_command_line(self):
        out = os.path.join(self.tmp, "t2.md")
        p = subprocess.run([sys.executable, TOOL] + self.dirs + ["--out", out],
                           capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(out, encoding="utf-8") as f:
            self.assertEqual(f.read(), p.stdout)
        self.assertIn("**Table 2 over 3 trainings** (replicates 1, 2, 3)", p.stdout)
        self.assertIn("| model | success % (replicate 1) | success % (replicate 2) | "
                      "success % (replicate 3) | mean % | sd between trainings | "
                      "mean binomial SE |", p.stdout)
        self.assertIn("| CMP | 76.0 | 78.0 | 80.0 | 78.0 | 2.00 | %.2f |"
                      % (sum(binomial_se(v) for v in SUCCESS["CMP"]) / 3), p.stdout)
        self.assertIn("| CMP better than CMP − LN | 21.0 | 2.08 | holds |", p.stdout)
        self.assertIn("| NN better than CMP − SAS − LN | 1.0 | 1.29 | does not hold |", p.stdout)

    def test_the_comparison_table_when_merged_csv_is_absent(self):
        dirs = []
        for rep in (1, 2):
            d = os.path.join(self.tmp, "cmp%d" % rep)
            make_run(d, rep, rep - 1, table_node="comparison")
            dirs.append(d)
        r = tool.aggregate(dirs)
        self.assertAlmostEqual({x["model"]: x for x in r["rows"]}["CMP"]["mean"], 77.0)

    def test_refuses_runs_that_are_not_replicates(self):
        other_args = dict(ARGS, epochs=20)
        bad = os.path.join(self.tmp, "bad-args")
        make_run(bad, 4, 0, args=other_args)
        self.assertIn("run %s has epochs = 20, run %s has epochs = 30: replicates differ by "
                      "'replicate' only" % (bad, self.dirs[0]),
                      self.error([self.dirs[0], bad]))
        seed = os.path.join(self.tmp, "bad-seed")
        make_run(seed, 5, 0, seed=7)
        self.assertIn("run %s has seed 7 (manifest.yaml), run %s has 2024" % (seed, self.dirs[0]),
                      self.error([self.dirs[0], seed]))
        graph = os.path.join(self.tmp, "bad-graph")
        make_run(graph, 6, 0, graph="deploy")
        self.assertIn("run %s is of graph 'deploy'" % graph, self.error([self.dirs[0], graph]))

    def test_refuses_the_same_replicate_twice(self):
        again = os.path.join(self.tmp, "again")
        make_run(again, 1, 1)
        self.assertIn("runs %s and %s have the same replicate 1" % (self.dirs[1], again),
                      self.error(self.dirs + [again]))

    def test_refuses_unfinished_runs_missing_tables_and_a_single_run(self):
        running = os.path.join(self.tmp, "running")
        make_run(running, 7, 0, status="running")
        self.assertIn("run %s did not finish (status: running)" % running,
                      self.error([self.dirs[0], running]))
        os.unlink(os.path.join(running, "timings.csv"))  # as a run still going has none
        self.assertIn("run %s did not finish (status: running)" % running,
                      self.error([self.dirs[0], running]))
        empty = os.path.join(self.tmp, "no-table")
        make_run(empty, 8, 0, table_node=None)
        self.assertIn("run %s has no Table 2 CSV (looked for table2/merged.csv; "
                      "comparison/comparison.csv)" % empty, self.error([self.dirs[0], empty]))
        self.assertIn("needs at least two runs, got 1", self.error(self.dirs[:1]))
        missing = os.path.join(self.tmp, "missing")
        self.assertIn("run directory %s does not exist" % missing,
                      self.error([self.dirs[0], missing]))

    def test_command_line_errors_exit_1_with_the_message(self):
        err, out = io.StringIO(), io.StringIO()
        with redirect_stderr(err), redirect_stdout(out):
            code = tool.main([self.dirs[0], self.dirs[0]])
        self.assertEqual(code, 1)
        self.assertEqual(out.getvalue(), "")
        self.assertIn("table2_replicates: error: runs %s and %s have the same replicate 3"
                      % (self.dirs[0], self.dirs[0]), err.getvalue())


if __name__ == "__main__":
    unittest.main()

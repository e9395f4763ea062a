#!/usr/bin/python3
"""Table 2 over several trainings: the spread between trainings beside the binomial one.

    tools/table2_replicates.py RUN_DIR [RUN_DIR ...] [--pair A B]... [--out FILE.md]

Each RUN_DIR is a finished ``cmpflow run graphs/table2-ablation.yaml --set replicate=k``: the same
graph, seed and arguments but for ``replicate``, which re-seeds the trainings only, so the runs
differ by the trained models alone (the same scenes, targets and episodes). Table 2 is read from
the CSV the ``table2`` node (eval.MergeTables) wrote, ``table2/merged.csv``, else from
``comparison/comparison.csv`` (eval.PaperComparison) or ``report/table_1.csv`` (eval.Report).

For each model: its success % in each run, the mean over the k runs, the sample standard
deviation between runs (n - 1) and the mean of the runs' binomial standard errors. For each pair
A vs B (``--pair``, in the order given; default the paper's ranking CMP > CMP − LN > NN > CMP −
SAS − LN, pair by pair): the difference of the means and its standard error from the spread
between trainings, sqrt(sd_A² / k + sd_B² / k); the claim "A is better than B" holds when the
difference exceeds twice that standard error.

Prints the tables as Markdown; ``--out`` writes them to a file too (atomically).
"""

import argparse
import math
import os
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "python"))
from cmpflow import runs  # noqa: E402
from cmpflow.errors import Error as CmpflowError  # noqa: E402

# Where a run of graphs/table2-ablation.yaml keeps Table 2: (node id, file), first found wins.
TABLE_FILES = [("table2", "merged.csv"), ("comparison", "comparison.csv"),
               ("report", "table_1.csv")]
# The paper's ranking on the real Baxter (shared/reference/cmp-method.md, Table 2).
DEFAULT_PAIRS = [("CMP", "CMP − LN"), ("CMP − LN", "NN"), ("NN", "CMP − SAS − LN")]
SUCCESS = "success %"


class ReplicateError(Exception):
    """Runs that cannot be aggregated: unreadable, unfinished, or not replicates of one graph."""


def _table2(run):
    """The Table 2 CSV of one opened run directory (a cmpflow.runs.Table)."""
    tried = []
    for node, name in TABLE_FILES:
        if node not in run.nodes:
            continue
        tried.append("%s/%s" % (node, name))
        try:
            files = run.files(node)
        except CmpflowError as e:
            tried[-1] += " (%s)" % e
            continue
        for f in files:
            if os.path.basename(f) == name:
                return runs.read_table(f)
    raise ReplicateError("run %s has no Table 2 CSV (looked for %s); was its table2 node "
                         "restored from a cache that is gone? Rerun it with --rerun table2"
                         % (run.path, "; ".join(tried) or "nodes table2, comparison, report"))


def _open(path):
    try:
        run = runs.open(path)
    except CmpflowError as e:
        status = _status(path)
        if status not in (None, "ok"):  # a run still going has no timings.csv yet
            raise ReplicateError("run %s did not finish (status: %s); aggregate finished runs "
                                 "only" % (os.path.abspath(path), status)) from None
        raise ReplicateError(str(e)) from None
    if run.status != "ok":
        raise ReplicateError("run %s did not finish (status: %s); aggregate finished runs only"
                             % (run.path, run.status))
    return run


def _status(path):
    """The manifest's status of a run directory that cmpflow.runs cannot open, if readable."""
    try:
        import yaml
        with open(os.path.join(path, "manifest.yaml"), encoding="utf-8") as f:
            manifest = yaml.safe_load(f)
    except Exception:  # noqa: BLE001 - any failure: no status to report
        return None
    return manifest.get("status") if isinstance(manifest, dict) else None


def _check_replicates(opened):
    """Every run: the same graph name, seed and args apart from ``replicate``; replicates
    distinct. Returns the replicate numbers."""
    first = opened[0]
    reps = []
    for run in opened:
        args = run.manifest.get("args") or {}
        if "replicate" not in args:
            raise ReplicateError("run %s has no 'replicate' argument: not a run of "
                                 "graphs/table2-ablation.yaml" % run.path)
        reps.append(args["replicate"])
        if run.name != first.name:
            raise ReplicateError("run %s is of graph '%s', run %s of '%s': replicates must be "
                                 "runs of one graph" % (run.path, run.name, first.path, first.name))
        for where, mine, theirs in [("manifest.yaml", run.manifest, first.manifest),
                                    ("graph.yaml", run.graph or {}, first.graph or {})]:
            if mine.get("seed") != theirs.get("seed"):
                raise ReplicateError("run %s has seed %s (%s), run %s has %s: replicates differ "
                                     "by 'replicate' only" % (run.path, mine.get("seed"), where,
                                                              first.path, theirs.get("seed")))
        a = {k: v for k, v in args.items() if k != "replicate"}
        b = {k: v for k, v in (first.manifest.get("args") or {}).items() if k != "replicate"}
        for key in sorted(set(a) | set(b)):
            if a.get(key, "(unset)") != b.get(key, "(unset)"):
                raise ReplicateError("run %s has %s = %s, run %s has %s = %s: replicates differ "
                                     "by 'replicate' only" % (run.path, key, a.get(key, "(unset)"),
                                                              first.path, key,
                                                              b.get(key, "(unset)")))
    for i, r in enumerate(reps):
        for j in range(i):
            if reps[j] == r:
                raise ReplicateError("runs %s and %s have the same replicate %s: each training "
                                     "must be counted once" % (opened[j].path, opened[i].path, r))
    return reps


def _success(table, run):
    """model -> (success %, its binomial standard error) of one run's Table 2."""
    for col in ("model", SUCCESS):
        if col not in table.columns:
            raise ReplicateError("table %s of run %s has no column '%s'; it has: %s"
                                 % (table.path, run.path, col, ", ".join(table.columns)))
    out = {}
    for rec in table.records():
        p, se = rec[SUCCESS], rec.get(SUCCESS + " stderr", float("nan"))
        if not isinstance(p, (int, float)) or math.isnan(p):
            raise ReplicateError("table %s of run %s: row '%s' has success %% '%s', not a number"
                                 % (table.path, run.path, rec["model"], p))
        if not isinstance(se, (int, float)) or math.isnan(se):
            # no standard error written: sqrt(p (1 - p) / n), as eval.OutcomeTable computes it
            if not isinstance(rec.get("episodes"), (int, float)):
                raise ReplicateError("table %s of run %s: row '%s' has neither a success %% "
                                     "stderr nor an episodes count" % (table.path, run.path,
                                                                        rec["model"]))
            se = 100.0 * math.sqrt((p / 100.0) * (1 - p / 100.0) / rec["episodes"])
        out[str(rec["model"])] = (float(p), float(se))
    return out


def aggregate(run_dirs, pairs=None):
    """The replicates' Table 2: a dict with ``replicates`` (k numbers, sorted), ``rows`` (model,
    per-run success %, mean, sd, mean binomial SE) and ``pairs`` (a, b, difference, se, holds).
    Raises ReplicateError."""
    if len(run_dirs) < 2:
        raise ReplicateError("the spread between trainings needs at least two runs, got %d"
                             % len(run_dirs))
    opened = [_open(p) for p in run_dirs]
    reps = _check_replicates(opened)
    order = sorted(range(len(opened)), key=lambda i: reps[i])
    opened = [opened[i] for i in order]
    reps = [reps[i] for i in order]
    tables = [_success(_table2(r), r) for r in opened]
    models = list(tables[0])
    for run, t in zip(opened, tables):
        if set(t) != set(models):
            raise ReplicateError("run %s has the models %s, run %s has %s: replicates must have "
                                 "the same rows" % (run.path, ", ".join(t), opened[0].path,
                                                    ", ".join(models)))
    k = len(opened)
    rows, stats = [], {}
    for m in models:
        values = np.array([t[m][0] for t in tables])
        ses = np.array([t[m][1] for t in tables])
        mean, sd = float(values.mean()), float(values.std(ddof=1))
        stats[m] = (mean, sd)
        rows.append({"model": m, "runs": values.tolist(), "mean": mean, "sd": sd,
                     "binomial_se": float(ses.mean())})
    if pairs is None:
        pairs = [p for p in DEFAULT_PAIRS if p[0] in stats and p[1] in stats]
    out_pairs = []
    for a, b in pairs:
        for m in (a, b):
            if m not in stats:
                raise ReplicateError("--pair names '%s', which is no row of Table 2 (rows: %s)"
                                     % (m, ", ".join(models)))
        diff = stats[a][0] - stats[b][0]
        se = math.sqrt(stats[a][1] ** 2 / k + stats[b][1] ** 2 / k)
        out_pairs.append({"a": a, "b": b, "difference": diff, "se": se, "holds": diff > 2 * se})
    return {"replicates": reps, "runs": [r.path for r in opened], "rows": rows,
            "pairs": out_pairs}


def markdown(result):
    k = len(result["replicates"])
    lines = ["**Table 2 over %d trainings** (replicates %s)" % (
        k, ", ".join(str(r) for r in result["replicates"])), ""]
    head = (["model"] + ["success %% (replicate %s)" % r for r in result["replicates"]] +
            ["mean %", "sd between trainings", "mean binomial SE"])
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in result["rows"]:
        cells = ([row["model"]] + ["%.1f" % v for v in row["runs"]] +
                 ["%.1f" % row["mean"], "%.2f" % row["sd"], "%.2f" % row["binomial_se"]])
        lines.append("| " + " | ".join(cells) + " |")
    if result["pairs"]:
        lines += ["", "| claim | difference of means (points) | SE between trainings | "
                  "difference > 2 SE |", "|---|---|---|---|"]
        for p in result["pairs"]:
            lines.append("| %s better than %s | %.1f | %.2f | %s |" % (
                p["a"], p["b"], p["difference"], p["se"],
                "holds" if p["holds"] else "does not hold"))
    lines += ["", "sd: the sample standard deviation of the runs' success %% (n − 1); SE of a "
              "difference: sqrt(sd_a² / k + sd_b² / k) with k = %d; mean binomial SE: the mean of "
              "the runs' sqrt(p (1 − p) / n)." % k]
    return "\n".join(lines) + "\n"


def _write_atomic(path, text):
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".table2_replicates.")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dirs", nargs="+", metavar="RUN_DIR",
                    help="runs of graphs/table2-ablation.yaml with --set replicate=k")
    ap.add_argument("--pair", nargs=2, action="append", metavar=("A", "B"),
                    help="compare row A with row B (claim: A is better); repeatable, in order")
    ap.add_argument("--out", metavar="FILE.md", help="write the Markdown to this file too")
    args = ap.parse_args(argv)
    try:
        text = markdown(aggregate(args.run_dirs, [tuple(p) for p in args.pair]
                                  if args.pair else None))
        if args.out:
            _write_atomic(args.out, text)
    except (ReplicateError, OSError) as e:
        print("table2_replicates: error: %s" % e, file=sys.stderr)
        return 1
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

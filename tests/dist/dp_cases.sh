#!/usr/bin/env bash
# Data-parallel training (issue 21; docs/learning.md, "Data-parallel training") on loopback, one
# CTest test per case: bash dp_cases.sh CASE. graphs/tests/dp-train.yaml (a CMP, an NN and an LN
# with data_parallel: true) is trained on 1 rank and on 2 ranks (cmpflow launch -n 2): every
# model's parameters and buffers agree within the stated tolerance, with the same epochs and
# steps, exactly one checkpoint per model in rank 0's run directory, and rank 1's model equal to
# rank 0's bit for bit (the trainer compares their digests). Environment from CTest: CMPFLOW, SRC.
set -uo pipefail
case_name=$1
GRAPH=$SRC/graphs/tests/dp-train.yaml
# The tolerance: max |a - b| over a tensor, relative to max |a| of that tensor (the measured
# figures are in docs/learning.md).
REL_TOL=${REL_TOL:-1e-3}
# shellcheck source=case_env.sh
source "$(dirname "$0")/case_env.sh"
models="dp_cmp dp_nn dp_ln"

case $case_name in
train_1_vs_2)
  "$CMPFLOW" run "$GRAPH" --threads 1 --cache c1 --out one >out1.txt 2>&1
  expect_rc 0 $? out1.txt
  "$CMPFLOW" launch -n 2 -- run "$GRAPH" --threads 1 --cache c2 --out two >out2.txt 2>&1
  expect_rc 0 $? out2.txt
  # every model: rank 1's the same as rank 0's (the trainers' digests over both ranks)
  n=$(grep -c "data-parallel: the model is the same on all 2 ranks" out2.txt)
  [ "$n" -ge 3 ] || { cat out2.txt; fail "$n of 3 trainings say their ranks' models are equal"; }
  expect_in out1.txt "data-parallel: the model is the same on all 1 ranks"
  [ "$(find two -name '*.pt' | wc -l)" -eq 3 ] || { find two; fail "not one checkpoint per model"; }
  for m in $models; do
    [ "$(find two/$m -name '*.pt' | wc -l)" -eq 1 ] || fail "not exactly one checkpoint in two/$m"
    # the same epochs (the curves) and steps (the trainer's last line)
    cmp -s <(cut -d, -f1 one/$m/curves.csv) <(cut -d, -f1 two/$m/curves.csv) ||
      fail "$m: the epochs differ: $(cut -d, -f1 one/$m/curves.csv | tr '\n' ' ') vs $(cut -d, -f1 two/$m/curves.csv | tr '\n' ' ')"
    for r in one two; do
      "$CMPFLOW" export model $r/$m --out e_$r/$m >/dev/null 2>&1 || fail "export of $r/$m failed"
    done
  done
  for out in out1.txt out2.txt; do grep -o "over [0-9]* steps" $out | sort -u >steps_$out; done
  cmp -s steps_out1.txt steps_out2.txt ||
    fail "the steps differ: $(tr '\n' ' ' <steps_out1.txt) vs $(tr '\n' ' ' <steps_out2.txt)"
  /usr/bin/python3 - "$REL_TOL" $models <<'PY' || fail "the models of 1 and 2 ranks differ"
import sys, torch
tol = float(sys.argv[1])
ok = True
for m in sys.argv[2:]:
    a = torch.load(f"e_one/{m}/model.pt")
    b = torch.load(f"e_two/{m}/model.pt")
    if sorted(a) != sorted(b):
        print(f"{m}: the tensors' names differ"); ok = False; continue
    abs_max, rel_max, worst = 0.0, 0.0, ""
    for k in a:
        x, y = a[k].double(), b[k].double()
        d = (x - y).abs().max().item() if x.numel() else 0.0
        r = d / max(x.abs().max().item(), 1e-12) if x.numel() else 0.0
        abs_max = max(abs_max, d)
        if r > rel_max: rel_max, worst = r, k
    print(f"{m}: {len(a)} tensors, max |1 rank - 2 ranks| {abs_max:.3g}, "
          f"max relative {rel_max:.3g} ({worst}); tolerance {tol:g}")
    ok = ok and rel_max <= tol
sys.exit(0 if ok else 1)
PY
  ;;
*) fail "unknown case" ;;
esac
echo "ok ($case_name)"

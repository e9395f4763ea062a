#!/usr/bin/env bash
# Training throughput of cmpflow against its Python PyTorch peers, each network kind at its
# Table 2 shape (96 px, 32 channels, batch 64; the cmp and nn models on a frozen trunk from the
# LN), on 1 and 2 threads: PAIRS pairs alternated A B A B in one run, the median ratio per case.
#   tests/benchmarks/learning/train_vs_peer.sh [BUILD_DIR] [PAIRS]   (default: build 3)
# Ours: build/bin/train_steps, 3 epochs of 1024 synthetic demonstrations, its rate over its setup
# (a frozen trunk's features) and its steps, our whole data path included; the peer:
# torch_peers.py, 16 steps on tensors already in memory. Neither validates inside the timed part
# (ours: the whole training's rate, validation and checkpoints too, is in the last column).
# Both pin OpenBLAS to the thread count. Needs Debian's python3-torch (/usr/bin/python3).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-build}
pairs=${2:-3}
bin="$build/bin/train_steps"
py=${CMPFLOW_PEER_PYTHON:-/usr/bin/python3}
[ -x "$bin" ] || { echo "train_vs_peer: $bin not built (cmake --build $build --target train_steps)" >&2; exit 1; }
"$py" -c "import torch" 2>/dev/null || { echo "train_vs_peer: $py has no torch (apt-get install python3-torch)" >&2; exit 1; }
rate() { sed -n 's/.*"demos_per_s": \([0-9.e+]*\).*/\1/p'; }
median() { sort -g | awk '{v[NR]=$1} END {print (NR%2 ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2)}'; }
printf '%-10s %7s %12s %12s %8s %14s\n' kind threads "ours/s" "peer/s" ratio "ours, whole/s"
for threads in 1 2; do
  for kind in cmp cmp-nosas nn ln; do
    trunk=(--trunk); [ "$kind" = ln ] && trunk=()
    ours=() peer=() ratios=() whole=()
    for ((i = 0; i < pairs; i++)); do
      line=$(OPENBLAS_NUM_THREADS=$threads "$bin" "$kind" --size 96 --threads "$threads" \
          --train 1024 --val 128 --epochs 3 "${trunk[@]}")
      o=$(rate <<<"$line")
      whole+=("$(sed -n 's/.*"training_demos_per_s": \([0-9.e+]*\).*/\1/p' <<<"$line")")
      p=$(OPENBLAS_NUM_THREADS=$threads "$py" "$here/torch_peers.py" "$kind" --size 96 \
          --threads "$threads" "${trunk[@]}" | rate)
      ours+=("$o") peer+=("$p") ratios+=("$(awk -v a="$o" -v b="$p" 'BEGIN {print a / b}')")
    done
    printf '%-10s %7s %12.1f %12.1f %8.2f %14.1f\n' "$kind" "$threads" \
      "$(printf '%s\n' "${ours[@]}" | median)" "$(printf '%s\n' "${peer[@]}" | median)" \
      "$(printf '%s\n' "${ratios[@]}" | median)" "$(printf '%s\n' "${whole[@]}" | median)"
  done
done

# What every multi-rank test script starts with (sourced by dist_cases.sh and dp_cases.sh, after
# they set case_name): a fresh working directory removed at the end (with any rank still running),
# no inherited rank settings, a cache of its own, and the helpers the cases share.
work=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$work"' EXIT
cd "$work"
unset RANK WORLD_SIZE LOCAL_RANK MASTER_ADDR MASTER_PORT SLURM_PROCID SLURM_NTASKS \
  OMPI_COMM_WORLD_RANK OMPI_COMM_WORLD_SIZE CMPFLOW_DIST_TOKEN GLOO_SOCKET_IFNAME
export CMPFLOW_CACHE_DIR=$work/cache

fail() { echo "FAIL ($case_name): $*"; exit 1; }
now() { date +%s.%N; }
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
# expect_in FILE TEXT: the fixed string TEXT is in FILE.
expect_in() { grep -qF -- "$2" "$1" || { echo "--- $1:"; cat "$1"; fail "'$2' not in $1"; }; }
# expect_rc WANT GOT [OUTPUT-FILE, default out.txt]
expect_rc() { [ "$2" -eq "$1" ] || { cat "${3:-out.txt}" 2>/dev/null; fail "exit code $2, expected $1"; }; }
# within START SECONDS: the time since START is below SECONDS.
within() {
  local t; t=$(python3 -c "print(round($(now) - $1, 2))")
  echo "$case_name: $t s"
  python3 -c "import sys; sys.exit(0 if $t < $2 else 1)" || fail "took $t s (limit $2 s)"
}

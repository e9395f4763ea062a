#!/usr/bin/env bash
# The c10d cases of tests/dist (one CTest test per case: bash dist_cases.sh CASE). Ranks talk over
# loopback on ports free at run time. Every failure case must end within a few seconds; the
# elapsed time is printed and checked. Environment from CTest: CMPFLOW, PEER (dist_peer), SRC,
# TEST_PLUGINS (a directory with one more plugin).
set -uo pipefail
case_name=$1
GRAPH=$SRC/graphs/examples/numbers.yaml
# shellcheck source=case_env.sh
source "$(dirname "$0")/case_env.sh"

# run_ranks N ENV-OF-RANK-0 ENV-OF-RANK-1 ...: starts `cmpflow run GRAPH` per rank by hand (so
# each rank can differ), each writing rank<r>.txt; waits for all; returns the number that failed.
run_ranks() {
  local n=$1; shift
  local port; port=$(free_port)
  local pids=() r=0
  for spec in "$@"; do
    # shellcheck disable=SC2086
    env RANK=$r WORLD_SIZE=$n MASTER_ADDR=127.0.0.1 MASTER_PORT=$port \
      CMPFLOW_DIST_CONNECT_TIMEOUT=${CONNECT_TIMEOUT:-20} $spec >"rank$r.txt" 2>&1 &
    pids+=($!)
    r=$((r + 1))
  done
  local failed=0
  for p in "${pids[@]}"; do wait "$p" || failed=$((failed + 1)); done
  return $failed
}

case $case_name in
collectives_2|collectives_3)
  n=${case_name#collectives_}
  t0=$(now)
  "$CMPFLOW" launch -n "$n" -- "$PEER" collectives >out.txt 2>&1; expect_rc 0 $?
  for r in $(seq 0 $((n - 1))); do expect_in out.txt "rank $r: collectives ok"; done
  within "$t0" 20 ;;
run_local)
  "$CMPFLOW" run "$GRAPH" --no-cache --quiet >out.txt 2>err.txt; expect_rc 0 $?
  expect_in out.txt "summary                examples.Summary             ran"
  expect_in out.txt "run directory: runs/numbers/"
  if grep -q rank err.txt; then cat err.txt; fail "a one-process run talks of ranks"; fi ;;
run_2)
  "$CMPFLOW" launch -n 2 -- run "$GRAPH" --no-cache --quiet --explain >out.txt 2>&1; expect_rc 0 $?
  expect_in out.txt "rank 1 (host"
  expect_in out.txt "cmpflow: rank 1: done, ran 0 node(s) and 1000 shared tick(s)"
  expect_in out.txt "ticks shared by 2 ranks (tick t on rank t mod 2)"
  [ "$(grep -c '^graph numbers' out.txt)" -eq 1 ] || fail "rank 0 did not report the graph once"
  [ "$(ls runs/numbers | wc -l)" -eq 1 ] || fail "not exactly one run directory"
  # the same results as one process: every file of the run directory
  "$CMPFLOW" run "$GRAPH" --no-cache --quiet --out one >/dev/null 2>&1; expect_rc 0 $?
  "$CMPFLOW" launch -n 2 -- run "$GRAPH" --no-cache --quiet --out two >/dev/null 2>&1; expect_rc 0 $?
  "$SRC/tools/same-outputs.sh" one two "numbers on 2 ranks" || fail "1 and 2 ranks differ"
  grep -q "^world_size: 2" two/manifest.yaml || fail "the manifest does not record the world size" ;;
trace_2)
  # --trace on 2 ranks: one Chrome trace on rank 0 with a process track per rank, rank 1's
  # share of the shared ticks on its own track, and rank 1's progress lines naming it.
  "$CMPFLOW" launch -n 2 -- run "$GRAPH" --no-cache --out two --trace t.json >out.txt 2>&1
  expect_rc 0 $?
  expect_in out.txt "[rank 1: range] 500/500 (100%) ticks"
  python3 - t.json <<'PY' || fail "the merged trace"
import json, sys
ev = json.load(open(sys.argv[1]))["traceEvents"]
names = {e["pid"]: e["args"]["name"] for e in ev if e.get("ph") == "M"}
assert names == {1: "rank 0", 2: "rank 1"}, names
for pid in (1, 2):
    ticks = [e for e in ev if e.get("ph") == "X" and e["pid"] == pid and e["name"].startswith("range #")]
    assert len(ticks) == 500, (pid, len(ticks))
    assert all(int(e["name"].split("#")[1]) % 2 == pid - 1 for e in ticks), pid
print("merged trace: 2 process tracks, 500 ticks each")
PY
  ;;
shard_tiny_e2e)
  # the whole pipeline at toy size on 1, 2 and 3 ranks, each from an empty cache: every file of
  # the run directories byte-identical; then 2 ranks again on 2's cache restore everything.
  tiny=$SRC/graphs/tiny-e2e.yaml
  "$CMPFLOW" run "$tiny" --threads 1 --cache c1 --out one --quiet >out1.txt 2>&1; expect_rc 0 $?
  for n in 2 3; do
    "$CMPFLOW" launch -n $n -- run "$tiny" --threads 1 --cache c$n --out r$n --quiet --explain \
      >out$n.txt 2>&1; expect_rc 0 $?
    expect_in out$n.txt "ticks shared by $n ranks"
    "$SRC/tools/same-outputs.sh" one r$n "tiny-e2e on $n ranks" || fail "1 and $n ranks differ"
    [ -z "$(ls c$n/tmp 2>/dev/null)" ] || fail "the cache of $n ranks kept temporaries"
  done
  [ "$(ls r3/../ | grep -c '^r3$')" -eq 1 ] || fail "no run directory"
  "$CMPFLOW" launch -n 2 -- run "$tiny" --threads 1 --cache c2 --out again --quiet \
    >again.txt 2>&1; expect_rc 0 $?
  # what runs again (the uncacheable nodes) is what runs again in one process
  "$CMPFLOW" run "$tiny" --threads 1 --cache c1 --out again1 --quiet >again1.txt 2>&1
  expect_rc 0 $?
  ran() { grep -E "^  [a-z0-9_]+ +[a-zA-Z.]+ +ran " "$1" | awk '{print $1}'; }
  [ -n "$(ran again1.txt)" ] && [ "$(ran again1.txt)" = "$(ran again.txt)" ] ||
    fail "2 ranks ran other nodes than one process from the cache: $(ran again.txt | xargs)"
  "$SRC/tools/same-outputs.sh" --subset one again "tiny-e2e restored on 2 ranks" ||
    fail "the restored run differs" ;;
place_2)
  # four nodes with a declared cost of 5 s, each writing a file it emits and an artifact: two run
  # on rank 1; their files reach rank 0's run directory and cache; the results equal one
  # process's; a rerun restores them all.
  {
    printf 'cmpflow: 1\nname: placed\nnodes:\n'
    for k in 1 2 3 4; do
      printf '  make%s: {type: test.MakeFile, params: {text: "file %s"}}\n' $k $k
      printf '  read%s: {type: test.ReadFile, inputs: {file: make%s.file}}\n' $k $k
    done
    printf 'outputs: {a: read1.text, b: read2.text, c: read3.text, d: read4.text}\n'
  } > placed.yaml
  P=(--plugin-path "$TEST_PLUGINS")
  "$CMPFLOW" "${P[@]}" run placed.yaml --cache c1 --out one --quiet >out1.txt 2>&1; expect_rc 0 $?
  "$CMPFLOW" launch -n 2 -- "${P[@]}" run placed.yaml --cache c2 --out two --quiet --explain \
    >out.txt 2>&1; expect_rc 0 $?
  [ "$(grep -c 'test.MakeFile .*on rank 1 (estimated 5 s)' out.txt)" -eq 2 ] ||
    { cat out.txt; fail "not two of the four costly nodes on rank 1"; }
  expect_in out.txt "cmpflow: rank 1: done, ran 2 node(s)"
  "$SRC/tools/same-outputs.sh" one two "placed on 2 ranks" || fail "1 and 2 ranks differ"
  for k in 1 2 3 4; do
    [ -f two/make$k/extra.txt ] || fail "make$k's artifact is not in rank 0's run directory"
  done
  "$CMPFLOW" launch -n 2 -- "${P[@]}" run placed.yaml --cache c2 --out three --quiet \
    >again.txt 2>&1; expect_rc 0 $?
  [ "$(grep -c 'test.ReadFile .*restored' again.txt)" -eq 4 ] &&
    [ "$(grep -cE '^  [a-z0-9_]+ +[a-zA-Z.]+ +ran ' again.txt)" -eq 0 ] ||
    { cat again.txt; fail "the rerun did not restore the four results"; } ;;
file_ticks_2)
  # a shared stream whose packets carry files, its ticks mixed with file-less ones in the same
  # batches: on 2 ranks every tick's file reaches rank 0, in tick order, as in one process.
  {
    printf 'cmpflow: 1\nname: file_ticks\nnodes:\n'
    printf '  files: {type: test.FileTicks, params: {count: 40}}\n'
    printf '  join: {type: test.JoinFiles, inputs: {file: files.file}}\n'
    printf '  ticks: {type: test.SlowSource, params: {count: 200, ms: 0}}\n'
    printf '  sum: {type: test.Sum, inputs: {x: ticks.out}}\n'
    printf 'outputs: {text: join.text, sum: sum.sum, order: sum.order}\n'
  } > file_ticks.yaml
  P=(--plugin-path "$TEST_PLUGINS")
  "$CMPFLOW" "${P[@]}" run file_ticks.yaml --no-cache --out one --quiet >out1.txt 2>&1
  expect_rc 0 $?
  "$CMPFLOW" launch -n 2 -- "${P[@]}" run file_ticks.yaml --no-cache --out two --quiet \
    >out.txt 2>&1; expect_rc 0 $?
  expect_in out.txt "cmpflow: rank 1: done, ran 0 node(s) and 120 shared tick(s)"
  "$SRC/tools/same-outputs.sh" one two "file ticks on 2 ranks" || fail "1 and 2 ranks differ"
  [ "$(cat two/join/joined.txt)" = "$(for t in $(seq 0 39); do echo "tick $t of files"; done)" ] ||
    fail "the joined text is not every tick's file in tick order" ;;
shard_rank_killed)
  # rank 1 is killed while it runs its share of a stream's ticks: rank 0 exits 1 naming it, the
  # cache holds no partial entry, and a rerun on 2 ranks restores what had finished.
  printf 'cmpflow: 1\nname: slow\nnodes:\n  make: {type: test.MakeFile}\n  ticks: {type: test.SlowSource, params: {count: 600, ms: 50}}\n  sum: {type: test.Sum, inputs: {x: ticks.out}}\noutputs: {s: sum.sum, f: make.file}\n' > slow.yaml
  port=$(free_port)
  common=(MASTER_ADDR=127.0.0.1 MASTER_PORT=$port WORLD_SIZE=2 CMPFLOW_DIST_HEARTBEAT_TIMEOUT=3)
  for r in 0 1; do
    env "${common[@]}" RANK=$r "$CMPFLOW" --plugin-path "$TEST_PLUGINS" run slow.yaml \
      --cache cache --quiet >rank$r.txt 2>&1 &
    eval "r$r=$!"
  done
  for _ in $(seq 100); do grep -q "joined" rank1.txt && break; sleep 0.1; done
  sleep 3  # into its ticks (600 of 50 ms: 15 s on each rank)
  t0=$(now)
  kill -9 "$r1"
  wait "$r0"; expect_rc 1 $?
  within "$t0" 10
  expect_in rank0.txt "lost rank 1 (host"
  expect_in rank0.txt "last activity: node 'ticks' (test.SlowSource, tick"
  [ -z "$(ls cache/tmp 2>/dev/null)" ] || fail "the cache kept a partial entry: $(ls cache/tmp)"
  sed -i 's/ms: 50/ms: 1/' slow.yaml  # quicker ticks for the rerun (new keys for them only)
  "$CMPFLOW" launch -n 2 -- --plugin-path "$TEST_PLUGINS" run slow.yaml --cache cache --quiet \
    >again.txt 2>&1; expect_rc 0 $?
  expect_in again.txt "make                   test.MakeFile                restored" ;;
launch_usage)
  "$CMPFLOW" launch -n 0 -- run "$GRAPH" >out.txt 2>&1; expect_rc 2 $?
  expect_in out.txt "-n expects a number of ranks in [1, 256], got '0'"
  "$CMPFLOW" launch -n 2 >out.txt 2>&1; expect_rc 2 $?
  expect_in out.txt "needs -n N and a command after --"
  "$CMPFLOW" launch -n 2 -- /no/such/program >out.txt 2>&1; expect_rc 1 $?
  expect_in out.txt "rank 1: cannot start /no/such/program"
  expect_in out.txt "rank 0 (pid"
  expect_in out.txt "exited with code 127" ;;
rank_too_big|world_zero|rank_not_a_number|rank_without_world)
  case $case_name in
    rank_too_big) vars=(RANK=2 WORLD_SIZE=2); msg="RANK=2 is not below WORLD_SIZE=2: ranks are 0 to 1" ;;
    world_zero) vars=(RANK=0 WORLD_SIZE=0); msg="WORLD_SIZE='0': expected an integer in [1, 65536]" ;;
    rank_not_a_number) vars=(SLURM_PROCID=x SLURM_NTASKS=2); msg="SLURM_PROCID='x': expected an integer" ;;
    rank_without_world) vars=(OMPI_COMM_WORLD_RANK=1); msg="OMPI_COMM_WORLD_SIZE is not set but OMPI_COMM_WORLD_RANK is" ;;
  esac
  t0=$(now)
  env "${vars[@]}" MASTER_ADDR=127.0.0.1 "$CMPFLOW" run "$GRAPH" >out.txt 2>&1; expect_rc 2 $?
  expect_in out.txt "$msg"
  "$CMPFLOW" run "$GRAPH" --rank 3 --world-size 2 --master-addr 127.0.0.1 >out.txt 2>&1
  expect_rc 2 $?
  expect_in out.txt "--rank=3 is not below --world-size=2"
  within "$t0" 10 ;;
unreachable)
  port=$(free_port)
  t0=$(now)
  RANK=1 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=$port "$CMPFLOW" run "$GRAPH" \
    --dist-connect-timeout 2 >out.txt 2>&1; expect_rc 1 $?
  expect_in out.txt "error: rank 1 of 2: cannot reach the rendezvous at 127.0.0.1:$port (MASTER_ADDR:MASTER_PORT) within 2 s"
  within "$t0" 8
  t0=$(now)
  RANK=1 WORLD_SIZE=2 MASTER_ADDR=no-such-host.invalid CMPFLOW_DIST_CONNECT_TIMEOUT=2 \
    "$CMPFLOW" run "$GRAPH" >out.txt 2>&1; expect_rc 1 $?
  expect_in out.txt "cannot reach the rendezvous at no-such-host.invalid:29500"
  within "$t0" 8 ;;
duplicate_rank)
  t0=$(now)
  run_ranks 3 "$CMPFLOW run $GRAPH" "$CMPFLOW run $GRAPH" "$CMPFLOW run $GRAPH --rank 1 --world-size 3"
  [ $? -eq 3 ] || fail "not every rank failed"
  cat rank*.txt > out.txt
  expect_in out.txt "rank 1 is claimed by two processes"
  expect_in rank0.txt "stopped the run: rank 1 is claimed by two processes"
  within "$t0" 10 ;;
duplicate_rank0)
  port=$(free_port)
  env RANK=0 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=$port CMPFLOW_DIST_CONNECT_TIMEOUT=4 \
    "$PEER" idle >first.txt 2>&1 &
  for _ in $(seq 50); do python3 -c "import socket; socket.create_connection(('127.0.0.1', $port))" \
    2>/dev/null && break; sleep 0.1; done
  t0=$(now)
  env RANK=0 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=$port "$PEER" idle >out.txt 2>&1
  expect_rc 1 $?
  expect_in out.txt "rank 0 cannot host the rendezvous at 127.0.0.1:$port"
  expect_in out.txt "do two processes have rank 0?"
  within "$t0" 5
  wait
  expect_in first.txt "rank(s) 1 of 2 did not join within 4 s" ;;
graph_mismatch)
  t0=$(now)
  run_ranks 2 "$CMPFLOW run $GRAPH --set count=10" "$CMPFLOW run $GRAPH --set count=20"
  [ $? -eq 2 ] || fail "not both ranks failed"
  expect_in rank0.txt "rank 1 (host"
  expect_in rank0.txt "runs a different graph (hash "
  expect_in rank1.txt "rank 0 (host"
  expect_in rank1.txt "every rank must run the same graph file with the same --set"
  within "$t0" 10 ;;
plugin_mismatch)
  t0=$(now)
  run_ranks 2 "$CMPFLOW run $GRAPH" "$CMPFLOW --plugin-path $TEST_PLUGINS run $GRAPH"
  [ $? -eq 2 ] || fail "not both ranks failed"
  expect_in rank0.txt "loaded different plugins ("
  expect_in rank0.txt "install the same cmpflow build on every machine"
  within "$t0" 10 ;;
token_missing|token_different)
  odd=no-token; [ "$case_name" = token_different ] && odd=other-token
  t0=$(now)
  CMPFLOW_DIST_TOKEN=secret DIST_PEER_ODD_RANK=1 DIST_PEER_ODD=$odd \
    "$CMPFLOW" launch -n 2 -- "$PEER" collectives >out.txt 2>&1; expect_rc 1 $?
  if [ $odd = no-token ]; then
    expect_in out.txt "rank 0: error: CMPFLOW_DIST_TOKEN is set on this rank but not on rank 1 (host"
    expect_in out.txt "rank 1: error: CMPFLOW_DIST_TOKEN is set on rank 0 (host"
    expect_in out.txt "but not on this rank: set the same token on every rank (or on none)"
  else
    expect_in out.txt "gave a different CMPFLOW_DIST_TOKEN from this rank's"
  fi
  # the token itself is never printed
  if grep -q secret out.txt; then fail "the token appears in the output"; fi
  within "$t0" 10 ;;
killed_rank|killed_rank0)
  victim=2; [ $case_name = killed_rank0 ] && victim=0
  CMPFLOW_DIST_HEARTBEAT_TIMEOUT=3 "$CMPFLOW" launch -n 3 -- "$PEER" idle >out.txt 2>&1 &
  launcher=$!
  for _ in $(seq 100); do grep -q "rank $victim ready" out.txt && break; sleep 0.1; done
  pid=$(sed -n "s/^rank $victim ready pid //p" out.txt)
  [ -n "$pid" ] || { cat out.txt; fail "rank $victim did not start"; }
  sleep 1.5  # one heartbeat carries the victim's activity
  t0=$(now)
  kill -9 "$pid"
  wait $launcher; expect_rc 1 $?
  within "$t0" 10
  expect_in out.txt "rank $victim (pid $pid) was killed by signal 9"
  if [ $victim = 2 ]; then
    # each of ranks 0 and 1 names rank 2: found itself, or told by the other
    for r in 0 1; do
      grep -qE "^rank $r: lost: (rank [01] stopped the run: )?lost rank 2 \(host" out.txt ||
        { cat out.txt; fail "rank $r does not name rank 2"; }
    done
    expect_in out.txt "no heartbeat for"
    expect_in out.txt "last activity: waiting for rank 0 (idle scenario)"
  else
    for r in 1 2; do expect_in out.txt "rank $r: lost: lost rank 0 (host"; done
    expect_in out.txt "which hosts the rendezvous store"
  fi ;;
rank_fails)
  t0=$(now)
  "$CMPFLOW" launch -n 3 -- "$PEER" fail >out.txt 2>&1; expect_rc 1 $?
  for r in 0 2; do
    expect_in out.txt "rank $r: error: rank 1 stopped the run: rank 1 (host"
  done
  expect_in out.txt "failed: the fail scenario's failure"
  within "$t0" 12 ;;
launch_sigterm)
  "$CMPFLOW" launch -n 2 -- "$PEER" idle >out.txt 2>&1 &
  launcher=$!
  for _ in $(seq 100); do [ "$(grep -c ready out.txt)" -eq 2 ] && break; sleep 0.1; done
  t0=$(now)
  kill -TERM $launcher
  wait $launcher; expect_rc 143 $?
  within "$t0" 5
  for r in 0 1; do expect_in out.txt "rank $r (pid"; done
  expect_in out.txt "was killed by signal 15" ;;
oversized)
  t0=$(now)
  "$CMPFLOW" launch -n 2 -- "$PEER" oversized >out.txt 2>&1; expect_rc 1 $?
  expect_in out.txt "rank 0: oversized refused"
  expect_in out.txt "rank 1: error: rank 0 stopped the run: rank 0 (host"
  expect_in out.txt "failed: refused an oversized message"
  within "$t0" 8 ;;
run_rank_killed)
  # rank 0 runs a node that waits until the run stops; rank 1 is killed: rank 0's heartbeat
  # watcher stops the executor and rank 0 exits 1 naming rank 1.
  printf 'cmpflow: 1\nname: stall\nnodes:\n  stall: {type: test.Stall}\n' > stall.yaml
  port=$(free_port)
  common=(MASTER_ADDR=127.0.0.1 MASTER_PORT=$port WORLD_SIZE=2 CMPFLOW_DIST_HEARTBEAT_TIMEOUT=3)
  env "${common[@]}" RANK=0 "$CMPFLOW" --plugin-path "$TEST_PLUGINS" run stall.yaml --no-cache \
    >rank0.txt 2>&1 &
  r0=$!
  env "${common[@]}" RANK=1 "$CMPFLOW" --plugin-path "$TEST_PLUGINS" run stall.yaml --no-cache \
    >rank1.txt 2>&1 &
  r1=$!
  for _ in $(seq 100); do grep -q "joined" rank1.txt && break; sleep 0.1; done
  sleep 1.5
  t0=$(now)
  kill -9 $r1
  wait $r0; expect_rc 1 $?
  within "$t0" 10
  expect_in rank0.txt "error: rank 0: lost rank 1 (host"
  expect_in rank0.txt "last activity: waiting for the other ranks" ;;
run_rank0_fails)
  # rank 0's graph fails: rank 1 exits 1 at once with rank 0's error.
  printf 'cmpflow: 1\nname: fails\nnodes:\n  boom: {type: test.Fail, params: {message: kaput}}\n' > fails.yaml
  t0=$(now)
  "$CMPFLOW" launch -n 2 -- --plugin-path "$TEST_PLUGINS" run fails.yaml --no-cache >out.txt 2>&1
  expect_rc 1 $?
  expect_in out.txt "error: rank 1: rank 0 stopped the run: rank 0 (host"
  expect_in out.txt "kaput"
  within "$t0" 10 ;;
*) fail "unknown case" ;;
esac
echo "ok: $case_name"

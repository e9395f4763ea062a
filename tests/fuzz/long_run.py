#!/usr/bin/env python3
# The long fuzzing run (docs/reliability.md), by CPU time: the harnesses of the sanitizer tree in
# turn, ROUND s of wall time each, one process at a time at nice 19 (one core), until each has used
# TARGET s of CPU or DEADLINE (epoch s) passes. A finding ends a round; its input is kept in
# DIR/<name>/ (crash-*, timeout-*, oom-*) and the next round goes on. Resumable: the totals
# (CPU s, wall s, executions, findings) are kept in DIR/state.json.
#   DEADLINE=$(( $(date +%s) + 3600 )) tests/fuzz/long_run.py
# Environment: CMPFLOW_FUZZ_LONG_DIR (DIR, default /tmp/cmpflow-fuzz-long), CMPFLOW_FUZZ_BIN (the
# harnesses, default build-sanitize/bin/fuzz), LD_LIBRARY_PATH (a copy of build-sanitize/lib when
# the tree is rebuilt during the run).
import os, resource, subprocess, sys, time, json, re
SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
T = os.environ.get('CMPFLOW_FUZZ_LONG_DIR', '/tmp/cmpflow-fuzz-long')
BIN = os.environ.get('CMPFLOW_FUZZ_BIN', SRC + '/build-sanitize/bin/fuzz')
TARGET = float(os.environ.get('TARGET', 900))
ROUND = int(os.environ.get('ROUND', 120))
DEADLINE = float(os.environ['DEADLINE'])
names = ['graph_fuzz', 'cache_entry_fuzz', 'dataset_fuzz', 'archive_fuzz']
env = dict(os.environ, ASAN_OPTIONS='detect_leaks=1',
           UBSAN_OPTIONS='print_stacktrace=1:halt_on_error=1')
state_file = T + '/state.json'
state = json.load(open(state_file)) if os.path.exists(state_file) else {
    n: {'cpu': 0.0, 'wall': 0.0, 'execs': 0, 'rounds': 0, 'findings': []} for n in names}
os.makedirs(T, exist_ok=True)
for n in names:
    os.makedirs(f'{T}/{n}/corpus', exist_ok=True)
    subprocess.run(f'cp -n {SRC}/tests/fuzz/corpus/{n}/* {T}/{n}/corpus/ 2>/dev/null', shell=True)
subprocess.run(f"for f in $(cd {SRC} && find graphs -name '*.yaml'); do cp -n {SRC}/$f {T}/graph_fuzz/corpus/seed-$(echo $f | tr / _); done", shell=True)
while time.time() < DEADLINE:
    todo = [n for n in names if state[n]['cpu'] < TARGET]
    if not todo: break
    for n in todo:
        if time.time() >= DEADLINE: break
        s = state[n]; s['rounds'] += 1
        log = f"{T}/{n}/log.{s['rounds']}"
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.time()
        with open(log, 'w') as out:
            rc = subprocess.call(['nice', '-n', '19', f'{BIN}/{n}', f'{T}/{n}/corpus',
                                  f'-max_total_time={ROUND}', '-timeout=25', '-rss_limit_mb=2560',
                                  '-max_len=65536', f'-artifact_prefix={T}/{n}/', '-print_final_stats=1'],
                                 stdout=out, stderr=subprocess.STDOUT,
                                 env=dict(env, CMPFLOW_FUZZ_SEED_OUT=f'{T}/{n}/corpus'))
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        s['cpu'] += (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
        s['wall'] += time.time() - t0
        text = open(log, errors='replace').read()
        m = re.search(r'stat::number_of_executed_units: (\d+)', text)
        if m: s['execs'] += int(m.group(1))
        if rc != 0:
            s['findings'].append({'round': s['rounds'], 'rc': rc, 'log': log,
                                  'what': '\n'.join(l for l in text.splitlines()
                                                    if 'ERROR' in l or 'finding' in l or 'runtime error' in l or 'SUMMARY' in l)[:2000]})
        json.dump(state, open(state_file, 'w'), indent=1)
json.dump(state, open(state_file, 'w'), indent=1)
print('done', time.ctime())

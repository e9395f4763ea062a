# What the sdk tests share (sourced): an environment without cmpflow's variables — the installed
# tree must find everything by itself — a scratch folder removed at exit, and the checks' helpers.
#   . "$(dirname "$0")/common.sh"; sdk_scratch cmpflow-NAME     (sets $work)
unset CMPFLOW_BUILD_DIR CMPFLOW_SOURCE_DIR CMPFLOW_PLUGIN_PATH CMPFLOW_DATA_DIR CMPFLOW_GRAPH_PATH \
      CMPFLOW_SCENE_OBJECTS CMPFLOW_CACHE_DIR
fail() { echo "FAIL: $*" >&2; exit 1; }
expect_in() {  # expect_in FILE TEXT WHAT
  grep -qF -- "$2" "$1" || { cat "$1" >&2; fail "$3: no '$2' in the output above"; }
}
lap() { echo "$1 ($(( $(date +%s) - t0 )) s)"; t0=$(date +%s); }  # a step's time since the last
sdk_scratch() {
  work=$(mktemp -d "/tmp/$1.XXXXXX")
  trap 'rm -rf "$work"' EXIT
}

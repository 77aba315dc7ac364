# tests/suite.sh -- sourced by tests/integ/run.sh and tests/tui/run.sh: the tree and the
# build a suite tests, and one test file run in its own temporary directory.
#
# Sets top (the tree, two folders above the script that sources this) and build
# (SAREC_BUILD, default build, made absolute); exports SAREC, SAREC_BUILD, SAREC_TOP and
# OPENBLAS_NUM_THREADS=1 for the tests; pass, fail and failed count what suite_run ran.
top=$(cd "$(dirname "$0")/../.." && pwd)
build=${SAREC_BUILD:-build}
case $build in /*) ;; *) build=$top/$build ;; esac
export SAREC="$build/bin/sarec" SAREC_BUILD="$build" SAREC_TOP="$top"
export OPENBLAS_NUM_THREADS=1
pass=0; fail=0; failed=""

# Run after each test, before its time is taken; a suite may define its own.
suite_after() { :; }

# suite_run TEST TAG LINES [COMMAND...]: run TEST (*.py with Debian's /usr/bin/python3,
# else sh; COMMAND, e.g. timeout 60, before the interpreter) in a new directory
# /tmp/sarec-TAG-XXXXXX, its output in a log there; then "[  PASSED  ] name (Ns)", or
# "[  FAILED  ] ..." with the last LINES lines of the log.  The directory is removed.
suite_run() {
  t=$1 tag=$2 lines=$3; shift 3
  name=$(basename "$t")
  dir=$(mktemp -d "/tmp/sarec-$tag-XXXXXX")
  start=$(date +%s)
  case $t in
    *.py) (cd "$dir" && "$@" /usr/bin/python3 "$t") > "$dir/log" 2>&1 ;;
    *)    (cd "$dir" && "$@" sh "$t") > "$dir/log" 2>&1 ;;
  esac
  rc=$?
  suite_after
  secs=$(( $(date +%s) - start ))
  if [ $rc -eq 0 ]; then
    pass=$((pass + 1)); echo "[  PASSED  ] $name (${secs}s)"
  else
    fail=$((fail + 1)); failed="$failed $name"
    echo "[  FAILED  ] $name (exit $rc, ${secs}s); last lines:"
    tail -n "$lines" "$dir/log" | sed 's/^/    /'
  fi
  rm -rf "$dir"
}

# suite_end LABEL: "LABEL failures: ..." if any failed, then "LABEL: N passed, N failed";
# true when none failed.
suite_end() {
  [ -n "$failed" ] && echo "$1 failures:$failed"
  echo "$1: $pass passed, $fail failed"
  [ $fail -eq 0 ]
}

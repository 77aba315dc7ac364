#!/bin/sh
# Integration tests: run every tests/integ/t_*.sh and t_*.py (or only those named:
# run.sh t_swmr.py t_sigkill) against the built binary, each in its own temporary
# directory, and close with "N passed, N failed".
# Environment: SAREC_BUILD (default build).  Python tests use Debian's /usr/bin/python3.
top=$(cd "$(dirname "$0")/../.." && pwd)
build=${SAREC_BUILD:-build}
case $build in /*) ;; *) build=$top/$build ;; esac
export SAREC="$build/bin/sarec" SAREC_BUILD="$build" SAREC_TOP="$top"
export PYTHONPATH="$top/tests/integ:$top/tools${PYTHONPATH:+:$PYTHONPATH}"
export OPENBLAS_NUM_THREADS=1
pass=0; fail=0; failed=""
if [ $# -eq 0 ]; then
  set -- "$top"/tests/integ/t_*.sh "$top"/tests/integ/t_*.py
else # names, with or without the extension
  for a; do
    shift
    case $a in *.py|*.sh) set -- "$@" "$top/tests/integ/${a##*/}" ;;
      *) set -- "$@" "$top/tests/integ/${a##*/}".py "$top/tests/integ/${a##*/}".sh ;; esac
  done
fi
for t; do
  [ -f "$t" ] || continue
  name=$(basename "$t")
  dir=$(mktemp -d /tmp/sarec-integ-XXXXXX)
  start=$(date +%s)
  case $t in
    *.py) (cd "$dir" && /usr/bin/python3 "$t") > "$dir/log" 2>&1 ;;
    *)    (cd "$dir" && sh "$t") > "$dir/log" 2>&1 ;;
  esac
  rc=$?
  secs=$(( $(date +%s) - start ))
  if [ $rc -eq 0 ]; then
    pass=$((pass + 1)); echo "[  PASSED  ] $name (${secs}s)"
  else
    fail=$((fail + 1)); failed="$failed $name"
    echo "[  FAILED  ] $name (exit $rc, ${secs}s); last lines:"; tail -n 25 "$dir/log" | sed 's/^/    /'
  fi
  rm -rf "$dir"
done
[ $((pass + fail)) -eq 0 ] && { echo "integration: no such test"; exit 1; }
[ -n "$failed" ] && echo "integration failures:$failed"
echo "integration: $pass passed, $fail failed"
[ $fail -eq 0 ]

#!/bin/sh
# Integration tests: run every tests/integ/t_*.sh and t_*.py (or only those named:
# run.sh t_swmr.py t_sigkill) against the built binary, each in its own temporary
# directory, and close with "N passed, N failed".
# Environment: SAREC_BUILD (default build).  Python tests use Debian's /usr/bin/python3.
. "$(dirname "$0")/../suite.sh"
export PYTHONPATH="$top/tests/integ:$top/tools${PYTHONPATH:+:$PYTHONPATH}"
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
  [ -f "$t" ] && suite_run "$t" integ 25
done
[ $((pass + fail)) -eq 0 ] && { echo "integration: no such test"; exit 1; }
suite_end integration

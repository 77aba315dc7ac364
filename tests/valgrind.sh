#!/bin/sh
# Run a representative set of sarec commands under valgrind (memcheck, full leak check) and
# report each: "valgrind: N passed, N failed".  `make valgrind`; not part of `make test`
# (a few minutes).  Leaks inside system libraries are suppressed in tests/valgrind.supp
# (one commented entry each); leaks in sarec's code are never suppressed.
# Environment: SAREC_BUILD (default build).
top=$(cd "$(dirname "$0")/.." && pwd)
build=${SAREC_BUILD:-build}
case $build in /*) ;; *) build=$top/$build ;; esac
S="$build/bin/sarec"
P="$build/lib/sarec/plugins/typsec.so"
S4T="$build/share/sarec/plants/s4t-ballasted.plant"
LAW="$build/share/sarec/laws/SarecFSS_B_m080q095_v1.law"
export OPENBLAS_NUM_THREADS=1 SAREC_BUILD="$build" PYTHONPATH="$top/tests/integ:$top/tools"
command -v valgrind > /dev/null || { echo "valgrind: not installed (apt-get install valgrind)"; exit 1; }
dir=$(mktemp -d /tmp/sarec-valgrind-XXXXXX)
cd "$dir" || exit 1
pass=0; fail=0; failed=""

# vg NAME ARGS...: run sarec ARGS under valgrind; fail on a memcheck error or a leak
vg() {
  name=$1; shift
  start=$(date +%s)
  valgrind -q --leak-check=full --show-leak-kinds=definite,indirect,possible \
    --errors-for-leak-kinds=definite,indirect,possible --error-exitcode=3 \
    --suppressions="$top/tests/valgrind.supp" --log-file="$name.vg" "$S" "$@" > "$name.out" 2>&1
  rc=$?
  secs=$(( $(date +%s) - start ))
  if [ $rc -eq 3 ] || [ -s "$name.vg" ]; then
    fail=$((fail + 1)); failed="$failed $name"
    echo "[  FAILED  ] $name (exit $rc, ${secs}s): sarec $*"; sed 's/^/    /' "$name.vg" | head -60
  elif [ $rc -ne 0 ]; then
    fail=$((fail + 1)); failed="$failed $name"
    echo "[  FAILED  ] $name (sarec exit $rc, ${secs}s): sarec $*"; tail -n 5 "$name.out" | sed 's/^/    /'
  else
    pass=$((pass + 1)); echo "[  PASSED  ] $name (${secs}s)"
  fi
}

cp "$top/laws/SarecFSS_B_m080q095_v1.txt" law.txt
/usr/bin/python3 - <<'PY'
import sarectest as st
st.random_plant("p.plant", [4.0], [0.02], st.S4T_HT_INPUTS, [st.chan("FB4Z", "g", "up", "ACCEL")])
PY
cat > small.plan <<PLAN
base --plant $P --mach 0.5 --duration 0.2 --excite noise:FLAP:0.3:1-20
q 30 50
seeds 0 1
PLAN

vg run_open run --plant "$P" --mach 0.5 --q 40 --excite logsweep:FLAP:1:0.5-20 --duration 0.5 --out open.h5 --quiet
vg run_closed run --plant "$S4T" --mach 0.8 --q 95 --law1 "$LAW" --set cmd_fdbk=closed --turb dryden \
  --at 0.2:cmd_fdbk=open --duration 0.4 --out closed.h5 --quiet
vg run_file run --set act=ideal --plant p.plant --point 0,0 --duration 0.3 --excite sine:HT:1:2 --out file.h5 --quiet
vg info_record info open.h5
vg info_plant info "$S4T"
vg info_plugin info "$P"
vg law_pack law pack law.txt -o law.law
vg law_show law show law.law
vg flutter flutter "$P" --mach 0.5
vg psd psd open.h5 --block 256 --csv
vg rms rms closed.h5
vg batch batch small.plan -j 1 --quiet
# a record whose writer was killed in SWMR mode: read as a SWMR reader
"$S" run --set act=ideal --plant p.plant --point 0,0 --duration 30 --pace 1 --excite sine:HT:1:2 \
  --out killed.h5 --quiet & kpid=$!
sleep 1.5; kill -KILL $kpid; wait $kpid 2>/dev/null
vg info_killed info killed.h5
vg rms_killed rms killed.h5
vg frf frf open.h5 --input FLAPPOS --output TSTEZ --block 256 --analytic --csv
vg stability stability "$S4T" --law "$LAW" --mach 0.8 --q-from 0 --q-to 100 --q-step 50 --no-refine --csv
cd /
rm -rf "$dir"
[ -n "$failed" ] && echo "valgrind failures:$failed"
echo "valgrind: $pass passed, $fail failed"
[ $fail -eq 0 ]

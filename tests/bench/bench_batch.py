"""`sarec batch` throughput (report only): a 36-case plan, 6 seeds x 3 q x 2 laws, 30 s
cases at 1 kHz, on the S4T ballasted set (build/share/sarec/plants/s4t-ballasted.plant;
Mach 0.8, q 30/40/50 psf, CMD loop closed, Dryden turbulence) or, without it, on the
example plant typsec (Mach 0.5, q 20/30/40).  Reports, at -j 1 and -j 2: the wall time,
cases per minute and the scaling; then the per-case overhead beyond the simulation: the
same 36 cases at 0.001 s (process fork, plant-set load, record creation, the record check
and the metrics) beside one whole `sarec run` process of 0.001 s and of 30 s.

Environment: SAREC (the binary), SAREC_BUILD (default: the binary's ../).  Best of 1
(each number is one run: the 2 cores may be shared)."""
import os
import subprocess
import time

import numpy as np

import sarecfiles
import sarectest as st

build = os.environ.get("SAREC_BUILD") or os.path.join(os.path.dirname(os.path.abspath(st.SAREC)), "..")
s4t = os.path.join(build, "share/sarec/plants/s4t-ballasted.plant")
if os.path.exists(s4t):
    plant, cond, qs, std = s4t, "--mach 0.8", "30 40 50", "S4T"
else:
    plant, cond, qs, std = os.path.join(build, "lib/sarec/plugins/typsec.so"), "--mach 0.5", \
        "20 30 40", "typsec"


def first_accel(stdname):
    """The first feedback accelerometer (name, unit, sign) of the channel standard."""
    path = os.path.join(build, f"share/sarec/standards/{stdname.lower()}.std")
    for line in open(path):
        w = line.split()
        if len(w) > 4 and w[1] == "ACCEL" and w[4] == "fb":
            return w[0], w[2], w[3]
    return ("TSTEZ", "g", "up")


name, unit, sign = first_accel(std)
for tag, gain in (("a", 0.002), ("b", -0.001)):
    text = sarecfiles.text_form(
        designer="Bench", function="FSS", configuration="B", design_mach=0.8, design_q_psf=40.0,
        version="v1", poc="bench", release_date="2026-12-15", standard=std, states=["x1"],
        sensors=[dict(name=name, unit=unit, sign=sign, description="")],
        controls=[dict(name="FLAPCMD", unit="deg", sign="ted", description="")],
        A=np.array([[-50.0]]), B=np.array([[50.0]]), C=np.array([[gain]]), D=np.array([[0.0]]))
    with open(f"{tag}.txt", "w") as fh:
        fh.write(text)
    st.run("law", "pack", f"{tag}.txt", "-o", f"{tag}.law")


def plan(path, duration):
    with open(path, "w") as fh:
        fh.write(f"base --plant {plant} {cond} --duration {duration} --turb dryden "
                 "--set cmd_fdbk=closed\n"
                 f"q {qs}\nlaw1 a.law b.law\nseeds count 6\n"
                 f"metrics rms:{name} peak:@POS,@RAT sat\n")


def batch(planfile, jobs, out):
    t0 = time.perf_counter()
    p = subprocess.run([st.SAREC, "batch", planfile, "-j", str(jobs), "--out-dir", out, "--quiet"],
                       capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode:
        print(p.stdout + p.stderr)
    return wall, p.stdout.strip().splitlines()[-1] if p.stdout.strip() else p.stderr.strip()


plan("b30.plan", 30)
plan("b0.plan", 0.001)
print(f"bench_batch: {os.path.basename(plant)}, 36 cases (6 seeds x 3 q x 2 laws), 30 s each")
res = {}
for j in (1, 2):
    wall, line = batch("b30.plan", j, f"d30-j{j}")
    res[j] = wall
    print(f"  -j {j}: {wall:7.2f} s wall, {36 / wall * 60:6.1f} cases/min, "
          f"{wall / 36:.3f} s per case   ({line})")
print(f"  scaling -j 2 vs -j 1: {res[1] / res[2]:.2f}x (ideal 2.00x on 2 idle cores)")
for j in (1, 2):
    wall, line = batch("b0.plan", j, f"d0-j{j}")
    print(f"  overhead: 36 cases of 0.001 s at -j {j}: {wall:.2f} s, {wall / 36 * 1000:.0f} ms per case")


def run_once(duration):
    t0 = time.perf_counter()
    subprocess.run([st.SAREC, "run", "--plant", plant, *cond.split(), "--q", qs.split()[1],
                    "--duration", str(duration), "--turb", "dryden", "--law1", "a.law",
                    "--set", "cmd_fdbk=closed", "--out", "one.h5", "--force", "--quiet"], check=True)
    return time.perf_counter() - t0


r0 = min(run_once(0.001) for _ in range(3))
r30 = min(run_once(30) for _ in range(3))
print(f"  one `sarec run` process: 0.001 s case {r0 * 1000:.0f} ms, 30 s case {r30:.3f} s "
      f"(best of 3); simulation alone ~{(r30 - r0):.3f} s per 30 s case")
print(f"  batch -j 1 per case minus the simulation: {(res[1] / 36 - (r30 - r0)) * 1000:.0f} ms")

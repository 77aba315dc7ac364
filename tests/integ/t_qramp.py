"""t_qramp.py -- `sarec run --q-ramp Q0:Q1:T`: q from 0.8 to 1.2 x the open-loop flutter q
(from `sarec flutter --csv`) over 20 s, then held, with Dryden turbulence.

  * a constant ramp (Q0:Q0:T) is the same run as --q Q0 --integrator dense, sample for
    sample (the ramp machinery changes nothing by itself);
  * the QBAR channel follows the ramp to the re-form step (0.25 psf), monotonic, ends at Q1;
    /config records the ramp and the dense integrator;
  * closed loop with the shipped M 0.95 SISO FSS law: completes 30 s, bounded;
  * open loop: diverges, after the ramp has crossed the flutter boundary.
"""
import h5py
import numpy as np

import sarectest as st
import t_stability as ts

qf = ts.flutter_q(0.95)
q0, q1, T = 0.8 * qf, 1.2 * qf, 20.0
path, law = ts.siso_fss(0.95)
ramp = f"{q0}:{q1}:{T}"
base = ["--plant", ts.PLANT, "--mach", 0.95, "--turb", "dryden", "--force", "--diverge-limit", 100]


def load(p, names):
    with h5py.File(p, "r") as f:
        a = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
        c = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f["config"].attrs.items()}
        return a, c, {n: f["channels"][n][:] for n in names if n in f["channels"]}


# constant ramp == fixed q, dense
st.run("run", *base, "--q-ramp", f"{q0}:{q0}:5", "--duration", 3, "--out", "c1.h5")
st.run("run", *base, "--q", q0, "--integrator", "dense", "--duration", 3, "--out", "c2.h5")
_, _, x1 = load("c1.h5", ["NIBAFTZ", "SGRUB"])
_, _, x2 = load("c2.h5", ["NIBAFTZ", "SGRUB", "QBAR"])
assert "QBAR" not in x2
assert np.array_equal(x1["NIBAFTZ"], x2["NIBAFTZ"]) and np.array_equal(x1["SGRUB"], x2["SGRUB"])

st.run("run", *base, "--q-ramp", ramp, "--duration", 30, "--law1", path, "--set",
       "cmd_fdbk=closed", "--out", "cl.h5")
a, c, s = load("cl.h5", ["QBAR", "NIBAFTZ", "HTPOS"])
print("closed loop:", a["outcome"], "config q_ramp", c["q_ramp"], c["integrator"])
assert a["outcome"] == "completed"
assert c["q_ramp"] == f"{q0:.10g}:{q1:.10g}:{T:.10g}" and "dense" in c["integrator"]
# the command line carries repr(q): parsed back to the same double, or within an ulp
st.close(c["q_ramp_from_psf"], q0, 1e-15, 0, "q_ramp_from_psf")
st.close(c["q_ramp_to_psf"], q1, 1e-15, 0, "q_ramp_to_psf")
t = np.arange(len(s["QBAR"])) * 1e-3
want = np.where(t >= T, q1, q0 + (q1 - q0) * t / T)
dev = np.abs(s["QBAR"] - want).max()
print(f"QBAR: {s['QBAR'][0]:.3f} .. {s['QBAR'][-1]:.3f} psf, max |QBAR - ramp| {dev:.4f} psf, "
      f"{len(np.unique(s['QBAR']))} models")
# within the re-form step (0.25 psf) of the ramp, to rounding of q (~ulps of q1)
assert dev <= 0.25 + 1e-12 * q1 and np.all(np.diff(s["QBAR"]) >= 0) and s["QBAR"][-1] == q1
acc = np.abs(s["NIBAFTZ"])
print(f"closed loop NIBAFTZ max {acc[:5000].max():.3f} g (0-5 s), {acc[25000:].max():.3f} g "
      f"(25-30 s); HT max {np.abs(s['HTPOS']).max():.3f} deg")
assert acc[25000:].max() < 3 * acc[:5000].max()

p = st.run("run", *base, "--q-ramp", ramp, "--duration", 60, "--out", "ol.h5", check=False)
a, c, s = load("ol.h5", ["QBAR"])
tc = T * (qf - q0) / (q1 - q0)
print(f"open loop: {a['outcome']} at {a.get('diverged_at_s')} s ({a.get('diverged_channel')}); "
      f"the ramp crosses {qf:.2f} psf at {tc:.2f} s")
assert a["outcome"] == "diverged" and a["diverged_at_s"] > tc
k = int(round(a["diverged_at_s"] * 1000))
assert s["QBAR"][k] > qf
print("ok")

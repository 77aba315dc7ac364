"""t_sigma.py -- `sarec sigma` against numpy: the singular values of I + L(e^{jwh}) of the
loop built independently in t_stability.py (broken at the controls and at the sensors),
to 1e-7 of the largest sigma (sarec's Hessenberg response and numpy's solve differ by up to
~3e-9 of it, depending on the OpenBLAS kernel); and for the SISO FSS law the link to the margins: min over w of |1 + L| equals
1 / max |S| (S = 1 / (1 + L)), is at most |1 - 10^(-GM/20)| and 2 sin(|PM| / 2), and the
q with the smaller sigma_min is the one with the smaller gain margin.
"""
import csv
import io

import numpy as np

import sarecfiles
import sarectest as st
import t_stability as ts


def sigma(path, q, at, fmin, fmax, n):
    out = st.run("sigma", ts.PLANT, "--law", path, "--mach", 0.95, "--q", q, "--at", at,
                 "--fmin", fmin, "--fmax", fmax, "--points", n, "--csv").stdout
    r = list(csv.DictReader(io.StringIO(out)))
    return (np.array([float(x[k]) for x in r]) for k in ("freq_hz", "sigma_min", "sigma_max"))


pl = sarecfiles.read_plant(ts.PLANT)
qf = ts.flutter_q(0.95)
q = 0.9 * qf
cases = [ts.siso_fss(0.95)] + ts.shipped(lambda d: len(d["controls"]) > 1 or len(d["sensors"]) > 2)
for path, law in cases:
    parts = ts.loop_parts(pl, law, 0.95, q)
    for at, ABC in (("controls", ts.loop_u(parts)), ("sensors", ts.loop_y(parts))):
        f, smin, smax = sigma(path, q, at, 0.5, 100, 40)
        L = ts.frf(*ABC, f)
        k = L.shape[1]
        s = np.array([np.linalg.svd(np.eye(k) + x, compute_uv=False) for x in L])
        # L = C (zI - A)^-1 B through ~100 states whose B and C scales differ widely:
        # the two programs' sums (and OpenBLAS kernels: Haswell vs Prescott) differ by up to
        # ~3e-9 of the largest sigma (the 2x2 sensor loop); 1e-7 leaves margin, and a
        # wrong loop (a sign, a factor) is off by O(1)
        sig = np.concatenate([smin, smax])
        st.close(smin, s[:, -1], 1e-7, 0, f"{law['name']} at the {at} ({k}x{k}): sigma_min",
                 scale=np.abs(sig).max())
        st.close(smax, s[:, 0], 1e-7, 0, f"{law['name']} at the {at} ({k}x{k}): sigma_max")

# SISO: sigma_min, sensitivity and margins
path, law = ts.siso_fss(0.95)
res = {}
for qq in (0.6 * qf, 1.2 * qf):
    f, smin, _ = sigma(path, qq, "controls", 0.1, 499, 3000)
    L = ts.frf(*ts.loop_u(ts.loop_parts(pl, law, 0.95, qq)), f)[:, 0, 0]
    Smax = np.abs(1 / (1 + L)).max()
    r = ts.rows(st.run("stability", ts.PLANT, "--law", path, "--mach", 0.95, "--q-from", qq,
                       "--q-to", qq, "--q-step", 1, "--csv").stdout)[0]
    gm, pm = float(r["gain_margin_db"]), float(r["phase_margin_deg"])
    m = smin.min()
    print(f"q {qq:.2f}: min sigma {m:.6f} at {f[np.argmin(smin)]:.3f} Hz, 1/max|S| "
          f"{1 / Smax:.6f}; GM {gm:.3f} dB -> |1 - 10^(-GM/20)| = "
          f"{abs(1 - 10 ** (-gm / 20)):.6f}; PM {pm:.2f} deg -> 2 sin(|PM|/2) = "
          f"{2 * np.sin(np.radians(abs(pm)) / 2):.6f}")
    st.close(m, 1 / Smax, 1e-7, 0, f"q {qq:.2f}: min sigma vs 1 / max |S|")  # as above
    # bounds (the margins' points are on the curve whose minimum m is): slack 1e-6
    # relative for the margins' printed digits and the root finders' tolerances
    gb, pb = abs(1 - 10 ** (-gm / 20)), 2 * np.sin(np.radians(abs(pm)) / 2)
    assert m <= gb * (1 + 1e-6) and m <= pb * (1 + 1e-6), (m, gb, pb)
    res[qq] = (m, abs(gm))
(m1, g1), (m2, g2) = res.values()
assert (m1 < m2) == (g1 < g2), res
print("ok")

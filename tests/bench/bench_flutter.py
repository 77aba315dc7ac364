"""Whole-process time of `sarec flutter PLANT --csv` over every Mach of a plant set (best of
5).  The plant: the generated S4T set build/share/sarec/plants/s4t-ballasted.plant when it
exists, else a synthetic 306-point set (6 Mach x 51 q, 0..500 psf) of 120 states: 60 modes
between 1 and 60 Hz, stiffened with q, one losing damping with q (flutter inside the grid),
mixed by a fixed dense similarity transform so A is dense."""
import os
import subprocess
import time

import numpy as np

import sarecfiles
import sarectest as st

real = os.path.join(os.path.dirname(os.path.abspath(st.SAREC)), "../share/sarec/plants/s4t-ballasted.plant")
if os.path.exists(real):
    path = real
else:
    path = "flutter-bench.plant"
    rng = np.random.default_rng(4)
    freqs = np.sort(rng.uniform(1, 60, 60))
    zetas = rng.uniform(0.01, 0.05, 60)
    mach, q = np.linspace(0.5, 1.0, 6, endpoint=False), np.linspace(0, 500, 51)
    T = np.eye(120) + 0.1 * rng.normal(size=(120, 120))
    Ti = np.linalg.inv(T)
    B, C, D = rng.normal(size=(120, 3)), rng.normal(size=(2, 120)), np.zeros((2, 3))
    outs = [st.chan("NIBAFTZ", "g", "up", "ACCEL"), st.chan("FB4Z", "g", "up", "ACCEL")]
    models = []
    for im, M in enumerate(mach):
        for qq in q:
            z = zetas.copy()
            z[10] = 0.03 - 0.0001 * qq * (1 + im)        # flutter between 50 and 300 psf
            models.append((T @ st.modal_A(freqs * (1 + 0.0005 * qq), z) @ Ti, B, C, D))
    sarecfiles.write_plant(path, "flutter_bench", "synthetic", "nobody", "bench", "S4T", mach, q,
                           [f"x{i}" for i in range(120)], st.S4T_HT_INPUTS, outs, models,
                           binary=True)


def once():
    t0 = time.perf_counter()
    p = subprocess.run([st.SAREC, "flutter", path, "--csv"], check=True, capture_output=True, text=True)
    return time.perf_counter() - t0, p.stdout


runs = [once() for _ in range(5)]
best = min(t for t, _ in runs)
out = runs[0][1].splitlines()
print(f"sarec flutter: {path} ({len(out) - 1} Mach), whole process best of 5 {best:.3f} s "
      f"(target <= 1 s)")
for l in out:
    print("   ", l)

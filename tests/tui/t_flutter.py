"""The status panel's open-loop flutter q at the shown Mach and the margin q/qf: at 80x24,
typsec at M 0.5 shows the q of `sarec flutter typsec.so --mach 0.5 --csv` (to the two
decimals shown) and q/qf of the current q; a Mach change recomputes it."""
import csv
import io
import re
import subprocess

import tuitest as tt


def flutter_q(mach):
    out = subprocess.run([tt.SAREC, "flutter", tt.PLANT, "--mach", str(mach), "--csv"],
                         check=True, capture_output=True, text=True).stdout
    return float(next(csv.DictReader(io.StringIO(out)))["q_psf"])


tt.pack_laws()
t = tt.Tui(tt.run_args(), name="fl")
m, s = t.wait(r"^Mach 0\.500  q 40\.0 psf  \(grid point 2,8\)  flutter ([0-9.]+) psf  q/qf ([0-9.]+)")
print(s)
qf = flutter_q(0.5)


def shown(text, want):
    """A value the panel shows to two decimals: within the rounding (0.005) of the CLI's,
    with 1e-9 of it for the two processes' computations (their eigenvalue sums may order
    differently), so a value on a rounding boundary may round either way."""
    assert abs(float(text) - want) <= 0.005 + 1e-9 * abs(want), (text, want)


shown(m.group(1), qf)
shown(m.group(2), 40 / qf)
assert all(len(l) <= 80 for l in s.splitlines())

# another Mach and q: recomputed for the new Mach
t.keys(":")
t.wait(r"^:$")
t.type("--mach 0.7 --q 20")
t.keys("Enter")
qf7 = flutter_q(0.7)
m, s = t.wait(r"^Mach 0\.700  q 20\.0 psf .*flutter ([0-9.]+) psf  q/qf ([0-9.]+)")
shown(m.group(1), qf7)
shown(m.group(2), 20 / qf7)
print("M 0.7:", m.group(0))
t.keys("q")
t.kill()
print("ok")

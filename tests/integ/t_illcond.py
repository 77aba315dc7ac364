"""Numerical guards at load (issue 9): a plant whose A is finite but so large that the RK4
step map overflows is refused before the run starts, with one line naming the grid point and
the cause (not a "diverged at t=0.001 s" record); a NaN in a plant or a law is refused too
(t_bad_input.py, t_bad_law.py), and a Tustin pole at 2/h by law.c's rcond check."""
import os

import numpy as np

import sarecfiles
import sarectest as st

outs = [st.chan("FB4Z", "g", "up", "ACCEL")]
A = st.modal_A([4.0], [0.02])
A[1, 0] = -1e200
B = np.array([[0, 0, 0], [1, 0, 0.0]])
C = np.array([[1.0, 0]])
D = np.zeros((1, 3))
sarecfiles.write_plant("huge.plant", "huge", "ill-conditioned test plant", "nobody", "test", "S4T",
                       [0.5], [0.0, 100.0], ["x0", "x1"], st.S4T_HT_INPUTS, outs,
                       [(A, B, C, D), (st.modal_A([4.0], [0.02]), B, C, D)])
for extra in (["--point", "0,0"], ["--mach", "0.5", "--q", "50"]):
    p = st.run("run", "--set", "act=ideal", "--plant", "huge.plant", *extra, "--duration", "0.2",
               "--out", "x.h5", check=False)
    err = p.stderr.strip()
    print(f"exit {p.returncode}: {err}")
    assert p.returncode == 1 and len(err.splitlines()) == 1, err
    assert "RK4 step map is not finite" in err and "Mach 0.5" in err, err
    assert not os.path.exists("x.h5")
# the well-conditioned grid point of the same set runs
st.run("run", "--set", "act=ideal", "--plant", "huge.plant", "--point", "0,1", "--duration", "0.2",
       "--out", "ok.h5", "--quiet")
print("ok")

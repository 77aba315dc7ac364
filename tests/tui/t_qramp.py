"""A q ramp typed on the `:` line reaches the engine: `:--q-ramp 20:40:1 --duration 2`
then a start gives a record whose QBAR channel rises from 20 to 40 psf over the
first second and holds, and whose /config names the ramp; a later `--q` cancels it."""
import numpy as np

import sarectest as st
import tuitest as tt

tt.pack_laws()
t = tt.Tui(tt.run_args(), name="qr")
t.wait(r"^SYS2 ")
t.keys(":")
t.wait(r"^:$")
t.type("--q-ramp 20:40:1 --duration 2 --out qr.h5")
t.keys("Enter")
t.wait(r"/ 2\.00 s")
t.keys("r")
t.wait(r"^Run (completed|diverged)")
with tt.h5_wait("qr.h5") as f:
    q = f["channels/QBAR"][:]
    ramp = f["config"].attrs["q_ramp"]
    ramp = ramp.decode() if isinstance(ramp, bytes) else ramp
print(f"QBAR {q[0]:.3f} .. {q[900]:.3f} .. {q[-1]:.3f} psf; q_ramp {ramp!r}")
# the model is re-formed every 0.25 psf: QBAR within 0.3 psf of the ramp (1.5 % of 20),
# and at its end q1 itself (to rounding)
st.close(q[0], 20.0, 0.015, 0, "QBAR at 0 s")
st.close(q[-1], 40.0, 1e-14, 0, "QBAR at the end")
assert np.all(np.diff(q) >= 0)
st.close(q[500], 30.0, 0.01, 0, "QBAR at 0.5 s")
assert ramp != "none"
t.keys(":")
t.wait(r"^:$")
t.type("--q 30 --out qr2.h5")
t.keys("Enter")
t.wait(r"q 30\.0 psf")
t.keys("r")
t.wait(r"^Run (completed|diverged)")
with tt.h5_wait("qr2.h5") as f:
    assert "QBAR" not in f["channels"], "a later --q cancels the ramp"
print("ok")
t.keys("q")
t.kill()

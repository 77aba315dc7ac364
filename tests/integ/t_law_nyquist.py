"""Numerical guards on a control law at load (issue 9): Tustin without prewarping misplaces a
pole by about (pi^2/12) (f/fN)^2 (fN the Nyquist frequency of the run rate), so the law
host refuses a law whose fastest pole is at or above fN/4 (about 5% off), and one whose
Tustin map I - (h/2) A is ill-conditioned.  One check in law.c serves `sarec run` (and so
the TUI and batch, which share the engine), `sarec stability`/`sigma` and `sarec law
pack`/`show`: one line naming the law file, the pole in Hz and the Nyquist frequency,
exit 1, no record written (an existing one left as it was).  A pole just below fN/4
runs; the refused law runs at a rate that puts its pole below a quarter of Nyquist."""
import os

import numpy as np

import sarecfiles
import sarectest as st

PLANT = os.path.join(os.environ["SAREC_BUILD"], "lib/sarec/plugins/typsec.so")
S4T = os.path.join(os.environ["SAREC_BUILD"], "share/sarec/plants/s4t-ballasted.plant")
META = dict(designer="Test", function="FSS", configuration="B", design_mach=0.5,
            design_q_psf=40.0, version="v1", poc="tests", release_date="2026-12-15",
            standard="typsec")
SENS = [dict(name="TSTEZ", unit="g", sign="up", description="trailing edge")]
CTL = [dict(name="FLAPCMD", unit="deg", sign="ted", description="flap")]


def law_mats(f_roll=None, zeta=0.7):
    """A 4 Hz band-pass (2 states) and, with f_roll (Hz), a second-order roll-off filter
    there (2 more states): the fast pole under test."""
    w0 = 2 * np.pi * 4.0
    A = np.array([[0.0, 1.0], [-w0 * w0, -2 * 0.5 * w0]])
    B = np.array([[0.0], [1.0]])
    C = np.array([[0.0, 0.1]])
    if f_roll is not None:
        w = 2 * np.pi * f_roll
        A = np.block([[A, np.zeros((2, 2))],
                      [np.zeros((2, 2)), np.array([[0.0, 1.0], [-w * w, -2 * zeta * w]])]])
        B = np.vstack([B, [[0.0], [w * w]]])
        C = np.hstack([C, [[1e-3, 0.0]]])
    return A, B, C, np.zeros((1, 1))


def write(path, **kw):
    A, B, C, D = law_mats(**kw)
    sarecfiles.write_law(path, **META, states=[f"x{i}" for i in range(len(A))], sensors=SENS,
                         controls=CTL, A=A, B=B, C=C, D=D)


def text(path, **kw):
    A, B, C, D = law_mats(**kw)
    with open(path, "w") as fh:
        fh.write(sarecfiles.text_form(**META, states=[f"x{i}" for i in range(len(A))],
                                      sensors=SENS, controls=CTL, A=A, B=B, C=C, D=D))


def run(law, *extra, out="r.h5"):
    return st.run("run", "--plant", PLANT, "--mach", "0.5", "--q", "40", "--law1", law,
                  "--duration", "0.2", "--out", out, "--force", "--quiet", *extra, check=False)


def refused(p, *want):
    err = p.stderr.strip()
    print(f"exit {p.returncode}: {err}")
    assert p.returncode == 1, p.returncode
    assert len(err.splitlines()) == 1, err
    for w in want:
        assert w in err, (w, err)
    return err


# ---- just below a quarter of Nyquist (125 Hz at 1 kHz): runs
write("r120.law", f_roll=120.0)
p = run("r120.law", out="keep.h5")
assert p.returncode == 0, p.stderr
before = open("keep.h5", "rb").read()

# ---- at 130 Hz (0.26 fN, 5% off): refused by `sarec run`, no record, the old one kept
write("r130.law", f_roll=130.0)
err = refused(run("r130.law", out="keep.h5"), "r130.law: field 'A'", "(130 Hz)",
              "25% of the Nyquist frequency 500 Hz", "rate 1000 Hz", "raise the rate above")
assert open("keep.h5", "rb").read() == before, "the existing record changed"
refused(run("r130.law", out="new.h5"), "r130.law", "130 Hz")
assert not os.path.exists("new.h5")
# ... and as SYS2
p = st.run("run", "--plant", PLANT, "--mach", "0.5", "--q", "40", "--law2", "r130.law",
           "--duration", "0.2", "--out", "new.h5", check=False)
refused(p, "r130.law", "130 Hz")
# at 2 kHz (Nyquist 1000 Hz, a quarter 250 Hz) the same law runs
p = run("r130.law", "--rate", "2000", out="fast.h5")
assert p.returncode == 0, p.stderr
assert os.path.exists("fast.h5")

# ---- a pole beyond Nyquist (600 Hz, lightly damped) and a real pole at -4000 rad/s
write("r600.law", f_roll=600.0, zeta=0.05)
refused(run("r600.law"), "r600.law", "(600 Hz)", "Nyquist frequency 500 Hz")
A, B, C, D = law_mats()
A = np.block([[A, np.zeros((2, 1))], [np.zeros((1, 2)), np.array([[-4000.0]])]])
sarecfiles.write_law("real.law", **META, states=["x0", "x1", "x2"], sensors=SENS, controls=CTL,
                     A=A, B=np.vstack([B, [[4000.0]]]), C=np.hstack([C, [[1e-3]]]), D=D)
refused(run("real.law"), "real.law", "(636.6 Hz)", "Nyquist frequency 500 Hz")

# ---- an ill-conditioned Tustin map with slow poles (-10, -20 rad/s): A is so far from
# normal that I - (h/2) A has rcond ~ 1e-17
sarecfiles.write_law("illc.law", **META, states=["x0", "x1"], sensors=SENS, controls=CTL,
                     A=np.array([[-10.0, 1e12], [0.0, -20.0]]), B=np.array([[0.0], [1.0]]),
                     C=np.array([[0.0, 0.1]]), D=np.zeros((1, 1)))
refused(run("illc.law"), "illc.law: field 'A'", "ill-conditioned", "rcond")

# ---- the same check in `sarec law pack` (at its --rate, 1000 by default) and `law show`
text("r130.txt", f_roll=130.0)
p = st.run("law", "pack", "r130.txt", "-o", "p130.law", check=False)
err = p.stderr.strip()
print(f"law pack: exit {p.returncode}: {err}")
assert p.returncode != 0 and len(err.splitlines()) == 1, err
assert "p130.law" in err and "130 Hz" in err and "Nyquist" in err, err
assert "(nothing written)" in err and not os.path.exists("p130.law"), err
st.run("law", "pack", "r130.txt", "-o", "p130.law", "--rate", "2000")
refused(st.run("law", "show", "p130.law", check=False), "p130.law", "130 Hz")
st.run("law", "show", "p130.law", "--rate", "2000")

# ---- and in the closed-loop analyses (S4T law: NIBAFTZ -> HTCMD, 130 Hz roll-off)
s4t = dict(META, standard="S4T", design_mach=0.95, design_q_psf=55.0)
A, B, C, D = law_mats(f_roll=130.0)
sarecfiles.write_law("s4t130.law", **s4t, states=[f"x{i}" for i in range(4)],
                     sensors=[dict(name="NIBAFTZ", unit="g", sign="up")],
                     controls=[dict(name="HTCMD", unit="deg", sign="ted")], A=A, B=B, C=C, D=D)
for cmd in (["stability", S4T, "--law", "s4t130.law", "--mach", 0.95],
            ["sigma", S4T, "--law", "s4t130.law", "--mach", 0.95, "--q", 30]):
    refused(st.run(*cmd, check=False), "s4t130.law", "130 Hz", "Nyquist frequency 500 Hz")
print("ok")

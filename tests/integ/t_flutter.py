"""`sarec flutter` and `sarec rootlocus` against independent computations.

(a) The example plant (typsec.so) at M 0.5: flutter at q = 66.0 psf, 12.0 Hz -- the values
    tests/unit/test_typsec.c derives independently (bisection to 1e-15 on the largest Re
    of LAPACK's eigenvalues of the plugin's own at() models; models/typsec/README quotes
    them, and t_diverge.py / t_run_record.py run above and below that boundary).
(b) A 2-DOF typical section with quasi-steady aerodynamics and apparent mass, built here,
    written as a plant set (two Mach, q 0..300 psf every 10 psf).  numpy computes
    (1) the linear interpolation of the damping ratio between the grid q that bracket the
    crossing (eigenvalues paired by nearest distance, not by eigenvectors) -- must equal
    `--no-refine` to 1e-6; (2) bisection on the model sarec interpolates between grid q
    (A linear in q) -- must equal the default (refined) answer to 1e-5; (3) bisection on
    the continuous model -- the refined answer must be within 1 %: the interpolated A
    differs from A(q) by at most h^2/8 |A''| (h = 10 psf), which moves the crossing by
    0.01 % here (printed).  Divergence likewise, numpy finding it where det A changes sign.
(c) rootlocus: the eigenvalues at every q equal numpy's eigvals as sets (1e-8 relative);
    on a plant whose two modes' frequencies cross, each tracked mode keeps its eigenvector
    identity (sorting by frequency would swap them); an off-grid Mach is interpolated and
    said so.
(d) --plot writes the figure (PLplot): in its SVG one data line per tracked mode; PNG too.
(e) Usage errors exit 2 with one line, a missing file exits 1 naming it, --help exits 0.
"""
import csv
import io
import os
import xml.etree.ElementTree as ET

import numpy as np

import sarecfiles
import sarectest as st

PI = np.pi
plug = os.path.join(os.environ["SAREC_BUILD"], "lib/sarec/plugins/typsec.so")


def rows(text):
    return list(csv.DictReader(io.StringIO(text)))


# ---------------------------------------------------------------------- (a) typsec
for extra in ([], ["--no-refine"]):
    p = st.run("flutter", plug, "--mach", "0.5", "--csv", *extra)
    r = rows(p.stdout)
    assert p.stdout.startswith("mach,q_psf,freq_hz,mode,mode_freq0_hz,"), p.stdout
    assert len(r) == 1 and float(r[0]["mach"]) == 0.5
    q, f = float(r[0]["q_psf"]), float(r[0]["freq_hz"])
    print(f"(a) typsec M 0.5 {extra or 'refined'}: flutter q {q:.3f} psf, {f:.3f} Hz, mode "
          f"{r[0]['mode']} ({r[0]['mode_freq0_hz']} Hz at q 0, {r[0]['mode_state']}), "
          f"divergence {r[0]['divergence_q_psf']} psf")
    # the quoted 66.0 psf, 12.0 Hz and 129.9 psf are rounded, and --no-refine interpolates
    # between grid q: within 0.75 %, 1.7 % and 0.75 % (0.5 psf, 0.2 Hz, 1 psf)
    st.close(q, 66.0, 0.0075, 0, "typsec flutter q, psf")
    st.close(f, 12.0, 0.017, 0, "typsec flutter frequency, Hz")
    # static divergence at 150 sqrt(1 - M^2) psf = 129.9 (models/typsec/README)
    st.close(float(r[0]["divergence_q_psf"]), 150 * np.sqrt(0.75), 0.0075, 0,
             "typsec divergence q, psf")
    assert r[0]["unstable_at_q0"] == ""
p = st.run("flutter", plug)
assert "summary: lowest flutter q" in p.stdout and p.stdout.count("\n 0.") == 6, p.stdout


# ------------------------------------------------------- (b) the typical section
def section_A(mach, q, b=1.0, a=-0.3, e=-0.1, r2=0.24, sigma=0.4, ftheta=10.0, mu=100.0,
              rho_ref=0.0023769, asound=1100.0, zs=0.02):
    """Pitch-plunge section (h down, theta nose up), states [h, theta, hd, thd]: quasi-steady
    circulatory lift P 2 pi rho U b (U th + hd + b(1/2 - a) thd) at the quarter chord,
    Theodorsen's noncirculatory terms (apparent mass makes A nonlinear in q), structural
    damping zs.  At fixed Mach a higher q is a denser gas."""
    U = mach * asound
    rho = 2.0 * q / U ** 2
    P = 1.0 / np.sqrt(1.0 - mach ** 2)
    wt = 2 * PI * ftheta
    wh = sigma * wt
    m = mu * PI * rho_ref * b * b
    S, I = m * b * (e - a), m * b * b * r2
    Ms = np.array([[m, S], [S, I]])
    K = np.diag([m * wh ** 2, I * wt ** 2])
    Cs = np.diag([2 * zs * m * wh, 2 * zs * I * wt])
    nc = PI * rho * b * b
    Ma = np.array([[nc, -nc * b * a], [-nc * a * b, nc * b * b * (0.125 + a * a)]])
    circ, arm = P * 2 * PI * rho * U * b, b * (a + 0.5)
    dQd, dQv = np.array([0.0, U]), np.array([1.0, b * (0.5 - a)])
    Fd = np.vstack([-circ * dQd, arm * circ * dQd])
    Fv = np.vstack([-(circ * dQv + [0.0, nc * U]), arm * circ * dQv - [0.0, nc * (0.5 - a) * U * b]])
    Mi = np.linalg.inv(Ms + Ma)
    A = np.zeros((4, 4))
    A[0, 2] = A[1, 3] = 1.0
    A[2:, :2] = Mi @ (-K + Fd)
    A[2:, 2:] = Mi @ (Fv - Cs)
    return A


def max_re(A, osc):
    ev = np.linalg.eigvals(A)
    ev = ev[(ev.imag != 0) if osc else (ev.imag == 0)]
    return ev.real.max() if ev.size else -np.inf


def bisect(fn, lo, hi, it=80):
    for _ in range(it):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if fn(mid) > 0 else (mid, hi)
    return 0.5 * (lo + hi)


MACH, Q = [0.4, 0.6], np.arange(0.0, 301.0, 10.0)
outs = [st.chan("NIBAFTZ", "g", "up", "ACCEL")]
rng = np.random.default_rng(7)
B, C, D = rng.normal(size=(4, 3)), rng.normal(size=(1, 4)), np.zeros((1, 3))
B[:2] = 0
grid = {(im, iq): section_A(M, q) for im, M in enumerate(MACH) for iq, q in enumerate(Q)}
sarecfiles.write_plant("sec.plant", "section", "t_flutter quasi-steady section", "nobody", "test",
                       "S4T", MACH, Q, ["h", "theta", "hdot", "thetadot"], st.S4T_HT_INPUTS, outs,
                       [(grid[im, iq], B, C, D) for im in range(2) for iq in range(len(Q))],
                       binary=True)
ref = rows(st.run("flutter", "sec.plant", "--csv").stdout)
grd = rows(st.run("flutter", "sec.plant", "--csv", "--no-refine").stdout)
assert [float(r["mach"]) for r in ref] == MACH and len(grd) == 2
for im, M in enumerate(MACH):
    osc = [max_re(grid[im, iq], True) for iq in range(len(Q))]
    k = next(i for i, v in enumerate(osc) if v > 0) - 1          # bracket [Q[k], Q[k+1]]
    # (1) grid interpolation of zeta, roots paired by distance
    ev1 = np.linalg.eigvals(grid[im, k + 1])
    w1 = max((e for e in ev1 if e.imag > 0), key=lambda e: e.real)
    ev0 = np.linalg.eigvals(grid[im, k])
    w0 = min((e for e in ev0 if e.imag > 0), key=lambda e: abs(e - w1))
    z0, z1 = -w0.real / abs(w0), -w1.real / abs(w1)
    t = z0 / (z0 - z1)
    q_grid = Q[k] + t * (Q[k + 1] - Q[k])
    f_grid = (abs(w0) + t * (abs(w1) - abs(w0))) / (2 * PI)
    # (2) bisection on sarec's interpolated model; (3) on the continuous model
    lin = lambda q: grid[im, k] + (q - Q[k]) / (Q[k + 1] - Q[k]) * (grid[im, k + 1] - grid[im, k])
    q_lin = bisect(lambda q: max_re(lin(q), True), Q[k], Q[k + 1])
    q_true = bisect(lambda q: max_re(section_A(M, q), True), Q[k], Q[k + 1])
    ev = np.linalg.eigvals(section_A(M, q_true))
    # the root on the boundary: Re 0 to the bisection's 2^-80 of the bracket (~1e-14 of |e|)
    f_true = max(abs(e.imag) for e in ev
                 if e.imag != 0 and abs(e.real) < 1e-8 * abs(e)) / (2 * PI)
    # a real root crosses zero where det A changes sign (a complex pair cannot change it)
    s0 = np.sign(np.linalg.det(grid[im, 0]))
    kd = next(i for i in range(len(Q)) if np.sign(np.linalg.det(grid[im, i])) != s0) - 1
    qd_true = bisect(lambda q: -s0 * np.linalg.det(section_A(M, q)), Q[kd], Q[kd + 1])
    g, r = grd[im], ref[im]
    print(f"(b) M {M}: true q {q_true:.4f} psf {f_true:.4f} Hz | grid-zeta numpy {q_grid:.4f} "
          f"sarec {g['q_psf']} | interpolated-A numpy {q_lin:.4f} sarec {r['q_psf']} "
          f"(error vs true {100 * (float(r['q_psf']) / q_true - 1):+.3f} %) | divergence true "
          f"{qd_true:.3f} sarec {r['divergence_q_psf']}")
    assert g["located"] == "grid" and r["located"] == "interpolated"
    # (1) the same interpolation of LAPACK eigenvalues (~1e-10 relative apart, on each of
    # three kernels: the CSV's 10 digits): 1e-6; (2) sarec's refinement stops on a 1e-7
    # bracket: 1e-5 (observed 1e-10);
    # (3) the model error of interpolating A (see the docstring): 1 %
    st.close(float(g["q_psf"]), q_grid, 1e-6, 0, f"M {M} --no-refine q vs numpy grid-zeta")
    st.close(float(g["freq_hz"]), f_grid, 1e-6, 0, f"M {M} --no-refine frequency")
    st.close(float(r["q_psf"]), q_lin, 1e-5, 0, f"M {M} refined q vs numpy on the interpolated A")
    st.close(float(r["q_psf"]), q_true, 0.01, 0, f"M {M} refined q vs the continuous model")
    st.close(float(r["freq_hz"]), f_true, 0.01, 0, f"M {M} refined frequency vs continuous")
    st.close(float(r["divergence_q_psf"]), qd_true, 0.01, 0, f"M {M} divergence q")
    assert r["mode_state"] in ("h", "theta", "hdot", "thetadot")


# ----------------------------------------------------- (c) rootlocus eigenvalues
def same_set(roots, A, what):
    """roots (Im >= 0 members) plus conjugates == eigvals(A) as multisets, 1e-8 relative to
    the largest |lambda| (two LAPACK calls on the same 4x4/5x5, ~1e-14 apart on any kernel;
    the CSV's 15 digits)."""
    full = [complex(a, b) for a, b in roots] + [complex(a, -b) for a, b in roots if b > 0]
    ev = list(np.linalg.eigvals(A))
    assert len(full) == len(ev), (what, full, ev)
    got = []
    for e in ev:
        j = min(range(len(full)), key=lambda i: abs(full[i] - e))
        got.append(full.pop(j))
    st.close(np.array(got), np.array(ev), 1e-8, 0, f"rootlocus {what} vs eigvals", quiet=True)


def locus(path, mach, *extra):
    p = st.run("rootlocus", path, "--mach", mach, "--csv", *extra)
    assert p.stdout.startswith("q_psf,mode,re,im,freq_hz,zeta\n")
    by_q = {}
    for r in rows(p.stdout):
        by_q.setdefault(float(r["q_psf"]), []).append(r)
    return p, by_q


for im, M in enumerate(MACH):
    p, by_q = locus("sec.plant", M)
    assert sorted(by_q) == list(Q)
    for iq, q in enumerate(Q):
        same_set([(float(r["re"]), float(r["im"])) for r in by_q[q]], grid[im, iq], (M, q))
        for r in by_q[q]:
            lam = complex(float(r["re"]), float(r["im"]))
            # columns derived from the same root, printed to 12 digits
            st.close(float(r["freq_hz"]), abs(lam) / (2 * PI), 1e-9, 0, "freq_hz", quiet=True)
            st.close(float(r["zeta"]), -lam.real / abs(lam), 1e-9, 1e-12, "zeta", quiet=True)
p, by_q = locus("sec.plant", 0.5)                     # off the grid: interpolated halfway
assert "not a grid Mach" in p.stderr and "interpolated" in p.stderr, p.stderr
for iq, q in enumerate(Q):
    same_set([(float(r["re"]), float(r["im"])) for r in by_q[q]],
             0.5 * (grid[0, iq] + grid[1, iq]), (0.5, q))

# Two modes whose frequencies cross: f1 = 5 + 0.1 q rises, f2 = 12.3 - 0.1 q falls (equal at
# q 36.5, between grid points), mixed by a fixed dense T so the states do not separate them,
# plus one real root.
def osc(f, z):
    w = 2 * PI * f
    return np.array([[0.0, 1.0], [-w * w, -2 * z * w]])


T = 2 * np.eye(5) + 0.4 * np.random.default_rng(11).normal(size=(5, 5))
Ti = np.linalg.inv(T)
def cross_A(q):
    Dg = np.zeros((5, 5))
    Dg[:2, :2] = osc(5.0 + 0.1 * q, 0.02)
    Dg[2:4, 2:4] = osc(12.3 - 0.1 * q, 0.05)
    Dg[4, 4] = -4.0 - 0.01 * q
    return T @ Dg @ Ti


def lam(f, z):
    w = 2 * PI * f
    return complex(-z * w, w * np.sqrt(1 - z * z))


QX = np.arange(0.0, 101.0, 5.0)
sarecfiles.write_plant("cross.plant", "cross", "frequency crossing", "nobody", "test", "S4T", [0.5],
                       QX, [f"x{i}" for i in range(5)], st.S4T_HT_INPUTS, outs,
                       [(cross_A(q), rng.normal(size=(5, 3)), rng.normal(size=(1, 5)),
                         np.zeros((1, 3))) for q in QX], binary=False)
p, by_q = locus("cross.plant", 0.5, "--plot", "cross.svg")
first = {r["mode"]: complex(float(r["re"]), float(r["im"])) for r in by_q[0.0]}
m1 = next(m for m, l in first.items() if abs(l - lam(5.0, 0.02)) < 1e-8 * abs(l))
m2 = next(m for m, l in first.items() if abs(l - lam(12.3, 0.05)) < 1e-8 * abs(l))
for q in QX:
    same_set([(float(r["re"]), float(r["im"])) for r in by_q[q]], cross_A(q), ("cross", q))
    got = {r["mode"]: complex(float(r["re"]), float(r["im"])) for r in by_q[q]}
    # eigenvalues of T D T^-1 (cond T ~ 3): ~1e-14 relative; 1e-8 as in same_set
    st.close(got[m1], lam(5.0 + 0.1 * q, 0.02), 1e-8, 0, f"mode {m1} at q {q}", quiet=True)
    st.close(got[m2], lam(12.3 - 0.1 * q, 0.05), 1e-8, 0, f"mode {m2} at q {q}", quiet=True)
# sorting by frequency would swap them: mode m1 is the lower at q 0 and the higher at q 100
assert abs(first[m1]) < abs(first[m2])
last = {r["mode"]: complex(float(r["re"]), float(r["im"])) for r in by_q[100.0]}
assert abs(last[m1]) > abs(last[m2])
print(f"(c) crossing: mode {m1} follows f1 = 5 + 0.1 q and mode {m2} f2 = 12.3 - 0.1 q through "
      "the crossing at q 36.5; eigenvalue sets equal numpy's at every q")

# ------------------------------------------------------------------------ (d) the figure
# PLplot's cairo SVG: the data lines are the 1.2-wide coloured strokes, one per mode (axes
# and grid are 1-wide black/grey, text is glyphs; cairo merges points that coincide on the
# page, so the real root that barely moves is a short line)
svg = ET.parse("cross.svg").getroot()
ns = "{http://www.w3.org/2000/svg}"
assert svg.tag == ns + "svg"
modes = {r["mode"] for rs in by_q.values() for r in rs}
lines = [e for e in svg.iter(ns + "path") if "stroke-width:1.2" in (e.get("style") or "")]
assert len(lines) == len(modes) == 3, (len(lines), modes)
for pl in lines:
    d = pl.get("d").split()
    assert d.count("M") == 1 and 1 <= d.count("L") <= len(QX) - 1, pl.get("d")[:80]
assert len({pl.get("style") for pl in lines}) == 3, "a colour per mode"
# the two oscillatory modes run through most of the q points
assert sorted(pl.get("d").split().count("L") for pl in lines)[1] >= len(QX) // 2
st.run("rootlocus", plug, "--mach", "0.5", "--plot", "typsec.png")
assert open("typsec.png", "rb").read(8) == b"\x89PNG\r\n\x1a\n"
assert os.path.getsize("typsec.png") > 5000
p = st.run("rootlocus", plug, "--mach", "0.5", "--plot", "typsec.gif", check=False)
assert p.returncode != 0 and "typsec.gif" in p.stderr, p.stderr
print(f"(d) cross.svg: {len(lines)} data lines for {len(modes)} modes; typsec.png written; "
      ".gif refused")

# ----------------------------------------------------------------- (e) usage errors
for args in (["flutter"], ["flutter", "a.plant", "b.plant"], ["flutter", "sec.plant", "--bogus"],
             ["flutter", "sec.plant", "--mach", "fast"], ["flutter", "sec.plant", "--mach"],
             ["rootlocus", "sec.plant"], ["rootlocus", "--mach", "0.5"],
             ["rootlocus", "sec.plant", "--mach", "-1"]):
    p = st.run(*args, check=False)
    assert p.returncode == 2 and p.stdout == "" and len(p.stderr.strip().splitlines()) == 1, (args, p)
for cmd in (["flutter", "missing.plant"], ["rootlocus", "missing.plant", "--mach", "0.5"]):
    p = st.run(*cmd, check=False)
    assert p.returncode == 1 and "missing.plant" in p.stderr, (cmd, p)
p = st.run("rootlocus", "sec.plant", "--mach", "0.9", check=False)  # outside the Mach grid
assert p.returncode == 1 and "outside the grid" in p.stderr, p
for cmd in ("flutter", "rootlocus"):
    p = st.run(cmd, "--help")
    assert p.returncode == 0 and p.stdout.startswith(f"usage: sarec {cmd}")
assert "flutter" in st.run("--help").stdout and "rootlocus" in st.run("--help").stdout
print("(e) usage errors exit 2, a missing file 1, --help 0")

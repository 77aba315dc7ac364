#!/usr/bin/python3
"""sarec_cl.py -- the discrete closed loop `sarec run` flies with one control law, built
in numpy/scipy independently of the C code (app/analysis/clstab.c), for laws/design.py and the
integration tests.

At step h: the plant's RK4 map (Phi, Gamma of plant.h), each commanded surface's actuator
(3rd-order linear part: ACT_SUBSTEPS = 10 RK4 substeps, or scipy's exact ZOH with
act='zoh') behind a delay line of round(delay / h) samples, the law Tustin-discretized by
scipy.signal.cont2discrete(method='bilinear'), and the junction's one-sample delay:
CMD_k = -CLO_{k-1}.  States: plant, actuators (p, r, a per surface), delay registers,
law, previous law output.

Channels are taken in the standard's units (the S4T plant sets and the shipped laws use
them: g with the standard's signs, deg trailing edge down); anything else is refused.
"""
import os
import sys

import numpy as np
from scipy import signal

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tools"))
import sarecfiles  # noqa: E402

SUBSTEPS = 10


def read_act(path):
    """Actuator table: {surface: dict(pos_lim, rate_lim, wa, wn, zeta, delay)}."""
    out = {}
    for line in open(path):
        s = line.split("#")[0].split()
        if len(s) == 7:
            out[s[0].upper()] = dict(zip(("pos_lim", "rate_lim", "wa", "wn", "zeta", "delay"),
                                         map(float, s[1:])))
    return out


def act_ss(p):
    """Continuous linear actuator: states p, r, a; input the delayed command."""
    k2 = p["wa"] + 2 * p["zeta"] * p["wn"]
    k1 = p["wn"] ** 2 + 2 * p["zeta"] * p["wn"] * p["wa"]
    k0 = p["wa"] * p["wn"] ** 2
    A = np.array([[0, 1, 0], [0, 0, 1], [-k0, -k1, -k2]], dtype=float)
    B = np.array([[0], [0], [k0]], dtype=float)
    return A, B


def rk4_map(A, B, h):
    """One classical RK4 step with the input held, as a map (Phi, Gamma)."""
    n = A.shape[0]
    I = np.eye(n)
    hA = h * A
    Phi = I + hA + hA @ hA / 2 + hA @ hA @ hA / 6 + hA @ hA @ hA @ hA / 24
    G = h * (I + hA / 2 + hA @ hA / 6 + hA @ hA @ hA / 24) @ B
    return Phi, G


def act_map(p, h, how="rk4"):
    A, B = act_ss(p)
    if how == "zoh":
        Ad, Bd, _, _, _ = signal.cont2discrete((A, B, np.eye(3), np.zeros((3, 1))), h, method="zoh")
        return Ad, Bd[:, 0]
    Ps, Gs = rk4_map(A, B, h / SUBSTEPS)
    Pa, Ga = np.eye(3), np.zeros((3, 1))
    for _ in range(SUBSTEPS):
        Pa, Ga = Ps @ Pa, Ps @ Ga + Gs
    return Pa, Ga[:, 0]


class Plant:
    """A plant set read with tools/sarecfiles.py; models interpolated as ps_model_at does."""

    def __init__(self, path):
        d = sarecfiles.read_plant(path)
        self.d = d
        self.mach, self.q = d["mach"], d["q_psf"]
        self.inputs = [c["name"] for c in d["inputs"]]
        self.in_group = [c["group"] for c in d["inputs"]]
        self.outputs = [c["name"] for c in d["outputs"]]
        self.n = len(d["states"])

    def _bracket(self, grid, v):
        for i, g in enumerate(grid):
            if abs(g - v) <= 1e-9 * max(1.0, abs(v)):
                return i, i, 0.0
        if v < grid[0] or v > grid[-1]:
            raise ValueError(f"{v} outside the grid {grid[0]}..{grid[-1]}")
        j = int(np.searchsorted(grid, v))
        return j - 1, j, (v - grid[j - 1]) / (grid[j] - grid[j - 1])

    def model(self, mach, q):
        """(A, B, C, D) at (mach, q): bilinear between the four surrounding grid points."""
        m0, m1, tm = self._bracket(self.mach, mach)
        q0, q1, tq = self._bracket(self.q, q)
        nq = len(self.q)
        M = self.d["models"]
        out = []
        for k in range(4):
            a = (1 - tm) * ((1 - tq) * M[m0 * nq + q0][k] + tq * M[m0 * nq + q1][k]) + \
                tm * ((1 - tq) * M[m1 * nq + q0][k] + tq * M[m1 * nq + q1][k])
            out.append(a)
        return tuple(out)


class Law:
    """A law in standard units: continuous A, B, C, D, sensor and control names."""

    def __init__(self, A, B, C, D, sensors, controls):
        self.A, self.B = np.atleast_2d(np.asarray(A, float)), np.atleast_2d(np.asarray(B, float))
        self.C, self.D = np.atleast_2d(np.asarray(C, float)), np.atleast_2d(np.asarray(D, float))
        nz = len(np.asarray(A).reshape(-1)) and self.A.shape[0]
        if nz == 0:
            self.A = np.zeros((0, 0))
            self.B = np.zeros((0, len(sensors)))
            self.C = np.zeros((len(controls), 0))
        self.sensors, self.controls = list(sensors), list(controls)

    @staticmethod
    def from_file(path):
        d = sarecfiles.read_law(path)
        for c in d["sensors"]:
            if c["unit"] != "g":
                raise ValueError(f"{path}: sensor {c['name']} not in g")
        for c in d["controls"]:
            if c["unit"] != "deg" or c["sign"] != "ted":
                raise ValueError(f"{path}: control {c['name']} not in deg ted")
        return Law(d["A"], d["B"], d["C"], d["D"], [c["name"] for c in d["sensors"]],
                   [c["name"] for c in d["controls"]])

    def discrete(self, h):
        nz = self.A.shape[0]
        if nz == 0:
            return self.A, self.B, self.C, self.D
        Ad, Bd, Cd, Dd, _ = signal.cont2discrete((self.A, self.B, self.C, self.D), h,
                                                 method="bilinear")
        return Ad, Bd, Cd, Dd


class Loop:
    """The closed loop of a plant set, the actuator table and a law at step h."""

    def __init__(self, plant, law, acts, h=1e-3, act="rk4", sensor_signs=None):
        self.P, self.L, self.h = plant, law, h
        self.surf = [c[:-3] for c in law.controls]
        self.act = [acts[s.upper()] for s in self.surf]
        self.maps = [act_map(a, h, act) for a in self.act]
        self.nd = [int(round(a["delay"] / h)) for a in self.act]
        self.ld = law.discrete(h)
        self.yrow = [plant.outputs.index(s) for s in law.sensors]

    def parts(self, mach, q):
        """Open loop at the controls: X+ = F X + Bc cmd; c = Cc X; y = Cy0 X (no cmd feed-
        through: the S4T surfaces enter through POS/RAT/ACC)."""
        A, B, C, D = self.P.model(mach, q)
        Phi, G = rk4_map(A, B, self.h)
        n, nu = self.P.n, len(self.surf)
        Ad, Bd, Cd, Dd = self.ld
        nz = Ad.shape[0]
        oa, os_, N = [], [], n
        for i in range(nu):
            oa.append(N)
            N += 3
            os_.append(N)
            N += self.nd[i]
        oz, oc = N, N + nz
        N = oc + nu
        self.oa = oa
        F = np.zeros((N, N))
        Bc = np.zeros((N, nu))
        F[:n, :n] = Phi
        yX = np.zeros((len(self.yrow), N))
        yX[:, :n] = C[self.yrow]
        for j, (nm, g) in enumerate(zip(self.P.inputs, self.P.in_group)):
            for i, s in enumerate(self.surf):
                if g in ("POS", "RAT", "ACC") and nm == s + g:
                    k = ("POS", "RAT", "ACC").index(g)
                    F[:n, oa[i] + k] += G[:, j]
                    yX[:, oa[i] + k] += D[self.yrow, j]
                elif g == "CMD" and nm == s + "CMD":
                    raise ValueError("CMD plant inputs not handled here")
        for i in range(nu):
            Pa, Ga = self.maps[i]
            F[oa[i]:oa[i] + 3, oa[i]:oa[i] + 3] = Pa
            nd = self.nd[i]
            if nd:
                F[oa[i]:oa[i] + 3, os_[i] + nd - 1] = Ga
                Bc[os_[i], i] = 1
                for k in range(1, nd):
                    F[os_[i] + k, os_[i] + k - 1] = 1
            else:
                Bc[oa[i]:oa[i] + 3, i] = Ga
        F[oz:oz + nz, oz:oz + nz] = Ad
        F[oz:oz + nz] += Bd @ yX
        F[oc:oc + nu, oz:oz + nz] = Cd
        F[oc:oc + nu] += Dd @ yX
        Cc = np.zeros((nu, N))
        Cc[:, oc:] = np.eye(nu)
        Bv = np.zeros((N, len(self.yrow)))
        Bv[oz:oz + nz] = Bd
        Bv[oc:oc + nu] = Dd
        return F, Bc, Cc, yX, Bv

    def gust(self, mach, q, outputs):
        """Closed loop with the gust inputs and chosen plant outputs:
        (Acl, Bw, Co, Do): X+ = Acl X + Bw [WG; WGDOT], out = Co X + Do [WG; WGDOT].
        Outputs may also be "<SURF>POS", "<SURF>RAT" (actuator states)."""
        F, Bc, Cc, yX, Bv = self.parts(mach, q)
        A, B, C, D = self.P.model(mach, q)
        Phi, G = rk4_map(A, B, self.h)
        n, N = self.P.n, F.shape[0]
        gi = [self.P.in_group.index("WG"), self.P.in_group.index("WGDOT")]
        Bw = np.zeros((N, 2))
        Bw[:n] = G[:, gi]
        Bw += Bv @ D[np.ix_(self.yrow, gi)]
        Co = np.zeros((len(outputs), N))
        Do = np.zeros((len(outputs), 2))
        for k, nm in enumerate(outputs):
            if nm in self.P.outputs:
                o = self.P.outputs.index(nm)
                Co[k, :n] = C[o]
                for j, (inm, g) in enumerate(zip(self.P.inputs, self.P.in_group)):
                    for i, sf in enumerate(self.surf):
                        if g in ("POS", "RAT", "ACC") and inm == sf + g:
                            Co[k, self.oa[i] + ("POS", "RAT", "ACC").index(g)] += D[o, j]
                Do[k] = D[o, gi]
            else:
                i = self.surf.index(nm[:-3])
                Co[k, self.oa[i] + ("POS", "RAT", "ACC").index(nm[-3:])] = 1
        return F - Bc @ Cc, Bw, Co, Do

    def acl(self, mach, q):
        F, Bc, Cc, _, _ = self.parts(mach, q)
        return F - Bc @ Cc

    def eig(self, mach, q):
        return np.linalg.eigvals(self.acl(mach, q))

    def loop_u(self, mach, q):
        """(A, B, C) of L_u = z^-1 K G at the controls."""
        F, Bc, Cc, _, _ = self.parts(mach, q)
        return F, Bc, Cc

    def loop_y(self, mach, q):
        """(A, B, C) of L_y = G z^-1 K at the sensors."""
        F, Bc, Cc, yX, Bv = self.parts(mach, q)
        Acl = F - Bc @ Cc
        return Acl - Bv @ yX, Bv, -yX


def frf(ABC, f_hz, h):
    A, B, C = ABC
    z = np.exp(2j * np.pi * np.asarray(f_hz) * h)
    N = A.shape[0]
    return np.array([C @ np.linalg.solve(zz * np.eye(N) - A, B) for zz in np.atleast_1d(z)])


def summarize(z, h, tol=1e-9):
    """(stable, min damping, its frequency Hz) of discrete roots z."""
    z = z[np.abs(z) > 0]
    s = np.log(z) / h
    w = np.abs(s)
    zeta = -s.real / w
    stable = not np.any(s.real > tol * np.maximum(1.0, w))
    i = int(np.argmin(zeta))
    return stable, float(zeta[i]), float(w[i] / (2 * np.pi))


def flutter_q(fn, q0, q1, dq=2.5, tol=0.01):
    """First q in [q0, q1] where fn(q) (-> stable?) turns False, by bisection; None if none."""
    qs = np.arange(q0, q1 + 1e-9, dq)
    prev = None
    for q in qs:
        st = fn(q)
        if prev is not None and prev[1] and not st:
            a, b = prev[0], q
            while b - a > tol:
                c = 0.5 * (a + b)
                if fn(c):
                    a = c
                else:
                    b = c
            return 0.5 * (a + b)
        prev = (q, st)
    return None


def dryden(mach, h, asound=530.0, intensity=0.003, length=4.0):
    """Discrete Dryden gust filter (Tustin) driven by unit white noise n_k / sqrt(h):
    (Ag, Bg, Cg, Dg) with outputs [WG; WGDOT]."""
    U = mach * asound
    T, sig = length / U, intensity * U
    num = sig * np.sqrt(T) * np.array([np.sqrt(3) * T, 1.0])
    den = np.array([T * T, 2 * T, 1.0])
    A, B, C, D = signal.tf2ss(num, den)
    C2 = np.vstack([C, C @ A])
    D2 = np.vstack([D, C @ B])
    Ad, Bd, Cd, Dd, _ = signal.cont2discrete((A, B / np.sqrt(h), C2, D2 / np.sqrt(h)), h,
                                             method="bilinear")
    return Ad, Bd, Cd, Dd


def rms(loop, mach, q, outputs):
    """Steady-state RMS of outputs under Dryden turbulence (None if unstable)."""
    from scipy import linalg
    Acl, Bw, Co, Do = loop.gust(mach, q, outputs)
    if np.max(np.abs(np.linalg.eigvals(Acl))) >= 1:
        return None
    Ag, Bg, Cg, Dg = dryden(mach, loop.h)
    N, ng = Acl.shape[0], Ag.shape[0]
    Aa = np.block([[Acl, Bw @ Cg], [np.zeros((ng, N)), Ag]])
    Ba = np.vstack([Bw @ Dg, Bg])
    Ca = np.hstack([Co, Do @ Cg])
    Da = Do @ Dg
    Pm = linalg.solve_discrete_lyapunov(Aa, Ba @ Ba.T)
    return np.sqrt(np.diag(Ca @ Pm @ Ca.T + Da @ Da.T))

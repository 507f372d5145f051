"""Reference for the Thrower FMU: the two-mass thrower of Vejdani & Hurst in numpy.

Written from the paper's equations with the errata of `models.md` (section 1), independently of the
model's own code, so that the tests compare two separate derivations:

* push from rest under a constant force: the paper's modal decomposition (eq. 5-24, corrected:
  `w_e = sqrt(k (1 + mu)/m_l)`, `z2 = -mu F/k_e (1 - A)`), in every damping regime;
* every later phase from an arbitrary state: the compression `delta = x_m - x_l` obeys a damped
  oscillator (forced by `F/m_m` while the motor pushes; unforced, with the natural frequency of the
  load alone, while the motor is stopped or held at `v_max`);
* events found by scanning a grid finer than the fastest oscillation and bisecting to the last bit;
* a brute-force integrator of the paper's literal on/off velocity rule, stepping the linear
  dynamics exactly over each fixed step with the force chosen at the start of the step.
"""

from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg import expm

PUSH, SLIDING, STOPPED, RELEASED = 1, 2, 3, 4


@dataclass(frozen=True)
class Params:
    m_m: float = 5.0
    m_l: float = 10.0
    k: float = 3000.0
    B: float = 0.0
    F_max: float = 1000.0
    v_max: float = 5.0
    l_motor: float = 1.0
    l_spring: float = 1.0
    velocityLimit: int = 0
    throttle: float = 1.0

    def with_(self, **kw):
        return replace(self, **kw)

    def fmu_start_values(self):
        """The parameters as FMU start values (throttle is an input and is left out)."""
        d = dict(self.__dict__)
        d.pop("throttle")
        return d

    @property
    def M(self):
        return self.m_l + self.m_m

    @property
    def mu(self):
        return self.m_l / self.m_m  # eq. 12

    @property
    def F(self):
        """The motor force command: throttle clipped to [0, 1] times F_max."""
        return float(np.clip(self.throttle, 0.0, 1.0)) * self.F_max

    @property
    def w_e(self):
        return np.sqrt(self.k * (1 + self.mu) / self.m_l)  # eq. 16 with the square root restored

    @property
    def zeta(self):
        m_e = self.m_l * (1 + self.mu)  # eq. 9
        B_e = self.B * (1 + self.mu) ** 2  # eq. 10
        return B_e / (2 * m_e * self.w_e)  # eq. 17

    @property
    def w_load(self):
        """Natural frequency of the load alone on the spring (motor stopped or held)."""
        return np.sqrt(self.k / self.m_l)

    @property
    def zeta_load(self):
        return self.B / (2 * np.sqrt(self.k * self.m_l))


class Oscillator:
    """y'' + 2 zeta w y' + w^2 y = c with the basis C (C(0)=1, C'(0)=0) and S (S(0)=0, S'(0)=1).

    C is the paper's A(t) (eq. 15/24); S is e^{-zeta w t} sin(w_d t)/w_d of eq. 20-21. Over- and
    critically damped cases use their real exponential forms (the two decay rates kept apart).
    """

    def __init__(self, w, zeta):
        self.w, self.zeta = float(w), float(zeta)
        if zeta < 1.0:
            self.kind = "under"
            self.wd = w * np.sqrt(1 - zeta * zeta)
        elif zeta == 1.0:
            self.kind = "critical"
        else:
            self.kind = "over"
            s = np.sqrt(zeta * zeta - 1)
            self.r_slow = -w / (zeta + s)  # = -w (zeta - s) without cancellation
            self.r_fast = -w * (zeta + s)

    def basis(self, t):
        t = np.asarray(t, dtype=float)
        w, z = self.w, self.zeta
        if self.kind == "under":
            e = np.exp(-z * w * t)
            c, s = np.cos(self.wd * t), np.sin(self.wd * t)
            return e * (c + z * w / self.wd * s), e * s / self.wd
        if self.kind == "critical":
            e = np.exp(-w * t)
            return e * (1 + w * t), t * e
        r1, r2 = self.r_slow, self.r_fast
        e1, e2 = np.exp(r1 * t), np.exp(r2 * t)
        return (r1 * e2 - r2 * e1) / (r1 - r2), (e1 - e2) / (r1 - r2)

    def solve(self, t, y0, v0, c=0.0):
        """y(t), y'(t) from y(0) = y0, y'(0) = v0 (uses C' = -w^2 S, S' = C - 2 zeta w S)."""
        C, S = self.basis(t)
        ys = c / self.w**2
        a = y0 - ys
        y = ys + a * C + v0 * S
        yd = -a * self.w**2 * S + v0 * (C - 2 * self.zeta * self.w * S)
        return y, yd


def push_from_rest(p, t, F=None):
    """Eq. 13-24 (corrected) through the modes: x = phi1 z1 + phi2 z2 with phi1 = (1, 1),
    phi2 = (1, -mu)."""
    F = p.F if F is None else F
    t = np.asarray(t, dtype=float)
    mu, M = p.mu, p.M
    k_e = p.k * (1 + mu) ** 2  # eq. 11
    osc = Oscillator(p.w_e, p.zeta)
    A, S = osc.basis(t)  # A(t) of eq. 15; A' = -w_e^2 S
    z1 = F * t**2 / (2 * M)  # eq. 13
    z1d = F * t / M
    z2 = -mu * F / k_e * (1 - A)  # eq. 14 without the spurious 1/(1+mu)
    z2d = -mu * F / k_e * p.w_e**2 * S
    x_l, v_l = z1 + z2, z1d + z2d
    x_m, v_m = z1 - mu * z2, z1d - mu * z2d
    delta, delta_d = x_m - x_l, v_m - v_l
    return dict(x_l=x_l, v_l=v_l, x_m=x_m, v_m=v_m, delta=delta, F_c=p.k * delta + p.B * delta_d)


def paper_eq_20_23(p, t, F=None):
    """Eq. 20-23 exactly as printed (with the corrected w_e), underdamped only: a cross-check."""
    F = p.F if F is None else F
    w, z, mu = p.w_e, p.zeta, p.mu
    wd = w * np.sqrt(1 - z * z)
    e = np.exp(-z * w * t)
    A = e * (z / np.sqrt(1 - z * z) * np.sin(wd * t) + np.cos(wd * t))  # eq. 24
    c = F / (p.m_l + p.m_m)
    return dict(
        v_l=c * (t - e * np.sin(wd * t) / wd),  # eq. 20
        v_m=c * (t + mu * e * np.sin(wd * t) / wd),  # eq. 21
        x_l=c * (0.5 * t**2 - (1 - A) / w**2),  # eq. 22
        x_m=c * (0.5 * t**2 + mu * (1 - A) / w**2),  # eq. 23
    )


def peak_compression(p, F=None):
    """Corrected eq. 19: the first (largest) peak of delta under push from rest, and its time."""
    F = p.F if F is None else F
    static = p.mu * F / ((1 + p.mu) * p.k)
    z = p.zeta
    if z >= 1:
        return static, np.inf
    root = np.sqrt(1 - z * z)
    return static * (1 + np.exp(-z * np.pi / root)), np.pi / (p.w_e * root)


# --- the phases from an arbitrary state ---------------------------------------------------------


def phase_motion(p, kind, s0, tau):
    """(x_l, v_l, x_m, v_m, F_c) at local times tau of a phase that starts from
    s0 = (x_l, v_l, x_m, v_m)."""
    x_l0, v_l0, x_m0, v_m0 = s0
    tau = np.asarray(tau, dtype=float)
    if kind == PUSH:
        F = p.F
        M = p.M
        X0 = (p.m_l * x_l0 + p.m_m * x_m0) / M
        V0 = (p.m_l * v_l0 + p.m_m * v_m0) / M
        X, V = X0 + V0 * tau + 0.5 * F / M * tau**2, V0 + F / M * tau
        # delta'' + 2 zeta w_e delta' + w_e^2 delta = F/m_m (subtract the two equations of motion)
        d, dd = Oscillator(p.w_e, p.zeta).solve(tau, x_m0 - x_l0, v_m0 - v_l0, F / p.m_m)
        x_l, v_l = X - p.m_m / M * d, V - p.m_m / M * dd
        x_m, v_m = X + p.m_l / M * d, V + p.m_l / M * dd
        return x_l, v_l, x_m, v_m, p.k * d + p.B * dd
    if kind in (SLIDING, STOPPED):
        vb = p.v_max if kind == SLIDING else 0.0
        x_m = x_m0 + vb * tau
        # the base moves at constant velocity: m_l delta'' + B delta' + k delta = 0
        d, dd = Oscillator(p.w_load, p.zeta_load).solve(tau, x_m0 - x_l0, vb - v_l0)
        return x_m - d, vb - dd, x_m, np.full_like(tau, vb), p.k * d + p.B * dd
    if kind == RELEASED:
        nan = np.full_like(tau, np.nan)
        return x_l0 + v_l0 * tau, np.full_like(tau, v_l0), nan, nan, np.zeros_like(tau)
    raise ValueError(kind)


def bisect(f, lo, hi):
    """The sign change of f in [lo, hi] (f(lo) and f(hi) of opposite signs) to the last bit."""
    flo = f(lo)
    while True:
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            return hi
        fm = f(mid)
        if (fm > 0) == (flo > 0):
            lo, flo = mid, fm
        else:
            hi = mid


def _first_crossing(tau, g, f, rising, significant=0.0):
    """Earliest crossing of g (sampled at tau; f evaluates it) upward (rising) or downward.

    A downward crossing must go below -significant at some grid point, so that a touch of zero
    (g >= 0 with a double root) is not taken as a crossing.
    """
    if rising:
        idx = np.nonzero((g[:-1] < 0) & (g[1:] >= 0))[0]
        if len(idx) == 0:
            return None
        i = idx[0]
        return bisect(f, tau[i], tau[i + 1])
    neg = np.nonzero(g < -significant)[0]
    if len(neg) == 0:
        return None
    j = neg[0]
    pos = np.nonzero(g[:j] > 0)[0]
    if len(pos) == 0:
        return 0.0
    i = pos[-1]
    return bisect(f, tau[i], tau[j])


@dataclass
class Segment:
    t0: float
    kind: int
    s0: tuple


@dataclass
class Throw:
    """The piecewise closed-form motion with its events."""

    p: Params
    segments: list
    t_stroke: float = np.nan
    v_at_stroke: float = np.nan
    t_release: float = np.nan
    v_release: float = np.nan
    t_velocity_limit: float = np.nan

    def at(self, t):
        """Dict of x_l, v_l, x_m, v_m, F_c, delta, phase at times t (NaN where not modelled)."""
        t = np.asarray(t, dtype=float)
        out = {n: np.full(t.shape, np.nan) for n in ["x_l", "v_l", "x_m", "v_m", "F_c"]}
        phase = np.zeros(t.shape, dtype=int)
        starts = [s.t0 for s in self.segments]
        which = np.searchsorted(starts, t, side="right") - 1
        motor_stopped = False
        for i, seg in enumerate(self.segments):
            sel = which == i
            if seg.kind == STOPPED:
                motor_stopped = True
            if not np.any(sel):
                continue
            vals = phase_motion(self.p, seg.kind, seg.s0, t[sel] - seg.t0)
            for n, v in zip(["x_l", "v_l", "x_m", "v_m", "F_c"], vals):
                out[n][sel] = v
            if seg.kind == RELEASED and motor_stopped:
                out["x_m"][sel] = self.p.l_motor
                out["v_m"][sel] = 0.0
            phase[sel] = seg.kind
        out["delta"] = np.where(phase == RELEASED, 0.0, out["x_m"] - out["x_l"])
        out["phase"] = phase
        return out


def throw(p, t_end):
    """Chain the phases from rest up to t_end (or release), locating each event by bisection."""
    segments = [Segment(0.0, PUSH, (0.0, 0.0, 0.0, 0.0))]
    res = Throw(p, segments)
    fscale = max(p.F_max, 1.0)
    w_fast = max(p.w_e, p.w_load)
    h = min(2 * np.pi / w_fast / 64, t_end / 200)
    while True:
        seg = segments[-1]
        if seg.kind == RELEASED:
            return res
        if seg.kind == STOPPED and seg.t0 == res.t_stroke:
            # the damper force jumps with the motor velocity: release at once if it is not pushing
            fc0 = phase_motion(p, STOPPED, seg.s0, np.array([0.0]))[4][0]
            if fc0 <= 0:
                segments.append(Segment(seg.t0, RELEASED, seg.s0))
                res.t_release, res.v_release = seg.t0, seg.s0[1]
                return res
        horizon = t_end - seg.t0
        if horizon <= 0:
            return res
        n = int(np.ceil(horizon / h)) + 1
        tau = np.linspace(0.0, horizon, n)

        def fn(i):
            return lambda x: phase_motion(p, seg.kind, seg.s0, np.array([x]))[i][0]

        x_l, v_l, x_m, v_m, F_c = phase_motion(p, seg.kind, seg.s0, tau)
        candidates = []
        if seg.kind in (PUSH, SLIDING):
            r = _first_crossing(tau, x_m - p.l_motor, lambda x: fn(2)(x) - p.l_motor, True)
            if r is not None:
                candidates.append((r, "stroke"))
        if seg.kind == PUSH and p.velocityLimit == 1:
            r = _first_crossing(tau, v_m - p.v_max, lambda x: fn(3)(x) - p.v_max, True)
            if r is not None:
                candidates.append((r, "vlimit"))
        if seg.kind == SLIDING:
            r = _first_crossing(tau, F_c - p.F, lambda x: fn(4)(x) - p.F, True)
            if r is not None:
                candidates.append((r, "resume"))
        r = _first_crossing(tau, F_c, fn(4), False, significant=1e-9 * fscale)
        if r is not None:
            candidates.append((r, "release"))
        if not candidates:
            return res
        r, what = min(candidates)
        s = tuple(float(v[0]) for v in phase_motion(p, seg.kind, seg.s0, np.array([r]))[:4])
        t = seg.t0 + r
        if what == "stroke":
            res.t_stroke, res.v_at_stroke = t, s[1]
            segments.append(Segment(t, STOPPED, (s[0], s[1], p.l_motor, 0.0)))
        elif what == "vlimit":
            if np.isnan(res.t_velocity_limit):
                res.t_velocity_limit = t
            segments.append(Segment(t, SLIDING, (s[0], s[1], s[2], p.v_max)))
        elif what == "resume":
            segments.append(Segment(t, PUSH, s))
        else:
            res.t_release, res.v_release = t, s[1]
            segments.append(Segment(t, RELEASED, s))


def stroke_time(p, F=None):
    """Eq. 25 solved for t_f by bisection on the push-from-rest closed form (first root)."""
    F = p.F if F is None else F
    h = 2 * np.pi / p.w_e / 64
    t_hi = h
    while push_from_rest(p, t_hi, F)["x_m"] < p.l_motor:
        t_hi += h
    return bisect(lambda t: push_from_rest(p, t, F)["x_m"] - p.l_motor, t_hi - h, t_hi)


# --- brute force: the literal on/off rule --------------------------------------------------------


def _step_maps(p, h):
    """Exact affine maps over one step h: (x_l, v_l, x_m, v_m, 1) for motor force on / off, and the
    load alone with the motor fixed (x_m, v_m = 0 held)."""
    k, B, ml, mm = p.k, p.B, p.m_l, p.m_m

    def aug(F):
        A = np.zeros((5, 5))
        A[0, 1] = 1
        A[1] = [-k / ml, -B / ml, k / ml, B / ml, 0]
        A[2, 3] = 1
        A[3] = [k / mm, B / mm, -k / mm, -B / mm, F / mm]
        return expm(A * h)

    stopped = np.zeros((5, 5))
    stopped[0, 1] = 1
    stopped[1] = [-k / ml, -B / ml, k / ml, 0, 0]  # v_m = 0
    return aug(p.F), aug(0.0), expm(stopped * h)


def brute_force_on_off(p, h, t_end):
    """The paper's rule read literally: force F while v_m < v_max, none otherwise; fixed step h.

    The motor stops dead at l_motor; the load is released at the first step where F_c <= 0 after
    it has been positive. Returns (t_release, v_release, t_stroke).
    """
    on, off, stopped = (m.tolist() for m in _step_maps(p, h))
    k, B = p.k, p.B
    xl = vl = xm = vm = 0.0
    t = 0.0
    n = 0
    t_stroke = np.nan
    is_stopped = False
    was_positive = False
    n_end = int(t_end / h) + 1
    while n < n_end:
        if is_stopped:
            m = stopped
        else:
            m = on if vm < p.v_max else off
        r0, r1, r2, r3 = m[0], m[1], m[2], m[3]
        xl, vl, xm, vm = (
            r0[0] * xl + r0[1] * vl + r0[2] * xm + r0[3] * vm + r0[4],
            r1[0] * xl + r1[1] * vl + r1[2] * xm + r1[3] * vm + r1[4],
            r2[0] * xl + r2[1] * vl + r2[2] * xm + r2[3] * vm + r2[4],
            r3[0] * xl + r3[1] * vl + r3[2] * xm + r3[3] * vm + r3[4],
        )
        n += 1
        t = n * h
        if not is_stopped and xm >= p.l_motor:
            xm, vm, is_stopped, t_stroke = p.l_motor, 0.0, True, t
        fc = k * (xm - xl) + B * (vm - vl)
        if fc > 0:
            was_positive = True
        elif was_positive:
            return t, vl, t_stroke
    return np.nan, np.nan, t_stroke

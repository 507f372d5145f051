"""An independent numpy/scipy reference of the modal closed loop of Lakatos et al.

It shares no code and no derivation shortcut with the Rust crates. The arm's inertia matrix and
gravity come from the point masses' Jacobians and potential; the modal basis from the closed-form
roots of det(K_d - lambda M) = 0 (checked against `scipy.linalg.eigh`). The compensated closed loop
is integrated in the form the paper proves for it: with gamma cancelled, z = W(q)^-1 (q - q_d)
obeys the decoupled modal dynamics (16) exactly, so q'' is the joint acceleration that makes
z'' = d^2/dt^2 f(q) equal to the right-hand side of (16), where f(q) = W(q)^T M(q) (q - q_d).
The derivatives of f are exact (second-order Taylor arithmetic), so this path needs neither
Appendix A, nor W'', nor the algebraic loop through q'' that the model itself solves.
The uncompensated loop (gamma = 0 in (15)) is (3) with u_q = W^-T u_z, integrated in joints.
"""

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.integrate import solve_ivp


class Jet:
    """A truncated Taylor series a + b s + c s^2 in one scalar s, for exact directional derivatives."""

    __slots__ = ("a", "b", "c")

    def __init__(self, a, b=0.0, c=0.0):
        self.a, self.b, self.c = a, b, c

    def __add__(self, o):
        if isinstance(o, Jet):
            return Jet(self.a + o.a, self.b + o.b, self.c + o.c)
        return Jet(self.a + o, self.b, self.c)

    __radd__ = __add__

    def __neg__(self):
        return Jet(-self.a, -self.b, -self.c)

    def __sub__(self, o):
        return self + (-o)

    def __rsub__(self, o):
        return (-self) + o

    def __mul__(self, o):
        if isinstance(o, Jet):
            return Jet(self.a * o.a, self.a * o.b + self.b * o.a, self.a * o.c + self.b * o.b + self.c * o.a)
        return Jet(self.a * o, self.b * o, self.c * o)

    __rmul__ = __mul__

    def __truediv__(self, o):
        if not isinstance(o, Jet):
            return Jet(self.a / o, self.b / o, self.c / o)
        a = self.a / o.a
        b = (self.b - a * o.b) / o.a
        c = (self.c - a * o.c - b * o.b) / o.a
        return Jet(a, b, c)

    def __rtruediv__(self, o):
        return Jet(o) / self


def _cos(x):
    if isinstance(x, Jet):
        c, s = math.cos(x.a), math.sin(x.a)
        return Jet(c, -s * x.b, -s * x.c - 0.5 * c * x.b * x.b)
    return math.cos(x)


def _sin(x):
    if isinstance(x, Jet):
        c, s = math.cos(x.a), math.sin(x.a)
        return Jet(s, c * x.b, c * x.c - 0.5 * s * x.b * x.b)
    return math.sin(x)


def _sqrt(x):
    if isinstance(x, Jet):
        a = math.sqrt(x.a)
        b = x.b / (2.0 * a)
        return Jet(a, b, (x.c - b * b) / (2.0 * a))
    return math.sqrt(x)


def _val(x):
    return x.a if isinstance(x, Jet) else x


@dataclass(frozen=True)
class ArmSetup:
    """The closed loop's parameters, named as the ModalArm FMU's parameters."""

    l1: float = 0.4
    l2: float = 0.4
    m1: float = 5.0
    m2: float = 5.0
    K1: float = 20.0
    K2: float = 10.0
    xi1: float = 0.7
    xi2: float = 0.0
    q1_des: float = 0.0
    q2_des: float = 0.0
    g: float = 9.81
    compensateGamma: bool = True
    limitCycle: bool = False
    mode: int = 1
    H_d: float = 0.08
    k_V: float = 1.5
    uz: tuple = (0.0, 0.0)  # the external modal inputs uz1, uz2, held constant

    def with_(self, **kw):
        return replace(self, **kw)


# --- the arm -------------------------------------------------------------------------------


def _jacobians(p, q1, q2):
    """Jacobians d(x, y)/dq of the two point masses (at half of each link)."""
    s1, c1 = _sin(q1), _cos(q1)
    s12, c12 = _sin(q1 + q2), _cos(q1 + q2)
    h1, h2 = 0.5 * p.l1, 0.5 * p.l2
    j1 = ((-h1 * s1, 0.0), (h1 * c1, 0.0))
    j2 = ((-p.l1 * s1 - h2 * s12, -h2 * s12), (p.l1 * c1 + h2 * c12, h2 * c12))
    return j1, j2


def mass_matrix(p, q1, q2):
    """M = sum_i m_i J_i^T J_i, as nested tuples (entries are floats or Jets)."""
    j1, j2 = _jacobians(p, q1, q2)

    def entry(r, c):
        return p.m1 * (j1[0][r] * j1[0][c] + j1[1][r] * j1[1][c]) + p.m2 * (
            j2[0][r] * j2[0][c] + j2[1][r] * j2[1][c]
        )

    m12 = entry(0, 1)
    return ((entry(0, 0), m12), (m12, entry(1, 1)))


def potential(p, q1, q2):
    """Gravity potential with g along -y: the masses' heights times m g."""
    h1, h2 = 0.5 * p.l1, 0.5 * p.l2
    y1 = h1 * _sin(q1)
    y2 = p.l1 * _sin(q1) + h2 * _sin(q1 + q2)
    return p.g * (p.m1 * y1 + p.m2 * y2)


def modal(p, q1, q2):
    """Ascending generalized eigenvalues of K_d w = lambda M w and the M-normalized W.

    Sign rule of the model's documentation: W[0, mode 1] > 0 and W[1, mode 2] > 0.
    Returns (lam1, lam2), W as nested tuples W[row][mode] (floats or Jets).
    """
    (m11, m12), (_, m22) = mass_matrix(p, q1, q2)
    k1, k2 = p.K1, p.K2
    det = m11 * m22 - m12 * m12
    tr = k1 * m22 + k2 * m11
    sq = _sqrt(tr * tr - 4.0 * k1 * k2 * det)
    lam = (2.0 * k1 * k2 / (tr + sq), (tr + sq) / (2.0 * det))
    cols = []
    for k, lk in enumerate(lam):
        # null vectors of the singular K_d - lambda M from its first and from its second row
        from_row1 = (lk * m12, k1 - lk * m11)
        from_row2 = (k2 - lk * m22, lk * m12)
        n1 = _val(from_row1[0]) ** 2 + _val(from_row1[1]) ** 2
        n2 = _val(from_row2[0]) ** 2 + _val(from_row2[1]) ** 2
        w = from_row1 if n1 >= n2 else from_row2
        norm = _sqrt(w[0] * w[0] * m11 + 2.0 * w[0] * w[1] * m12 + w[1] * w[1] * m22)
        sign = 1.0 if _val(w[k]) > 0 else -1.0
        cols.append((sign * w[0] / norm, sign * w[1] / norm))
    W = ((cols[0][0], cols[1][0]), (cols[0][1], cols[1][1]))
    return lam, W


def modal_coordinates(p, q1, q2):
    """f(q) = W^T M (q - q_d) = W^-1 (q - q_d), eq. (6)."""
    (m11, m12), (_, m22) = mass_matrix(p, q1, q2)
    lam, W = modal(p, q1, q2)
    e1, e2 = q1 - p.q1_des, q2 - p.q2_des
    r1 = m11 * e1 + m12 * e2
    r2 = m12 * e1 + m22 * e2
    return (W[0][0] * r1 + W[1][0] * r2, W[0][1] * r1 + W[1][1] * r2), lam


# --- numpy views ---------------------------------------------------------------------------


def M_np(p, q):
    return np.array(mass_matrix(p, float(q[0]), float(q[1])), dtype=float)


def modal_np(p, q):
    lam, W = modal(p, float(q[0]), float(q[1]))
    return np.array(lam, dtype=float), np.array(W, dtype=float)


def _along(fun, p, q, v):
    """fun evaluated on the line q + s v: its outputs are Jets (value, d/ds, 1/2 d^2/ds^2 at s = 0)."""
    return fun(p, Jet(float(q[0]), float(v[0])), Jet(float(q[1]), float(v[1])))


def _jac_f(p, q):
    """d f / d q (2x2) and d lambda / d q (2x2, row = mode)."""
    J = np.empty((2, 2))
    dl = np.empty((2, 2))
    for i, e in enumerate(((1.0, 0.0), (0.0, 1.0))):
        z, lam = _along(modal_coordinates, p, q, e)
        J[:, i] = (z[0].b, z[1].b)
        dl[:, i] = (lam[0].b, lam[1].b)
    return J, dl


def state_outputs(p, q, dq):
    """z, z', lambda, lambda' at a joint state (z' = (df/dq) q' is eq. 8 solved for z')."""
    z, lam = _along(modal_coordinates, p, q, dq)
    return (
        np.array([z[0].a, z[1].a]),
        np.array([z[0].b, z[1].b]),
        np.array([lam[0].a, lam[1].a]),
        np.array([lam[0].b, lam[1].b]),
    )


def energy(p, z, dz, lam):
    """Eq. (24) for the controlled mode."""
    k = p.mode - 1
    return 0.5 * dz[k] ** 2 / lam[k] + 0.5 * z[k] ** 2


def _damping(p):
    xi = [p.xi1, p.xi2]
    if p.limitCycle:
        xi[p.mode - 1] = 0.0  # eq. 23 requires the excited mode undamped
    return np.array(xi)


def modal_input(p, z, dz, lam, dlam):
    """u_z: the external step plus, with the limit cycle, eq. (26) with the corrected last term."""
    uz = np.array(p.uz, dtype=float)
    if p.limitCycle:
        k = p.mode - 1
        Ht = energy(p, z, dz, lam) - p.H_d
        uz[k] += lam[k] * (-p.k_V * Ht * dz[k] + dlam[k] / (2.0 * lam[k] ** 2) * dz[k])
    return uz


def acceleration(p, q, dq):
    """The closed loop's q'' at a joint state."""
    q = np.asarray(q, dtype=float)
    dq = np.asarray(dq, dtype=float)
    zj, lamj = _along(modal_coordinates, p, q, dq)
    z = np.array([zj[0].a, zj[1].a])
    dz = np.array([zj[0].b, zj[1].b])
    lam = np.array([lamj[0].a, lamj[1].a])
    dlam = np.array([lamj[0].b, lamj[1].b])
    xi = _damping(p)
    uz = modal_input(p, z, dz, lam, dlam)
    if p.compensateGamma:
        # (16): z'' = u_z - 2 diag(xi sqrt(lam)) z' - diag(lam) z, and z'' = J q'' + q'^T f'' q'
        ddz = uz - 2.0 * xi * np.sqrt(lam) * dz - lam * z
        curv = 2.0 * np.array([zj[0].c, zj[1].c])
        J, _ = _jac_f(p, q)
        return np.linalg.solve(J, ddz - curv)
    # (3) with (15) and gamma = 0: M q'' = W^-T u_z - D_d q' - K_d (q - q_d), D_d by (10)
    M = M_np(p, q)
    W = np.array(modal(p, float(q[0]), float(q[1]))[1], dtype=float)
    MW = M @ W  # = W^-T
    Dd = MW @ np.diag(2.0 * xi * np.sqrt(lam)) @ MW.T
    Kd = np.diag([p.K1, p.K2])
    rhs = MW @ uz - Dd @ dq - Kd @ (q - np.array([p.q1_des, p.q2_des]))
    return np.linalg.solve(M, rhs)


def joint_torque(p, q, dq, ddq):
    """Eq. (1): tau = M q'' + C q' + g, with C q' = M' q' - 1/2 d(q'^T M q')/dq (Lagrange)."""
    q = np.asarray(q, dtype=float)
    dq = np.asarray(dq, dtype=float)
    Mj = mass_matrix(p, Jet(float(q[0]), float(dq[0])), Jet(float(q[1]), float(dq[1])))
    Mdot = np.array([[Mj[r][c].b for c in range(2)] for r in range(2)])
    grad_ke = np.empty(2)
    grad_v = np.empty(2)
    for i, e in enumerate(((1.0, 0.0), (0.0, 1.0))):
        Me = mass_matrix(p, Jet(float(q[0]), e[0]), Jet(float(q[1]), e[1]))
        dM = np.array([[Me[r][c].b for c in range(2)] for r in range(2)])
        grad_ke[i] = 0.5 * dq @ dM @ dq
        grad_v[i] = potential(p, Jet(float(q[0]), e[0]), Jet(float(q[1]), e[1])).b
    return M_np(p, q) @ ddq + Mdot @ dq - grad_ke + grad_v


def simulate(p, q0, dq0, t_end, t_eval=None, method="DOP853", rtol=1e-12, atol=1e-12):
    """solve_ivp of the closed loop; the result has dense output (`sol.sol(t)`)."""

    def rhs(_t, y):
        return np.concatenate([y[2:], acceleration(p, y[:2], y[2:])])

    y0 = np.concatenate([np.asarray(q0, dtype=float), np.asarray(dq0, dtype=float)])
    sol = solve_ivp(rhs, (0.0, t_end), y0, method=method, rtol=rtol, atol=atol, t_eval=t_eval, dense_output=True)
    if not sol.success:
        raise RuntimeError(sol.message)
    return sol


def trajectory_outputs(p, ts, ys):
    """z, z', lambda, H along states ys (4 x N)."""
    n = len(ts)
    z, dz, lam, H = np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2)), np.empty(n)
    for i in range(n):
        z[i], dz[i], lam[i], _ = state_outputs(p, ys[:2, i], ys[2:, i])
        H[i] = energy(p, z[i], dz[i], lam[i])
    return z, dz, lam, H

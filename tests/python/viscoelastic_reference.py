"""Independent numpy/scipy references for the visco-elastic joint (Ozparpucu & Haddadin).

Written from the paper's equations (eq. 6-7 with the dots restored, eq. 15-18, Table II,
Table III, eq. 28 with the parenthesis corrected, eq. 40), not from the Rust sources:

    M q''     + D_J (q' - theta') + K_J (q - theta) = 0
    B theta'' + D_J (theta' - q') + K_J (theta - q) = tau_m

Sources: 1 velocity (u = theta'), 2 acceleration (u = theta''), 3 torque (u = tau_m in N m).
"""

import numpy as np
from scipy.integrate import quad
from scipy.linalg import expm

VELOCITY, ACCELERATION, TORQUE = 1, 2, 3
OUTPUTS = ("q", "dq", "theta", "dtheta", "phi", "tau_J")


def damping_coefficient(D, K_J=100.0, M=1.0):
    """D_J for a damping ratio D."""
    return 2.0 * D * np.sqrt(K_J * M)


# ---------------------------------------------------------------------------------------------
# Exact zero-order-hold propagation of the physical equations.


def physical_system(source, M=1.0, B=1.0 / 3.0, K_J=100.0, D_J=0.0):
    """(A, b) of x' = A x + b u with x = (q, q', theta, theta').

    Under the velocity source theta' is the input: the fourth state is carried along unchanged
    (its row is zero) and theta' = u is used wherever the equations need it.
    """
    A = np.zeros((4, 4))
    b = np.zeros(4)
    A[0, 1] = 1.0  # q' = dq
    # M q'' = -K_J (q - theta) - D_J (q' - theta')
    A[1, 0] = -K_J / M
    A[1, 1] = -D_J / M
    A[1, 2] = K_J / M
    if source == VELOCITY:
        b[1] = D_J / M  # theta' = u
        b[2] = 1.0  # theta' = u
    else:
        A[1, 3] = D_J / M
        A[2, 3] = 1.0
        if source == ACCELERATION:
            b[3] = 1.0
        elif source == TORQUE:
            # B theta'' = tau_m - K_J (theta - q) - D_J (theta' - q')
            A[3, 0] = K_J / B
            A[3, 1] = D_J / B
            A[3, 2] = -K_J / B
            A[3, 3] = -D_J / B
            b[3] = 1.0 / B
        else:
            raise ValueError(source)
    return A, b


def zoh(A, b, h):
    """Exact discretisation of x' = A x + b u with u held over h: exp([[A, b], [0, 0]] h)."""
    n = A.shape[0]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n] = A
    aug[:n, n] = b
    E = expm(aug * h)
    return E[:n, :n], E[:n, n]


def outputs(x, u, source, K_J=100.0, D_J=0.0):
    """The joint's outputs from the state and the input currently held."""
    q, dq, theta, dtheta = x
    if source == VELOCITY:
        dtheta = u
    phi = theta - q
    return {
        "q": q,
        "dq": dq,
        "theta": theta,
        "dtheta": dtheta,
        "phi": phi,
        "tau_J": K_J * phi + D_J * (dtheta - dq),
    }


def piecewise_constant_response(source, x0, inputs, h, M=1.0, B=1.0 / 3.0, K_J=100.0, D_J=0.0):
    """Outputs at t = h, 2h, ...: input inputs[k] held over [k h, (k+1) h]."""
    A, b = physical_system(source, M, B, K_J, D_J)
    Ad, bd = zoh(A, b, h)
    x = np.array(x0, dtype=float)
    if source == VELOCITY:
        x[3] = 0.0
    rows = []
    for u in inputs:
        x = Ad @ x + bd * u
        rows.append(outputs(x, u, source, K_J, D_J))
    return {k: np.array([r[k] for r in rows]) for k in OUTPUTS}


# ---------------------------------------------------------------------------------------------
# Closed forms of the oscillator x'' + 2 D w x' + w^2 x = f, from rest.


def impulse(t, w, D):
    """Unit impulse response h and its derivative h' (h(0) = 0, h'(0) = 1)."""
    t = np.asarray(t, dtype=float)
    e = np.exp(-D * w * t)
    if D < 1.0:
        wd = w * np.sqrt(1.0 - D * D)
        s, c = np.sin(wd * t), np.cos(wd * t)
        return e * s / wd, e * (c - D * w * s / wd)
    if D == 1.0:
        return t * e, e * (1.0 - w * t)
    ws = w * np.sqrt(D * D - 1.0)
    sh, ch = np.sinh(ws * t), np.cosh(ws * t)
    return e * sh / ws, e * (ch - D * w * sh / ws)


def step(t, w, D):
    """Unit step response g and g' (g(0) = g'(0) = 0, forcing 1): g' = h, g = (1 - h' - 2 D w h)/w^2."""
    hh, dh = impulse(t, w, D)
    return (1.0 - dh - 2.0 * D * w * hh) / (w * w), hh


def constant_input_from_rest(source, t, u, M=1.0, B=1.0 / 3.0, K_J=100.0, D_J=0.0):
    """Closed-form outputs under a constant input from rest.

    velocity:     phi'' + 2 D w phi' + w^2 phi = 0 with phi'(0+) = u (theta' jumps to u);
    acceleration: the same oscillator forced by theta'' = u;
    torque:       the oscillator with w_bar = w sqrt(1 + alpha), D_bar = D sqrt(1 + alpha)
                  forced by tau_m/B, and the momentum M q' + B theta' = tau_m t.
    """
    t = np.asarray(t, dtype=float)
    w = np.sqrt(K_J / M)
    D = D_J / (2.0 * np.sqrt(K_J * M))
    if source == VELOCITY:
        hh, dh = impulse(t, w, D)
        phi, dphi = u * hh, u * dh
        dtheta = np.full_like(t, u)
        theta = u * t
        dq = dtheta - dphi
        q = theta - phi
    elif source == ACCELERATION:
        g, dg = step(t, w, D)
        phi, dphi = u * g, u * dg
        dtheta = u * t
        theta = u * t * t / 2.0
        dq = dtheta - dphi
        q = theta - phi
    elif source == TORQUE:
        alpha = M / B
        g, dg = step(t, w * np.sqrt(1.0 + alpha), D * np.sqrt(1.0 + alpha))
        phi, dphi = (u / B) * g, (u / B) * dg
        dq = (u * t - B * dphi) / (M + B)
        q = (u * t * t / 2.0 - B * phi) / (M + B)
        dtheta = dq + dphi
        theta = q + phi
    else:
        raise ValueError(source)
    return {
        "q": q,
        "dq": dq,
        "theta": theta,
        "dtheta": dtheta,
        "phi": phi,
        "tau_J": K_J * phi + D_J * dphi,
    }


# ---------------------------------------------------------------------------------------------
# Switching functions and the speed gain, as printed in the paper (eq. 28 corrected).


def sigma_velocity(t, w, D, t_f):
    """sigma*(t) of the velocity source: eq. 15 (D = 0), 16, 17 (D = 1), 18 (D > 1)."""
    tau = t_f - np.asarray(t, dtype=float)
    if D == 0.0:
        return -w * np.sin(w * tau)
    if D < 1.0:
        r = np.sqrt(1.0 - D * D)
        wd = w * r
        return -(w / r) * np.exp(-D * w * tau) * np.cos(wd * tau + np.arctan((2 * D * D - 1) / (2 * D * r)))
    if D == 1.0:
        return w * w * np.exp(-w * tau) * (tau - 2.0 / w)
    s = np.sqrt(D * D - 1.0)
    return 2 * D * w * np.exp(-D * w * tau) * (
        (2 * D * D - 1) / (2 * D * s) * np.sinh(s * w * tau) - np.cosh(s * w * tau)
    )


def lambda3_acceleration(t, w, D, t_f):
    """sigma* = lambda3*(t) of the acceleration source, Table III."""
    tau = t_f - np.asarray(t, dtype=float)
    if D == 0.0:
        return -1.0 + np.cos(w * tau)
    if D < 1.0:
        r = np.sqrt(1.0 - D * D)
        return -1.0 + np.exp(-D * w * tau) / r * np.cos(w * r * tau + np.arctan(D / r))
    if D == 1.0:
        return -1.0 + np.exp(-w * tau) * (1.0 - w * tau)
    s = np.sqrt(D * D - 1.0)
    return -1.0 + np.exp(-D * w * tau) * (np.cosh(s * w * tau) - D / s * np.sinh(s * w * tau))


def lambda3_torque(t, w, D, t_f, alpha):
    """sigma* of the torque source: Table III with w_bar = sqrt(1+alpha) w, D_bar = sqrt(1+alpha) D,
    scaled by 1/(1+alpha)."""
    k = np.sqrt(1.0 + alpha)
    return lambda3_acceleration(t, w * k, D * k, t_f) / (1.0 + alpha)


def costate_sigma_velocity(t, w, D, t_f):
    """sigma* = b^T lambda(t), lambda(t) = exp(A^T (t_f - t)) lambda(t_f), lambda(t_f) = (0, -1),
    for the reduced velocity-source dynamics x = (phi, q'), phi' = u - q',
    q'' = w^2 phi + 2 D w (u - q') (eq. 12-13, 36)."""
    A = np.array([[0.0, -1.0], [w * w, -2.0 * D * w]])
    b = np.array([1.0, 2.0 * D * w])
    lam_f = np.array([0.0, -1.0])
    return np.array([b @ (expm(A.T * (t_f - ti)) @ lam_f) for ti in np.atleast_1d(t)])


def switching_instants(w, D, t_f):
    """Instants t in (0, t_f) where sigma* of the velocity source changes sign (Table II).

    0 < D < 1 from eq. 16: w_d tau + arctan((2D^2-1)/(2D sqrt(1-D^2))) = pi/2 + k pi.
    """
    if D == 0.0:
        taus = np.pi / w * np.arange(1, int(w * t_f / np.pi) + 2)
    elif D < 1.0:
        r = np.sqrt(1.0 - D * D)
        wd = w * r
        a = np.arctan((2 * D * D - 1) / (2 * D * r))
        k0 = int(np.ceil((a - np.pi / 2) / np.pi))  # first k with a positive tau
        taus = (np.pi / 2 - a + np.pi * np.arange(k0, k0 + int(wd * t_f / np.pi) + 3)) / wd
    elif D == 1.0:
        taus = np.array([2.0 / w])
    else:
        s = np.sqrt(D * D - 1.0)
        c = 2 * D * D - 1
        taus = np.array([np.log((c + 2 * D * s) / (c - 2 * D * s)) / (2 * w * s)])
    taus = taus[(taus > 0) & (taus < t_f)]
    return np.sort(t_f - taus)


def speed_gain(w, D, t_f):
    """eq. 40: integral_0^t_f |sigma*| dt by adaptive quadrature, switching instants as breakpoints."""
    edges = np.concatenate(([0.0], switching_instants(w, D, t_f), [t_f]))
    total = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        val, err = quad(lambda t: abs(sigma_velocity(t, w, D, t_f)), a, b, epsabs=1e-13, epsrel=1e-12, limit=200)
        total += val
    return total


def bang_bang(t, w, D, t_f, u_max=1.0):
    """Optimal motor velocity of eq. 11: u_max where sigma* < 0, -u_max where sigma* > 0."""
    return np.where(sigma_velocity(t, w, D, t_f) > 0.0, -u_max, u_max)

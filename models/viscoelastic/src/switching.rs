//! The switching functions `sigma*` of the three optimal-control problems (eq. 15-18 and
//! Table II for the velocity source, Table III for the acceleration source, Table III scaled for
//! the torque source) and the switching instants of Table II.
//!
//! All are written in the time to go `tau = t_f - t`. The optimal control is `u_max` where
//! `sigma* < 0` and `u_min` where `sigma* > 0` (eq. 11, 20).

use crate::joint::{Normalized, Source};
use fmu::math::PortableMath as _;
use std::f64::consts::PI;

/// The four damping regimes of the paper, each with its own closed form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regime {
    Undamped,
    Underdamped,
    Critical,
    Overdamped,
}

impl Regime {
    /// The regime of damping ratio `d >= 0`.
    pub fn of(d: f64) -> Regime {
        if d == 0.0 {
            Regime::Undamped
        } else if d < 1.0 {
            Regime::Underdamped
        } else if d == 1.0 {
            Regime::Critical
        } else {
            Regime::Overdamped
        }
    }
}

/// `sigma* = lambda1* + 2 D omega lambda2*` of the velocity source (eq. 15-18).
pub fn sigma_velocity(omega: f64, d: f64, tau: f64) -> f64 {
    let w = omega;
    match Regime::of(d) {
        Regime::Undamped => -w * (w * tau).sin_p(),
        Regime::Underdamped => {
            let r = (1.0 - d * d).sqrt();
            let wd = w * r;
            let beta = ((2.0 * d * d - 1.0) / (2.0 * d * r)).atan_p();
            -w / r * (-d * w * tau).exp_p() * (wd * tau + beta).cos_p()
        }
        Regime::Critical => w * w * (-w * tau).exp_p() * (tau - 2.0 / w),
        Regime::Overdamped => {
            let s = (d * d - 1.0).sqrt();
            // e^{-D w tau} sinh and cosh as decaying exponentials (no overflow for long tau).
            let (ep, em) = ((-(d - s) * w * tau).exp_p(), (-(d + s) * w * tau).exp_p());
            let (sh, ch) = ((ep - em) / 2.0, (ep + em) / 2.0);
            2.0 * d * w * ((2.0 * d * d - 1.0) / (2.0 * d * s) * sh - ch)
        }
    }
}

/// `sigma* = lambda3*` of the acceleration source (Table III).
pub fn sigma_acceleration(omega: f64, d: f64, tau: f64) -> f64 {
    let w = omega;
    match Regime::of(d) {
        Regime::Undamped => -1.0 + (w * tau).cos_p(),
        Regime::Underdamped => {
            let r = (1.0 - d * d).sqrt();
            -1.0 + (-d * w * tau).exp_p() / r * (w * r * tau + (d / r).atan_p()).cos_p()
        }
        Regime::Critical => -1.0 + (-w * tau).exp_p() * (1.0 - w * tau),
        Regime::Overdamped => {
            let s = (d * d - 1.0).sqrt();
            let (ep, em) = ((-(d - s) * w * tau).exp_p(), (-(d + s) * w * tau).exp_p());
            let (sh, ch) = ((ep - em) / 2.0, (ep + em) / 2.0);
            -1.0 + ch - d / s * sh
        }
    }
}

/// `sigma* = lambda3*` of the torque source: Table III with `omega_bar = omega sqrt(1+alpha)`,
/// `D_bar = D sqrt(1+alpha)`, scaled by `1/(1+alpha)` (eq. 27-28, corrected).
pub fn sigma_torque(p: &Normalized, tau: f64) -> f64 {
    sigma_acceleration(p.omega_bar(), p.damping_bar(), tau) / (1.0 + p.alpha)
}

/// The switching function of `source` at time to go `tau`.
pub fn sigma(source: Source, p: &Normalized, tau: f64) -> f64 {
    match source {
        Source::Velocity => sigma_velocity(p.omega, p.damping, tau),
        Source::Acceleration => sigma_acceleration(p.omega, p.damping, tau),
        Source::Torque => sigma_torque(p, tau),
    }
}

/// The `k`-th positive zero (k = 0, 1, ...) in `tau` of the velocity source's `sigma*`;
/// `None` if there is none (for `D >= 1` there is exactly one).
pub fn zero_tau(omega: f64, d: f64, k: usize) -> Option<f64> {
    let kf = k as f64;
    match Regime::of(d) {
        Regime::Undamped => Some((kf + 1.0) * PI / omega),
        Regime::Underdamped => {
            // omega_d tau + arctan((2D^2-1)/(2D sqrt(1-D^2))) = pi/2 + k pi, and
            // pi/2 - arcsin(2D^2-1) = arccos(2D^2-1) = 2 arccos D.
            let wd = omega * (1.0 - d * d).sqrt();
            Some((2.0 * d.acos_p() + kf * PI) / wd)
        }
        Regime::Critical => (k == 0).then_some(2.0 / omega),
        Regime::Overdamped => (k == 0).then(|| {
            let s = (d * d - 1.0).sqrt();
            let r = 2.0 * d * d - 1.0;
            ((r + 2.0 * d * s) / (r - 2.0 * d * s)).ln_p() / (2.0 * omega * s)
        }),
    }
}

/// The switching instants of Table II in `(0, t_f)`, ascending: where the optimal motor velocity
/// changes sign. After the last one the control is `u_max` up to `t_f`.
pub fn switching_instants(omega: f64, d: f64, t_f: f64) -> Vec<f64> {
    let mut ts = Vec::new();
    let mut k = 0;
    while let Some(tau) = zero_tau(omega, d, k) {
        if tau.partial_cmp(&t_f) != Some(std::cmp::Ordering::Less) {
            break;
        }
        ts.push(t_f - tau);
        k += 1;
    }
    ts.reverse();
    ts
}

/// The optimal motor velocity (Table II) at time `t` in units of `u_max`: `+1` or `-1`.
/// At a switching instant it takes the value of the interval that follows.
pub fn bang_bang_sign(instants: &[f64], t: f64) -> f64 {
    let later = instants.iter().filter(|&&s| s > t).count();
    if later % 2 == 0 { 1.0 } else { -1.0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::oscillator::Oscillator;

    const DS: [f64; 9] = [0.0, 0.1, 0.4, 0.7, 0.8, 1.0, 1.5, 2.0, 5.0];

    /// Classical RK4 for an autonomous linear system `y' = f(y)` in `tau`.
    fn rk4<const N: usize>(
        f: impl Fn(&[f64; N]) -> [f64; N],
        y0: [f64; N],
        tau: f64,
        n: usize,
    ) -> [f64; N] {
        let mut y = y0;
        let h = tau / n as f64;
        let add = |y: &[f64; N], k: &[f64; N], s: f64| {
            let mut r = *y;
            for i in 0..N {
                r[i] += s * k[i];
            }
            r
        };
        for _ in 0..n {
            let k1 = f(&y);
            let k2 = f(&add(&y, &k1, h / 2.0));
            let k3 = f(&add(&y, &k2, h / 2.0));
            let k4 = f(&add(&y, &k3, h));
            for i in 0..N {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        y
    }

    /// Eq. 13 with the initial values of eq. 14: sigma = lambda1 + 2 D omega lambda2.
    #[test]
    fn velocity_sigma_against_costates_eq13() {
        let w = 10.0;
        for d in DS {
            let f = |l: &[f64; 2]| [w * w * l[1], -l[0] - 2.0 * d * w * l[1]];
            for tau in [0.05, 0.31, 1.0] {
                let l = rk4(f, [0.0, -1.0], tau, 20_000);
                let num = l[0] + 2.0 * d * w * l[1];
                let cf = sigma_velocity(w, d, tau);
                assert!(
                    (num - cf).abs() < 1e-9 * w * w,
                    "D={d} tau={tau}: {num} vs {cf}"
                );
            }
        }
    }

    /// Eq. 21: the third costate of the acceleration source.
    #[test]
    fn acceleration_sigma_against_costates_eq21() {
        let w = 10.0;
        for d in DS {
            let f = |l: &[f64; 3]| {
                let s = l[0] + 2.0 * d * w * l[1];
                [w * w * l[1], -s, s]
            };
            for tau in [0.05, 0.31, 1.0] {
                let l = rk4(f, [0.0, -1.0, 0.0], tau, 20_000);
                let cf = sigma_acceleration(w, d, tau);
                assert!(
                    (l[2] - cf).abs() < 1e-11,
                    "D={d} tau={tau}: {} vs {cf}",
                    l[2]
                );
            }
        }
    }

    /// Eq. 26 integrated with the physical omega, D, alpha against the scaled Table III, which
    /// holds only with omega_bar = omega sqrt(1+alpha), D_bar = D sqrt(1+alpha). The printed
    /// sqrt(1 + alpha omega), sqrt(1 + alpha D) fail.
    #[test]
    fn torque_sigma_against_costates_eq26() {
        let (w, al) = (10.0, 3.0);
        for d in DS {
            let p = Normalized {
                omega: w,
                damping: d,
                alpha: al,
            };
            let f = |l: &[f64; 3]| {
                let s = l[0] + 2.0 * d * w * l[1];
                [w * w * l[1], -(al + 1.0) * s, s]
            };
            for tau in [0.05, 0.31, 1.0] {
                let l = rk4(f, [0.0, -1.0, 0.0], tau, 40_000);
                let cf = sigma_torque(&p, tau);
                assert!(
                    (l[2] - cf).abs() < 1e-11,
                    "D={d} tau={tau}: {} vs {cf}",
                    l[2]
                );
            }
        }
        // The printed parenthesisation gives a different function.
        let (d, tau) = (0.4, 0.31);
        let f = |l: &[f64; 3]| {
            let s = l[0] + 2.0 * d * w * l[1];
            [w * w * l[1], -(al + 1.0) * s, s]
        };
        let l = rk4(f, [0.0, -1.0, 0.0], tau, 40_000);
        let printed =
            sigma_acceleration((1.0 + al * w).sqrt(), (1.0 + al * d).sqrt(), tau) / (1.0 + al);
        assert!((l[2] - printed).abs() > 1e-3);
    }

    /// The costates are those of `lambda' = -A^T lambda`, `lambda(t_f) = -e_{q'}` for the reduced
    /// dynamics of `Normalized::affine`: eq. 13, 21, 26 follow from the joint's equations.
    #[test]
    fn costate_equations_follow_from_the_dynamics() {
        let p = Normalized {
            omega: 10.0,
            damping: 0.4,
            alpha: 3.0,
        };
        for source in Source::ALL {
            let (a, b) = p.affine(source);
            let n = a.nrows();
            let tau = 0.27;
            // lambda(t_f - tau) = -exp(A^T tau) e_{q'}.
            let lam = -(a.transpose() * tau)
                .exp()
                .column(crate::joint::DQ)
                .into_owned();
            let s = lam.dot(&b);
            let cf = sigma(source, &p, tau);
            assert!((s - cf).abs() < 1e-12, "{source:?} n={n}: {s} vs {cf}");
        }
    }

    /// The paper's per-regime forms agree with the single stable form `sigma* = h''` near every
    /// regime boundary, and Table III is `-1 + h'`.
    #[test]
    fn regime_forms_agree_with_the_impulse_response() {
        let w = 10.0;
        for d in [1e-9, 0.4, 0.999_999, 1.0, 1.000_001, 3.0] {
            let osc = Oscillator::new(w, d);
            for tau in [0.0, 0.02, 0.2, 0.9, 3.0] {
                let sv = sigma_velocity(w, d, tau);
                assert!((sv - osc.ddh(tau)).abs() < 1e-8, "D={d} tau={tau}");
                let sa = sigma_acceleration(w, d, tau);
                assert!((sa - (-1.0 + osc.dh(tau))).abs() < 1e-8, "D={d} tau={tau}");
            }
        }
    }

    #[test]
    fn switching_instants_of_table2() {
        let (w, t_f) = (10.0, 1.0);
        // D = 1: t* = t_f - 2/omega.
        let ts = switching_instants(w, 1.0, t_f);
        assert_eq!(ts.len(), 1);
        assert!((ts[0] - (t_f - 0.2)).abs() < 1e-15);
        // D = 0: sin(omega (t_f - t)) changes sign at t_f - k pi/omega: three in (0, 1).
        let ts = switching_instants(w, 0.0, t_f);
        assert_eq!(ts.len(), 3);
        for d in DS {
            let ts = switching_instants(w, d, t_f);
            for &t in &ts {
                let tau = t_f - t;
                let (a, b) = (
                    sigma_velocity(w, d, tau - 1e-7),
                    sigma_velocity(w, d, tau + 1e-7),
                );
                assert!(a * b < 0.0, "D={d}: no sign change at t={t}");
            }
            // No other sign change on a fine grid.
            let mut changes = 0;
            let n = 100_000;
            for i in 0..n {
                let (t0, t1) = (i as f64 / n as f64, (i + 1) as f64 / n as f64);
                if sigma_velocity(w, d, t_f - t0) * sigma_velocity(w, d, t_f - t1) < 0.0 {
                    changes += 1;
                }
            }
            assert_eq!(changes, ts.len(), "D={d}");
            // u = u_max where sigma < 0 (eq. 11).
            for i in 0..200 {
                let t = (i as f64 + 0.5) / 200.0;
                let s = sigma_velocity(w, d, t_f - t);
                if s.abs() > 1e-6 {
                    assert_eq!(bang_bang_sign(&ts, t), -s.signum(), "D={d} t={t}");
                }
            }
        }
    }

    /// The acceleration and torque sources' switching functions never turn positive (eq. 23, 29).
    #[test]
    fn acceleration_and_torque_sigma_are_never_positive() {
        for d in DS {
            let p = Normalized {
                omega: 10.0,
                damping: d,
                alpha: 3.0,
            };
            for i in 0..2000 {
                let tau = i as f64 * 1e-3;
                assert!(sigma(Source::Acceleration, &p, tau) <= 1e-15);
                assert!(sigma(Source::Torque, &p, tau) <= 1e-15);
            }
        }
    }
}

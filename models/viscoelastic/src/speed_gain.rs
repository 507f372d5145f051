//! The joint speed gain `epsilon = max q'(t_f) / theta'_max` of the velocity source from rest
//! (eq. 40) and its closed forms for a given switching number (Table IV, corrected).

use crate::oscillator::Oscillator;
use crate::switching::zero_tau;
use fmu::math::PortableMath as _;

/// `epsilon(t_f) = integral_0^t_f |sigma*(t)| dt` (eq. 40).
///
/// Since `sigma*(t) = h''(t_f - t)` with `h` the oscillator's impulse response, the integral over
/// each interval between consecutive switching instants is `|h'(tau_b) - h'(tau_a)|`: exact, no
/// quadrature.
pub fn speed_gain(omega: f64, d: f64, t_f: f64) -> f64 {
    let osc = Oscillator::new(omega, d);
    let mut eps = 0.0;
    let mut dh_a = 1.0;
    let mut k = 0;
    loop {
        let tau_b = match zero_tau(omega, d, k) {
            Some(z) if z < t_f => z,
            _ => t_f,
        };
        let dh_b = osc.dh(tau_b);
        eps += (dh_b - dh_a).abs();
        if tau_b >= t_f {
            return eps;
        }
        dh_a = dh_b;
        k += 1;
    }
}

/// The switching number `n` of Table IV's rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Switches {
    Finite(u32),
    /// The limit `n -> infinity` (`t_f -> infinity`).
    Infinite,
}

/// `F1(D) = exp(-2 D arccos(D) / sqrt(1 - D^2))` for `0 < D < 1`: the printed
/// `exp(-D/sqrt(1-D^2) (pi - arctan(2D sqrt(1-D^2)/(1-2D^2))))` with the arctan on its branch in
/// `(0, pi)`.
pub fn f1(d: f64) -> f64 {
    (-2.0 * d * d.acos_p() / (1.0 - d * d).sqrt()).exp_p()
}

/// `F2(D) = (2D^2 - 1 + 2D sqrt(D^2 - 1))^(-D/sqrt(D^2 - 1))` for `D > 1`.
pub fn f2(d: f64) -> f64 {
    let s = (d * d - 1.0).sqrt();
    (2.0 * d * d - 1.0 + 2.0 * d * s).powf_p(-d / s)
}

/// `F3(D) = exp(-pi D / sqrt(1 - D^2))` for `0 < D < 1`: the decay of `|h'|` over half a damped
/// period.
pub fn f3(d: f64) -> f64 {
    (-std::f64::consts::PI * d / (1.0 - d * d).sqrt()).exp_p()
}

/// Table IV, corrected: the speed gain for switching number `n` with `sigma*(0) = 0`, i.e.
/// `t_f` at the `(n+1)`-th zero of `sigma*`. `None` where the table has no entry (`D >= 1` has at
/// most one switch; its `n = 1` entry is the limit `t_f -> infinity`); `D = 0, n -> infinity`
/// is `+infinity`.
pub fn table4(d: f64, n: Switches) -> Option<f64> {
    use Switches::*;
    if d == 0.0 {
        return Some(match n {
            Finite(n) => 2.0 * (f64::from(n) + 1.0),
            Infinite => f64::INFINITY,
        });
    }
    if d < 1.0 {
        let (a, c) = (f1(d), f3(d));
        return Some(match n {
            Finite(0) => 1.0 + a,
            Finite(n) => {
                let geometric: f64 = (0..n).map(|i| c.powi(i as i32)).sum();
                1.0 + a * (2.0 * geometric + c.powi(n as i32))
            }
            Infinite => 1.0 + 2.0 * a / (1.0 - c),
        });
    }
    let f = if d == 1.0 { (-2.0f64).exp_p() } else { f2(d) };
    match n {
        Finite(0) => Some(1.0 + f),
        Finite(1) => Some(1.0 + 2.0 * f),
        _ => None,
    }
}

/// Table IV's `0 < D < 1` column exactly as printed (principal arctan in `F1`, `2 F1` factored
/// out of the `n >= 2` entry). Kept to show where it is wrong.
pub fn table4_printed_underdamped(d: f64, n: u32) -> f64 {
    let r = (1.0 - d * d).sqrt();
    let f1 =
        (-d / r * (std::f64::consts::PI - (2.0 * d * r / (1.0 - 2.0 * d * d)).atan_p())).exp_p();
    let c = f3(d);
    match n {
        0 => 1.0 + f1,
        1 => 1.0 + f1 * (2.0 + c),
        n => {
            let geometric: f64 = (0..n).map(|i| c.powi(i as i32)).sum();
            1.0 + 2.0 * f1 * (geometric + c.powi(n as i32))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::switching::{sigma_velocity, switching_instants};

    /// Adaptive Simpson quadrature, an independent check of the closed form.
    fn adaptive_simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> f64 {
        #[allow(clippy::too_many_arguments)]
        fn rec(
            f: &dyn Fn(f64) -> f64,
            a: f64,
            b: f64,
            fa: f64,
            fm: f64,
            fb: f64,
            whole: f64,
            tol: f64,
            depth: u32,
        ) -> f64 {
            let m = 0.5 * (a + b);
            let (lm, rm) = (0.5 * (a + m), 0.5 * (m + b));
            let (flm, frm) = (f(lm), f(rm));
            let left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
            let right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
            let delta = left + right - whole;
            if depth == 0 || delta.abs() <= 15.0 * tol {
                left + right + delta / 15.0
            } else {
                rec(f, a, m, fa, flm, fm, left, tol / 2.0, depth - 1)
                    + rec(f, m, b, fm, frm, fb, right, tol / 2.0, depth - 1)
            }
        }
        let m = 0.5 * (a + b);
        let (fa, fm, fb) = (f(a), f(m), f(b));
        rec(
            f,
            a,
            b,
            fa,
            fm,
            fb,
            (b - a) / 6.0 * (fa + 4.0 * fm + fb),
            tol,
            50,
        )
    }

    /// Eq. 40 by quadrature of |sigma*| with the switching instants as breakpoints.
    fn speed_gain_by_quadrature(w: f64, d: f64, t_f: f64) -> f64 {
        let mut pts = vec![0.0];
        pts.extend(switching_instants(w, d, t_f));
        pts.push(t_f);
        let f = |t: f64| sigma_velocity(w, d, t_f - t).abs();
        pts.windows(2)
            .map(|p| adaptive_simpson(&f, p[0], p[1], 1e-13))
            .sum()
    }

    #[test]
    fn closed_form_against_quadrature() {
        for d in [0.0, 0.2, 0.4, 0.75, 1.0, 2.0, 4.0] {
            for t_f in [0.1, 0.5, 1.0, 2.3] {
                let cf = speed_gain(10.0, d, t_f);
                let q = speed_gain_by_quadrature(10.0, d, t_f);
                assert!((cf - q).abs() < 1e-10, "D={d} t_f={t_f}: {cf} vs {q}");
            }
        }
    }

    /// Table V row 1 (velocity source, omega = 10 rad/s, t_f = 1 s): 6.16, 1.94, 1.27, 1.10.
    /// The D = 2 entry is 1.090 at t_f = 1 s; the printed 1.10 is the t_f -> infinity limit.
    #[test]
    fn table5_velocity_row() {
        let round2 = |x: f64| (x * 100.0).round() / 100.0;
        assert_eq!(round2(speed_gain(10.0, 0.0, 1.0)), 6.16);
        assert_eq!(round2(speed_gain(10.0, 0.4, 1.0)), 1.94);
        assert_eq!(round2(speed_gain(10.0, 1.0, 1.0)), 1.27);
        let at_1s = speed_gain(10.0, 2.0, 1.0);
        assert_eq!((at_1s * 1000.0).round() / 1000.0, 1.090);
        let limit = table4(2.0, Switches::Finite(1)).unwrap();
        assert_eq!(round2(limit), 1.10);
        assert!((speed_gain(10.0, 2.0, 30.0) - limit).abs() < 1e-12);
    }

    /// The corrected Table IV equals eq. 40 at t_f on the (n+1)-th zero of sigma*.
    #[test]
    fn corrected_table4_equals_eq40() {
        let w = 10.0;
        for d in [0.0, 0.05, 0.3, 0.6, 0.7, 0.75, 0.9, 0.99] {
            for n in 0..6u32 {
                let t_f = zero_tau(w, d, n as usize).unwrap();
                let eq40 = speed_gain(w, d, t_f);
                let t4 = table4(d, Switches::Finite(n)).unwrap();
                assert!((eq40 - t4).abs() < 1e-12, "D={d} n={n}: {eq40} vs {t4}");
            }
            if d > 0.0 {
                let inf = table4(d, Switches::Infinite).unwrap();
                let long = speed_gain(w, d, 4000.0 / w);
                assert!((inf - long).abs() < 1e-9, "D={d}: {inf} vs {long}");
            }
        }
        for d in [1.0, 1.2, 2.0, 5.0] {
            let t_f = zero_tau(w, d, 0).unwrap();
            let t0 = table4(d, Switches::Finite(0)).unwrap();
            assert!((speed_gain(w, d, t_f) - t0).abs() < 1e-12, "D={d}");
            let t1 = table4(d, Switches::Finite(1)).unwrap();
            assert!((speed_gain(w, d, 400.0) - t1).abs() < 1e-12, "D={d}");
            assert_eq!(table4(d, Switches::Finite(2)), None);
        }
    }

    /// Where the printed Table IV is wrong: its n >= 2 entry (it gives 2n+3 at D -> 0 and
    /// disagrees with eq. 40 at every D), and its F1 for D > 1/sqrt(2).
    #[test]
    fn printed_table4_is_wrong_where_stated() {
        let w = 10.0;
        // n = 0, 1 as printed are right below 1/sqrt(2).
        for d in [0.1, 0.4, 0.7] {
            for n in 0..2 {
                let t4 = table4(d, Switches::Finite(n)).unwrap();
                assert!((table4_printed_underdamped(d, n) - t4).abs() < 1e-12);
            }
        }
        // n >= 2: wrong for every D, and 2n + 3 instead of 2(n+1) as D -> 0.
        for d in [0.1, 0.4, 0.7] {
            for n in 2..4 {
                let eq40 = speed_gain(w, d, zero_tau(w, d, n as usize).unwrap());
                // The printed entry counts the last half-swing twice: it is off by F1 F3^n.
                let extra = f1(d) * f3(d).powi(n as i32);
                let printed = table4_printed_underdamped(d, n);
                assert!(
                    extra > 1e-6 && (printed - eq40 - extra).abs() < 1e-12,
                    "D={d} n={n}"
                );
            }
        }
        for n in 2..5u32 {
            let near0 = table4_printed_underdamped(1e-12, n);
            assert!((near0 - f64::from(2 * n + 3)).abs() < 1e-9);
            assert!(
                (speed_gain(w, 0.0, zero_tau(w, 0.0, n as usize).unwrap()) - f64::from(2 * n + 2))
                    .abs()
                    < 1e-12
            );
        }
        // F1 with the principal arctan collapses above 1/sqrt(2).
        for d in [0.75, 0.8, 0.9] {
            let eq40 = speed_gain(w, d, zero_tau(w, d, 0).unwrap());
            let printed = table4_printed_underdamped(d, 0);
            assert!((eq40 - (1.0 + f1(d))).abs() < 1e-12);
            assert!(eq40 - printed > 1e-3, "D={d}: printed {printed} vs {eq40}");
        }
    }

    /// Table IV's D = 0 column, and the continuity of the corrected columns at D -> 0 and D -> 1.
    #[test]
    fn table4_limits() {
        assert_eq!(table4(0.0, Switches::Finite(0)), Some(2.0));
        assert_eq!(table4(0.0, Switches::Finite(1)), Some(4.0));
        for n in 0..4 {
            let a = table4(1e-10, Switches::Finite(n)).unwrap();
            assert!((a - 2.0 * (f64::from(n) + 1.0)).abs() < 1e-8);
        }
        let below = table4(1.0 - 1e-9, Switches::Finite(0)).unwrap();
        let at = table4(1.0, Switches::Finite(0)).unwrap();
        let above = table4(1.0 + 1e-9, Switches::Finite(0)).unwrap();
        assert!((below - at).abs() < 1e-6 && (above - at).abs() < 1e-6);
    }
}

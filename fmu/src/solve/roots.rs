//! Bracketed location of the first sign change of a function (event location).
//!
//! The function is `g(t) >= 0` before the event and `g(t) < 0` after it; the engine builds it as
//! the minimum over the indicators of `sign_i · z_i(t)`, so its first root is the earliest
//! crossing of any indicator. Illinois false position converges superlinearly near a simple
//! root; a bisection step is forced whenever the bracket fails to halve in three iterations,
//! which bounds the work at kinks of the minimum and at multiple roots.

use crate::model::ModelResult;

/// Bracket width asked for, relative to the time scale `max(1, |t|)`.
pub const RELATIVE_WIDTH: f64 = 1e-13;

/// Width at which a bracket around `t` counts as located.
pub fn width_at(t: f64) -> f64 {
    RELATIVE_WIDTH * t.abs().max(1.0)
}

/// Narrows `[a, b]` with `g(a) = ga >= 0` and `g(b) = gb < 0` to a bracket no wider than
/// `width_at(b)` (or two adjacent floating-point numbers) and returns `(t_left, t_right)`:
/// `g(t_left) >= 0`, `g(t_right) < 0`.
pub fn locate(
    mut g: impl FnMut(f64) -> ModelResult<f64>,
    mut a: f64,
    mut ga: f64,
    mut b: f64,
    mut gb: f64,
) -> ModelResult<(f64, f64)> {
    if !(ga >= 0.0 && gb < 0.0 && a < b) {
        return Err(format!(
            "event location: [{a}, {b}] does not bracket a sign change (g = {ga}, {gb})"
        ));
    }
    // Which end was replaced last (+1: a, -1: b), for the Illinois halving.
    let mut side = 0i8;
    let mut width_ref = b - a;
    let mut since_ref = 0;
    for _ in 0..400 {
        let w = b - a;
        let tol = width_at(b);
        if w <= tol {
            break;
        }
        let mut c = if since_ref >= 3 && w > 0.5 * width_ref {
            width_ref = w;
            since_ref = 0;
            a + 0.5 * w
        } else {
            // ga >= 0 > gb, so the denominator is nonzero.
            b - gb * (w / (gb - ga))
        };
        // Keep the trial point strictly inside, at least a quarter width from either end, so
        // that a root sitting on an end (g(a) = 0) still shrinks the bracket to `tol`.
        let margin = (0.25 * tol).min(0.25 * w);
        c = c.clamp(a + margin, b - margin);
        if c <= a || c >= b || !c.is_finite() {
            break; // a and b are adjacent floats
        }
        let gc = g(c)?;
        if gc.is_nan() {
            return Err(format!(
                "event location: indicator is not a number at t = {c}"
            ));
        }
        if gc < 0.0 {
            b = c;
            gb = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
        since_ref += 1;
        if b - a <= 0.5 * width_ref {
            width_ref = b - a;
            since_ref = 0;
        }
    }
    Ok((a, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(f: impl Fn(f64) -> f64, a: f64, b: f64) -> ((f64, f64), usize) {
        let mut n = 0;
        let r = locate(
            |t| {
                n += 1;
                Ok(f(t))
            },
            a,
            f(a),
            b,
            f(b),
        )
        .unwrap();
        (r, n)
    }

    #[test]
    fn simple_root_is_bracketed_tightly_and_fast() {
        let root = std::f64::consts::LN_2;
        let ((l, r), n) = run(|t| (-t).exp() - 0.5, 0.0, 3.0);
        assert!(l <= root && root <= r + 1e-16, "{l} {r}");
        assert!(r - l <= 1e-13);
        assert!((-l).exp() - 0.5 >= 0.0 && (-r).exp() - 0.5 < 0.0);
        assert!(n < 30, "{n} evaluations");
    }

    #[test]
    fn large_times_use_relative_width() {
        let root = 1000.0 + 1.0 / 3.0;
        let ((l, r), _) = run(|t| root - t, 900.0, 1100.0);
        assert!(r - l <= 1e-13 * 1100.0);
        assert!(l <= root && root <= r);
    }

    #[test]
    fn root_at_left_end_and_flat_functions() {
        // g(a) = 0 exactly: the event is right at a.
        let ((l, r), _) = run(|t| -t, 0.0, 1.0);
        assert_eq!(l, 0.0);
        assert!(r <= 1e-13);
        // Triple root: slow for false position, the bisection safeguard bounds the work.
        let ((l, r), n) = run(|t| (0.3 - t).powi(3), 0.0, 1.0);
        assert!(l <= 0.3 && 0.3 <= r && r - l <= 1e-13);
        assert!(n < 200, "{n} evaluations");
        // Step function (a discontinuous indicator).
        let ((l, r), n) = run(|t| if t < 0.6 { 1.0 } else { -1.0 }, 0.0, 1.0);
        assert!(l < 0.6 && 0.6 <= r && r - l <= 1e-13);
        assert!(n < 80, "{n} evaluations");
    }

    #[test]
    fn kink_of_a_minimum_of_two_indicators() {
        // The earliest of two roots wins.
        let f = |t: f64| (0.7 - t).min(3.0 * (0.4 - t));
        let ((l, r), _) = run(f, 0.0, 1.0);
        assert!(l <= 0.4 && 0.4 <= r && r - l <= 1e-13);
    }

    #[test]
    fn bad_bracket_is_an_error() {
        assert!(locate(|_| Ok(1.0), 0.0, 1.0, 1.0, 1.0).is_err());
        assert!(locate(|_| Ok(1.0), 1.0, 1.0, 0.0, -1.0).is_err());
    }
}

//! Interior extrema of the states within a step, where a threshold can be crossed and
//! re-crossed without any sign change between the step's ends.

use crate::model::ModelResult;

/// Times inside `(0, 1)` (as fractions of a step of size `h`) where some component's cubic
/// Hermite interpolant from `(x0, dx0)` to `(x1, dx1)` has an extremum, for components whose
/// derivative changes sign. Calls `visit` for each.
#[inline]
pub fn hermite_extrema(
    x0: &[f64],
    dx0: &[f64],
    x1: &[f64],
    dx1: &[f64],
    h: f64,
    mut visit: impl FnMut(f64) -> ModelResult,
) -> ModelResult {
    let ends = x0.iter().zip(x1).zip(dx0.iter().zip(dx1));
    for ((&xa, &xb), (&da, &db)) in ends {
        let (d0, d1) = (da * h, db * h);
        if !((d0 > 0.0 && d1 < 0.0) || (d0 < 0.0 && d1 > 0.0)) {
            continue;
        }
        // p(θ) = x0 + d0 θ + (3Δ - 2d0 - d1) θ² + (d0 + d1 - 2Δ) θ³ with Δ = x1 - x0;
        // p'(θ) = d0 + 2 c2 θ + 3 c3 θ² changes sign on (0, 1): one root there.
        let delta = xb - xa;
        let c2 = 3.0 * delta - 2.0 * d0 - d1;
        let c3 = d0 + d1 - 2.0 * delta;
        visit(derivative_root(d0, 2.0 * c2, 3.0 * c3))?;
    }
    Ok(())
}

/// The root in `(0, 1)` of `p'(θ) = c0 + c1 θ + c2 θ²` given that `p'` changes sign there.
///
/// Closed form with the cancellation-free quadratic formula, so that an extremum very close to
/// an end of a long step (a small hop after a bounce) is located to rounding accuracy; the
/// check is only as good as this location. Falls back to bisection if rounding puts neither
/// root inside.
pub fn derivative_root(c0: f64, c1: f64, c2: f64) -> f64 {
    let disc = (c1 * c1 - 4.0 * c2 * c0).max(0.0);
    let q = -0.5 * (c1 + c1.signum() * disc.sqrt());
    for r in [c0 / q, q / c2] {
        if r > 0.0 && r < 1.0 {
            return r;
        }
    }
    let dp = |th: f64| c0 + th * (c1 + c2 * th);
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if (dp(mid) > 0.0) == (c0 > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Cubic Hermite interpolation of the states at fraction `th` of a step `h`.
pub fn hermite(x0: &[f64], dx0: &[f64], x1: &[f64], dx1: &[f64], h: f64, th: f64, out: &mut [f64]) {
    let (t2, t3) = (th * th, th * th * th);
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + th;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = t3 - t2;
    for i in 0..out.len() {
        out[i] = h00 * x0[i] + h10 * h * dx0[i] + h01 * x1[i] + h11 * h * dx1[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivative_root_near_the_ends_and_in_the_middle() {
        // p'(θ) = (θ - r)(θ - 7) scaled: one root r in (0, 1).
        for r in [1e-9, 3.3e-6, 0.5, 1.0 - 1e-9] {
            let (c0, c1, c2) = (7.0 * r * 3.0, -(r + 7.0) * 3.0, 3.0);
            let got = derivative_root(c0, c1, c2);
            assert!((got - r).abs() <= 1e-15 * 8.0, "{r}: {got}");
        }
        // Linear p' (c2 = 0) and a near-zero c2 from rounding.
        assert!((derivative_root(2.0, -4.0, 0.0) - 0.5).abs() < 1e-16);
        assert!((derivative_root(2.0, -4.0, 1e-17) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn apex_of_a_thrown_mass_is_found_in_a_long_step() {
        // h(t) = v t - g t²/2 over [0, 6]: apex at v / g, very close to the step's start.
        let (v, g, h) = (2e-4, 9.81, 6.0);
        let x0 = [0.0, v];
        let dx0 = [v, -g];
        let x1 = [v * h - 0.5 * g * h * h, v - g * h];
        let dx1 = [v - g * h, -g];
        let mut seen = Vec::new();
        hermite_extrema(&x0, &dx0, &x1, &dx1, h, |th| {
            seen.push(th * h);
            Ok(())
        })
        .unwrap();
        assert_eq!(seen.len(), 1);
        assert!((seen[0] - v / g).abs() < 1e-15, "{seen:?}");
        let mut x = [0.0; 2];
        hermite(&x0, &dx0, &x1, &dx1, h, seen[0] / h, &mut x);
        assert!((x[0] - v * v / (2.0 * g)).abs() < 1e-18);
    }
}

//! Locating the first instant a closed-form event function becomes positive.
//!
//! Event functions here are smooth but oscillatory (several roots per stroke), so a root is
//! first bracketed by scanning on a grid finer than the fastest oscillation, then refined. A
//! function that only touches zero from below (a zero with zero slope, e.g. the contact force of
//! an undamped push) never becomes positive and is therefore never reported.

/// How the bracket found by scanning is refined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refine {
    /// Illinois-modified regula falsi with a bisection safeguard (fast, used by default).
    Illinois,
    /// Plain bisection to the last representable bit (slow; the independent reference).
    Bisection,
}

/// The first `t` in `(t0, t1]` at which `g` changes from `<= 0` to `> 0`, scanning with step
/// `dt`. Returns the smallest `t` found with `g(t) > 0` (the bracket's right end after
/// refinement), so an event handled at that instant sees the condition already met.
pub fn first_up_crossing(
    g: impl Fn(f64) -> f64,
    t0: f64,
    t1: f64,
    dt: f64,
    refine: Refine,
) -> Option<f64> {
    // Written to reject NaN as well as empty intervals.
    if t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater)
        || dt.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
    {
        return None;
    }
    let n = ((t1 - t0) / dt).ceil().clamp(1.0, 1e9);
    // Index-based grid: accumulating dt would drift.
    let steps = n as u64;
    let at = |i: u64| {
        if i == steps {
            t1
        } else {
            t0 + (t1 - t0) * (i as f64) / (steps as f64)
        }
    };
    let finish = |lo: f64, hi: f64, g_lo: f64, g_hi: f64| match refine {
        Refine::Illinois => illinois(&g, lo, hi, g_lo, g_hi),
        Refine::Bisection => bisect(&g, lo, hi),
    };
    // (t, g) of the two previous grid points, to spot a local maximum between grid points.
    let mut prev: Option<(f64, f64)> = None;
    let mut lo = t0;
    let mut g_lo = g(t0);
    for i in 1..=steps {
        let hi = at(i);
        let g_hi = g(hi);
        if g_hi > 0.0 && g_lo <= 0.0 {
            return Some(finish(lo, hi, g_lo, g_hi));
        }
        // A grazing crossing: g rises and falls again between three grid points, all <= 0.
        // Its peak may still be positive; find it and bracket the crossing before it.
        if let Some((t_a, g_a)) = prev
            && g_a < g_lo
            && g_lo >= g_hi
            && g_lo <= 0.0
        {
            let (t_p, g_p) = golden_max(&g, t_a, hi);
            if g_p > 0.0 {
                return Some(finish(t_a, t_p, g_a, g_p));
            }
        }
        prev = Some((lo, g_lo));
        lo = hi;
        g_lo = g_hi;
    }
    None
}

/// Golden-section search for the maximum of `g` on `[a, b]` (unimodal there), stopping once
/// the positive part is reached or the bracket cannot shrink any more.
fn golden_max(g: &impl Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let s = golden_section(g, a, b, 200, |a, b, gc, gd| {
        gc.max(gd) > 0.0 || b - a <= 4.0 * f64::EPSILON * b.abs().max(a.abs())
    });
    if s.c.1 > s.d.1 { s.c } else { s.d }
}

/// The last bracket of a [`golden_section`] search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Golden {
    pub a: f64,
    pub b: f64,
    /// The inner points `(c, g(c))` and `(d, g(d))`, `a < c < d < b`.
    pub c: (f64, f64),
    pub d: (f64, f64),
}

/// Golden-section search for a maximum of `g` on `[a, b]`: at most `rounds` reductions of the
/// bracket, each made only while `done(a, b, g(c), g(d))` is false.
pub(crate) fn golden_section(
    g: &impl Fn(f64) -> f64,
    mut a: f64,
    mut b: f64,
    rounds: usize,
    done: impl Fn(f64, f64, f64, f64) -> bool,
) -> Golden {
    let r = (5.0_f64.sqrt() - 1.0) / 2.0;
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut gc, mut gd) = (g(c), g(d));
    for _ in 0..rounds {
        if done(a, b, gc, gd) {
            break;
        }
        if gc > gd {
            b = d;
            d = c;
            gd = gc;
            c = b - r * (b - a);
            gc = g(c);
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + r * (b - a);
            gd = g(d);
        }
    }
    Golden {
        a,
        b,
        c: (c, gc),
        d: (d, gd),
    }
}

/// Bisection keeping `g(lo) <= 0 < g(hi)`, until the bracket cannot shrink any more.
pub fn bisect(g: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..2000 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if g(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// Illinois regula falsi on a bracket with `g(lo) <= 0 < g(hi)`; falls back to bisection when
/// it stalls. Converges superlinearly to a simple root and never leaves the bracket.
fn illinois(
    g: &impl Fn(f64) -> f64,
    mut lo: f64,
    mut hi: f64,
    mut g_lo: f64,
    mut g_hi: f64,
) -> f64 {
    let mut side = 0i8;
    for iter in 0..300 {
        let width = hi - lo;
        if width <= 4.0 * f64::EPSILON * hi.abs().max(lo.abs()) || width <= f64::MIN_POSITIVE {
            break;
        }
        let mut t = if g_hi != g_lo {
            hi - g_hi * (hi - lo) / (g_hi - g_lo)
        } else {
            0.5 * (lo + hi)
        };
        // Every fourth iteration bisects, so slow convergence costs at most a factor.
        if !(t > lo && t < hi) || iter % 4 == 3 {
            t = 0.5 * (lo + hi);
        }
        if t <= lo || t >= hi {
            break;
        }
        let gt = g(t);
        if gt > 0.0 {
            hi = t;
            g_hi = gt;
            if side == 1 {
                g_lo *= 0.5;
            }
            side = 1;
        } else {
            lo = t;
            g_lo = gt;
            if side == -1 {
                g_hi *= 0.5;
            }
            side = -1;
        }
    }
    // Finish with bisection so both refinements end at the same last-bit bracket.
    bisect(g, lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_first_of_several_roots() {
        let g = |t: f64| (10.0 * t).sin() - 0.5; // roots at asin(0.5)/10 + 2 pi n/10 ...
        for r in [Refine::Illinois, Refine::Bisection] {
            let t = first_up_crossing(g, 0.0, 5.0, 0.01, r).unwrap();
            assert!((t - (0.5f64).asin() / 10.0).abs() < 1e-15, "{t}");
        }
    }

    #[test]
    fn touches_are_not_crossings() {
        // 1 - cos >= 0 touches zero at 2 pi n: -(1 - cos) never becomes positive.
        let g = |t: f64| -(1.0 - t.cos());
        assert_eq!(
            first_up_crossing(g, 0.0, 30.0, 0.001, Refine::Illinois),
            None
        );
    }

    #[test]
    fn grazing_crossing_between_grid_points_is_found() {
        // Peak of 1e-6 above zero, far narrower than the grid step.
        let g = |t: f64| 1e-6 - (t - 0.5055).powi(2);
        let t = first_up_crossing(g, 0.0, 1.0, 0.01, Refine::Bisection).unwrap();
        assert!((t - (0.5055 - 1e-3)).abs() < 1e-12, "{t}");
        let t = first_up_crossing(g, 0.0, 1.0, 0.01, Refine::Illinois).unwrap();
        assert!((t - (0.5055 - 1e-3)).abs() < 1e-12, "{t}");
        // A peak that stays below zero is no crossing.
        assert_eq!(
            first_up_crossing(|t| g(t) - 2e-6, 0.0, 1.0, 0.01, Refine::Illinois),
            None
        );
    }

    #[test]
    fn degenerate_intervals() {
        assert_eq!(
            first_up_crossing(|t| t, 1.0, 1.0, 0.1, Refine::Illinois),
            None
        );
        assert_eq!(
            first_up_crossing(|t| t, 0.0, 1.0, 0.0, Refine::Illinois),
            None
        );
        assert_eq!(
            first_up_crossing(|t| t, 0.0, 1.0, f64::NAN, Refine::Illinois),
            None
        );
    }
}

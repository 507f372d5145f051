//! Reference values for the paper's Fig. 5-9: throws computed in closed form over a range of
//! stiffnesses, and the stiffness that maximises a chosen velocity.

use crate::analytic::Params;
use crate::roots::golden_section;
use crate::throw::{Throw, VelocityLimit};
use fmu::math::PortableMath as _;

/// One throw's figures of merit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPoint {
    pub k: f64,
    pub b: f64,
    pub force: f64,
    pub limit: VelocityLimit,
    /// Stroke time `t_f` (eq. 25), if the motor reached `l_motor`.
    pub t_stroke: Option<f64>,
    /// Load velocity at the stroke end (eq. 20 at `t_f`: the paper's Fig. 5 metric).
    pub v_at_stroke: Option<f64>,
    pub t_release: Option<f64>,
    /// Load velocity when contact is lost (the physical throw velocity).
    pub v_release: Option<f64>,
    /// Largest motor velocity (Fig. 6).
    pub v_motor_peak: f64,
    /// Largest spring compression.
    pub delta_max: f64,
    /// Rigid-connection velocity `sqrt(2 F l_motor/(m_l + m_m))` (Fig. 5 dashed line).
    pub v_rigid: f64,
}

/// The throw with parameters `p` (stiffness `p.k`, damping `p.b`) under `limit`.
pub fn sweep_point(p: Params, limit: VelocityLimit) -> SweepPoint {
    let th = Throw::new(p, limit);
    SweepPoint {
        k: p.k,
        b: p.b,
        force: p.force,
        limit,
        t_stroke: th.t_stroke,
        v_at_stroke: th.v_at_stroke,
        t_release: th.t_release,
        v_release: th.v_release,
        v_motor_peak: th.v_motor_peak,
        delta_max: th.delta_max,
        v_rigid: p.rigid_velocity(),
    }
}

/// `n >= 2` logarithmically spaced values from `lo` to `hi` inclusive.
pub fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let n = n.max(2);
    let (a, b) = (lo.ln_p(), hi.ln_p());
    (0..n)
        .map(|i| (a + (b - a) * i as f64 / (n - 1) as f64).exp_p())
        .collect()
}

/// [`sweep_point`] for every stiffness in `ks`, other parameters from `base`.
pub fn sweep(base: Params, ks: &[f64], limit: VelocityLimit) -> Vec<SweepPoint> {
    ks.iter()
        .map(|&k| sweep_point(Params { k, ..base }, limit))
        .collect()
}

/// The stiffness in `[k_lo, k_hi]` maximising `metric` and the maximum: the best point of a
/// log grid of `n` points, refined by golden-section search between its grid neighbours (the
/// metric has several local maxima over the whole range, but is smooth near each).
pub fn optimum(
    base: Params,
    limit: VelocityLimit,
    metric: impl Fn(&SweepPoint) -> f64,
    k_lo: f64,
    k_hi: f64,
    n: usize,
) -> (f64, f64) {
    let f = |ln_k: f64| {
        metric(&sweep_point(
            Params {
                k: ln_k.exp_p(),
                ..base
            },
            limit,
        ))
    };
    let grid = log_grid(k_lo, k_hi, n);
    let values: Vec<f64> = grid.iter().map(|k| f(k.ln_p())).collect();
    let mut best = 0;
    for (i, v) in values.iter().enumerate() {
        if *v > values[best] {
            best = i;
        }
    }
    let a = grid[best.saturating_sub(1)].ln_p();
    let b = grid[(best + 1).min(grid.len() - 1)].ln_p();
    let last = golden_section(&f, a, b, 80, |a, b, _, _| (b - a).abs() < 1e-12);
    let k = (0.5 * (last.a + last.b)).exp_p();
    let v = f(k.ln_p()).max(values[best]);
    if v > values[best] {
        (k, v)
    } else {
        (grid[best], values[best])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_is_logarithmic_and_inclusive() {
        let g = log_grid(10.0, 1e5, 401);
        assert_eq!(g.len(), 401);
        assert!((g[0] - 10.0).abs() < 1e-12 && (g[400] - 1e5).abs() < 1e-7);
        assert!((g[100] / g[99] - g[300] / g[299]).abs() < 1e-12);
    }

    #[test]
    fn soft_and_stiff_limits() {
        // Very stiff: the rigid connection; every velocity close to the rigid one.
        let p = Params::paper(1e8, 0.0);
        let s = sweep_point(p, VelocityLimit::None);
        assert!((s.v_at_stroke.unwrap() - s.v_rigid).abs() < 0.02 * s.v_rigid);
        // Velocity-limited and very stiff: the load cannot beat v_max by much.
        let s = sweep_point(p, VelocityLimit::Sliding);
        assert!(s.v_release.unwrap() < 1.05 * p.v_max);
    }
}

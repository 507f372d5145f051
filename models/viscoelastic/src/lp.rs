//! Table V rows 2 and 3: maximising `q'(t_f)` under box constraints on the control and on the
//! motor velocity, discretised exactly and solved as a linear program.
//!
//! The control is held constant over `N` intervals of length `h = t_f/N`; the dynamics are
//! propagated exactly with the zero-order-hold matrices `(Ad, Bd)` of the matrix exponential, so
//! the only approximations are the piecewise-constant control and the constraint
//! `|theta'| <= theta'_max` being imposed at the grid points. With the states kept as variables
//! the constraint matrix is banded and sparse; the interior-point solver Clarabel solves it.
//!
//! The returned objective is not the solver's but `q'(t_f)` recomputed by propagating the
//! returned (box-clipped) profile exactly: what a replay through the joint FMU gives.

use crate::discretize::zoh;
use crate::joint::{DQ, DTHETA, Normalized, Source};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::DVector;

/// The discretised optimal-control problem, from rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Problem {
    pub params: Normalized,
    pub source: Source,
    /// Final time [s].
    pub t_f: f64,
    /// Bound on the control `|u| <= u_max` (`theta'`, `theta''` or `tau_m/B`, Table I).
    pub u_max: f64,
    /// Bound on the motor velocity `|theta'| <= dtheta_max` [rad/s] (`f64::INFINITY`: none).
    pub dtheta_max: f64,
    /// Number of intervals `N`.
    pub intervals: usize,
}

impl Problem {
    /// The setting of Table V: omega = 10 rad/s, alpha = 3, t_f = 1 s, |theta'| <= 1 rad/s,
    /// |theta''| <= 20 rad/s^2, |tau_m/B| <= 20 rad/s^2 (and |theta'| <= 1 for the velocity
    /// source's own control).
    pub fn table5(source: Source, damping: f64, intervals: usize) -> Problem {
        Problem {
            params: Normalized {
                omega: 10.0,
                damping,
                alpha: 3.0,
            },
            source,
            t_f: 1.0,
            u_max: if source == Source::Velocity {
                1.0
            } else {
                20.0
            },
            dtheta_max: 1.0,
            intervals,
        }
    }
}

/// The optimal profile and what it achieves.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Control on each interval `[k h, (k+1) h)`, `N` values.
    pub u: Vec<f64>,
    /// Grid times `k h`, `N + 1` values.
    pub t: Vec<f64>,
    /// Deflection `phi`, link velocity `q'` and motor velocity `theta'` at the grid points
    /// (for the velocity source `theta'` at `t_k` is the control of the interval that starts there).
    pub phi: Vec<f64>,
    pub dq: Vec<f64>,
    pub dtheta: Vec<f64>,
    /// `q'(t_f)` of the profile, by exact propagation.
    pub objective: f64,
    /// The solver's objective `q'(t_f)` (agrees with `objective` to the solver's tolerance).
    pub solver_objective: f64,
    /// Largest violation of `|theta'| <= dtheta_max` at the grid points (solver tolerance).
    pub max_violation: f64,
    pub iterations: u32,
}

impl Solution {
    /// The speed gain `epsilon = q'(t_f)/theta'_max`.
    pub fn speed_gain(&self, dtheta_max: f64) -> f64 {
        self.objective / dtheta_max
    }
}

/// Solves `problem`; errors name the failing check or the solver's status.
pub fn solve(problem: &Problem) -> Result<Solution, String> {
    problem.params.validate()?;
    let n_int = problem.intervals;
    if n_int == 0 {
        return Err("intervals must be >= 1".into());
    }
    if !(problem.t_f.is_finite() && problem.t_f > 0.0) {
        return Err(format!("t_f = {} must be finite and > 0", problem.t_f));
    }
    if !(problem.u_max.is_finite() && problem.u_max > 0.0) {
        return Err(format!("u_max = {} must be finite and > 0", problem.u_max));
    }
    if problem.dtheta_max.is_nan() || problem.dtheta_max <= 0.0 {
        return Err(format!("dtheta_max = {} must be > 0", problem.dtheta_max));
    }
    let (a, b) = problem.params.affine(problem.source);
    let h = problem.t_f / n_int as f64;
    let (ad, bd) = zoh(&a, &b, h);
    let nx = a.nrows();
    let velocity = problem.source == Source::Velocity;
    let u_bound = if velocity {
        problem.u_max.min(problem.dtheta_max)
    } else {
        problem.u_max
    };

    // Variables: u_0..u_{N-1}, then x_1..x_N (nx each). x_0 = 0.
    let n_var = n_int + nx * n_int;
    let xi = |k: usize, i: usize| n_int + (k - 1) * nx + i;
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    let mut rhs = Vec::new();
    let mut row = 0;
    // Dynamics: x_{k+1} - Ad x_k - Bd u_k = 0.
    for k in 0..n_int {
        for i in 0..nx {
            rows.push(row);
            cols.push(xi(k + 1, i));
            vals.push(1.0);
            if k > 0 {
                for j in 0..nx {
                    if ad[(i, j)] != 0.0 {
                        rows.push(row);
                        cols.push(xi(k, j));
                        vals.push(-ad[(i, j)]);
                    }
                }
            }
            if bd[i] != 0.0 {
                rows.push(row);
                cols.push(k);
                vals.push(-bd[i]);
            }
            rhs.push(0.0);
            row += 1;
        }
    }
    let n_eq = row;
    // Boxes: +-u_k <= u_bound, +-theta'_k <= dtheta_max.
    for k in 0..n_int {
        for s in [1.0, -1.0] {
            rows.push(row);
            cols.push(k);
            vals.push(s);
            rhs.push(u_bound);
            row += 1;
        }
    }
    if !velocity && problem.dtheta_max.is_finite() {
        for k in 1..=n_int {
            for s in [1.0, -1.0] {
                rows.push(row);
                cols.push(xi(k, DTHETA));
                vals.push(s);
                rhs.push(problem.dtheta_max);
                row += 1;
            }
        }
    }
    let n_ineq = row - n_eq;
    let a_mat = CscMatrix::new_from_triplets(row, n_var, rows, cols, vals);
    let p_mat = CscMatrix::<f64>::zeros((n_var, n_var));
    let mut cost = vec![0.0; n_var];
    cost[xi(n_int, DQ)] = -1.0;
    let cones = [
        SupportedConeT::ZeroConeT(n_eq),
        SupportedConeT::NonnegativeConeT(n_ineq),
    ];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .map_err(|e| format!("solver settings: {e}"))?;
    let mut solver = DefaultSolver::new(&p_mat, &cost, &a_mat, &rhs, &cones, settings)
        .map_err(|e| format!("solver setup: {e:?}"))?;
    solver.solve();
    let sol = &solver.solution;
    if !matches!(
        sol.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) {
        return Err(format!("LP not solved: {:?}", sol.status));
    }
    let u: Vec<f64> = sol.x[..n_int]
        .iter()
        .map(|v| v.clamp(-u_bound, u_bound))
        .collect();

    // Replay the profile exactly.
    let mut x = DVector::zeros(nx);
    let mut out = Solution {
        t: (0..=n_int).map(|k| k as f64 * h).collect(),
        phi: vec![0.0],
        dq: vec![0.0],
        dtheta: vec![if velocity { u[0] } else { 0.0 }],
        objective: 0.0,
        solver_objective: -sol.obj_val,
        max_violation: 0.0,
        iterations: sol.iterations,
        u: Vec::new(),
    };
    for (k, &uk) in u.iter().enumerate() {
        x = &ad * &x + &bd * uk;
        out.phi.push(x[0]);
        out.dq.push(x[DQ]);
        let dth = if velocity {
            u.get(k + 1).copied().unwrap_or(uk)
        } else {
            x[DTHETA]
        };
        out.dtheta.push(dth);
        out.max_violation = out.max_violation.max(dth.abs() - problem.dtheta_max);
    }
    out.max_violation = out.max_violation.max(0.0);
    out.objective = x[DQ];
    out.u = u;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::speed_gain::speed_gain;

    fn round2(x: f64) -> f64 {
        (x * 100.0).round() / 100.0
    }

    /// Without state constraint and with a generous horizon the acceleration source's optimum is
    /// u = u_max throughout (eq. 23): q'(t_f) of a constant acceleration.
    #[test]
    fn unconstrained_acceleration_source_is_max_throughout() {
        let p = Problem {
            dtheta_max: f64::INFINITY,
            intervals: 200,
            ..Problem::table5(Source::Acceleration, 0.4, 0)
        };
        let s = solve(&p).unwrap();
        assert!(
            s.u.iter().all(|&u| (u - 20.0).abs() < 1e-6),
            "{:?}",
            &s.u[..5]
        );
        assert!((s.objective - s.solver_objective).abs() < 1e-7);
    }

    /// The velocity source's LP converges to eq. 40 (first order in h: the switches fall between
    /// grid points).
    #[test]
    fn velocity_source_lp_converges_to_eq40() {
        for d in [0.0, 0.4, 1.0, 2.0] {
            let exact = speed_gain(10.0, d, 1.0);
            let s = solve(&Problem::table5(Source::Velocity, d, 1000)).unwrap();
            let eps = s.speed_gain(1.0);
            assert!(eps <= exact + 1e-9, "D={d}: {eps} > {exact}");
            assert!(exact - eps < 2e-4, "D={d}: {eps} vs {exact}");
        }
    }

    /// The velocity source's LP optimum is the bang-bang control of Table II: away from the
    /// switching instants it follows the sign of -sigma*.
    #[test]
    fn velocity_source_lp_is_bang_bang() {
        use crate::switching::{sigma_velocity, switching_instants};
        for d in [0.0, 0.4] {
            let n = 500;
            let s = solve(&Problem::table5(Source::Velocity, d, n)).unwrap();
            let h = 1.0 / n as f64;
            let instants = switching_instants(10.0, d, 1.0);
            for (k, &u) in s.u.iter().enumerate() {
                let mid = (k as f64 + 0.5) * h;
                if instants.iter().all(|&ts| (ts - mid).abs() > h) {
                    let want = -sigma_velocity(10.0, d, 1.0 - mid).signum();
                    assert!((u - want).abs() < 1e-6, "D={d} k={k}: {u} vs {want}");
                }
            }
        }
    }

    /// Table V rows 2 and 3 (acceleration and torque sources, |theta'| <= 1): every printed digit.
    #[test]
    fn table5_rows_2_and_3() {
        let expected = [
            (Source::Acceleration, [5.85, 1.90, 1.26, 1.09]),
            (Source::Torque, [1.68, 1.31, 1.16, 1.06]),
        ];
        for (source, row) in expected {
            for (d, want) in [0.0, 0.4, 1.0, 2.0].into_iter().zip(row) {
                let s = solve(&Problem::table5(source, d, 1000)).unwrap();
                let eps = s.speed_gain(1.0);
                assert!(
                    s.max_violation < 1e-7,
                    "{source:?} D={d}: violation {}",
                    s.max_violation
                );
                assert!((s.objective - s.solver_objective).abs() < 1e-7 * s.objective);
                assert_eq!(round2(eps), want, "{source:?} D={d}: epsilon = {eps}");
            }
        }
    }

    #[test]
    fn rejects_bad_problems() {
        let p = Problem {
            intervals: 0,
            ..Problem::table5(Source::Torque, 0.0, 0)
        };
        assert!(solve(&p).is_err_and(|e| e.contains("intervals")));
        let p = Problem {
            u_max: -1.0,
            ..Problem::table5(Source::Torque, 0.0, 10)
        };
        assert!(solve(&p).is_err_and(|e| e.contains("u_max")));
    }
}

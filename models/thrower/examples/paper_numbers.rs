//! Prints the closed-form reference numbers of the paper's Fig. 5-9: optimum stiffness and
//! velocities for B = 0 and B = 50, with and without the velocity limit.
//!
//! `cargo run --release -p thrower --example paper_numbers`

use thrower::analytic::Params;
use thrower::sweep::{SweepPoint, log_grid, optimum, sweep};
use thrower::throw::VelocityLimit;

fn main() {
    let (k_lo, k_hi, n) = (10.0, 1e5, 401);
    for limit in [
        VelocityLimit::None,
        VelocityLimit::Sliding,
        VelocityLimit::Coast,
    ] {
        for force in [1000.0, 500.0, 2000.0] {
            for b in [0.0, 50.0] {
                let base = Params {
                    force,
                    ..Params::paper(1.0, b)
                };
                let stroke = |s: &SweepPoint| s.v_at_stroke.unwrap_or(f64::NEG_INFINITY);
                let release = |s: &SweepPoint| s.v_release.unwrap_or(f64::NEG_INFINITY);
                let (k_s, v_s) = optimum(base, limit, stroke, k_lo, k_hi, n);
                let (k_r, v_r) = optimum(base, limit, release, k_lo, k_hi, n);
                let at_s = sweep(base, &[k_s], limit)[0];
                let at_r = sweep(base, &[k_r], limit)[0];
                let grid = sweep(base, &log_grid(k_lo, k_hi, n), limit);
                let (k_vm, vm_min) = grid
                    .iter()
                    .map(|s| (s.k, s.v_motor_peak))
                    .fold((0.0, f64::INFINITY), |a, x| if x.1 < a.1 { x } else { a });
                println!(
                    "{limit:?} F={force} B={b}: rigid {:.4} | max v_at_stroke {v_s:.4} at k={k_s:.2} \
                     (v_release {:.4}, motor peak {:.4}) | max v_release {v_r:.4} at k={k_r:.2} \
                     (v_at_stroke {:.4}, motor peak {:.4}) | min motor peak over grid {vm_min:.4} at k={k_vm:.1}",
                    base.rigid_velocity(),
                    at_s.v_release.unwrap_or(f64::NAN),
                    at_s.v_motor_peak,
                    at_r.v_at_stroke.unwrap_or(f64::NAN),
                    at_r.v_motor_peak,
                );
            }
        }
    }
}

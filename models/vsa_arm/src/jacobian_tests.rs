//! The exact (automatic-differentiation) Jacobian of the VSA plant, and its state variables.

use crate::VsaArm;
use arm::parameters::{Gravity, VsaDrive};
use fmu::Model;
use fmu::testing::{Side, check, check_state_variables, exact, rand_seq};

fn random_state(r: &mut impl FnMut() -> f64) -> [f64; 8] {
    let q = [1.5 * r(), 1.5 * r()];
    // Deflections up to 0.4 rad: well into the stiffening of the springs (phi0 = 0.2).
    [
        q[0],
        q[1],
        3.0 * r(),
        3.0 * r(),
        q[0] + 0.4 * r(),
        q[1] + 0.4 * r(),
        5.0 * r(),
        5.0 * r(),
    ]
}

#[test]
fn jacobian_matches_finite_differences_at_random_states() {
    let mut r = rand_seq(0x75a_0001);
    let mut worst: f64 = 0.0;
    for g in [9.81, 0.0] {
        for _ in 0..40 {
            let m = VsaArm {
                gravity: Gravity { g },
                drive: VsaDrive {
                    b1: 0.1 * (1.0 + 0.5 * r()),
                    b2: 0.1 * (1.0 + 0.5 * r()),
                    k_psi1: 20.0 * (1.0 + 0.5 * r()),
                    k_psi2: 10.0 * (1.0 + 0.5 * r()),
                    ..VsaDrive::default()
                },
                tau_m1: 5.0 * r(),
                tau_m2: 5.0 * r(),
                ..VsaArm::default()
            };
            worst = worst.max(check(&m, 0.0, &random_state(&mut r), Side::Central, 1e-7));
        }
    }
    eprintln!("VsaArm: Jacobian vs finite differences {worst:.2e}");
}

/// The motor torques act on the motor accelerations only, through 1/B.
#[test]
fn input_columns_are_the_inverse_motor_inertias() {
    let m = VsaArm {
        drive: VsaDrive {
            b1: 0.2,
            b2: 0.05,
            ..VsaDrive::default()
        },
        ..VsaArm::default()
    };
    let b = [m.drive.b1, m.drive.b2];
    let mut r = rand_seq(0x75a_0002);
    let (_, dfdu) = exact(&m, 0.0, &random_state(&mut r));
    for i in 0..8 {
        for j in 0..2 {
            let expect = if i == 6 + j { 1.0 / b[j] } else { 0.0 };
            // Exact up to the rounding of the dual quotient.
            assert!(
                (dfdu[(i, j)] - expect).abs() <= 1e-15 * expect.abs(),
                "({i}, {j}): {} vs {expect}",
                dfdu[(i, j)]
            );
        }
    }
}

#[test]
fn state_variables_show_the_states() {
    let mut r = rand_seq(0x75a_0003);
    let mut m = VsaArm::default();
    for _ in 0..5 {
        check_state_variables(&mut m, 0.0, &random_state(&mut r));
    }
}

#[test]
fn directional_derivative_is_announced() {
    const { assert!(VsaArm::INFO.capabilities.provides_directional_derivative) };
}

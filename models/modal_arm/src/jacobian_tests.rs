//! The exact (automatic-differentiation) Jacobian of the closed loop, and the state variables.

use crate::ModalArm;
use arm::parameters::Gravity;
use fmu::Model;
use fmu::testing::{Side, check, check_state_variables, exact, rand_seq};

/// The closed loop in each configuration: gamma compensated or not, limit cycle on either mode
/// or off, vertical or horizontal plane, off-zero set point.
fn configurations() -> Vec<ModalArm> {
    let mut out = Vec::new();
    for compensate_gamma in [true, false] {
        for (limit_cycle, mode) in [(false, 1), (true, 1), (true, 2)] {
            for g in [9.81, 0.0] {
                out.push(ModalArm {
                    compensate_gamma,
                    limit_cycle,
                    mode,
                    gravity: Gravity { g },
                    xi2: 0.3,
                    q1_des: 0.5,
                    q2_des: 1.0,
                    ..ModalArm::default()
                });
            }
        }
    }
    out
}

#[test]
fn jacobian_matches_finite_differences_in_every_configuration() {
    let mut r = rand_seq(0xa11_0001);
    let mut worst: f64 = 0.0;
    for base in configurations() {
        for _ in 0..100 {
            let m = ModalArm {
                uz1: 50.0 * r(),
                uz2: 50.0 * r(),
                ..base.clone()
            };
            let x = [0.5 + 1.5 * r(), 1.0 + 1.5 * r(), 3.0 * r(), 3.0 * r()];
            worst = worst.max(check(&m, 0.0, &x, Side::Central, 1e-7));
        }
    }
    eprintln!("ModalArm: Jacobian vs finite differences {worst:.2e}");
}

/// The kinematic rows are exact, and the modal inputs act on q'' only.
#[test]
fn kinematic_rows_and_input_columns() {
    let m = ModalArm {
        limit_cycle: true,
        uz1: 3.0,
        ..ModalArm::default()
    };
    let (dfdx, dfdu) = exact(&m, 0.0, &[0.2, -0.4, 1.0, 0.5]);
    for j in 0..4 {
        assert_eq!(dfdx[(0, j)], if j == 2 { 1.0 } else { 0.0 });
        assert_eq!(dfdx[(1, j)], if j == 3 { 1.0 } else { 0.0 });
    }
    for j in 0..2 {
        assert_eq!((dfdu[(0, j)], dfdu[(1, j)]), (0.0, 0.0));
        assert!(dfdu[(2, j)] != 0.0 || dfdu[(3, j)] != 0.0);
    }
}

/// Where the closed loop is undefined the Jacobian is NaN, like the derivatives. With the
/// default arm, M(q) is diagonal, diag(0.8, 0.2), at q2 = 2 pi/3; K_d = diag(40, 10) is then
/// proportional to it and the two modal eigenvalues coincide.
#[test]
fn undefined_closed_loop_gives_nan() {
    let m = ModalArm {
        k1: 40.0,
        ..ModalArm::default()
    };
    let x = [0.1, 2.0 * std::f64::consts::FRAC_PI_3, 0.5, 0.0];
    assert!(m.closed_loop(&x).is_err_and(|e| e.contains("not distinct")));
    let mut dx = [0.0; 4];
    m.derivatives(0.0, &x, &mut dx);
    assert!(dx.iter().all(|v| v.is_nan()));
    let (dfdx, dfdu) = exact(&m, 0.0, &x);
    assert!(dfdx.iter().chain(dfdu.iter()).all(|v| v.is_nan()));
}

#[test]
fn state_variables_show_the_states() {
    let mut r = rand_seq(0xa11_0002);
    for mut m in configurations() {
        check_state_variables(&mut m, 0.0, &[r(), r(), 2.0 * r(), 2.0 * r()]);
    }
}

#[test]
fn directional_derivative_is_announced() {
    const { assert!(ModalArm::INFO.capabilities.provides_directional_derivative) };
}

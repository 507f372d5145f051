//! The exact Jacobian of the joint under every motor source, and its state variables.

use crate::ViscoElasticJoint;
use fmu::Model;
use fmu::testing::{Side, check, check_outputs_finite, check_state_variables, exact, rand_seq};
use viscoelastic::Source;

fn random_joint(r: &mut impl FnMut() -> f64, source: Source) -> ViscoElasticJoint {
    ViscoElasticJoint {
        m: 1.0 + 0.5 * r(),
        b: 0.4 + 0.2 * r(),
        k_j: 100.0 * (1.0 + 0.5 * r()),
        d_j: 2.0 * (1.0 + r()),
        source: source.value(),
        u: 3.0 * r(),
        ..ViscoElasticJoint::default()
    }
}

#[test]
fn jacobian_matches_finite_differences_for_every_source() {
    let mut r = rand_seq(0x0e1a_0001);
    let mut worst: f64 = 0.0;
    for source in Source::ALL {
        for _ in 0..20 {
            let m = random_joint(&mut r, source);
            let x = [r(), 5.0 * r(), r(), 5.0 * r()];
            worst = worst.max(check(&m, 0.0, &x, Side::Central, 1e-8));
            // The input acts on theta' (or theta under the velocity source) only through its
            // own equation: the columns are those of the equations of motion.
            let (dfdx, dfdu) = exact(&m, 0.0, &x);
            let expect = match source {
                Source::Velocity => [0.0, m.d_j / m.m, 1.0, 0.0],
                Source::Acceleration => [0.0, 0.0, 0.0, 1.0],
                Source::Torque => [0.0, 0.0, 0.0, 1.0 / m.b],
            };
            for (i, e) in expect.iter().enumerate() {
                assert_eq!(dfdu[(i, 0)], *e, "{source:?} row {i}");
            }
            let motor_free = source == Source::Velocity;
            assert_eq!(
                dfdx.row(3).iter().all(|v| *v == 0.0),
                source != Source::Torque
            );
            assert_eq!(dfdx[(2, 3)] == 0.0, motor_free);
        }
    }
    eprintln!("ViscoElasticJoint: Jacobian vs finite differences {worst:.2e}");
}

#[test]
fn state_variables_show_the_states_for_every_source() {
    let mut r = rand_seq(0x0e1a_0002);
    for source in Source::ALL {
        let mut m = random_joint(&mut r, source);
        check_state_variables(&mut m, 0.2, &[r(), r(), r(), r()]);
    }
}

#[test]
fn own_finite_check_covers_every_output() {
    let mut r = rand_seq(0x0e1a_0003);
    for source in Source::ALL {
        let mut m = random_joint(&mut r, source);
        m.set_states(&[r(), r(), r(), r()]);
        m.outputs(0.2);
        check_outputs_finite(&m);
    }
}

#[test]
fn directional_derivative_is_announced() {
    const {
        assert!(
            ViscoElasticJoint::INFO
                .capabilities
                .provides_directional_derivative
        )
    };
}

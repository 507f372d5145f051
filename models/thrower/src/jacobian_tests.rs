//! The exact Jacobian of the thrower in every phase, and its state variables.

use crate::Thrower;
use crate::throw::Motor;
use fmu::solve::Engine;
use fmu::testing::{Side, check, check_state_variables, exact, rand_seq};
use fmu::{Context, Model};
use std::collections::BTreeSet;

const MOTORS: [Motor; 4] = [
    Motor::Driving,
    Motor::Sliding,
    Motor::Coasting,
    Motor::Stopped,
];

fn random_state(r: &mut impl FnMut() -> f64) -> [f64; 4] {
    [0.5 * r(), 8.0 * r(), 0.5 * r(), 8.0 * r()]
}

/// Every phase (contact or released, each motor mode) and every velocity-limit setting, at
/// random states, damping and interior throttle.
#[test]
fn jacobian_matches_finite_differences_in_every_phase() {
    let mut r = rand_seq(0x7a11_0001);
    let mut worst: f64 = 0.0;
    for limit in [0, 1, 2] {
        for contact in [true, false] {
            for motor in MOTORS {
                for _ in 0..10 {
                    let mut m = Thrower {
                        k: 2000.0 * (1.0 + r().abs()),
                        b: 30.0 * (1.0 + r()),
                        velocity_limit: limit,
                        throttle: 0.5 + 0.45 * r(),
                        ..Thrower::default()
                    };
                    m.set_phase_for_test(contact, motor);
                    let x = random_state(&mut r);
                    worst = worst.max(check(&m, 0.0, &x, Side::Central, 1e-8));
                    let (_, dfdu) = exact(&m, 0.0, &x);
                    let pushing = motor == Motor::Driving;
                    assert_eq!(dfdu[(3, 0)] != 0.0, pushing, "{contact} {motor:?}");
                }
            }
        }
    }
    eprintln!("Thrower: Jacobian vs finite differences in every phase {worst:.2e}");
}

/// Outside `[0, 1]` the throttle is clipped: no sensitivity. At the ends the derivative is the
/// one-sided one into the range.
#[test]
fn throttle_column_follows_the_clip() {
    let mut r = rand_seq(0x7a11_0002);
    let x = random_state(&mut r);
    for (throttle, side, gain) in [
        (1.7, Side::Central, 0.0),
        (-0.4, Side::Central, 0.0),
        (f64::NAN, Side::Central, 0.0),
        (1.0, Side::Backward, 1.0),
        (0.0, Side::Forward, 1.0),
        (0.3, Side::Central, 1.0),
    ] {
        let m = Thrower {
            b: 20.0,
            throttle,
            ..Thrower::default()
        };
        check(&m, 0.0, &x, side, 1e-8);
        let (_, dfdu) = exact(&m, 0.0, &x);
        assert_eq!(dfdu[(3, 0)], gain * m.f_max / m.m_m, "throttle {throttle}");
    }
}

/// Along whole throws with each velocity limit, at every communication point: the phases the
/// model really goes through, with the discrete state its events left.
#[test]
fn jacobian_matches_finite_differences_along_throws() {
    let mut phases = BTreeSet::new();
    let mut worst: f64 = 0.0;
    for (limit, b) in [(0, 0.0), (1, 40.0), (2, 40.0), (1, 0.0)] {
        let mut m = Thrower {
            b,
            velocity_limit: limit,
            ..Thrower::default()
        };
        let mut ctx = Context::discard();
        m.initialize(&mut ctx).unwrap();
        let mut engine = Engine::new::<Thrower>();
        let h = 2e-3;
        for i in 0..300 {
            let (t0, t1) = (i as f64 * h, (i + 1) as f64 * h);
            m.step_begin(t0, h, &mut ctx).unwrap();
            engine
                .advance(&mut m, t0, t1, 1e-10, false, &mut ctx)
                .unwrap();
            m.outputs(t1);
            phases.insert(m.phase);
            let mut x = [0.0; 4];
            m.states(&mut x);
            worst = worst.max(check(&m, t1, &x, Side::Backward, 1e-8));
        }
    }
    assert_eq!(phases, BTreeSet::from([1, 2, 3, 4]), "phases visited");
    eprintln!("Thrower: Jacobian vs finite differences along throws {worst:.2e}");
}

#[test]
fn state_variables_show_the_states() {
    let mut r = rand_seq(0x7a11_0003);
    for contact in [true, false] {
        for motor in MOTORS {
            let mut m = Thrower::default();
            m.set_phase_for_test(contact, motor);
            check_state_variables(&mut m, 0.1, &random_state(&mut r));
        }
    }
}

#[test]
fn directional_derivative_is_announced() {
    const { assert!(Thrower::INFO.capabilities.provides_directional_derivative) };
}

//! The phase system the instance keeps between steps ([`fmu::Model::STEADY_SYSTEM`]) is renewed
//! by events, throttle changes (which may switch the phase at the step's start), state restores
//! and resets: the steps agree to the bit with a fresh instance restored from the serialized
//! state before each step.

use crate::Thrower;
use fmu::instance::Instance;
use fmu::log::Status;
use fmu::testing::{Between, check_steps_against_fresh_instances, vr};

#[test]
fn throttle_changes_restores_and_resets_between_steps_are_seen() {
    // No limit, then the sliding velocity limit (a lower throttle ends the sliding at the
    // step's start) and the coasting one; with and without damping.
    for (limit, b) in [(0, 0.0), (1, 30.0), (2, 0.0)] {
        let init = move |i: &mut Instance<Thrower>| {
            assert_eq!(
                i.set(&[vr::<Thrower>("velocityLimit")], &[limit]),
                Status::Ok
            );
            assert_eq!(i.set(&[vr::<Thrower>("B")], &[b]), Status::Ok);
            assert_eq!(i.set(&[vr::<Thrower>("v_max")], &[3.0]), Status::Ok);
        };
        let between = |k: usize| match k {
            _ if k % 40 == 15 => Between::Set(vec![("throttle", 0.2 + 0.002 * k as f64)]),
            _ if k % 40 == 30 => Between::Set(vec![("throttle", 1.0)]),
            260 => Between::Restore(90),
            330 => Between::Reset,
            _ => Between::Nothing,
        };
        check_steps_against_fresh_instances(&init, &between, 1e-3, 450);
    }
}

#[test]
fn own_finite_check_covers_every_output() {
    use fmu::{Context, Model};
    let mut m = Thrower::default();
    m.initialize(&mut Context::discard()).unwrap();
    m.outputs(0.0);
    fmu::testing::check_outputs_finite(&m);
}

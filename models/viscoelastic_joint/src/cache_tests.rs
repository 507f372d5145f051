//! The system the instance keeps between steps ([`fmu::Model::STEADY_SYSTEM`]) is renewed by
//! every change of the input, state restore and reset: the steps agree to the bit with a fresh
//! instance restored from the serialized state before each step.

use crate::ViscoElasticJoint;
use fmu::instance::Instance;
use fmu::log::Status;
use fmu::testing::{Between, check_steps_against_fresh_instances, vr};
use viscoelastic::Source;

#[test]
fn input_changes_restores_and_resets_between_steps_are_seen() {
    for source in Source::ALL {
        let init = move |i: &mut Instance<ViscoElasticJoint>| {
            assert_eq!(
                i.set(&[vr::<ViscoElasticJoint>("source")], &[source.value()]),
                Status::Ok
            );
            assert_eq!(i.set(&[vr::<ViscoElasticJoint>("D_J")], &[0.4]), Status::Ok);
        };
        let between = |k: usize| match k {
            // The same input again, then a new one after steps with the old one.
            _ if k % 50 == 10 => Between::Set(vec![("u", 0.5)]),
            _ if k % 50 == 20 => Between::Set(vec![("u", -1.25 + 0.01 * k as f64)]),
            150 => Between::Restore(40),
            220 => Between::Reset,
            _ => Between::Nothing,
        };
        check_steps_against_fresh_instances(&init, &between, 1e-3, 300);
    }
}

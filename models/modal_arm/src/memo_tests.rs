//! The closed loop the model memoizes (the last stage of a step is the first of the next, and
//! the outputs complete it) never changes a result: the steps agree to the bit with a fresh
//! instance, whose memo is empty, restored from the serialized state before each step.

use crate::ModalArm;
use fmu::instance::Instance;
use fmu::log::Status;
use fmu::testing::{Between, check_steps_against_fresh_instances, vr};

#[test]
fn input_changes_restores_and_resets_between_steps_are_seen() {
    for limit_cycle in [false, true] {
        let init = move |i: &mut Instance<ModalArm>| {
            assert_eq!(i.set(&[vr::<ModalArm>("q1_start")], &[0.3]), Status::Ok);
            assert_eq!(i.set(&[vr::<ModalArm>("uz1")], &[40.0]), Status::Ok);
            assert_eq!(
                i.set(&[vr::<ModalArm>("limitCycle")], &[limit_cycle]),
                Status::Ok
            );
            // The limit-cycle mode is undamped (eq. 23); a damping set on it is warned about.
            let xi1 = if limit_cycle { 0.0 } else { 0.7 };
            assert_eq!(i.set(&[vr::<ModalArm>("xi1")], &[xi1]), Status::Ok);
        };
        let between = |k: usize| match k {
            // The same input again, then new ones after steps with the old one.
            _ if k % 40 == 10 => Between::Set(vec![("uz1", 40.0)]),
            _ if k % 40 == 20 => Between::Set(vec![("uz2", -5.0 + 0.1 * k as f64)]),
            90 => Between::Restore(30),
            130 => Between::Reset,
            _ => Between::Nothing,
        };
        check_steps_against_fresh_instances(&init, &between, 1e-3, 160);
    }
}

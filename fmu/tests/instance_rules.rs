//! The FMI state machine and argument checks of `Instance`, driven in-process with the test
//! model. (The same rules through the C ABI are tested against the built FMU in the fixture's
//! tests.)
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{Log, Shared, last, vr};
use fmu::instance::{Call, Instance, Interface, Lifecycle, StatusKind, ValueType};
use fmu::log::{Category, Status};
use oscillator::Oscillator;
use std::sync::Arc;

fn new(logging: bool) -> (Instance<Oscillator>, Log) {
    let log: Log = Arc::default();
    let inst = Instance::<Oscillator>::new("osc", logging, Box::new(Shared(log.clone()))).unwrap();
    (inst, log)
}

fn initialized() -> (Instance<Oscillator>, Log) {
    let (mut i, log) = new(false);
    assert_eq!(i.setup_experiment(Some(1e-10), 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    (i, log)
}

#[test]
fn lifecycle_allows_the_standard_sequence() {
    let (mut i, _) = initialized();
    assert_eq!(i.lifecycle(), Lifecycle::StepComplete);
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
    assert_eq!(i.terminate(), Status::Ok);
    assert_eq!(i.lifecycle(), Lifecycle::Terminated);
    let mut x = [0.0];
    assert_eq!(i.get(&[vr("x")], &mut x), Status::Ok);
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.lifecycle(), Lifecycle::Instantiated);
}

#[test]
fn calls_out_of_order_are_errors_that_change_nothing() {
    let (mut i, log) = new(false);
    assert_eq!(i.do_step(0.0, 0.1), Status::Error);
    assert!(
        last(&log).contains("fmi2DoStep is not allowed in state instantiated"),
        "{}",
        last(&log)
    );
    assert_eq!(i.exit_initialization_mode(), Status::Error);
    assert_eq!(i.terminate(), Status::Error);
    let mut x = [0.0];
    assert_eq!(i.get(&[vr("x")], &mut x), Status::Error);
    assert_eq!(i.lifecycle(), Lifecycle::Instantiated);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Error);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Error);
    assert_eq!(i.lifecycle(), Lifecycle::InitializationMode);
}

#[test]
fn bad_values_and_references_are_rejected_atomically() {
    let (mut i, log) = new(false);
    let (vk, vm) = (vr("k"), vr("m"));
    assert_eq!(i.set(&[vk, vm], &[4.0, f64::NAN]), Status::Error);
    assert!(last(&log).contains("not finite"));
    assert_eq!(i.set(&[vk, 999], &[4.0, 1.0]), Status::Error);
    assert!(last(&log).contains("unknown value reference 999"));
    assert_eq!(
        i.set(&[vr("forceMode")], &[1.0]),
        Status::Error,
        "enumeration via Real"
    );
    assert!(last(&log).contains("not Real"));
    assert_eq!(i.set(&[vr("forceMode")], &[7]), Status::Error);
    assert!(last(&log).contains("not an item of enumeration ForceMode"));
    assert_eq!(i.set(&[vr("x")], &[1.0]), Status::Error);
    assert!(last(&log).contains("is an output"));
    assert_eq!(i.set(&[vr("omega0")], &[1.0]), Status::Error);
    // None of the rejected calls changed k.
    i.enter_initialization_mode();
    let mut k = [0.0];
    assert_eq!(i.get(&[vk], &mut k), Status::Ok);
    assert_eq!(k[0], Oscillator::default().k);
    assert_eq!(i.set(&[vk], &[1.0, 2.0]), Status::Error, "length mismatch");
}

#[test]
fn fixed_parameters_cannot_change_after_initialization() {
    let (mut i, log) = initialized();
    assert_eq!(i.set(&[vr("k")], &[3.0]), Status::Error);
    assert!(last(&log).contains("parameter k is fixed"));
    assert_eq!(i.set(&[vr("F")], &[3.0]), Status::Ok, "inputs can");
    assert_eq!(i.lifecycle(), Lifecycle::StepComplete);
}

#[test]
fn do_step_checks_its_arguments() {
    let (mut i, log) = initialized();
    for h in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        assert_eq!(i.do_step(0.0, h), Status::Error, "h = {h}");
    }
    assert_eq!(i.do_step(0.5, 0.1), Status::Error);
    assert!(
        last(&log).contains("differs from the FMU's time"),
        "{}",
        last(&log)
    );
    assert_eq!(
        i.lifecycle(),
        Lifecycle::StepComplete,
        "argument errors keep the state"
    );
    // Within 1e-9 relative the master's time is adopted.
    assert_eq!(i.do_step(1e-10, 0.1), Status::Ok);
    assert_eq!(i.time(), 1e-10 + 0.1);
}

#[test]
fn stop_time_bounds_the_steps() {
    let (mut i, _) = new(false);
    i.setup_experiment(None, 0.0, Some(0.15));
    i.enter_initialization_mode();
    i.exit_initialization_mode();
    assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
    assert_eq!(i.do_step(0.1, 0.1), Status::Error);
    assert_eq!(i.lifecycle(), Lifecycle::StepComplete);
}

#[test]
fn invalid_parameters_fail_initialization_with_their_name() {
    let (mut i, log) = new(false);
    i.set(&[vr("m")], &[0.0]);
    i.enter_initialization_mode();
    assert_eq!(i.exit_initialization_mode(), Status::Error);
    assert!(last(&log).contains("m = 0 must be > 0"), "{}", last(&log));
    assert_eq!(i.lifecycle(), Lifecycle::Error);
    assert_eq!(i.do_step(0.0, 0.1), Status::Error);
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.lifecycle(), Lifecycle::Instantiated);

    let (mut i, log) = new(false);
    i.set(&[vr("c")], &[-1.0]);
    i.enter_initialization_mode();
    assert_eq!(i.exit_initialization_mode(), Status::Error);
    assert!(
        last(&log).contains("parameter c = -1 is below its minimum 0"),
        "{}",
        last(&log)
    );
}

#[test]
fn values_read_in_initialization_mode_follow_the_parameters() {
    let (mut i, _) = new(false);
    i.enter_initialization_mode();
    i.set(&[vr("x0"), vr("k")], &[0.25, 64.0]);
    let mut v = [0.0; 2];
    assert_eq!(i.get(&[vr("x"), vr("omega0")], &mut v), Status::Ok);
    assert_eq!(v, [0.25, 8.0]);
    i.set(&[vr("x0")], &[0.5]);
    i.get(&[vr("x")], &mut v[..1]);
    assert_eq!(v[0], 0.5);
}

#[test]
fn logging_honours_the_filter_but_always_reports_errors() {
    let (mut i, log) = new(false);
    i.set_debug_logging(false, &[]);
    i.do_step(0.0, 1.0);
    assert_eq!(
        log.lock().unwrap().len(),
        1,
        "errors are reported with logging off"
    );
    assert_eq!(log.lock().unwrap()[0].1, Category::StatusError);
    assert_eq!(
        i.set_debug_logging(true, &["logNoSuchThing"]),
        Status::Error
    );
    assert_eq!(i.set_debug_logging(true, &["logAll"]), Status::Ok);
    log.lock().unwrap().clear();
    i.enter_initialization_mode();
    assert!(log.lock().unwrap().iter().any(|m| m.1 == Category::All));
}

#[test]
fn events_are_logged_under_log_events() {
    let (mut i, log) = new(true);
    i.setup_experiment(Some(1e-10), 0.0, None);
    i.enter_initialization_mode();
    i.exit_initialization_mode();
    i.set_debug_logging(false, &["logAll"]);
    assert_eq!(i.do_step(0.0, 1.0), Status::Ok);
    let msgs = log.lock().unwrap();
    assert!(
        msgs.iter()
            .any(|m| m.1 == Category::Events && m.2.contains("crosses zero")),
        "{msgs:?}"
    );
}

#[test]
fn a_failing_step_puts_the_instance_in_the_error_state() {
    let (mut i, log) = new(false);
    i.set(&[vr("maxCrossings")], &[1]);
    i.enter_initialization_mode();
    i.exit_initialization_mode();
    assert_eq!(i.do_step(0.0, 5.0), Status::Error);
    assert!(last(&log).contains("maxCrossings"), "{}", last(&log));
    assert_eq!(i.lifecycle(), Lifecycle::Error);
    let mut x = [0.0];
    assert_eq!(
        i.get(&[vr("x")], &mut x),
        Status::Ok,
        "values stay readable"
    );
    assert_eq!(i.do_step(i.time(), 0.1), Status::Error);
}

#[test]
fn state_restores_from_the_error_state_and_continues_identically() {
    let (mut i, _) = initialized();
    i.do_step(0.0, 0.3);
    let saved = i.get_state().unwrap();
    i.do_step(0.3, 0.2);
    let mut a = [0.0; 2];
    i.get(&[vr("x"), vr("v")], &mut a);
    i.set_state(&saved);
    i.do_step(0.3, 0.2);
    let mut b = [0.0; 2];
    i.get(&[vr("x"), vr("v")], &mut b);
    assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
}

#[test]
fn serialized_state_round_trips_and_rejects_damage() {
    let (mut i, _) = initialized();
    i.do_step(0.0, 0.37);
    let core = i.get_state().unwrap();
    let bytes = fmu::snapshot::serialize(i.token(), &core).unwrap();
    let back = fmu::snapshot::deserialize::<Oscillator>(i.token(), &bytes).unwrap();
    assert_eq!(back.time, core.time);
    assert_eq!(back.model.x.to_bits(), core.model.x.to_bits());
    for bit in [0, 8 * 12 + 3, 8 * (bytes.len() / 2), 8 * bytes.len() - 1] {
        let mut bad = bytes.clone();
        bad[bit / 8] ^= 1 << (bit % 8);
        assert!(
            fmu::snapshot::deserialize::<Oscillator>(i.token(), &bad).is_err(),
            "bit {bit}"
        );
    }
    for n in [0, 7, 20, bytes.len() - 1] {
        assert!(fmu::snapshot::deserialize::<Oscillator>(i.token(), &bytes[..n]).is_err());
    }
    let err = fmu::snapshot::deserialize::<Oscillator>("{other}", &bytes).unwrap_err();
    assert!(err.contains("another model"), "{err}");
}

#[test]
fn two_instances_with_different_parameters_are_independent() {
    let (mut a, _) = new(false);
    let (mut b, _) = new(false);
    b.set(&[vr("k")], &[100.0]);
    for i in [&mut a, &mut b] {
        i.enter_initialization_mode();
        i.exit_initialization_mode();
    }
    let (mut xa, mut xb) = ([0.0], [0.0]);
    for n in 0..50 {
        let t = n as f64 * 0.01;
        assert_eq!(a.do_step(t, 0.01), Status::Ok);
        assert_eq!(b.do_step(t, 0.01), Status::Ok);
    }
    a.get(&[vr("x")], &mut xa);
    b.get(&[vr("x")], &mut xb);
    let reference = |k: f64| {
        // x'' + 0.4 x' + k x = 0 from x = 1 at rest, underdamped.
        let (z, w) = (0.2 / k.sqrt(), k.sqrt());
        let wd = w * (1.0 - z * z).sqrt();
        let t: f64 = 0.5;
        (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin())
    };
    assert!(
        (xa[0] - reference(16.0)).abs() < 1e-12,
        "{} vs {}",
        xa[0],
        reference(16.0)
    );
    assert!(
        (xb[0] - reference(100.0)).abs() < 1e-12,
        "{} vs {}",
        xb[0],
        reference(100.0)
    );
}

#[test]
fn instances_step_on_their_own_threads() {
    let handles: Vec<_> = [4.0, 9.0, 16.0, 25.0]
        .into_iter()
        .map(|k| {
            std::thread::spawn(move || {
                let (mut i, _) = new(false);
                i.set(&[vr("k")], &[k]);
                i.enter_initialization_mode();
                i.exit_initialization_mode();
                for n in 0..200 {
                    assert_eq!(i.do_step(n as f64 * 0.005, 0.005), Status::Ok);
                }
                let mut x = [0.0];
                i.get(&[vr("x")], &mut x);
                (k, x[0])
            })
        })
        .collect();
    for h in handles {
        let (k, x) = h.join().unwrap();
        let (mut i, _) = new(false);
        i.set(&[vr("k")], &[k]);
        i.enter_initialization_mode();
        i.exit_initialization_mode();
        i.do_step(0.0, 1.0);
        let mut y = [0.0];
        i.get(&[vr("x")], &mut y);
        assert!((x - y[0]).abs() < 1e-12, "k = {k}: {x} vs {}", y[0]);
    }
}

#[test]
fn reset_keeps_the_solver_caches_and_the_results() {
    let run = |i: &mut Instance<Oscillator>| {
        assert_eq!(i.setup_experiment(Some(1e-10), 0.0, None), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        for k in 0..50 {
            assert_eq!(i.do_step(f64::from(k) * 0.01, 0.01), Status::Ok);
        }
        let mut x = [0.0; 2];
        assert_eq!(i.get(&[vr("x"), vr("v")], &mut x), Status::Ok);
        x
    };
    let (mut i, _) = new(false);
    let first = run(&mut i);
    let computed = i.transitions_computed();
    assert!(computed >= 1);
    assert_eq!(i.reset(), Status::Ok);
    let second = run(&mut i);
    // The same bits, and no exponential computed again.
    assert_eq!(first.map(f64::to_bits), second.map(f64::to_bits));
    assert_eq!(i.transitions_computed(), computed);
}

/// Empty calls are judged by the state like any other (FMI 2.0 state tables).
#[test]
fn empty_calls_in_a_wrong_state_are_refused() {
    let (mut i, log) = new(false);
    let mut none: [f64; 0] = [];
    assert_eq!(i.get(&[], &mut none), Status::Error);
    assert!(
        last(&log).contains("is not allowed in state instantiated"),
        "{}",
        last(&log)
    );
    assert_eq!(i.require(Call::Get(ValueType::String)), Err(Status::Error));
    assert_eq!(i.require(Call::Set(ValueType::String)), Ok(()));
    assert_eq!(
        i.require(Call::GetStatus(StatusKind::Real)),
        Err(Status::Error)
    );
    assert!(last(&log).contains("fmi2GetRealStatus is not allowed in state instantiated"));
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(
        i.require(Call::GetStatus(StatusKind::Real)),
        Err(Status::Error)
    );
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.require(Call::GetStatus(StatusKind::Real)), Ok(()));
    assert_eq!(i.terminate(), Status::Ok);
    assert_eq!(i.require(Call::Get(ValueType::String)), Ok(()));
    assert_eq!(i.set::<f64>(&[], &[]), Status::Error);
    assert_eq!(i.require(Call::Set(ValueType::String)), Err(Status::Error));
    assert!(last(&log).contains("fmi2SetString is not allowed in state terminated"));
}

/// Values read in Initialization Mode come from an initialization that checks the parameters
/// first, as fmi2ExitInitializationMode does; the instance stays usable.
#[test]
fn reads_during_initialization_check_the_parameters_first() {
    let (mut i, log) = new(false);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.set(&[vr("m")], &[0.0]), Status::Ok);
    let mut x = [0.0];
    assert_eq!(i.get(&[vr("x")], &mut x), Status::Error);
    assert!(last(&log).contains("invalid parameters"), "{}", last(&log));
    assert_eq!(i.lifecycle(), Lifecycle::InitializationMode);
    assert_eq!(i.set(&[vr("m")], &[2.0]), Status::Ok);
    assert_eq!(i.get(&[vr("x")], &mut x), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
}

/// An OK status means finite results: an output that overflows makes the initialization fail
/// with the output's name.
#[test]
fn a_non_finite_output_is_never_returned_with_ok() {
    let (mut i, log) = new(false);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    // a = (F - c v - k x) / m overflows although every value set is finite.
    assert_eq!(i.set(&[vr("x0"), vr("F")], &[-1e307, 1.7e308]), Status::Ok);
    let mut a = [0.0];
    assert_eq!(i.get(&[vr("a")], &mut a), Status::Error);
    assert!(
        last(&log).contains("output a = inf is not finite"),
        "{}",
        last(&log)
    );
    assert_eq!(i.exit_initialization_mode(), Status::Error);
    assert!(
        last(&log).contains("a = inf is not finite"),
        "{}",
        last(&log)
    );
    assert_eq!(i.lifecycle(), Lifecycle::Error);
}

/// Model Exchange: states a host's integrator sets that make results overflow give Discard
/// (retry with a smaller step), naming what overflowed, never OK with inf.
#[test]
fn model_exchange_overflow_is_a_discard() {
    let log: Log = Arc::default();
    let mut i = Instance::<Oscillator>::create(
        "osc",
        Interface::ModelExchange,
        fmu::instance::Api::Fmi2,
        true,
        Box::new(Shared(log.clone())),
    )
    .unwrap();
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(i.set_continuous_states(&[1e308, 0.0]), Status::Ok);
    let mut dx = [0.0; 2];
    assert_eq!(i.get_derivatives(&mut dx), Status::Discard);
    let mut a = [0.0];
    assert_eq!(i.get(&[vr("a")], &mut a), Status::Discard);
    assert!(
        last(&log).contains("a = -inf is not finite"),
        "{}",
        last(&log)
    );
    // Back to sane states, everything is OK again.
    assert_eq!(i.set_continuous_states(&[0.5, 0.0]), Status::Ok);
    assert_eq!(i.get_derivatives(&mut dx), Status::Ok);
    assert_eq!(dx[1], -16.0 * 0.5);
}

/// FMI 3.0's own rules are the instance's, behind version-neutral calls: the state rule comes
/// first, then the value type's access rule; `time` is a Float64 variable.
#[test]
fn fmi3_rules_live_in_the_instance() {
    let log: Log = Arc::default();
    let mut i = Instance::<Oscillator>::create(
        "osc",
        Interface::CoSimulation,
        fmu::instance::Api::Fmi3,
        false,
        Box::new(Shared(log.clone())),
    )
    .unwrap();
    let mode = vr("forceMode");
    assert_eq!(i.get_int64(&[mode], &mut [0]), Status::Error);
    assert!(
        last(&log).contains("fmi3GetInt64 is not allowed in state instantiated"),
        "{}",
        last(&log)
    );
    assert_eq!(i.set::<i32>(&[mode], &[1]), Status::Error);
    assert!(
        last(&log).contains("is an enumeration; FMI 3.0 accesses enumerations with fmi3SetInt64"),
        "{}",
        last(&log)
    );
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(
        i.set_int64(&[mode], &[i64::from(i32::MAX) + 1]),
        Status::Error
    );
    assert!(last(&log).contains("is not an item"), "{}", last(&log));
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(
        i.enter_initialization_mode_with(None, 0.5, None),
        Status::Ok
    );
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let time_vr = fmu::description::fmi3_vars::<Oscillator>().unwrap().time_vr;
    let mut out = [0.0, 0.0];
    assert_eq!(i.get(&[time_vr, vr("x")], &mut out), Status::Ok);
    assert_eq!(out[0], 0.5);
    assert_eq!(i.set(&[time_vr], &[1.0]), Status::Error);
    assert!(
        last(&log).contains("independent variable"),
        "{}",
        last(&log)
    );
}

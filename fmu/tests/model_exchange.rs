//! Model Exchange through `Instance`, in-process with the test model: the lifecycle, the
//! continuous part against the closed form of the damped oscillator, event handling in event
//! mode, directional derivatives and the separation of the two interfaces.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{Log, Shared, last, vr};
use fmu::Model;
use fmu::instance::{Api, Instance, Interface, Lifecycle};
use fmu::log::Status;
use oscillator::Oscillator;
use std::sync::Arc;

fn create(interface: Interface, api: Api) -> (Instance<Oscillator>, Log) {
    let log: Log = Arc::default();
    let inst =
        Instance::<Oscillator>::create("osc", interface, api, false, Box::new(Shared(log.clone())))
            .unwrap();
    (inst, log)
}

/// Closed form of m x'' + c x' + k x = 0 with the test model's defaults (x0 = 1, v0 = 0).
fn closed_form(t: f64) -> [f64; 2] {
    let d = Oscillator::default();
    let w0 = (d.k / d.m).sqrt();
    let zeta = d.c / (2.0 * (d.k * d.m).sqrt());
    let s = zeta * w0;
    let wd = w0 * (1.0 - zeta * zeta).sqrt();
    let e = (-s * t).exp();
    let x = e * ((wd * t).cos() + s / wd * (wd * t).sin());
    let v = -e * (w0 * w0 / wd) * (wd * t).sin();
    [x, v]
}

fn initialized_me() -> (Instance<Oscillator>, Log) {
    let (mut i, log) = create(Interface::ModelExchange, Api::Fmi2);
    assert_eq!(i.setup_experiment(Some(1e-10), 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.lifecycle(), Lifecycle::EventMode);
    (i, log)
}

#[test]
fn the_standard_sequence_and_the_continuous_part() {
    let (mut i, _) = initialized_me();
    let (status, info) = i.new_discrete_states();
    assert_eq!(status, Status::Ok);
    assert!(!info.new_discrete_states_needed && !info.values_of_continuous_states_changed);
    assert_eq!(info.next_event_time, None);
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(i.lifecycle(), Lifecycle::ContinuousTimeMode);

    let mut x = [0.0; 2];
    assert_eq!(i.get_continuous_states(&mut x), Status::Ok);
    assert_eq!(x, [1.0, 0.0]);
    let mut nominal = [0.0; 2];
    assert_eq!(i.get_nominals(&mut nominal), Status::Ok);
    assert!(nominal.iter().all(|&v| v > 0.0));

    // Derivatives at points of the closed-form trajectory are its derivatives.
    let d = Oscillator::default();
    for t in [0.1, 0.37, 1.2] {
        let xt = closed_form(t);
        assert_eq!(i.set_time(t), Status::Ok);
        assert_eq!(i.set_continuous_states(&xt), Status::Ok);
        let mut dx = [0.0; 2];
        assert_eq!(i.get_derivatives(&mut dx), Status::Ok);
        assert_eq!(dx[0], xt[1]);
        let acc = (-d.c * xt[1] - d.k * xt[0]) / d.m;
        assert!((dx[1] - acc).abs() <= 1e-14 * acc.abs().max(1.0));
        // The derivative variables read the same values, the state variables the states.
        let n = Oscillator::variables().len() as u32;
        let mut got = [0.0; 4];
        assert_eq!(i.get(&[n, n + 1, vr("x"), vr("v")], &mut got), Status::Ok);
        assert_eq!(got, [dx[0], dx[1], xt[0], xt[1]]);
        let mut z = [0.0];
        assert_eq!(i.get_event_indicators(&mut z), Status::Ok);
        assert_eq!(z[0], xt[0]);
    }
    let (status, enter, terminate) = i.completed_integrator_step();
    assert_eq!(status, Status::Ok);
    assert!(!enter && !terminate);
    assert_eq!(i.terminate(), Status::Ok);
}

#[test]
fn a_state_event_is_handled_in_event_mode() {
    let (mut i, _) = initialized_me();
    let _ = i.new_discrete_states();
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    // First zero of x by bisection on the closed form.
    let (mut lo, mut hi) = (0.0, 1.0);
    assert!(closed_form(hi)[0] < 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if closed_form(mid)[0] > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    // Before the crossing: event mode finds nothing to do.
    assert_eq!(i.set_time(lo), Status::Ok);
    assert_eq!(i.set_continuous_states(&closed_form(lo)), Status::Ok);
    assert_eq!(i.enter_event_mode(), Status::Ok);
    let (status, _) = i.new_discrete_states();
    assert_eq!(status, Status::Ok);
    let mut c = [0];
    assert_eq!(i.get(&[vr("crossings")], &mut c), Status::Ok);
    assert_eq!(c[0], 0);
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    // Just after it, as an integrator's root finder reports: the model counts the crossing.
    assert_eq!(i.set_time(hi), Status::Ok);
    assert_eq!(i.set_continuous_states(&closed_form(hi)), Status::Ok);
    assert_eq!(i.enter_event_mode(), Status::Ok);
    let (status, info) = i.new_discrete_states();
    assert_eq!(status, Status::Ok);
    assert!(!info.values_of_continuous_states_changed);
    let mut t = [0.0];
    assert_eq!(i.get(&[vr("crossings")], &mut c), Status::Ok);
    assert_eq!(i.get(&[vr("t_last_crossing")], &mut t), Status::Ok);
    assert_eq!((c[0], t[0]), (1, hi));
    // The same instant again is no second crossing.
    let _ = i.new_discrete_states();
    assert_eq!(i.get(&[vr("crossings")], &mut c), Status::Ok);
    assert_eq!(c[0], 1);
}

#[test]
fn directional_derivatives_are_the_jacobian() {
    let (mut i, log) = initialized_me();
    let d = Oscillator::default();
    let n = Oscillator::variables().len() as u32;
    let (der_x, der_v) = (n, n + 1);
    let (x, v, f) = (vr("x"), vr("v"), vr("F"));
    let mut out = [0.0; 2];
    // d(der)/dx
    assert_eq!(
        i.directional_derivative(&[der_x, der_v], &[x], &[1.0], &mut out),
        Status::Ok
    );
    assert_eq!(out, [0.0, -d.k / d.m]);
    // A combination of seeds, and an input.
    assert_eq!(
        i.directional_derivative(&[der_x, der_v], &[x, v, f], &[2.0, -1.0, 3.0], &mut out),
        Status::Ok
    );
    let expect = [-1.0, (-2.0 * d.k + d.c + 3.0) / d.m];
    for (o, e) in out.iter().zip(expect) {
        assert!((o - e).abs() <= 1e-15 * e.abs().max(1.0), "{o} vs {e}");
    }
    // A state variable as unknown is the selection of its seed.
    let mut one = [0.0];
    assert_eq!(
        i.directional_derivative(&[v], &[x, v], &[5.0, 7.0], &mut one),
        Status::Ok
    );
    assert_eq!(one[0], 7.0);
    // Neither a state nor an input: a clear error.
    assert_eq!(
        i.directional_derivative(&[der_v], &[vr("k")], &[1.0], &mut one),
        Status::Error
    );
    assert!(last(&log).contains("neither a continuous state nor a Real input"));
    assert_eq!(
        i.directional_derivative(&[vr("a")], &[x], &[1.0], &mut one),
        Status::Error
    );
}

/// The rules of `Instance` itself, call by call; the C-ABI layers add the error state an
/// `Error` leads to (tested through them).
#[test]
fn wrong_calls_are_errors_that_keep_the_instance_usable() {
    let (mut i, log) = initialized_me();
    let mut two = [0.0; 2];
    assert_eq!(i.get_continuous_states(&mut [0.0; 3]), Status::Error);
    assert!(last(&log).contains("3 states passed, but the model has 2"));
    // States are set by the host's integrator, in continuous-time mode only.
    assert_eq!(i.set_continuous_states(&[1.0, 0.0]), Status::Error);
    assert!(last(&log).contains("is not allowed in state event mode"));
    assert_eq!(i.set_time(f64::INFINITY), Status::Error);
    assert_eq!(i.do_step(0.0, 0.1), Status::Error);
    assert!(
        last(&log).contains("is not allowed in state event mode"),
        "{}",
        last(&log)
    );
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(i.set_continuous_states(&[f64::NAN, 0.0]), Status::Error);
    assert!(last(&log).contains("not finite"));
    // In continuous-time mode only continuous Real inputs may be set.
    assert_eq!(i.set(&[vr("k")], &[20.0]), Status::Error);
    assert!(last(&log).contains("cannot be set in continuous-time mode"));
    assert_eq!(i.set(&[vr("F")], &[1.0]), Status::Ok);
    assert_eq!(i.new_discrete_states().0, Status::Error);
    // Derivative variables are read-only.
    let n = Oscillator::variables().len() as u32;
    assert_eq!(i.set(&[n], &[1.0]), Status::Error);
    assert!(last(&log).contains("state derivative"));
    assert_eq!(i.get_continuous_states(&mut two), Status::Ok);
    assert_eq!(i.lifecycle(), Lifecycle::ContinuousTimeMode);
}

#[test]
fn the_interfaces_are_kept_apart() {
    let (mut cs, log) = create(Interface::CoSimulation, Api::Fmi2);
    assert_eq!(cs.enter_initialization_mode(), Status::Ok);
    assert_eq!(cs.exit_initialization_mode(), Status::Ok);
    assert_eq!(cs.lifecycle(), Lifecycle::StepComplete);
    assert_eq!(cs.set_time(0.5), Status::Error);
    assert!(last(&log).contains("created for Co-Simulation"));
    assert_eq!(cs.get_derivatives(&mut [0.0; 2]), Status::Error);
    // A state of one interface is not restored into the other.
    let cs_state = cs.get_state().unwrap();
    let (mut me, me_log) = initialized_me();
    assert_eq!(me.set_state(&cs_state), Status::Error);
    assert!(last(&me_log).contains("Co-Simulation instance"));
    // The ME state round trip continues identically.
    let _ = me.new_discrete_states();
    assert_eq!(me.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(me.set_continuous_states(&[0.25, -1.0]), Status::Ok);
    let saved = me.get_state().unwrap();
    assert_eq!(me.set_continuous_states(&[9.0, 9.0]), Status::Ok);
    assert_eq!(me.set_state(&saved), Status::Ok);
    let mut x = [0.0; 2];
    assert_eq!(me.get_continuous_states(&mut x), Status::Ok);
    assert_eq!(x, [0.25, -1.0]);
}

#[test]
fn fmi3_messages_name_fmi3_calls() {
    let (mut i, log) = create(Interface::CoSimulation, Api::Fmi3);
    assert_eq!(i.do_step(0.0, 0.1), Status::Error);
    let m = last(&log);
    assert!(m.contains("fmi3DoStep") && !m.contains("fmi2"), "{m}");
    assert_eq!(i.get::<f64>(&[9999], &mut [0.0]), Status::Error);
    let m = last(&log);
    assert!(m.contains("fmi3GetFloat64"), "{m}");
}

#[test]
fn early_return_stops_at_the_event() {
    let (mut i, _) = create(Interface::CoSimulation, Api::Fmi3);
    i.set_co_simulation_options(true, true);
    assert_eq!(i.setup_experiment(Some(1e-10), 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    // With event mode used, initialization ends in event mode.
    assert_eq!(i.lifecycle(), Lifecycle::EventMode);
    assert_eq!(i.new_discrete_states().0, Status::Ok);
    assert_eq!(i.enter_step_mode(), Status::Ok);
    let (status, info) = i.do_step_info(0.0, 1.0);
    assert_eq!(status, Status::Ok);
    assert!(info.early_return && info.event_handling_needed);
    let t_cross = info.last_successful_time;
    // The first zero of the closed form.
    assert!(closed_form(t_cross - 1e-9)[0] > 0.0 && closed_form(t_cross + 1e-9)[0] < 0.0);
    assert_eq!(i.time(), t_cross);
    let mut c = [0];
    assert_eq!(i.get(&[vr("crossings")], &mut c), Status::Ok);
    assert_eq!(c[0], 1);
    assert_eq!(i.enter_event_mode(), Status::Ok);
    assert_eq!(i.new_discrete_states().0, Status::Ok);
    assert_eq!(i.enter_step_mode(), Status::Ok);
    // The next crossing, half a damped period later.
    let (status, info) = i.do_step_info(t_cross, 2.0 - t_cross);
    assert_eq!(status, Status::Ok);
    assert!(info.early_return);
    let t2 = info.last_successful_time;
    assert!(closed_form(t2 - 1e-9)[0] < 0.0 && closed_form(t2 + 1e-9)[0] > 0.0);
}

#[test]
fn an_indicator_found_exactly_at_zero_is_decided_by_its_direction() {
    // A root finder may stop with x exactly 0.0: moving on to the other side is a crossing,
    // moving back (or resting) is not.
    let crossings = |v: f64| {
        let (mut i, _) = initialized_me();
        let _ = i.new_discrete_states();
        assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
        assert_eq!(i.set_time(0.4), Status::Ok);
        assert_eq!(i.set_continuous_states(&[0.0, v]), Status::Ok);
        assert_eq!(i.enter_event_mode(), Status::Ok);
        assert_eq!(i.new_discrete_states().0, Status::Ok);
        let mut c = [0];
        assert_eq!(i.get(&[vr("crossings")], &mut c), Status::Ok);
        // Leaving zero afterwards on the side taken is no second crossing.
        assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
        assert_eq!(i.set_continuous_states(&[1e-3 * v.signum(), v]), Status::Ok);
        assert_eq!(i.enter_event_mode(), Status::Ok);
        assert_eq!(i.new_discrete_states().0, Status::Ok);
        let mut c2 = [0];
        assert_eq!(i.get(&[vr("crossings")], &mut c2), Status::Ok);
        (c[0], c2[0])
    };
    // x starts at +1: moving down through zero crosses once.
    assert_eq!(crossings(-2.0), (1, 1));
    // Moving up again from zero: a touch, no crossing (and x > 0 afterwards is no crossing).
    assert_eq!(crossings(2.0).0, 0);
}

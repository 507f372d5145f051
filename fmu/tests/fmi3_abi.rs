//! The FMI 3.0 C ABI through the symbols `export_fmi!` emits, called in-process with the test
//! model (an underdamped oscillator whose zero crossings have a closed form).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{last, vr};
use fmu::fmi3::types::*;
use oscillator::Oscillator;
use std::ffi::{CStr, CString, c_char, c_void};
use std::sync::Mutex;

fmu::export_fmi!(Oscillator);

use __fmi3_exports as f;

/// Messages the FMU logged for one instance: `(status, category, message)`.
type Log = Mutex<Vec<(Fmi3Status, String, String)>>;

unsafe extern "C" fn log_message(
    env: Fmi3InstanceEnvironment,
    status: Fmi3Status,
    category: Fmi3String,
    message: Fmi3String,
) {
    // SAFETY: every test passes a pointer to a live `Log` as the environment; the strings are
    // NUL-terminated (FMI contract).
    let (log, cat, msg) = unsafe {
        (
            &*(env as *const Log),
            CStr::from_ptr(category).to_string_lossy().into_owned(),
            CStr::from_ptr(message).to_string_lossy().into_owned(),
        )
    };
    log.lock().unwrap().push((status, cat, msg));
}

fn token() -> CString {
    CString::new(fmu::description::token::<Oscillator>()).unwrap()
}

struct Inst {
    c: Fmi3Instance,
    log: Box<Log>,
}

impl Drop for Inst {
    fn drop(&mut self) {
        // SAFETY: created by an instantiate function and freed only here.
        unsafe { f::fmi3FreeInstance(self.c) };
    }
}

/// Host side of the intermediate-update callback: what it was called with, what it answers.
#[derive(Default)]
struct Intermediate {
    log: Log,
    calls: Vec<(f64, bool, bool, bool, bool)>,
    request_early_return: bool,
    /// An instance (address) the callback calls back into, as a hostile host would.
    reenter: usize,
    /// The statuses of those calls: doStep, terminate, reset, getFloat64, freeInstance.
    reentry: Vec<Fmi3Status>,
}

unsafe extern "C" fn intermediate_update(
    env: Fmi3InstanceEnvironment,
    t: f64,
    set_requested: Fmi3Boolean,
    get_allowed: Fmi3Boolean,
    step_finished: Fmi3Boolean,
    can_return_early: Fmi3Boolean,
    early_return_requested: *mut Fmi3Boolean,
    early_return_time: *mut f64,
) {
    let host_ptr = env as *mut Intermediate;
    // SAFETY: the tests using this callback pass a live `Intermediate` as the environment; no
    // reference to it is held while the FMU is called (its logger reads the same host).
    let reenter = unsafe { (*host_ptr).reenter };
    if reenter != 0 {
        let c = reenter as Fmi3Instance;
        let (mut ev, mut term, mut early, mut last_t) = (0, 0, 0, 0.0);
        let mut x = [0.0];
        // SAFETY: a live instance (its doStep is running); out-pointers to locals.
        let statuses = unsafe {
            [
                f::fmi3DoStep(c, t, 0.1, 0, &mut ev, &mut term, &mut early, &mut last_t),
                f::fmi3Terminate(c),
                f::fmi3Reset(c),
                f::fmi3GetFloat64(c, [vr("x")].as_ptr(), 1, x.as_mut_ptr(), 1),
            ]
        };
        // A free from inside is refused as well (logged; the instance stays alive).
        // SAFETY: as above.
        unsafe { f::fmi3FreeInstance(c) };
        // SAFETY: as above; the FMU calls are over.
        unsafe { (*host_ptr).reentry.extend(statuses) };
    }
    // SAFETY: as above.
    let host = unsafe { &mut *host_ptr };
    host.calls.push((
        t,
        set_requested != 0,
        get_allowed != 0,
        step_finished != 0,
        can_return_early != 0,
    ));
    // SAFETY: out-pointers from the FMU, valid for the call.
    unsafe {
        *early_return_requested = u8::from(host.request_early_return);
        *early_return_time = t;
    }
}

unsafe extern "C" fn log_into_intermediate(
    env: Fmi3InstanceEnvironment,
    status: Fmi3Status,
    category: Fmi3String,
    message: Fmi3String,
) {
    // SAFETY: as `log_message`, with an `Intermediate` as the environment.
    let host = unsafe { &*(env as *const Intermediate) };
    // SAFETY: NUL-terminated strings (FMI contract).
    let (cat, msg) = unsafe {
        (
            CStr::from_ptr(category).to_string_lossy().into_owned(),
            CStr::from_ptr(message).to_string_lossy().into_owned(),
        )
    };
    host.log.lock().unwrap().push((status, cat, msg));
}

/// `fmi3InstantiateModelExchange` with no resources, invisible, logging off.
fn instantiate_me(
    name: &CStr,
    token: &CStr,
    env: *mut c_void,
    log: Fmi3LogMessageCallback,
) -> Fmi3Instance {
    // SAFETY: valid strings; `env` is what `log` (if any) expects.
    unsafe {
        f::fmi3InstantiateModelExchange(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            0,
            0,
            env,
            log,
        )
    }
}

/// What `fmi3InstantiateCoSimulation` is given besides name, token and environment.
struct CoSim<'a> {
    event_mode: bool,
    early_return: bool,
    required: &'a [u32],
    log: Fmi3LogMessageCallback,
    intermediate: Fmi3IntermediateUpdateCallback,
}

/// `fmi3InstantiateCoSimulation` with no resources, invisible, logging off; no required
/// intermediate variables are passed as `(NULL, 0)`.
fn instantiate_cs(name: &CStr, token: &CStr, env: *mut c_void, o: CoSim) -> Fmi3Instance {
    let required = if o.required.is_empty() {
        std::ptr::null()
    } else {
        o.required.as_ptr()
    };
    // SAFETY: valid strings and array; `env` is what the callbacks (if any) expect.
    unsafe {
        f::fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            0,
            0,
            u8::from(o.event_mode),
            u8::from(o.early_return),
            required,
            o.required.len(),
            env,
            o.log,
            o.intermediate,
        )
    }
}

fn co_simulation(event_mode: bool, early_return: bool) -> Inst {
    let log: Box<Log> = Box::default();
    let name = CString::new("osc").unwrap();
    let options = CoSim {
        event_mode,
        early_return,
        required: &[],
        log: Some(log_message),
        intermediate: None,
    };
    let c = instantiate_cs(&name, &token(), &*log as *const Log as *mut c_void, options);
    assert!(!c.is_null(), "{}", last(&log));
    Inst { c, log }
}

fn model_exchange() -> Inst {
    let log: Box<Log> = Box::default();
    let name = CString::new("osc").unwrap();
    let env = &*log as *const Log as *mut c_void;
    let c = instantiate_me(&name, &token(), env, Some(log_message));
    assert!(!c.is_null(), "{}", last(&log));
    Inst { c, log }
}

fn initialize(i: &Inst) {
    // SAFETY: live instance.
    unsafe {
        assert_eq!(
            f::fmi3EnterInitializationMode(i.c, 1, 1e-10, 0.0, 0, 0.0),
            FMI3_OK,
            "{}",
            last(&i.log)
        );
        assert_eq!(
            f::fmi3ExitInitializationMode(i.c),
            FMI3_OK,
            "{}",
            last(&i.log)
        );
    }
}

fn get_f64(i: &Inst, vrs: &[u32]) -> Vec<f64> {
    let mut out = vec![0.0; vrs.len()];
    // SAFETY: arrays of the announced lengths.
    let s = unsafe { f::fmi3GetFloat64(i.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
    assert_eq!(s, FMI3_OK, "{}", last(&i.log));
    out
}

struct Step {
    status: Fmi3Status,
    event: bool,
    terminate: bool,
    early: bool,
    last: f64,
}

fn do_step(i: &Inst, t: f64, h: f64) -> Step {
    let (mut event, mut terminate, mut early, mut last_t) = (9u8, 9u8, 9u8, f64::NAN);
    // SAFETY: live instance, out-pointers to locals.
    let status = unsafe {
        f::fmi3DoStep(
            i.c,
            t,
            h,
            0,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last_t,
        )
    };
    Step {
        status,
        event: event != 0,
        terminate: terminate != 0,
        early: early != 0,
        last: last_t,
    }
}

/// Closed form of the default oscillator (m = 1, c = 0.4, k = 16, x0 = 1, v0 = 0, F = 0).
fn x_exact(t: f64) -> f64 {
    let (wn, zeta) = (4.0_f64, 0.4_f64 / 8.0);
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin())
}

/// First zero crossing of `x_exact`: `tan(wd t) = -wd / (zeta wn)`.
fn first_crossing() -> f64 {
    let (wn, zeta) = (4.0_f64, 0.4_f64 / 8.0);
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    (std::f64::consts::PI - (wd / (zeta * wn)).atan()) / wd
}

#[test]
fn version_and_function_list() {
    // SAFETY: returns a static string.
    let v = unsafe { CStr::from_ptr(f::fmi3GetVersion()) };
    assert_eq!(v.to_str().unwrap(), "3.0");
    let names: std::collections::HashSet<_> = fmu::fmi3::FUNCTIONS.iter().collect();
    assert_eq!(names.len(), fmu::fmi3::FUNCTIONS.len(), "duplicates");
    assert!(fmu::fmi3::FUNCTIONS.iter().all(|n| n.starts_with("fmi3")));
}

#[test]
fn co_simulation_follows_the_closed_form() {
    let i = co_simulation(false, false);
    initialize(&i);
    let (x, h) = (vr("x"), 0.01);
    let mut t = 0.0;
    for _ in 0..150 {
        let s = do_step(&i, t, h);
        assert_eq!(s.status, FMI3_OK, "{}", last(&i.log));
        assert!(!s.early && !s.event && !s.terminate);
        t += h;
        assert!((s.last - t).abs() < 1e-12, "{} vs {t}", s.last);
        let got = get_f64(&i, &[x])[0];
        assert!(
            (got - x_exact(t)).abs() < 1e-8,
            "t = {t}: {got} vs {}",
            x_exact(t)
        );
    }
}

#[test]
fn early_return_stops_exactly_at_the_event() {
    let i = co_simulation(true, true);
    initialize(&i);
    // Event mode was asked for: initialization ends in event mode.
    let (mut a, mut b, mut c, mut d, mut e, mut next) = (0, 0, 0, 0, 0, 0.0);
    // SAFETY: live instance, out-pointers to locals.
    unsafe {
        assert_eq!(
            f::fmi3UpdateDiscreteStates(i.c, &mut a, &mut b, &mut c, &mut d, &mut e, &mut next),
            FMI3_OK
        );
        assert_eq!(f::fmi3EnterStepMode(i.c), FMI3_OK, "{}", last(&i.log));
    }
    let s = do_step(&i, 0.0, 1.0);
    assert_eq!(s.status, FMI3_OK, "{}", last(&i.log));
    assert!(s.early && s.event, "early {} event {}", s.early, s.event);
    let t1 = first_crossing();
    assert!((s.last - t1).abs() < 1e-10, "{} vs {t1}", s.last);
    let got = get_f64(&i, &[vr("t_last_crossing"), vr("x")]);
    assert!(
        (got[0] - t1).abs() < 1e-10 && got[1].abs() < 1e-9,
        "{got:?}"
    );
    // The host handles the event, then continues from the event time.
    // SAFETY: live instance, out-pointers to locals.
    unsafe {
        assert_eq!(f::fmi3EnterEventMode(i.c), FMI3_OK, "{}", last(&i.log));
        assert_eq!(
            f::fmi3UpdateDiscreteStates(i.c, &mut a, &mut b, &mut c, &mut d, &mut e, &mut next),
            FMI3_OK
        );
        assert_eq!(a, 0, "no further event iteration is ever needed");
        assert_eq!(f::fmi3EnterStepMode(i.c), FMI3_OK);
    }
    // The next crossing is half a damped period later.
    let s = do_step(&i, s.last, 2.0 - s.last);
    assert!(s.early, "second crossing inside the step");
    let (wn, zeta) = (4.0_f64, 0.05_f64);
    let t2 = t1 + std::f64::consts::PI / (wn * (1.0 - zeta * zeta).sqrt());
    assert!((s.last - t2).abs() < 1e-10, "{} vs {t2}", s.last);
    let crossings = {
        let mut n = [0i32];
        let v = [vr("crossings")];
        // SAFETY: arrays of the announced lengths.
        unsafe { f::fmi3GetInt32(i.c, v.as_ptr(), 1, n.as_mut_ptr(), 1) };
        n[0]
    };
    assert_eq!(crossings, 2);
}

#[test]
fn without_early_return_the_step_reaches_its_end() {
    let i = co_simulation(false, false);
    initialize(&i);
    let s = do_step(&i, 0.0, 1.0);
    assert_eq!(s.status, FMI3_OK);
    assert!(!s.early);
    assert_eq!(s.last, 1.0);
    let t_last = get_f64(&i, &[vr("t_last_crossing")])[0];
    assert!(
        (x_exact(t_last)).abs() < 1e-9,
        "event still located inside the step"
    );
}

fn with_callback(host: *mut Intermediate) -> Fmi3Instance {
    let name = CString::new("osc").unwrap();
    let options = CoSim {
        event_mode: false,
        early_return: true,
        required: &[],
        log: Some(log_into_intermediate),
        intermediate: Some(intermediate_update),
    };
    let c = instantiate_cs(&name, &token(), host.cast::<c_void>(), options);
    assert!(!c.is_null());
    // SAFETY: live instance.
    unsafe {
        assert_eq!(
            f::fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0),
            FMI3_OK
        );
        assert_eq!(f::fmi3ExitInitializationMode(c), FMI3_OK);
    }
    c
}

#[test]
fn intermediate_update_is_offered_at_each_event() {
    // Owned through a raw pointer: the FMU calls back into it during fmi3DoStep.
    let host = Box::into_raw(Box::<Intermediate>::default());
    let c = with_callback(host);
    let (mut ev, mut term, mut early, mut t) = (0, 0, 0, 0.0);
    // The host declines the early return: the step goes on to its end, through both crossings
    // in [0, 1.5] (at t1 and t1 + pi / wd).
    // SAFETY: live instance, out-pointers to locals.
    let s = unsafe { f::fmi3DoStep(c, 0.0, 1.5, 0, &mut ev, &mut term, &mut early, &mut t) };
    assert_eq!(s, FMI3_OK);
    assert_eq!((early, t), (0, 1.5));
    let t1 = first_crossing();
    let t2 = t1 + std::f64::consts::PI / (4.0 * (1.0_f64 - 0.05 * 0.05).sqrt());
    {
        // SAFETY: no call into the FMU is running.
        let calls = unsafe { &(*host).calls };
        assert_eq!(calls.len(), 2, "{calls:?}");
        assert!((calls[0].0 - t1).abs() < 1e-10, "{calls:?}");
        assert!((calls[1].0 - t2).abs() < 1e-10, "{calls:?}");
        for &(_, set, get, finished, can_return) in calls {
            assert!(!set && !get && finished && can_return);
        }
    }
    let mut n = [0i32];
    // SAFETY: arrays of the announced lengths.
    unsafe { f::fmi3GetInt32(c, [vr("crossings")].as_ptr(), 1, n.as_mut_ptr(), 1) };
    assert_eq!(n[0], 2);
    // Now the host asks for it: the step ends at the next event (t1 + 2 pi / wd).
    // SAFETY: no call into the FMU is running.
    unsafe { (*host).request_early_return = true };
    // SAFETY: as above.
    let s = unsafe { f::fmi3DoStep(c, 1.5, 1.0, 0, &mut ev, &mut term, &mut early, &mut t) };
    assert_eq!(s, FMI3_OK);
    assert_eq!(early, 1);
    assert!((t - (2.0 * t2 - t1)).abs() < 1e-10, "{t}");
    // SAFETY: no call into the FMU is running.
    assert_eq!(unsafe { (*host).calls.last().unwrap().0 }, t);
    // SAFETY: created above, freed once; then the host's data.
    unsafe {
        f::fmi3FreeInstance(c);
        drop(Box::from_raw(host));
    }
}

#[test]
fn calls_from_inside_the_intermediate_update_are_refused() {
    let host = Box::into_raw(Box::<Intermediate>::default());
    let c = with_callback(host);
    // SAFETY: no call into the FMU is running.
    unsafe { (*host).reenter = c as usize };
    let (mut ev, mut term, mut early, mut t) = (0, 0, 0, 0.0);
    // SAFETY: live instance, out-pointers to locals.
    let s = unsafe { f::fmi3DoStep(c, 0.0, 1.5, 0, &mut ev, &mut term, &mut early, &mut t) };
    // The outer step is not disturbed: it reaches its end through both crossings.
    assert_eq!((s, early, t), (FMI3_OK, 0, 1.5));
    // SAFETY: no call into the FMU is running.
    let (reentry, log) = unsafe { ((*host).reentry.clone(), last(&(*host).log)) };
    assert_eq!(reentry, vec![FMI3_ERROR; 8], "{log}");
    assert!(
        log.contains("while another call of this instance is still running"),
        "{log}"
    );
    // SAFETY: no call into the FMU is running.
    unsafe { (*host).reenter = 0 };
    // The instance is intact and steps on.
    // SAFETY: as above.
    let s = unsafe { f::fmi3DoStep(c, 1.5, 0.5, 0, &mut ev, &mut term, &mut early, &mut t) };
    assert_eq!((s, t), (FMI3_OK, 2.0));
    // SAFETY: created above, freed once; then the host's data.
    unsafe {
        f::fmi3FreeInstance(c);
        drop(Box::from_raw(host));
    }
}

/// Leaves the error state a refused call left the instance in: reset, then Initialization Mode.
fn back_to_initialization(i: &Inst) {
    // SAFETY: a live instance.
    unsafe {
        assert_eq!(f::fmi3Reset(i.c), FMI3_OK);
        assert_eq!(
            f::fmi3EnterInitializationMode(i.c, 0, 0.0, 0.0, 0, 0.0),
            FMI3_OK
        );
    }
}

#[test]
fn enumerations_are_int64_and_integers_int32() {
    let i = co_simulation(false, false);
    let fm = [vr("forceMode")];
    let mut v64 = [0i64];
    let mut v32 = [0i32];
    // SAFETY: arrays of the announced lengths on a live instance.
    unsafe {
        // Before initialization the call is refused under its own name.
        assert_eq!(
            f::fmi3GetInt64(i.c, fm.as_ptr(), 1, v64.as_mut_ptr(), 1),
            FMI3_ERROR
        );
        let m = last(&i.log);
        assert!(m.contains("fmi3GetInt64 is not allowed"), "{m}");
        // The error leaves the instance in the error state; a reset leads out.
        assert_eq!(
            f::fmi3EnterInitializationMode(i.c, 0, 0.0, 0.0, 0, 0.0),
            FMI3_ERROR
        );
        assert!(last(&i.log).contains("an earlier call failed"));
        back_to_initialization(&i);
        assert_eq!(
            f::fmi3GetInt64(i.c, fm.as_ptr(), 1, v64.as_mut_ptr(), 1),
            FMI3_OK
        );
        assert_eq!(v64[0], 1);
        assert_eq!(
            f::fmi3SetInt64(i.c, fm.as_ptr(), 1, [2i64].as_ptr(), 1),
            FMI3_OK
        );
        assert_eq!(
            f::fmi3GetInt64(i.c, fm.as_ptr(), 1, v64.as_mut_ptr(), 1),
            FMI3_OK
        );
        assert_eq!(v64[0], 2);
        assert_eq!(
            f::fmi3SetInt64(i.c, fm.as_ptr(), 1, [1i64 << 40].as_ptr(), 1),
            FMI3_ERROR
        );
        assert!(last(&i.log).contains("not an item"), "{}", last(&i.log));
        back_to_initialization(&i);
        assert_eq!(
            f::fmi3SetInt64(i.c, fm.as_ptr(), 1, [7i64].as_ptr(), 1),
            FMI3_ERROR
        );
        assert!(last(&i.log).contains("allowed are"), "{}", last(&i.log));
        back_to_initialization(&i);
        assert_eq!(
            f::fmi3GetInt32(i.c, fm.as_ptr(), 1, v32.as_mut_ptr(), 1),
            FMI3_ERROR
        );
        assert!(last(&i.log).contains("fmi3GetInt64"), "{}", last(&i.log));
        back_to_initialization(&i);
        let mc = [vr("maxCrossings")];
        assert_eq!(
            f::fmi3GetInt32(i.c, mc.as_ptr(), 1, v32.as_mut_ptr(), 1),
            FMI3_OK
        );
        assert_eq!(v32[0], 1000);
        assert_eq!(
            f::fmi3GetInt64(i.c, mc.as_ptr(), 1, v64.as_mut_ptr(), 1),
            FMI3_ERROR
        );
        assert!(last(&i.log).contains("maxCrossings"), "{}", last(&i.log));
        back_to_initialization(&i);
        // Booleans are one byte; any non-zero byte is true.
        let inv = [vr("invertForce")];
        assert_eq!(
            f::fmi3SetBoolean(i.c, inv.as_ptr(), 1, [7u8].as_ptr(), 1),
            FMI3_OK
        );
        let mut b = [0u8];
        assert_eq!(
            f::fmi3GetBoolean(i.c, inv.as_ptr(), 1, b.as_mut_ptr(), 1),
            FMI3_OK
        );
        assert_eq!(b[0], 1);
    }
}

#[test]
fn bad_arguments_are_errors_with_reasons() {
    let i = co_simulation(false, false);
    initialize(&i);
    let x = [vr("x")];
    let mut out = [0.0; 2];
    // SAFETY: arrays at least as long as announced; NULL only with the counts being checked.
    unsafe {
        assert_eq!(
            f::fmi3GetFloat64(i.c, x.as_ptr(), 1, out.as_mut_ptr(), 2),
            FMI3_ERROR
        );
        assert!(last(&i.log).contains("nValues = 2"), "{}", last(&i.log));
        assert_eq!(
            f::fmi3GetFloat64(i.c, std::ptr::null(), 1, out.as_mut_ptr(), 1),
            FMI3_ERROR
        );
        assert!(last(&i.log).contains("NULL"), "{}", last(&i.log));
        assert_eq!(
            f::fmi3GetFloat32(i.c, std::ptr::null(), 0, std::ptr::null_mut(), 0),
            FMI3_OK
        );
        let mut f32v = [0f32];
        assert_eq!(
            f::fmi3GetFloat32(i.c, x.as_ptr(), 1, f32v.as_mut_ptr(), 1),
            FMI3_ERROR
        );
        assert!(
            last(&i.log).contains("no Float32 variables")
                && last(&i.log).contains("x (value reference"),
            "{}",
            last(&i.log)
        );
        assert_eq!(
            f::fmi3SetString(i.c, x.as_ptr(), 1, std::ptr::null(), 1),
            FMI3_ERROR
        );
        assert_eq!(f::fmi3EnterConfigurationMode(i.c), FMI3_ERROR);
        assert!(
            last(&i.log).contains("structural parameters"),
            "{}",
            last(&i.log)
        );
        assert_eq!(f::fmi3EvaluateDiscreteStates(i.c), FMI3_ERROR);
        assert_eq!(f::fmi3ActivateModelPartition(i.c, 0, 0.0), FMI3_ERROR);
        assert_eq!(
            f::fmi3GetOutputDerivatives(i.c, x.as_ptr(), 1, [1].as_ptr(), out.as_mut_ptr(), 1),
            FMI3_ERROR
        );
        assert!(
            last(&i.log).contains("maxOutputDerivativeOrder"),
            "{}",
            last(&i.log)
        );
        // Model Exchange calls on a Co-Simulation instance.
        assert_eq!(f::fmi3SetTime(i.c, 1.0), FMI3_ERROR);
        assert!(
            last(&i.log).contains("fmi3InstantiateModelExchange"),
            "{}",
            last(&i.log)
        );
        // Generated variables cannot be set (checked after the state rule, so from a state
        // that allows setting: the errors above left the instance in the error state).
        assert_eq!(f::fmi3Reset(i.c), FMI3_OK);
        let time_vr = fmu::description::fmi3_vars::<Oscillator>().unwrap().time_vr;
        assert_eq!(
            f::fmi3SetFloat64(i.c, [time_vr].as_ptr(), 1, [1.0].as_ptr(), 1),
            FMI3_ERROR
        );
        assert!(
            last(&i.log).contains("independent variable"),
            "{}",
            last(&i.log)
        );
        assert_eq!(f::fmi3Reset(i.c), FMI3_OK);
        assert_eq!(
            f::fmi3SetFloat64(i.c, [9999].as_ptr(), 1, [1.0].as_ptr(), 1),
            FMI3_ERROR
        );
        assert!(last(&i.log).contains("unknown"), "{}", last(&i.log));
        // A NULL out-argument of fmi3DoStep.
        let (mut a, mut b, mut t) = (0, 0, 0.0);
        assert_eq!(
            f::fmi3DoStep(
                i.c,
                0.0,
                0.1,
                0,
                &mut a,
                &mut b,
                std::ptr::null_mut(),
                &mut t
            ),
            FMI3_ERROR
        );
        // A NULL instance.
        assert_eq!(f::fmi3Terminate(std::ptr::null_mut()), FMI3_ERROR);
    }
    // Messages use FMI 3.0 names only.
    for (_, _, m) in i.log.lock().unwrap().iter() {
        assert!(!m.contains("fmi2"), "{m}");
    }
}

#[test]
fn time_and_event_indicators_are_variables() {
    let v3 = fmu::description::fmi3_vars::<Oscillator>().unwrap();
    let i = co_simulation(false, false);
    initialize(&i);
    assert_eq!(do_step(&i, 0.0, 0.25).status, FMI3_OK);
    let got = get_f64(&i, &[v3.indicator_vr(0), vr("x"), v3.time_vr]);
    assert_eq!(got[2], 0.25);
    assert_eq!(got[0], got[1], "the indicator of the oscillator is x");
    assert!((got[1] - x_exact(0.25)).abs() < 1e-8);
}

#[test]
fn instantiation_refusals_are_logged() {
    let log: Box<Log> = Box::default();
    let env = &*log as *const Log as *mut c_void;
    let name = CString::new("osc").unwrap();
    let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    let c = instantiate_me(&name, &wrong, env, Some(log_message));
    assert!(c.is_null());
    assert!(last(&log).contains("does not match"), "{}", last(&log));
    let tok = token();
    let c = f::fmi3InstantiateScheduledExecution(
        name.as_ptr(),
        tok.as_ptr(),
        std::ptr::null(),
        0,
        0,
        env,
        Some(log_message),
        None,
        None,
        None,
    );
    assert!(c.is_null());
    assert!(last(&log).contains("Scheduled Execution"), "{}", last(&log));
    // Required intermediate variables cannot be served.
    let req = [vr("x")];
    let options = CoSim {
        event_mode: false,
        early_return: false,
        required: &req,
        log: Some(log_message),
        intermediate: None,
    };
    let c = instantiate_cs(&name, &tok, env, options);
    assert!(c.is_null());
    assert!(last(&log).contains("intermediateUpdate"), "{}", last(&log));
    // No logger at all: refused silently, without a crash.
    let empty = CString::new("").unwrap();
    let c = instantiate_me(&empty, &tok, std::ptr::null_mut(), None);
    assert!(c.is_null());
}

#[test]
fn model_exchange_sequence_and_derivatives() {
    let i = model_exchange();
    initialize(&i);
    let (mut a, mut b, mut c, mut d, mut e, mut next) = (0, 0, 0, 0, 0, 0.0);
    let (mut nx, mut nz) = (0usize, 0usize);
    let mut x = [0.0; 2];
    let mut dx = [0.0; 2];
    let mut z = [0.0; 1];
    let mut nominal = [0.0; 2];
    // SAFETY: live instance, arrays of the announced lengths.
    unsafe {
        assert_eq!(
            f::fmi3UpdateDiscreteStates(i.c, &mut a, &mut b, &mut c, &mut d, &mut e, &mut next),
            FMI3_OK
        );
        assert_eq!(
            f::fmi3EnterContinuousTimeMode(i.c),
            FMI3_OK,
            "{}",
            last(&i.log)
        );
        assert_eq!(f::fmi3GetNumberOfContinuousStates(i.c, &mut nx), FMI3_OK);
        assert_eq!(f::fmi3GetNumberOfEventIndicators(i.c, &mut nz), FMI3_OK);
        assert_eq!((nx, nz), (2, 1));
        assert_eq!(f::fmi3SetTime(i.c, 0.5), FMI3_OK);
        assert_eq!(
            f::fmi3SetContinuousStates(i.c, [0.25, -2.0].as_ptr(), 2),
            FMI3_OK
        );
        assert_eq!(f::fmi3GetContinuousStates(i.c, x.as_mut_ptr(), 2), FMI3_OK);
        assert_eq!(x, [0.25, -2.0]);
        assert_eq!(
            f::fmi3GetContinuousStateDerivatives(i.c, dx.as_mut_ptr(), 2),
            FMI3_OK
        );
        assert_eq!(dx[0], -2.0);
        assert!((dx[1] - (-0.4 * -2.0 - 16.0 * 0.25)).abs() < 1e-12);
        assert_eq!(f::fmi3GetEventIndicators(i.c, z.as_mut_ptr(), 1), FMI3_OK);
        assert_eq!(z[0], 0.25);
        assert_eq!(
            f::fmi3GetNominalsOfContinuousStates(i.c, nominal.as_mut_ptr(), 2),
            FMI3_OK
        );
        let (mut enter, mut term) = (9u8, 9u8);
        assert_eq!(
            f::fmi3CompletedIntegratorStep(i.c, 1, &mut enter, &mut term),
            FMI3_OK
        );
        assert_eq!((enter, term), (0, 0));
        // The host locates the crossing and handles it in event mode.
        assert_eq!(
            f::fmi3SetContinuousStates(i.c, [-1e-6, -2.0].as_ptr(), 2),
            FMI3_OK
        );
        assert_eq!(f::fmi3EnterEventMode(i.c), FMI3_OK);
        assert_eq!(
            f::fmi3UpdateDiscreteStates(i.c, &mut a, &mut b, &mut c, &mut d, &mut e, &mut next),
            FMI3_OK
        );
        let mut n = [0i32];
        assert_eq!(
            f::fmi3GetInt32(i.c, [vr("crossings")].as_ptr(), 1, n.as_mut_ptr(), 1),
            FMI3_OK
        );
        assert_eq!(n[0], 1);
        assert_eq!(
            f::fmi3DoStep(i.c, 0.0, 0.1, 0, &mut a, &mut b, &mut c, &mut next),
            FMI3_ERROR
        );
        // After an error only reading, restoring, reset and free are allowed.
        assert_eq!(f::fmi3Terminate(i.c), FMI3_ERROR);
        assert_eq!(f::fmi3Reset(i.c), FMI3_OK);
    }
}

#[test]
fn adjoint_is_the_transpose_of_the_directional_derivative() {
    let i = model_exchange();
    initialize(&i);
    let v3 = fmu::description::fmi3_vars::<Oscillator>().unwrap();
    let unknowns = [
        v3.layout.derivative_vr(0),
        v3.layout.derivative_vr(1),
        vr("x"),
    ];
    let knowns = [vr("x"), vr("v"), vr("F")];
    // J column by column from the directional derivative, and row by row from the adjoint.
    let mut jd = [[0.0; 3]; 3];
    let mut ja = [[0.0; 3]; 3];
    for k in 0..3 {
        let mut e = [0.0; 3];
        e[k] = 1.0;
        let mut col = [0.0; 3];
        let mut row = [0.0; 3];
        // SAFETY: arrays of the announced lengths.
        unsafe {
            assert_eq!(
                f::fmi3GetDirectionalDerivative(
                    i.c,
                    unknowns.as_ptr(),
                    3,
                    knowns.as_ptr(),
                    3,
                    e.as_ptr(),
                    3,
                    col.as_mut_ptr(),
                    3
                ),
                FMI3_OK,
                "{}",
                last(&i.log)
            );
            assert_eq!(
                f::fmi3GetAdjointDerivative(
                    i.c,
                    unknowns.as_ptr(),
                    3,
                    knowns.as_ptr(),
                    3,
                    e.as_ptr(),
                    3,
                    row.as_mut_ptr(),
                    3
                ),
                FMI3_OK,
                "{}",
                last(&i.log)
            );
        }
        for r in 0..3 {
            jd[r][k] = col[r];
            ja[k][r] = row[r];
        }
    }
    assert_eq!(jd, ja);
    // Against the model: d(dv/dt)/dx = -k/m, d(dv/dt)/dv = -c/m, d(dv/dt)/dF = 1/m.
    assert_eq!(jd[0], [0.0, 1.0, 0.0]);
    assert_eq!(jd[1], [-16.0, -0.4, 1.0]);
    assert_eq!(jd[2], [1.0, 0.0, 0.0]);
    // A known that is neither a state nor a Real input.
    let mut out = [0.0; 1];
    // SAFETY: arrays of the announced lengths.
    let s = unsafe {
        f::fmi3GetAdjointDerivative(
            i.c,
            unknowns.as_ptr(),
            1,
            [vr("m")].as_ptr(),
            1,
            [1.0].as_ptr(),
            1,
            out.as_mut_ptr(),
            1,
        )
    };
    assert_eq!(s, FMI3_ERROR);
    assert!(last(&i.log).contains("fmi3GetAdjointDerivative") && last(&i.log).contains("known m"));
}

#[test]
fn fmu_state_survives_serialization() {
    let i = co_simulation(false, false);
    initialize(&i);
    assert_eq!(do_step(&i, 0.0, 0.3).status, FMI3_OK);
    let mut state: Fmi3FmuState = std::ptr::null_mut();
    let mut size = 0usize;
    // SAFETY: live instance and pointers to locals.
    unsafe {
        assert_eq!(f::fmi3GetFMUState(i.c, &mut state), FMI3_OK);
        assert_eq!(
            f::fmi3SerializedFMUStateSize(i.c, state, &mut size),
            FMI3_OK
        );
    }
    let mut bytes = vec![0u8; size];
    // SAFETY: buffer of `size` bytes.
    unsafe {
        assert_eq!(
            f::fmi3SerializeFMUState(i.c, state, bytes.as_mut_ptr(), size),
            FMI3_OK
        );
        assert_eq!(f::fmi3FreeFMUState(i.c, &mut state), FMI3_OK);
    }
    assert!(state.is_null());
    let x_then = get_f64(&i, &[vr("x")])[0];
    assert_eq!(do_step(&i, 0.3, 0.5).status, FMI3_OK);
    let x_later = get_f64(&i, &[vr("x")])[0];
    // Restore into a fresh instance and redo the step: bit-identical.
    let j = co_simulation(false, false);
    let mut restored: Fmi3FmuState = std::ptr::null_mut();
    // SAFETY: buffer of `size` bytes; pointer to a local.
    unsafe {
        assert_eq!(
            f::fmi3DeserializeFMUState(j.c, bytes.as_ptr(), size, &mut restored),
            FMI3_OK,
            "{}",
            last(&j.log)
        );
        assert_eq!(
            f::fmi3SetFMUState(j.c, restored),
            FMI3_OK,
            "{}",
            last(&j.log)
        );
    }
    assert_eq!(get_f64(&j, &[vr("x")])[0], x_then);
    assert_eq!(do_step(&j, 0.3, 0.5).status, FMI3_OK);
    assert_eq!(get_f64(&j, &[vr("x")])[0].to_bits(), x_later.to_bits());
    // A damaged byte string is refused.
    bytes[size / 2] ^= 0xff;
    let mut other: Fmi3FmuState = std::ptr::null_mut();
    // SAFETY: as above.
    unsafe {
        assert_eq!(
            f::fmi3DeserializeFMUState(j.c, bytes.as_ptr(), size, &mut other),
            FMI3_ERROR
        );
        assert_eq!(f::fmi3SetFMUState(j.c, 0x1234 as Fmi3FmuState), FMI3_ERROR);
        assert!(last(&j.log).contains("not issued"), "{}", last(&j.log));
        assert_eq!(f::fmi3FreeFMUState(j.c, &mut restored), FMI3_OK);
    }
}

#[test]
fn variable_dependencies_follow_the_description() {
    let i = co_simulation(false, false);
    let a = vr("a");
    let mut n = 0usize;
    // SAFETY: live instance, pointer to a local.
    unsafe {
        // In initialization: `a` is an initial unknown, depending on every known.
        assert_eq!(
            f::fmi3GetNumberOfVariableDependencies(i.c, a, &mut n),
            FMI3_OK
        );
    }
    assert!(n > 3, "{n}");
    initialize(&i);
    // SAFETY: as above.
    unsafe {
        assert_eq!(
            f::fmi3GetNumberOfVariableDependencies(i.c, a, &mut n),
            FMI3_OK
        );
    }
    let mut ed = vec![9usize; n];
    let mut ind = vec![0u32; n];
    let mut ei = vec![9usize; n];
    let mut kinds = vec![0; n];
    // SAFETY: arrays of n elements.
    unsafe {
        assert_eq!(
            f::fmi3GetVariableDependencies(
                i.c,
                a,
                ed.as_mut_ptr(),
                ind.as_mut_ptr(),
                ei.as_mut_ptr(),
                kinds.as_mut_ptr(),
                n
            ),
            FMI3_OK
        );
    }
    let v3 = fmu::description::fmi3_vars::<Oscillator>().unwrap();
    // Declared feed-through from F, plus the states and time.
    assert_eq!(ind, vec![vr("F"), vr("x"), vr("v"), v3.time_vr]);
    assert!(ed.iter().chain(&ei).all(|&e| e == 0));
    assert!(kinds.iter().all(|&k| k == FMI3_DEPENDENT));
    // A parameter is no unknown.
    // SAFETY: live instance, pointer to a local.
    unsafe {
        assert_eq!(
            f::fmi3GetNumberOfVariableDependencies(i.c, vr("m"), &mut n),
            FMI3_ERROR
        );
    }
    assert!(last(&i.log).contains("no dependencies"), "{}", last(&i.log));
}

#[test]
fn a_panic_in_the_model_is_an_error_not_an_abort() {
    let i = co_simulation(false, false);
    // SAFETY: arrays of the announced lengths on a live instance.
    unsafe {
        assert_eq!(
            f::fmi3EnterInitializationMode(i.c, 0, 0.0, 0.0, 0, 0.0),
            FMI3_OK
        );
        let p = [vr("panicAt")];
        assert_eq!(
            f::fmi3SetFloat64(i.c, p.as_ptr(), 1, [0.5].as_ptr(), 1),
            FMI3_OK
        );
        assert_eq!(f::fmi3ExitInitializationMode(i.c), FMI3_OK);
    }
    assert_eq!(do_step(&i, 0.0, 0.5).status, FMI3_OK);
    let s = do_step(&i, 0.5, 0.5);
    assert_eq!(s.status, FMI3_ERROR);
    assert!(last(&i.log).contains("panic"), "{}", last(&i.log));
    // SAFETY: live instance.
    unsafe {
        assert_eq!(f::fmi3Reset(i.c), FMI3_OK);
    }
}

#[test]
fn debug_logging_categories() {
    let i = co_simulation(false, false);
    let cats = [c"logEvents".as_ptr(), c"logAll".as_ptr()];
    let bad = [c"logNothing".as_ptr()];
    // SAFETY: arrays of the announced lengths of NUL-terminated strings.
    unsafe {
        assert_eq!(f::fmi3SetDebugLogging(i.c, 1, 2, cats.as_ptr()), FMI3_OK);
    }
    initialize(&i);
    let traced = i
        .log
        .lock()
        .unwrap()
        .iter()
        .any(|(_, c, m)| c == "logAll" && m.contains("fmi3ExitInitializationMode"));
    assert!(traced);
    // SAFETY: an array of the announced length of NUL-terminated strings.
    unsafe {
        assert_eq!(f::fmi3SetDebugLogging(i.c, 1, 1, bad.as_ptr()), FMI3_ERROR);
    }
    assert!(last(&i.log).contains("logNothing"), "{}", last(&i.log));
    let _ = c_char::default();
}

/// The FMI 3.0 Model Exchange state rules where they differ from FMI 2.0, and the error state
/// any error leads to (regressions of calls once accepted).
#[test]
fn model_exchange_calls_follow_the_fmi3_tables() {
    let i = model_exchange();
    let mut nominal = [0.0; 2];
    // SAFETY: live instance, arrays of the announced lengths.
    unsafe {
        // Nominals only from Initialization Mode on.
        assert_eq!(
            f::fmi3GetNominalsOfContinuousStates(i.c, nominal.as_mut_ptr(), 2),
            FMI3_ERROR
        );
        assert!(last(&i.log).contains("not allowed in state instantiated"));
        assert_eq!(f::fmi3Reset(i.c), FMI3_OK);
    }
    initialize(&i);
    let (mut a, mut b, mut c, mut d, mut e, mut next) = (0, 0, 0, 0, 0, 0.0);
    // SAFETY: as above.
    unsafe {
        assert_eq!(
            f::fmi3UpdateDiscreteStates(i.c, &mut a, &mut b, &mut c, &mut d, &mut e, &mut next),
            FMI3_OK
        );
        let saved = {
            let mut s: *mut c_void = std::ptr::null_mut();
            assert_eq!(f::fmi3GetFMUState(i.c, &mut s), FMI3_OK);
            s
        };
        // Event Mode: no second fmi3EnterEventMode, no continuous states.
        assert_eq!(f::fmi3EnterEventMode(i.c), FMI3_ERROR);
        assert!(last(&i.log).contains("fmi3EnterEventMode is not allowed in state event mode"));
        // The error state: refused with the reason, until the saved state is restored.
        assert_eq!(f::fmi3EnterContinuousTimeMode(i.c), FMI3_ERROR);
        assert!(
            last(&i.log).contains("an earlier call failed"),
            "{}",
            last(&i.log)
        );
        assert_eq!(f::fmi3SetFMUState(i.c, saved), FMI3_OK);
        assert_eq!(
            f::fmi3SetContinuousStates(i.c, [0.25, -2.0].as_ptr(), 2),
            FMI3_ERROR
        );
        assert_eq!(f::fmi3SetFMUState(i.c, saved), FMI3_OK);
        assert_eq!(f::fmi3EnterContinuousTimeMode(i.c), FMI3_OK);
        // Continuous-time mode: Float64 inputs may change, Int32 and Boolean values not.
        let crossings = [vr("crossings")];
        assert_eq!(
            f::fmi3SetInt32(i.c, crossings.as_ptr(), 1, [1i32].as_ptr(), 1),
            FMI3_ERROR
        );
        assert!(
            last(&i.log).contains("continuous-time mode"),
            "{}",
            last(&i.log)
        );
        let mut s = saved;
        assert_eq!(f::fmi3FreeFMUState(i.c, &mut s), FMI3_OK);
    }
}

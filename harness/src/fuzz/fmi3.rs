//! FMI 3.0 raw calls: the functions of fmi3Functions.h through their pointers (common and
//! Co-Simulation ones resolved by the importer's table, Model Exchange ones here), and an
//! intermediate-update callback that re-enters the instance with the call the sequence chose.
//!
//! As in [`super::fmi2`], arrays are never NULL and every buffer has the length passed.

use std::cell::{Cell, RefCell};
use std::ffi::{CString, c_char, c_int, c_void};

use libloading::Library;

use super::call::{Op, Outcome, Reentry, ReentryResult, Ty};
use super::plumbing::{
    Continuous, Handle, Names, States, continuous_names, cstring, skipped, state_fns, status,
    symbol, with_reals,
};
use super::session::{Session, Setup};
use crate::import::FmiVersion;
use crate::import::fmi3::ffi::{
    COMMON_FUNCTIONS, Fmi3Boolean, Fmi3Instance, Fmi3IntermediateUpdateCallbackFn, Functions,
    OutBool,
};
use crate::import::fmi3::{LogEnv, log_callback};
use crate::import::log::LogSink;

type InstantiateMe = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    bool,
    bool,
    *mut c_void,
    crate::import::fmi3::ffi::Fmi3LogMessageCallback,
) -> Fmi3Instance;

/// The Model Exchange functions (fmi3FunctionTypes.h).
#[derive(Clone, Copy)]
struct Me {
    instantiate: InstantiateMe,
    completed_integrator_step:
        unsafe extern "C" fn(Fmi3Instance, bool, *mut OutBool, *mut OutBool) -> c_int,
    continuous: Continuous,
}

impl Me {
    /// # Safety
    /// The library follows fmi3Functions.h.
    unsafe fn resolve(l: &Library) -> Option<Me> {
        let continuous = continuous_names(FmiVersion::Fmi3);
        // SAFETY: each type below is the one fmi3FunctionTypes.h gives the symbol.
        unsafe {
            Some(Me {
                instantiate: symbol(l, COMMON_FUNCTIONS[2])?,
                completed_integrator_step: symbol(l, continuous[1])?,
                continuous: Continuous::resolve(l, continuous)?,
            })
        }
    }
}

/// The instance environment. `log` first: the importer's log callback reads the environment
/// as its [`LogEnv`]. Leaked, so that the FMU's pointer to it can never dangle.
#[repr(C)]
struct Env {
    log: LogEnv,
    f: Functions,
    instance: Cell<Fmi3Instance>,
    /// The call to make at the next callback (armed before each fmi3DoStep).
    plan: Cell<Option<(Reentry, bool)>>,
    results: RefCell<Vec<ReentryResult>>,
    outputs: Vec<u32>,
    inputs: Vec<u32>,
    step: f64,
}

/// One FMI 3.0 binary and its current instance.
pub struct Session3 {
    f: Functions,
    me: Option<Me>,
    instance: Fmi3Instance,
    reentry: Option<(Reentry, bool)>,
    states: States,
    names: Names,
    resource_path: CString,
    env: &'static Env,
    sink: &'static LogSink,
    _library: Library,
}

/// The signature `fmi3GetDirectionalDerivative` and `fmi3GetAdjointDerivative` share.
type DerivativeFn = unsafe extern "C" fn(
    Fmi3Instance,
    *const u32,
    usize,
    *const u32,
    usize,
    *const f64,
    usize,
    *mut f64,
    usize,
) -> c_int;

/// Calls a derivative function with `(unknowns, knowns, seeds)` and `out_len` results (the
/// unknowns' count for the directional derivative, the knowns' for the adjoint).
fn derivative(
    fun: DerivativeFn,
    c: Fmi3Instance,
    (unknowns, knowns, seeds): (&[u32], &[u32], &[f64]),
    out_len: usize,
) -> Outcome {
    let mut out = vec![0.0; out_len];
    // SAFETY: every pointer is passed with its own slice's length, `out` has `out_len` values.
    let s = unsafe {
        fun(
            c,
            unknowns.as_ptr(),
            unknowns.len(),
            knowns.as_ptr(),
            knowns.len(),
            seeds.as_ptr(),
            seeds.len(),
            out.as_mut_ptr(),
            out.len(),
        )
    };
    with_reals(s, out)
}

impl Session3 {
    pub fn open(setup: Setup) -> Result<Session3, String> {
        let library = crate::import::open_library(&setup.binary)
            .map_err(|e| format!("cannot load {}: {e}", setup.binary.display()))?;
        // SAFETY: the binary is an FMI 3.0 FMU's, so its symbols follow fmi3Functions.h.
        let f = unsafe { Functions::resolve(&library) }.map_err(|missing| {
            format!("{} lacks {}", setup.binary.display(), missing.join(", "))
        })?;
        // SAFETY: as above.
        let me = unsafe { Me::resolve(&library) };
        let sink: &'static LogSink = Box::leak(Box::new(LogSink::new(setup.echo)));
        let env: &'static Env = Box::leak(Box::new(Env {
            log: LogEnv::new(sink, "fuzz"),
            f,
            instance: Cell::new(std::ptr::null_mut()),
            plan: Cell::new(None),
            results: RefCell::new(Vec::new()),
            outputs: setup.outputs,
            inputs: setup.inputs,
            step: setup.step,
        }));
        Ok(Session3 {
            f,
            me,
            instance: std::ptr::null_mut(),
            reentry: None,
            states: States::new(state_fns!(f), setup.foreign),
            names: Names::new(&setup.token),
            resource_path: cstring(&setup.resource_path),
            env,
            sink,
            _library: library,
        })
    }

    fn env_ptr(&self) -> *mut c_void {
        (self.env as *const Env).cast_mut().cast()
    }
}

/// The intermediate-update callback: makes the planned call on the instance it interrupts and
/// records its status and the flags it was made under.
#[allow(clippy::too_many_arguments)] // fmi3IntermediateUpdateCallback's signature
unsafe extern "C" fn intermediate_update(
    env: *mut c_void,
    time: f64,
    set_requested: Fmi3Boolean,
    get_allowed: Fmi3Boolean,
    _step_finished: Fmi3Boolean,
    can_return_early: Fmi3Boolean,
    early_return_requested: *mut OutBool,
    early_return_time: *mut f64,
) {
    let (set_requested, get_allowed, can_return_early) =
        (set_requested != 0, get_allowed != 0, can_return_early != 0);
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: the environment is the leaked `Env` of the session that instantiated.
        let env = unsafe { &*(env as *const Env) };
        let Some((call, early)) = env.plan.take() else {
            return;
        };
        let c = env.instance.get();
        let f = &env.f;
        let status = match call {
            Reentry::DoStep => {
                let (mut a, mut b, mut e) = (0u8, 0u8, 0u8);
                let mut last = 0.0;
                // SAFETY: re-entering the instance is what is tested; the out-arguments are
                // locals.
                unsafe { (f.do_step)(c, time, env.step, true, &mut a, &mut b, &mut e, &mut last) }
            }
            // SAFETY: the instance handle only (re-entry under test).
            Reentry::Terminate => unsafe { (f.terminate)(c) },
            // SAFETY: as above.
            Reentry::Reset => unsafe { (f.reset)(c) },
            // SAFETY: as above.
            Reentry::EnterEventMode => unsafe { (f.enter_event_mode)(c) },
            Reentry::GetFloat64 => {
                let mut out = vec![0.0; env.outputs.len()];
                let n = out.len();
                // SAFETY: `outputs` and `out` hold `n` elements.
                unsafe { (f.get_float64)(c, env.outputs.as_ptr(), n, out.as_mut_ptr(), n) }
            }
            Reentry::SetFloat64 => {
                let values = vec![0.0; env.inputs.len()];
                let n = values.len();
                // SAFETY: `inputs` and `values` hold `n` elements.
                unsafe { (f.set_float64)(c, env.inputs.as_ptr(), n, values.as_ptr(), n) }
            }
            Reentry::GetFmuState => {
                let mut state: *mut c_void = std::ptr::null_mut();
                // SAFETY: a local receives the new state (which is leaked).
                unsafe { (f.get_fmu_state)(c, &mut state) }
            }
        };
        env.results.borrow_mut().push(ReentryResult {
            call,
            status,
            get_allowed,
            set_requested,
            time,
        });
        if early && can_return_early && !early_return_requested.is_null() {
            // SAFETY: non-NULL out-arguments the FMU passed for this call.
            unsafe {
                *early_return_requested = 1;
                if !early_return_time.is_null() {
                    *early_return_time = time;
                }
            }
        }
    }));
}

impl Session for Session3 {
    fn handle(&self) -> Handle {
        self.instance
    }

    fn states(&self) -> &States {
        &self.states
    }

    fn states_mut(&mut self) -> &mut States {
        &mut self.states
    }

    fn sink(&self) -> &LogSink {
        self.sink
    }

    fn version_call(&mut self, op: &Op) -> Outcome {
        let f = self.f;
        let c = self.instance;
        match op {
            Op::Instantiate {
                model_exchange,
                token,
                visible,
                logging_on,
                event_mode_used,
                early_return_allowed,
                reentry,
            } => {
                let token = self.names.token(token);
                let instance = if *model_exchange {
                    let Some(me) = self.me else {
                        return skipped("the binary has no Model Exchange functions");
                    };
                    // SAFETY: the strings and the environment outlive the instance.
                    unsafe {
                        (me.instantiate)(
                            self.names.name.as_ptr(),
                            token,
                            self.resource_path.as_ptr(),
                            *visible,
                            *logging_on,
                            self.env_ptr(),
                            Some(log_callback()),
                        )
                    }
                } else {
                    let no_vrs: [u32; 0] = [];
                    // SAFETY: as above; no required intermediate variables.
                    unsafe {
                        (f.instantiate_co_simulation)(
                            self.names.name.as_ptr(),
                            token,
                            self.resource_path.as_ptr(),
                            *visible,
                            *logging_on,
                            *event_mode_used,
                            *early_return_allowed,
                            no_vrs.as_ptr(),
                            0,
                            self.env_ptr(),
                            Some(log_callback()),
                            reentry
                                .map(|_| intermediate_update as Fmi3IntermediateUpdateCallbackFn),
                        )
                    }
                };
                self.instance = instance;
                self.reentry = *reentry;
                self.env.instance.set(instance);
                Outcome {
                    instance: Some(!instance.is_null()),
                    ..Outcome::default()
                }
            }
            Op::SetDebugLogging { on, categories } => {
                let texts: Vec<CString> = categories.iter().map(|c| cstring(c)).collect();
                let ptrs: Vec<*const c_char> = texts.iter().map(|t| t.as_ptr()).collect();
                // SAFETY: `ptrs` holds `ptrs.len()` strings alive during the call.
                status(unsafe { (f.set_debug_logging)(c, *on, ptrs.len(), ptrs.as_ptr()) })
            }
            Op::EnterInitializationMode {
                tolerance,
                start,
                stop,
            } => {
                // SAFETY: plain values only.
                status(unsafe {
                    (f.enter_initialization_mode)(
                        c,
                        tolerance.is_some(),
                        tolerance.unwrap_or(0.0),
                        *start,
                        stop.is_some(),
                        stop.unwrap_or(0.0),
                    )
                })
            }
            // SAFETY: the instance handle only.
            Op::ExitInitializationMode => status(unsafe { (f.exit_initialization_mode)(c) }),
            // SAFETY: the instance handle only.
            Op::EnterConfigurationMode => status(unsafe { (f.enter_configuration_mode)(c) }),
            // SAFETY: the instance handle only.
            Op::ExitConfigurationMode => status(unsafe { (f.exit_configuration_mode)(c) }),
            // SAFETY: the instance handle only.
            Op::Terminate => status(unsafe { (f.terminate)(c) }),
            // SAFETY: the instance handle only.
            Op::Reset => status(unsafe { (f.reset)(c) }),
            // SAFETY: the instance handle only.
            Op::EnterEventMode => status(unsafe { (f.enter_event_mode)(c) }),
            // SAFETY: the instance handle only.
            Op::EnterStepMode => status(unsafe { (f.enter_step_mode)(c) }),
            Op::FreeInstance => {
                // SAFETY: the handle came from an instantiate function and is not used again.
                unsafe { (f.free_instance)(c) };
                self.instance = std::ptr::null_mut();
                self.env.instance.set(std::ptr::null_mut());
                Outcome::default()
            }
            Op::Get { ty, vrs } => get(&f, c, *ty, vrs),
            Op::Set {
                ty,
                vrs,
                values,
                texts,
            } => set(&f, c, *ty, vrs, values, texts),
            Op::DoStep { t, h, no_set_prior } => {
                self.env.plan.set(self.reentry);
                let (mut event, mut terminate, mut early) = (0u8, 0u8, 0u8);
                let mut last = f64::NAN;
                // SAFETY: four locals for the four out-arguments.
                let s = unsafe {
                    (f.do_step)(
                        c,
                        *t,
                        *h,
                        *no_set_prior,
                        &mut event,
                        &mut terminate,
                        &mut early,
                        &mut last,
                    )
                };
                self.env.plan.set(None);
                let mut out = status(s);
                if s <= 2 {
                    out.last_successful_time = Some(last);
                }
                out.reentries = self.env.results.take();
                out
            }
            Op::UpdateDiscreteStates => {
                let mut flags = [0u8; 5];
                let mut next = 0.0;
                let [a, b, cc, d, e] = &mut flags;
                // SAFETY: five locals for the Boolean out-arguments and one for the time.
                status(unsafe { (f.update_discrete_states)(c, a, b, cc, d, e, &mut next) })
            }
            Op::DirectionalDerivative {
                unknowns,
                knowns,
                seeds,
            } => derivative(
                f.get_directional_derivative,
                c,
                (unknowns, knowns, seeds),
                unknowns.len(),
            ),
            Op::AdjointDerivative {
                unknowns,
                knowns,
                seeds,
            } => derivative(
                f.get_adjoint_derivative,
                c,
                (unknowns, knowns, seeds),
                knowns.len(),
            ),
            Op::GetOutputDerivatives { vrs, orders } => {
                let mut out = vec![0.0; vrs.len()];
                // SAFETY: three arrays of vrs.len() elements.
                let s = unsafe {
                    (f.get_output_derivatives)(
                        c,
                        vrs.as_ptr(),
                        vrs.len(),
                        orders.as_ptr(),
                        out.as_mut_ptr(),
                        out.len(),
                    )
                };
                with_reals(s, out)
            }
            Op::SetupExperiment { .. }
            | Op::CancelStep
            | Op::Status { .. }
            | Op::SetRealInputDerivatives { .. } => skipped("not in FMI 3.0"),
            _ => {
                let Some(me) = self.me else {
                    return skipped("the binary has no Model Exchange functions");
                };
                me_call(&me, c, op)
            }
        }
    }

    fn read_reals(&mut self, vrs: &[u32]) -> (i32, Vec<f64>) {
        let mut out = vec![0.0; vrs.len()];
        if self.instance.is_null() {
            return (3, out);
        }
        let n = vrs.len();
        // SAFETY: `vrs` and `out` have `n` elements.
        let s =
            unsafe { (self.f.get_float64)(self.instance, vrs.as_ptr(), n, out.as_mut_ptr(), n) };
        (s, out)
    }
}

fn get(f: &Functions, c: Fmi3Instance, ty: Ty, vrs: &[u32]) -> Outcome {
    let n = vrs.len();
    let p = vrs.as_ptr();
    match ty {
        Ty::Float64 => {
            let mut out = vec![0.0; n];
            // SAFETY: `vrs` and `out` hold `n` elements (one value per scalar).
            let s = unsafe { (f.get_float64)(c, p, n, out.as_mut_ptr(), n) };
            with_reals(s, out)
        }
        Ty::Float32 => {
            let mut out = vec![0.0f32; n];
            // SAFETY: as above.
            let s = unsafe { (f.get_float32)(c, p, n, out.as_mut_ptr(), n) };
            with_reals(s, out.iter().map(|v| f64::from(*v)).collect())
        }
        Ty::Int32 => {
            let mut out = vec![0i32; n];
            // SAFETY: as above.
            status(unsafe { (f.get_int32)(c, p, n, out.as_mut_ptr(), n) })
        }
        Ty::Int64 => {
            let mut out = vec![0i64; n];
            // SAFETY: as above.
            status(unsafe { (f.get_int64)(c, p, n, out.as_mut_ptr(), n) })
        }
        Ty::Boolean => {
            let mut out = vec![0u8; n];
            // SAFETY: as above.
            status(unsafe { (f.get_boolean)(c, p, n, out.as_mut_ptr(), n) })
        }
        Ty::String => {
            let mut out: Vec<*const c_char> = vec![std::ptr::null(); n];
            // SAFETY: as above; the strings returned are not read.
            status(unsafe { (f.get_string)(c, p, n, out.as_mut_ptr(), n) })
        }
        Ty::Binary => {
            let mut sizes = vec![0usize; n];
            let mut out: Vec<*const u8> = vec![std::ptr::null(); n];
            // SAFETY: as above; the bytes returned are not read.
            status(unsafe { (f.get_binary)(c, p, n, sizes.as_mut_ptr(), out.as_mut_ptr(), n) })
        }
    }
}

fn set(
    f: &Functions,
    c: Fmi3Instance,
    ty: Ty,
    vrs: &[u32],
    values: &[f64],
    texts: &[String],
) -> Outcome {
    let n = vrs.len();
    let p = vrs.as_ptr();
    match ty {
        // SAFETY: `vrs` and `values` hold `n` elements (one value per scalar).
        Ty::Float64 => status(unsafe { (f.set_float64)(c, p, n, values.as_ptr(), n) }),
        Ty::Float32 => {
            let v: Vec<f32> = values.iter().map(|x| *x as f32).collect();
            // SAFETY: as above.
            status(unsafe { (f.set_float32)(c, p, n, v.as_ptr(), n) })
        }
        Ty::Int32 => {
            let v: Vec<i32> = values.iter().map(|x| *x as i32).collect();
            // SAFETY: as above.
            status(unsafe { (f.set_int32)(c, p, n, v.as_ptr(), n) })
        }
        Ty::Int64 => {
            let v: Vec<i64> = values.iter().map(|x| *x as i64).collect();
            // SAFETY: as above.
            status(unsafe { (f.set_int64)(c, p, n, v.as_ptr(), n) })
        }
        Ty::Boolean => {
            let v: Vec<bool> = values.iter().map(|x| *x != 0.0).collect();
            // SAFETY: as above.
            status(unsafe { (f.set_boolean)(c, p, n, v.as_ptr(), n) })
        }
        Ty::String => {
            let owned: Vec<CString> = texts.iter().map(|t| cstring(t)).collect();
            let ptrs: Vec<*const c_char> = owned.iter().map(|t| t.as_ptr()).collect();
            // SAFETY: `n` strings alive during the call.
            status(unsafe { (f.set_string)(c, p, n, ptrs.as_ptr(), n) })
        }
        Ty::Binary => {
            let sizes: Vec<usize> = texts.iter().map(|t| t.len()).collect();
            let ptrs: Vec<*const u8> = texts.iter().map(|t| t.as_ptr()).collect();
            // SAFETY: `n` byte arrays of the sizes given, alive during the call.
            status(unsafe { (f.set_binary)(c, p, n, sizes.as_ptr(), ptrs.as_ptr(), n) })
        }
    }
}

/// The Model Exchange calls.
fn me_call(me: &Me, c: Fmi3Instance, op: &Op) -> Outcome {
    match op {
        Op::CompletedIntegratorStep { no_set_prior } => {
            let (mut enter, mut terminate) = (0u8, 0u8);
            // SAFETY: two locals for the two out-arguments.
            status(unsafe {
                (me.completed_integrator_step)(c, *no_set_prior, &mut enter, &mut terminate)
            })
        }
        _ => me
            .continuous
            .call(c, op)
            .unwrap_or_else(|| skipped("not an FMI 3.0 call")),
    }
}

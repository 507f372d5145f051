//! FMI 3.0 raw calls: the functions of fmi3Functions.h through their pointers (common and
//! Co-Simulation ones resolved by the importer's table, Model Exchange ones here), and an
//! intermediate-update callback that re-enters the instance with the call the sequence chose.
//!
//! As in [`super::fmi2`], arrays are never NULL and every buffer has the length passed.

use std::cell::{Cell, RefCell};
use std::ffi::{CString, c_char, c_int, c_void};

use libloading::Library;

use super::call::{Op, Outcome, Reentry, ReentryResult, Token, Ty, materialize};
use super::session::{Session, Setup};
use crate::import::fmi3::ffi::{
    Fmi3Boolean, Fmi3Instance, Fmi3IntermediateUpdateCallbackFn, Functions, OutBool,
};
use crate::import::fmi3::{LogEnv, log_callback};
use crate::import::log::LogSink;

type Arr = unsafe extern "C" fn(Fmi3Instance, *mut f64, usize) -> c_int;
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
    enter_continuous_time_mode: unsafe extern "C" fn(Fmi3Instance) -> c_int,
    completed_integrator_step:
        unsafe extern "C" fn(Fmi3Instance, bool, *mut OutBool, *mut OutBool) -> c_int,
    set_time: unsafe extern "C" fn(Fmi3Instance, f64) -> c_int,
    set_continuous_states: unsafe extern "C" fn(Fmi3Instance, *const f64, usize) -> c_int,
    get_derivatives: Arr,
    get_event_indicators: Arr,
    get_continuous_states: Arr,
    get_nominals: Arr,
}

/// # Safety
/// `T` must be the function type the standard's header gives the symbol.
unsafe fn symbol<T: Copy>(library: &Library, name: &str) -> Option<T> {
    let name = format!("{name}\0");
    // SAFETY: the caller guarantees `T` is the symbol's type.
    unsafe { library.get::<T>(name.as_bytes()) }
        .ok()
        .map(|s| *s)
}

impl Me {
    /// # Safety
    /// The library follows fmi3Functions.h.
    unsafe fn resolve(l: &Library) -> Option<Me> {
        // SAFETY: each type below is the one fmi3FunctionTypes.h gives the symbol.
        unsafe {
            Some(Me {
                instantiate: symbol(l, "fmi3InstantiateModelExchange")?,
                enter_continuous_time_mode: symbol(l, "fmi3EnterContinuousTimeMode")?,
                completed_integrator_step: symbol(l, "fmi3CompletedIntegratorStep")?,
                set_time: symbol(l, "fmi3SetTime")?,
                set_continuous_states: symbol(l, "fmi3SetContinuousStates")?,
                get_derivatives: symbol(l, "fmi3GetContinuousStateDerivatives")?,
                get_event_indicators: symbol(l, "fmi3GetEventIndicators")?,
                get_continuous_states: symbol(l, "fmi3GetContinuousStates")?,
                get_nominals: symbol(l, "fmi3GetNominalsOfContinuousStates")?,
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
    states: [*mut c_void; 3],
    buffers: Vec<Vec<u8>>,
    foreign: Vec<u8>,
    name: CString,
    token: CString,
    wrong_token: CString,
    empty: CString,
    resource_path: CString,
    env: &'static Env,
    sink: &'static LogSink,
    _library: Library,
}

fn cstring(text: &str) -> CString {
    CString::new(text.replace('\0', " ")).unwrap_or_default()
}

fn status(raw: c_int) -> Outcome {
    Outcome {
        status: Some(raw),
        ..Outcome::default()
    }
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

fn with_reals(raw: c_int, reals: Vec<f64>) -> Outcome {
    Outcome {
        status: Some(raw),
        reals,
        ..Outcome::default()
    }
}

fn skipped(why: &'static str) -> Outcome {
    Outcome {
        skipped: Some(why),
        ..Outcome::default()
    }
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
        let wrong: String = setup.token.chars().rev().collect();
        Ok(Session3 {
            f,
            me,
            instance: std::ptr::null_mut(),
            reentry: None,
            states: [std::ptr::null_mut(); 3],
            buffers: Vec::new(),
            foreign: setup.foreign,
            name: cstring("fuzz"),
            token: cstring(&setup.token),
            wrong_token: cstring(&wrong),
            empty: cstring(""),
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
    fn exec(&mut self, op: &Op) -> Outcome {
        let f = self.f;
        let c = self.instance;
        if c.is_null() && !matches!(op, Op::Instantiate { .. }) {
            return skipped("no instance");
        }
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
                let token = match token {
                    Token::Right => self.token.as_ptr(),
                    Token::Wrong => self.wrong_token.as_ptr(),
                    Token::Empty => self.empty.as_ptr(),
                    Token::Null => std::ptr::null(),
                };
                let instance = if *model_exchange {
                    let Some(me) = self.me else {
                        return skipped("the binary has no Model Exchange functions");
                    };
                    // SAFETY: the strings and the environment outlive the instance.
                    unsafe {
                        (me.instantiate)(
                            self.name.as_ptr(),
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
                            self.name.as_ptr(),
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
            Op::GetFmuState(slot) => {
                // SAFETY: the slot is the FMU's own state pointer (or NULL) to update.
                status(unsafe { (f.get_fmu_state)(c, &mut self.states[*slot]) })
            }
            Op::SetFmuState(slot) => {
                // SAFETY: a pointer the FMU issued (maybe freed or of another instance, which
                // the FMU must detect) or NULL.
                status(unsafe { (f.set_fmu_state)(c, self.states[*slot]) })
            }
            Op::FreeFmuState(slot) => {
                // SAFETY: as above.
                status(unsafe { (f.free_fmu_state)(c, &mut self.states[*slot]) })
            }
            Op::Serialize(slot) => {
                let state = self.states[*slot];
                let mut size = 0usize;
                // SAFETY: `size` is a local the FMU writes.
                let s = unsafe { (f.serialized_fmu_state_size)(c, state, &mut size) };
                if s > 1 || size > (64 << 20) {
                    return status(s);
                }
                let mut buffer = vec![0u8; size];
                // SAFETY: `buffer` holds `size` bytes.
                let s2 = unsafe { (f.serialize_fmu_state)(c, state, buffer.as_mut_ptr(), size) };
                if s2 <= 1 {
                    self.buffers.push(buffer);
                }
                status(s.max(s2))
            }
            Op::Deserialize { bytes, slot } => {
                let Some(data) = materialize(bytes, &self.buffers, &self.foreign) else {
                    return skipped("no such buffer");
                };
                // SAFETY: `data` holds `data.len()` bytes; the slot receives the new state.
                status(unsafe {
                    (f.deserialize_fmu_state)(c, data.as_ptr(), data.len(), &mut self.states[*slot])
                })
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

    fn mark(&self) -> u64 {
        self.sink.mark()
    }

    fn messages_since(&self, mark: u64) -> Vec<String> {
        self.sink
            .since(mark)
            .iter()
            .map(|m| m.to_string())
            .collect()
    }

    fn buffers(&self) -> &[Vec<u8>] {
        &self.buffers
    }

    fn add_buffer(&mut self, bytes: Vec<u8>) {
        self.buffers.push(bytes);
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
    let arr = |g: Arr, n: usize| {
        let mut out = vec![0.0; n];
        // SAFETY: `out` holds the `n` values passed as its length.
        let s = unsafe { g(c, out.as_mut_ptr(), n) };
        with_reals(s, out)
    };
    match op {
        // SAFETY: the handle only.
        Op::EnterContinuousTimeMode => status(unsafe { (me.enter_continuous_time_mode)(c) }),
        // SAFETY: a plain value.
        Op::SetTime(t) => status(unsafe { (me.set_time)(c, *t) }),
        Op::CompletedIntegratorStep { no_set_prior } => {
            let (mut enter, mut terminate) = (0u8, 0u8);
            // SAFETY: two locals for the two out-arguments.
            status(unsafe {
                (me.completed_integrator_step)(c, *no_set_prior, &mut enter, &mut terminate)
            })
        }
        Op::SetContinuousStates(x) => {
            // SAFETY: `x` holds the `x.len()` values passed.
            status(unsafe { (me.set_continuous_states)(c, x.as_ptr(), x.len()) })
        }
        Op::GetDerivatives(n) => arr(me.get_derivatives, *n),
        Op::GetEventIndicators(n) => arr(me.get_event_indicators, *n),
        Op::GetContinuousStates(n) => arr(me.get_continuous_states, *n),
        Op::GetNominals(n) => arr(me.get_nominals, *n),
        _ => skipped("not an FMI 3.0 call"),
    }
}

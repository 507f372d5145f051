//! FMI 2.0 raw calls: every function of fmi2Functions.h called through its pointer with the
//! arguments the generator chose, wrong states and extreme values included. The binary is
//! loaded and its common and Co-Simulation functions resolved by the importer's code; the
//! Model Exchange functions, which the importer's table leaves out, are resolved here.
//!
//! Pointers passed are never NULL where the standard requires an array (an empty `Vec` gives a
//! dangling, non-NULL pointer), and every buffer the FMU writes has the length passed with it.

use std::ffi::{CString, c_char, c_int};
use std::sync::Arc;

use libloading::Library;

use super::call::{Op, Outcome, Ty};
use super::plumbing::{
    Continuous, Handle, Names, States, continuous_names, cstring, skipped, state_fns, status,
    symbol, with_reals,
};
use super::session::{Session, Setup};
use crate::import::FmiVersion;
use crate::import::fmi2::ffi::{
    Fmi2CallbackFunctions, Fmi2Component, Functions, MODEL_EXCHANGE_FUNCTIONS, boolean,
};
use crate::import::fmi2::logger::{self, LoggerEnv};
use crate::import::log::LogSink;

/// `fmi2EventInfo`, laid out as in fmi2FunctionTypes.h.
#[repr(C)]
#[derive(Debug, Default, Clone, Copy)]
struct EventInfo {
    new_discrete_states_needed: c_int,
    terminate_simulation: c_int,
    nominals_of_continuous_states_changed: c_int,
    values_of_continuous_states_changed: c_int,
    next_event_time_defined: c_int,
    next_event_time: f64,
}

/// The Model Exchange functions (fmi2FunctionTypes.h).
#[derive(Clone, Copy)]
struct Me {
    enter_event_mode: unsafe extern "C" fn(Fmi2Component) -> c_int,
    new_discrete_states: unsafe extern "C" fn(Fmi2Component, *mut EventInfo) -> c_int,
    completed_integrator_step:
        unsafe extern "C" fn(Fmi2Component, c_int, *mut c_int, *mut c_int) -> c_int,
    continuous: Continuous,
}

impl Me {
    /// # Safety
    /// The library follows fmi2Functions.h.
    unsafe fn resolve(l: &Library) -> Option<Me> {
        // The event functions precede the continuous-time ones in the list.
        let names = &MODEL_EXCHANGE_FUNCTIONS;
        let continuous = continuous_names(FmiVersion::Fmi2);
        // SAFETY: each type below is the one fmi2FunctionTypes.h gives the symbol.
        unsafe {
            Some(Me {
                enter_event_mode: symbol(l, names[0])?,
                new_discrete_states: symbol(l, names[1])?,
                completed_integrator_step: symbol(l, continuous[1])?,
                continuous: Continuous::resolve(l, continuous)?,
            })
        }
    }
}

/// One FMI 2.0 binary and its current instance.
pub struct Session2 {
    f: Functions,
    me: Option<Me>,
    component: Fmi2Component,
    states: States,
    names: Names,
    resource_uri: CString,
    // The FMU may keep pointers to the callbacks and the environment: they live as long as
    // the session, which outlives every instance.
    callbacks: Box<Fmi2CallbackFunctions>,
    _env: Box<LoggerEnv>,
    sink: Arc<LogSink>,
    _library: Library,
}

impl Session2 {
    pub fn open(setup: Setup) -> Result<Session2, String> {
        let library = crate::import::open_library(&setup.binary)
            .map_err(|e| format!("cannot load {}: {e}", setup.binary.display()))?;
        // SAFETY: the binary is an FMI 2.0 FMU's, so its symbols follow fmi2Functions.h.
        let f = unsafe { Functions::resolve(&library) }.map_err(|missing| {
            format!("{} lacks {}", setup.binary.display(), missing.join(", "))
        })?;
        // SAFETY: as above.
        let me = unsafe { Me::resolve(&library) };
        let sink = Arc::new(LogSink::new(setup.echo));
        let mut env = Box::new(LoggerEnv::new(Arc::as_ptr(&sink)));
        let callbacks = logger::callbacks(&mut env);
        Ok(Session2 {
            f,
            me,
            component: std::ptr::null_mut(),
            states: States::new(state_fns!(f), setup.foreign),
            names: Names::new(&setup.token),
            resource_uri: cstring(&setup.resource_uri),
            callbacks,
            _env: env,
            sink,
            _library: library,
        })
    }
}

impl Session for Session2 {
    fn handle(&self) -> Handle {
        self.component
    }

    fn states(&self) -> &States {
        &self.states
    }

    fn states_mut(&mut self) -> &mut States {
        &mut self.states
    }

    fn sink(&self) -> &LogSink {
        &self.sink
    }

    fn version_call(&mut self, op: &Op) -> Outcome {
        let f = self.f;
        let c = self.component;
        match op {
            Op::Instantiate {
                model_exchange,
                token,
                visible,
                logging_on,
                ..
            } => {
                let token = self.names.token(token);
                // SAFETY: the strings and callbacks live in the session, which outlives the
                // instance; a NULL token is what is being tested.
                let component = unsafe {
                    (f.instantiate)(
                        self.names.name.as_ptr(),
                        if *model_exchange { 0 } else { 1 },
                        token,
                        self.resource_uri.as_ptr(),
                        &*self.callbacks,
                        boolean(*visible),
                        boolean(*logging_on),
                    )
                };
                self.component = component;
                Outcome {
                    instance: Some(!component.is_null()),
                    ..Outcome::default()
                }
            }
            Op::SetDebugLogging { on, categories } => {
                let texts: Vec<CString> = categories.iter().map(|c| cstring(c)).collect();
                let ptrs: Vec<*const c_char> = texts.iter().map(|t| t.as_ptr()).collect();
                // SAFETY: `ptrs` holds `ptrs.len()` strings alive during the call.
                status(unsafe { (f.set_debug_logging)(c, boolean(*on), ptrs.len(), ptrs.as_ptr()) })
            }
            Op::SetupExperiment {
                tolerance,
                start,
                stop,
            } => {
                // SAFETY: plain values only.
                status(unsafe {
                    (f.setup_experiment)(
                        c,
                        boolean(tolerance.is_some()),
                        tolerance.unwrap_or(0.0),
                        *start,
                        boolean(stop.is_some()),
                        stop.unwrap_or(0.0),
                    )
                })
            }
            Op::EnterInitializationMode { .. } => {
                // SAFETY: the instance handle only.
                status(unsafe { (f.enter_initialization_mode)(c) })
            }
            Op::ExitInitializationMode => {
                // SAFETY: the instance handle only.
                status(unsafe { (f.exit_initialization_mode)(c) })
            }
            // SAFETY: the instance handle only.
            Op::Terminate => status(unsafe { (f.terminate)(c) }),
            // SAFETY: the instance handle only.
            Op::Reset => status(unsafe { (f.reset)(c) }),
            Op::FreeInstance => {
                // SAFETY: the handle came from fmi2Instantiate and is not used afterwards.
                unsafe { (f.free_instance)(c) };
                self.component = std::ptr::null_mut();
                Outcome::default()
            }
            Op::Get { ty, vrs } => {
                let n = vrs.len();
                match ty {
                    Ty::Float64 | Ty::Float32 => {
                        let mut out = vec![0.0; n];
                        // SAFETY: `vrs` and `out` both hold `n` elements.
                        let s = unsafe { (f.get_real)(c, vrs.as_ptr(), n, out.as_mut_ptr()) };
                        with_reals(s, out)
                    }
                    Ty::Int32 | Ty::Int64 => {
                        let mut out = vec![0; n];
                        // SAFETY: as above.
                        status(unsafe { (f.get_integer)(c, vrs.as_ptr(), n, out.as_mut_ptr()) })
                    }
                    Ty::Boolean => {
                        let mut out = vec![0; n];
                        // SAFETY: as above.
                        status(unsafe { (f.get_boolean)(c, vrs.as_ptr(), n, out.as_mut_ptr()) })
                    }
                    Ty::String | Ty::Binary => {
                        let mut out: Vec<*const c_char> = vec![std::ptr::null(); n];
                        // SAFETY: as above; the strings returned are not read.
                        status(unsafe { (f.get_string)(c, vrs.as_ptr(), n, out.as_mut_ptr()) })
                    }
                }
            }
            Op::Set {
                ty,
                vrs,
                values,
                texts,
            } => {
                let n = vrs.len();
                match ty {
                    Ty::Float64 | Ty::Float32 => {
                        // SAFETY: `vrs` and `values` both hold `n` elements.
                        status(unsafe { (f.set_real)(c, vrs.as_ptr(), n, values.as_ptr()) })
                    }
                    Ty::Int32 | Ty::Int64 | Ty::Boolean => {
                        let ints: Vec<c_int> = values.iter().map(|v| *v as c_int).collect();
                        // SAFETY: as above.
                        status(unsafe {
                            if *ty == Ty::Boolean {
                                (f.set_boolean)(c, vrs.as_ptr(), n, ints.as_ptr())
                            } else {
                                (f.set_integer)(c, vrs.as_ptr(), n, ints.as_ptr())
                            }
                        })
                    }
                    Ty::String | Ty::Binary => {
                        let owned: Vec<CString> = texts.iter().map(|t| cstring(t)).collect();
                        let ptrs: Vec<*const c_char> = owned.iter().map(|t| t.as_ptr()).collect();
                        // SAFETY: `n` strings alive during the call.
                        status(unsafe { (f.set_string)(c, vrs.as_ptr(), n, ptrs.as_ptr()) })
                    }
                }
            }
            Op::DoStep { t, h, no_set_prior } => {
                // SAFETY: plain values only.
                status(unsafe { (f.do_step)(c, *t, *h, boolean(*no_set_prior)) })
            }
            // SAFETY: the instance handle only.
            Op::CancelStep => status(unsafe { (f.cancel_step)(c) }),
            Op::Status { function, kind } => {
                let mut real = f64::NAN;
                let mut int: c_int = 0;
                let mut text: *const c_char = std::ptr::null();
                // SAFETY: each out-pointer is to a local of the type the function writes.
                let s = unsafe {
                    match *function {
                        "fmi2GetStatus" => (f.get_status)(c, *kind, &mut int),
                        "fmi2GetRealStatus" => (f.get_real_status)(c, *kind, &mut real),
                        "fmi2GetIntegerStatus" => (f.get_integer_status)(c, *kind, &mut int),
                        "fmi2GetBooleanStatus" => (f.get_boolean_status)(c, *kind, &mut int),
                        _ => (f.get_string_status)(c, *kind, &mut text),
                    }
                };
                let mut out = status(s);
                if *function == "fmi2GetRealStatus" {
                    out.reals = vec![real];
                    if *kind == super::judge::FMI2_LAST_SUCCESSFUL_TIME && s <= 1 {
                        out.last_successful_time = Some(real);
                    }
                }
                out
            }
            Op::DirectionalDerivative {
                unknowns,
                knowns,
                seeds,
            } => {
                let mut out = vec![0.0; unknowns.len()];
                // SAFETY: `seeds` has knowns.len() values, `out` unknowns.len().
                let s = unsafe {
                    (f.get_directional_derivative)(
                        c,
                        unknowns.as_ptr(),
                        unknowns.len(),
                        knowns.as_ptr(),
                        knowns.len(),
                        seeds.as_ptr(),
                        out.as_mut_ptr(),
                    )
                };
                with_reals(s, out)
            }
            Op::SetRealInputDerivatives {
                vrs,
                orders,
                values,
            } => {
                // SAFETY: three arrays of vrs.len() elements.
                status(unsafe {
                    (f.set_real_input_derivatives)(
                        c,
                        vrs.as_ptr(),
                        vrs.len(),
                        orders.as_ptr(),
                        values.as_ptr(),
                    )
                })
            }
            Op::GetOutputDerivatives { vrs, orders } => {
                let mut out = vec![0.0; vrs.len()];
                // SAFETY: three arrays of vrs.len() elements.
                let s = unsafe {
                    (f.get_real_output_derivatives)(
                        c,
                        vrs.as_ptr(),
                        vrs.len(),
                        orders.as_ptr(),
                        out.as_mut_ptr(),
                    )
                };
                with_reals(s, out)
            }
            Op::EnterConfigurationMode
            | Op::ExitConfigurationMode
            | Op::EnterStepMode
            | Op::AdjointDerivative { .. } => skipped("not in FMI 2.0"),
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
        if self.component.is_null() {
            return (3, out);
        }
        // SAFETY: `vrs` and `out` have the same length.
        let s =
            unsafe { (self.f.get_real)(self.component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
}

/// The Model Exchange calls.
fn me_call(me: &Me, c: Fmi2Component, op: &Op) -> Outcome {
    match op {
        // SAFETY: the instance handle only.
        Op::EnterEventMode => status(unsafe { (me.enter_event_mode)(c) }),
        Op::UpdateDiscreteStates => {
            let mut info = EventInfo::default();
            // SAFETY: `info` is laid out as fmi2EventInfo.
            status(unsafe { (me.new_discrete_states)(c, &mut info) })
        }
        Op::CompletedIntegratorStep { no_set_prior } => {
            let (mut enter, mut terminate) = (0, 0);
            // SAFETY: two locals for the two out-arguments.
            status(unsafe {
                (me.completed_integrator_step)(
                    c,
                    boolean(*no_set_prior),
                    &mut enter,
                    &mut terminate,
                )
            })
        }
        _ => me
            .continuous
            .call(c, op)
            .unwrap_or_else(|| skipped("not an FMI 2.0 call")),
    }
}

//! A Model Exchange importer for FMI 2.0 and FMI 3.0: one ME instance behind a safe API that is
//! the same for both versions ([`MeInstance`]).
//!
//! It exists so that one FMU's binaries for several platforms (native, Windows under wine,
//! aarch64 under qemu) can be run through the same host loop (the harness's `me_loop`) and
//! their results compared; the Co-Simulation importer ([`crate::Instance`]) never calls the ME
//! functions. The binary is loaded here, not through [`Fmu::load`], because that table holds
//! only the common and Co-Simulation functions.
//!
//! Every call checks its status: OK and Warning are success (as in the Co-Simulation importer),
//! anything else is an [`ImportError::Call`] naming the function, the instance, the status and
//! the messages the FMU logged during the call.

use std::collections::HashMap;
use std::ffi::{c_char, c_int};
use std::path::PathBuf;
use std::sync::Arc;

use libloading::Library;

use crate::archive::ExtractedDir;
use crate::description::{BaseType, Fmi3Type, FmiVersion, ModelDescription, ScalarVariable, Value};
use crate::error::{ImportError, Result, Status};
use crate::fmi2::ffi::{Fmi2CallbackFunctions, Fmi2EventInfo, boolean as fmi2_boolean};
use crate::fmi2::logger::{self, LoggerEnv};
use crate::fmi2::model_exchange as me2;
use crate::fmi3::model_exchange as me3;
use crate::fmu_file::Fmu;
use crate::handle::{Handle, InstanceHandle, Names, cstring};
use crate::log::{LogMessage, LogSink};
use crate::slave::{DiscreteStates, InstanceOptions};

/// `fmi2Type` value for Model Exchange.
const FMI2_MODEL_EXCHANGE: c_int = 0;

/// The C signatures of the functions a Model Exchange instance of version `fmi` resolves, for
/// the comparison with the standard's headers.
pub fn function_signatures(fmi: FmiVersion) -> Vec<fmi_common::c_type::Signature> {
    match fmi {
        FmiVersion::Fmi2 => me2::Functions::signatures(),
        FmiVersion::Fmi3 => me3::Functions::signatures(),
    }
}

static NAMES2: Names = Names {
    get_fmu_state: "fmi2GetFMUstate",
    set_fmu_state: "fmi2SetFMUstate",
    free_fmu_state: "fmi2FreeFMUstate",
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize",
    serialize_fmu_state: "fmi2SerializeFMUstate",
    deserialize_fmu_state: "fmi2DeSerializeFMUstate",
    can_get_and_set_fmu_state: "canGetAndSetFMUstate",
    can_serialize_fmu_state: "canSerializeFMUstate",
};

static NAMES3: Names = Names {
    get_fmu_state: "fmi3GetFMUState",
    set_fmu_state: "fmi3SetFMUState",
    free_fmu_state: "fmi3FreeFMUState",
    serialized_fmu_state_size: "fmi3SerializedFMUStateSize",
    serialize_fmu_state: "fmi3SerializeFMUState",
    deserialize_fmu_state: "fmi3DeserializeFMUState",
    can_get_and_set_fmu_state: "canGetAndSetFMUState",
    can_serialize_fmu_state: "canSerializeFMUState",
};

/// The version-specific part of an instance: its function table and what the FMU may keep
/// pointers to (boxed, so that moving the instance does not move them).
enum Backend {
    Fmi2 {
        functions: Box<me2::Functions>,
        _callbacks: Box<Fmi2CallbackFunctions>,
        _env: Box<LoggerEnv>,
    },
    Fmi3 {
        functions: Box<me3::Functions>,
        /// The exact type of every value reference, to pick the getter and setter.
        types: HashMap<u32, Fmi3Type>,
        _env: Box<super::fmi3::LogEnv>,
    },
}

/// What fmi2CompletedIntegratorStep / fmi3CompletedIntegratorStep reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct IntegratorStep {
    /// The FMU asks for Event Mode now (a step event).
    pub enter_event_mode: bool,
    pub terminate_simulation: bool,
}

/// One Model Exchange instance of an FMI 2.0 or 3.0 FMU. Dropping it frees it
/// (fmi2FreeInstance / fmi3FreeInstance).
pub struct MeInstance {
    // First, so that the free function runs while the callbacks and the library still exist.
    handle: InstanceHandle,
    backend: Backend,
    n_states: usize,
    n_indicators: usize,
    /// Positions in the description's `variables` of the continuous states, in state order.
    states: Vec<usize>,
    // Keeps the code loaded while the instance exists, then the unpacked files.
    _library: Library,
    _dir: Arc<ExtractedDir>,
}

impl std::fmt::Debug for MeInstance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.handle.debug(f, "MeInstance")
    }
}

/// Positions (in `d.variables`) of the continuous states, in the order of `<Derivatives>`,
/// which is the order of the state vector in both versions.
pub fn state_variables(d: &ModelDescription) -> std::result::Result<Vec<usize>, String> {
    d.derivatives
        .iter()
        .map(|u| {
            let der = d.variables.get(u.variable).ok_or_else(|| {
                format!(
                    "ModelStructure/Derivatives names variable {} of {}",
                    u.variable,
                    d.variables.len()
                )
            })?;
            der.derivative.ok_or_else(|| {
                format!(
                    "derivative '{}' has no 'derivative' attribute naming its state",
                    der.name
                )
            })
        })
        .collect()
}

/// The binary of the ME interface for this platform: the Co-Simulation path with the ME
/// `modelIdentifier` (they may differ).
fn me_binary_path(fmu: &Fmu) -> Result<PathBuf> {
    let description_error = |message: String| ImportError::Description {
        path: fmu.source().to_path_buf(),
        message,
    };
    let Some(id) = fmu.description().model_exchange_identifier.as_deref() else {
        return Err(description_error(
            "the FMU does not provide Model Exchange (no <ModelExchange> element)".into(),
        ));
    };
    let cs = fmu.binary_path();
    let ext = cs
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(cs.with_file_name(format!("{id}.{ext}")))
}

/// The version string a `GetVersion` function returned (empty for NULL).
///
/// # Safety
/// `f` returns NULL or a NUL-terminated string that stays valid (the standard: static).
unsafe fn version_of(f: unsafe extern "C" fn() -> *const c_char) -> String {
    // SAFETY: no arguments; the result is static per the caller's contract.
    let p = unsafe { f() };
    if p.is_null() {
        return String::new();
    }
    // SAFETY: non-NULL and NUL-terminated per the caller's contract.
    unsafe { std::ffi::CStr::from_ptr(p) }
        .to_string_lossy()
        .into_owned()
}

fn flag(b: u8) -> bool {
    b != 0
}

impl MeInstance {
    /// Loads the FMU's Model Exchange binary for this platform and instantiates it with default
    /// options (not visible, no debug logging, messages kept but not printed).
    pub fn new(fmu: &Fmu, name: &str) -> Result<MeInstance> {
        MeInstance::with_options(fmu, name, InstanceOptions::default())
    }

    /// As [`MeInstance::new`] with `visible`, `loggingOn` and echoing of the log chosen.
    pub fn with_options(fmu: &Fmu, name: &str, options: InstanceOptions) -> Result<MeInstance> {
        let path = me_binary_path(fmu)?;
        let source = fmu.source().to_path_buf();
        let binary_error = |message: String| ImportError::Binary {
            path: source.clone(),
            message,
        };
        if !path.is_file() {
            return Err(binary_error(format!(
                "the Model Exchange binary {} is not in the archive",
                path.display()
            )));
        }
        let library = super::open_library(&path)
            .map_err(|e| binary_error(format!("cannot load {}: {e}", path.display())))?;
        let description = fmu.description.clone();
        let states = state_variables(&description).map_err(|message| ImportError::Description {
            path: source.clone(),
            message,
        })?;
        let n_states = states.len();
        let n_indicators = usize::try_from(description.number_of_event_indicators)
            .map_err(|_| binary_error("numberOfEventIndicators does not fit usize".into()))?;
        let missing = |standard: &'static str| {
            let path = path.clone();
            move |names: Vec<String>| ImportError::MissingFunctions {
                path,
                standard,
                names,
            }
        };
        let sink = Arc::new(LogSink::new(options.echo_log));
        let (handle, backend) = match description.fmi {
            FmiVersion::Fmi2 => {
                // SAFETY: the description says FMI 2.0, so the library follows
                // fmi2FunctionTypes.h and the symbols are typed as there.
                let functions = Box::new(
                    unsafe { me2::Functions::resolve(&library) }.map_err(missing("FMI 2.0"))?,
                );
                // SAFETY: fmi2GetVersion takes no arguments and returns a static string.
                let version = unsafe { version_of(functions.get_version) };
                if !version.starts_with("2.") {
                    return Err(binary_error(format!(
                        "fmi2GetVersion returned \"{version}\", expected \"2.0\""
                    )));
                }
                let c_name = cstring(name, "instance name", name)?;
                let c_guid = cstring(&description.guid, "guid", name)?;
                let c_resources = cstring(&fmu.resource_uri(), "resource location", name)?;
                let mut env = Box::new(LoggerEnv::new(Arc::as_ptr(&sink)));
                let callbacks = Box::new(Fmi2CallbackFunctions {
                    logger: Some(logger::host_logger()),
                    allocate_memory: Some(logger::fmi_import_fmi2_allocate),
                    free_memory: Some(logger::fmi_import_fmi2_free),
                    step_finished: None,
                    component_environment: (&mut *env as *mut LoggerEnv).cast(),
                });
                // SAFETY: all strings are NUL-terminated and live across the call; the
                // callbacks and the logger environment are boxed and kept by the instance
                // for its whole life.
                let handle = unsafe {
                    (functions.instantiate)(
                        c_name.as_ptr(),
                        FMI2_MODEL_EXCHANGE,
                        c_guid.as_ptr(),
                        c_resources.as_ptr(),
                        &*callbacks,
                        fmi2_boolean(options.visible),
                        fmi2_boolean(options.logging_on),
                    )
                };
                let handle = InstanceHandle::new(
                    handle,
                    "fmi2Instantiate",
                    name,
                    description.clone(),
                    sink,
                    functions.shared(),
                    &NAMES2,
                )?;
                let backend = Backend::Fmi2 {
                    functions,
                    _callbacks: callbacks,
                    _env: env,
                };
                (handle, backend)
            }
            FmiVersion::Fmi3 => {
                // SAFETY: the description says FMI 3.0, so the library follows
                // fmi3FunctionTypes.h and the symbols are typed as there.
                let functions = Box::new(
                    unsafe { me3::Functions::resolve(&library) }.map_err(missing("FMI 3.0"))?,
                );
                // SAFETY: fmi3GetVersion takes no arguments and returns a static string.
                let version = unsafe { version_of(functions.get_version) };
                if !version.starts_with("3.") {
                    return Err(binary_error(format!(
                        "fmi3GetVersion returned \"{version}\", expected \"3.0\""
                    )));
                }
                let c_name = cstring(name, "instance name", name)?;
                let c_token = cstring(&description.guid, "instantiation token", name)?;
                let c_resources = cstring(&fmu.resource_path(), "resource path", name)?;
                let mut env = Box::new(super::fmi3::LogEnv::new(Arc::as_ptr(&sink), name));
                // SAFETY: all strings are NUL-terminated and live across the call; the
                // environment is boxed and kept by the instance for its whole life.
                let handle = unsafe {
                    (functions.instantiate_model_exchange)(
                        c_name.as_ptr(),
                        c_token.as_ptr(),
                        c_resources.as_ptr(),
                        options.visible,
                        options.logging_on,
                        (&mut *env as *mut super::fmi3::LogEnv).cast(),
                        Some(super::fmi3::log_callback()),
                    )
                };
                let handle = InstanceHandle::new(
                    handle,
                    "fmi3InstantiateModelExchange",
                    name,
                    description.clone(),
                    sink,
                    functions.shared(),
                    &NAMES3,
                )?;
                let types = description
                    .variables
                    .iter()
                    .filter_map(|v| v.fmi3_type.map(|t| (v.value_reference, t)))
                    .collect();
                let backend = Backend::Fmi3 {
                    functions,
                    types,
                    _env: env,
                };
                (handle, backend)
            }
        };
        let mut instance = MeInstance {
            handle,
            backend,
            n_states,
            n_indicators,
            states,
            _library: library,
            _dir: fmu.dir.clone(),
        };
        instance.check_sizes()?;
        Ok(instance)
    }

    /// FMI 3.0 says how many states and indicators the instance has; they must match the
    /// description, or the arrays this host passes would have the wrong length.
    fn check_sizes(&mut self) -> Result<()> {
        let Backend::Fmi3 { functions, .. } = &self.backend else {
            return Ok(());
        };
        let f = **functions;
        let mut nx = 0usize;
        // SAFETY: `nx` is a valid out pointer for the call.
        self.handle
            .call("fmi3GetNumberOfContinuousStates", |c| unsafe {
                (f.get_number_of_continuous_states)(c, &mut nx)
            })?;
        let mut nz = 0usize;
        // SAFETY: `nz` is a valid out pointer for the call.
        self.handle
            .call("fmi3GetNumberOfEventIndicators", |c| unsafe {
                (f.get_number_of_event_indicators)(c, &mut nz)
            })?;
        if nx != self.n_states || nz != self.n_indicators {
            return Err(self.handle.usage(format!(
                "the FMU reports {nx} continuous states and {nz} event indicators, the model \
                 description {} and {}",
                self.n_states, self.n_indicators
            )));
        }
        Ok(())
    }

    pub fn name(&self) -> &str {
        self.handle.name()
    }

    pub fn description(&self) -> &ModelDescription {
        self.handle.description()
    }

    pub fn fmi_version(&self) -> FmiVersion {
        match self.backend {
            Backend::Fmi2 { .. } => FmiVersion::Fmi2,
            Backend::Fmi3 { .. } => FmiVersion::Fmi3,
        }
    }

    /// Length of the state vector (and of the derivative vector).
    pub fn number_of_states(&self) -> usize {
        self.n_states
    }

    pub fn number_of_event_indicators(&self) -> usize {
        self.n_indicators
    }

    /// Positions in the description's `variables` of the continuous states, in state order.
    pub fn state_variables(&self) -> &[usize] {
        &self.states
    }

    /// All messages the FMU logged that are still kept (the most recent 200).
    pub fn log(&self) -> Vec<LogMessage> {
        self.handle.log()
    }

    /// The most recent `n` messages, for errors raised by the host rather than by a call.
    pub fn last_messages(&self, n: usize) -> Vec<LogMessage> {
        self.handle.last_messages(n)
    }

    /// A usage error of this instance (a request the host cannot make of this FMU).
    pub fn usage(&self, message: impl Into<String>) -> ImportError {
        self.handle.usage(message)
    }

    /// Runs one FMI 2.0 call; an FMI 3.0 instance never gets here (callers match first).
    fn call2(
        &mut self,
        function: &'static str,
        f: impl FnOnce(&me2::Functions, Handle) -> c_int,
    ) -> Result<Status> {
        match &self.backend {
            Backend::Fmi2 { functions, .. } => {
                let functions: &me2::Functions = functions;
                self.handle.call(function, |c| f(functions, c))
            }
            Backend::Fmi3 { .. } => Err(self.wrong_version(function)),
        }
    }

    /// Runs one FMI 3.0 call.
    fn call3(
        &mut self,
        function: &'static str,
        f: impl FnOnce(&me3::Functions, Handle) -> c_int,
    ) -> Result<Status> {
        match &self.backend {
            Backend::Fmi3 { functions, .. } => {
                let functions: &me3::Functions = functions;
                self.handle.call(function, |c| f(functions, c))
            }
            Backend::Fmi2 { .. } => Err(self.wrong_version(function)),
        }
    }

    fn wrong_version(&self, function: &str) -> ImportError {
        self.handle.usage(format!(
            "{function} called on an instance of the other FMI version"
        ))
    }

    fn is_fmi2(&self) -> bool {
        matches!(self.backend, Backend::Fmi2 { .. })
    }

    /// The exact FMI 3.0 type of `vr` (`None` for FMI 2.0 or an unknown reference).
    fn fmi3_type(&self, vr: u32) -> Option<Fmi3Type> {
        match &self.backend {
            Backend::Fmi3 { types, .. } => types.get(&vr).copied(),
            Backend::Fmi2 { .. } => None,
        }
    }

    fn check_len(&self, function: &str, what: &str, got: usize, want: usize) -> Result<()> {
        if got == want {
            Ok(())
        } else {
            Err(self.handle.usage(format!(
                "{function}: {got} {what} passed, the model has {want}"
            )))
        }
    }

    // ----- life cycle -----

    /// fmi2SetupExperiment + fmi2EnterInitializationMode, or fmi3EnterInitializationMode with
    /// the same experiment (FMI 3.0 has no separate setup call).
    pub fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<()> {
        let (tol_defined, tol) = (tolerance.is_some(), tolerance.unwrap_or(0.0));
        let (stop_defined, stop) = (stop_time.is_some(), stop_time.unwrap_or(0.0));
        if self.is_fmi2() {
            self.call2("fmi2SetupExperiment", |f, c| {
                // SAFETY: scalar arguments on a live instance.
                unsafe {
                    (f.setup_experiment)(
                        c,
                        fmi2_boolean(tol_defined),
                        tol,
                        start_time,
                        fmi2_boolean(stop_defined),
                        stop,
                    )
                }
            })?;
            self.call2("fmi2EnterInitializationMode", |f, c| {
                // SAFETY: a live instance, no other arguments.
                unsafe { (f.enter_initialization_mode)(c) }
            })?;
        } else {
            self.call3("fmi3EnterInitializationMode", |f, c| {
                // SAFETY: scalar arguments on a live instance.
                unsafe {
                    (f.enter_initialization_mode)(
                        c,
                        tol_defined,
                        tol,
                        start_time,
                        stop_defined,
                        stop,
                    )
                }
            })?;
        }
        Ok(())
    }

    /// Leaves Initialization Mode; the instance is then in Event Mode (both versions).
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        if self.is_fmi2() {
            self.call2("fmi2ExitInitializationMode", |f, c| {
                // SAFETY: a live instance, no other arguments.
                unsafe { (f.exit_initialization_mode)(c) }
            })?;
        } else {
            self.call3("fmi3ExitInitializationMode", |f, c| {
                // SAFETY: a live instance, no other arguments.
                unsafe { (f.exit_initialization_mode)(c) }
            })?;
        }
        Ok(())
    }

    pub fn enter_event_mode(&mut self) -> Result<()> {
        if self.is_fmi2() {
            self.call2("fmi2EnterEventMode", |f, c| {
                // SAFETY: a live instance, no other arguments.
                unsafe { (f.enter_event_mode)(c) }
            })?;
        } else {
            self.call3("fmi3EnterEventMode", |f, c| {
                // SAFETY: a live instance, no other arguments.
                unsafe { (f.enter_event_mode)(c) }
            })?;
        }
        Ok(())
    }

    /// One fmi2NewDiscreteStates / fmi3UpdateDiscreteStates call (FMI 2.0's
    /// `newDiscreteStatesNeeded` is `discrete_states_need_update`).
    pub fn update_discrete_states(&mut self) -> Result<DiscreteStates> {
        if self.is_fmi2() {
            let mut info = Fmi2EventInfo::default();
            self.call2("fmi2NewDiscreteStates", |f, c| {
                // SAFETY: `info` is a valid fmi2EventInfo for the FMU to fill.
                unsafe { (f.new_discrete_states)(c, &mut info) }
            })?;
            Ok(DiscreteStates {
                discrete_states_need_update: info.new_discrete_states_needed != 0,
                terminate_simulation: info.terminate_simulation != 0,
                nominals_of_continuous_states_changed: info.nominals_of_continuous_states_changed
                    != 0,
                values_of_continuous_states_changed: info.values_of_continuous_states_changed != 0,
                next_event_time: (info.next_event_time_defined != 0)
                    .then_some(info.next_event_time),
            })
        } else {
            let (mut again, mut terminate, mut nominals, mut values, mut defined) =
                (0u8, 0u8, 0u8, 0u8, 0u8);
            let mut next = 0.0;
            self.call3("fmi3UpdateDiscreteStates", |f, c| {
                // SAFETY: six out pointers valid for the call.
                unsafe {
                    (f.update_discrete_states)(
                        c,
                        &mut again,
                        &mut terminate,
                        &mut nominals,
                        &mut values,
                        &mut defined,
                        &mut next,
                    )
                }
            })?;
            Ok(DiscreteStates {
                discrete_states_need_update: flag(again),
                terminate_simulation: flag(terminate),
                nominals_of_continuous_states_changed: flag(nominals),
                values_of_continuous_states_changed: flag(values),
                next_event_time: flag(defined).then_some(next),
            })
        }
    }

    pub fn enter_continuous_time_mode(&mut self) -> Result<()> {
        if self.is_fmi2() {
            self.call2("fmi2EnterContinuousTimeMode", |f, c| {
                // SAFETY: a live instance, no other arguments.
                unsafe { (f.enter_continuous_time_mode)(c) }
            })?;
        } else {
            self.call3("fmi3EnterContinuousTimeMode", |f, c| {
                // SAFETY: a live instance, no other arguments.
                unsafe { (f.enter_continuous_time_mode)(c) }
            })?;
        }
        Ok(())
    }

    /// Tells the FMU an integrator step was accepted; it may ask for Event Mode or the end.
    pub fn completed_integrator_step(
        &mut self,
        no_set_fmu_state_prior: bool,
    ) -> Result<IntegratorStep> {
        if self.is_fmi2() {
            let (mut event, mut terminate): (c_int, c_int) = (0, 0);
            self.call2("fmi2CompletedIntegratorStep", |f, c| {
                // SAFETY: two out pointers valid for the call.
                unsafe {
                    (f.completed_integrator_step)(
                        c,
                        fmi2_boolean(no_set_fmu_state_prior),
                        &mut event,
                        &mut terminate,
                    )
                }
            })?;
            Ok(IntegratorStep {
                enter_event_mode: event != 0,
                terminate_simulation: terminate != 0,
            })
        } else {
            let (mut event, mut terminate) = (0u8, 0u8);
            self.call3("fmi3CompletedIntegratorStep", |f, c| {
                // SAFETY: two out pointers valid for the call.
                unsafe {
                    (f.completed_integrator_step)(
                        c,
                        no_set_fmu_state_prior,
                        &mut event,
                        &mut terminate,
                    )
                }
            })?;
            Ok(IntegratorStep {
                enter_event_mode: flag(event),
                terminate_simulation: flag(terminate),
            })
        }
    }

    pub fn terminate(&mut self) -> Result<()> {
        if self.is_fmi2() {
            self.call2("fmi2Terminate", |f, c| {
                // SAFETY: a live instance, no other arguments.
                unsafe { (f.terminate)(c) }
            })?;
        } else {
            self.call3("fmi3Terminate", |f, c| {
                // SAFETY: a live instance, no other arguments.
                unsafe { (f.terminate)(c) }
            })?;
        }
        Ok(())
    }

    // ----- continuous part -----

    pub fn set_time(&mut self, t: f64) -> Result<()> {
        if self.is_fmi2() {
            // SAFETY: a scalar argument on a live instance.
            self.call2("fmi2SetTime", |f, c| unsafe { (f.set_time)(c, t) })?;
        } else {
            // SAFETY: a scalar argument on a live instance.
            self.call3("fmi3SetTime", |f, c| unsafe { (f.set_time)(c, t) })?;
        }
        Ok(())
    }

    /// `x` must have [`MeInstance::number_of_states`] elements.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<()> {
        if self.is_fmi2() {
            self.check_len("fmi2SetContinuousStates", "states", x.len(), self.n_states)?;
            self.call2("fmi2SetContinuousStates", |f, c| {
                // SAFETY: `x` is readable for `x.len()` values.
                unsafe { (f.set_continuous_states)(c, x.as_ptr(), x.len()) }
            })?;
        } else {
            self.check_len("fmi3SetContinuousStates", "states", x.len(), self.n_states)?;
            self.call3("fmi3SetContinuousStates", |f, c| {
                // SAFETY: `x` is readable for `x.len()` values.
                unsafe { (f.set_continuous_states)(c, x.as_ptr(), x.len()) }
            })?;
        }
        Ok(())
    }

    /// `out` must have [`MeInstance::number_of_states`] elements.
    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> Result<()> {
        if self.is_fmi2() {
            self.check_len(
                "fmi2GetContinuousStates",
                "states",
                out.len(),
                self.n_states,
            )?;
            self.call2("fmi2GetContinuousStates", |f, c| {
                // SAFETY: `out` is writable for `out.len()` values.
                unsafe { (f.get_continuous_states)(c, out.as_mut_ptr(), out.len()) }
            })?;
        } else {
            self.check_len(
                "fmi3GetContinuousStates",
                "states",
                out.len(),
                self.n_states,
            )?;
            self.call3("fmi3GetContinuousStates", |f, c| {
                // SAFETY: `out` is writable for `out.len()` values.
                unsafe { (f.get_continuous_states)(c, out.as_mut_ptr(), out.len()) }
            })?;
        }
        Ok(())
    }

    /// The state derivatives at the current time and states; `out` has one per state.
    pub fn get_derivatives(&mut self, out: &mut [f64]) -> Result<()> {
        if self.is_fmi2() {
            self.check_len(
                "fmi2GetDerivatives",
                "derivatives",
                out.len(),
                self.n_states,
            )?;
            self.call2("fmi2GetDerivatives", |f, c| {
                // SAFETY: `out` is writable for `out.len()` values.
                unsafe { (f.get_derivatives)(c, out.as_mut_ptr(), out.len()) }
            })?;
        } else {
            let function = "fmi3GetContinuousStateDerivatives";
            self.check_len(function, "derivatives", out.len(), self.n_states)?;
            self.call3(function, |f, c| {
                // SAFETY: `out` is writable for `out.len()` values.
                unsafe { (f.get_continuous_state_derivatives)(c, out.as_mut_ptr(), out.len()) }
            })?;
        }
        Ok(())
    }

    /// `out` must have [`MeInstance::number_of_event_indicators`] elements.
    pub fn get_event_indicators(&mut self, out: &mut [f64]) -> Result<()> {
        let n = self.n_indicators;
        if self.is_fmi2() {
            self.check_len("fmi2GetEventIndicators", "event indicators", out.len(), n)?;
            self.call2("fmi2GetEventIndicators", |f, c| {
                // SAFETY: `out` is writable for `out.len()` values.
                unsafe { (f.get_event_indicators)(c, out.as_mut_ptr(), out.len()) }
            })?;
        } else {
            self.check_len("fmi3GetEventIndicators", "event indicators", out.len(), n)?;
            self.call3("fmi3GetEventIndicators", |f, c| {
                // SAFETY: `out` is writable for `out.len()` values.
                unsafe { (f.get_event_indicators)(c, out.as_mut_ptr(), out.len()) }
            })?;
        }
        Ok(())
    }

    // ----- values by value reference -----

    /// The FMI 3.0 type all of `vrs` share, for one get or set call of the `family` given.
    fn fmi3_group(&self, vrs: &[u32], family: &str) -> Result<Option<Fmi3Type>> {
        let mut group = None;
        for &vr in vrs {
            let t = self.fmi3_type(vr).ok_or_else(|| {
                self.usage(format!(
                    "value reference {vr} is not a variable of the model"
                ))
            })?;
            match group {
                None => group = Some(t),
                Some(g) if g == t => {}
                Some(g) => {
                    return Err(self.usage(format!(
                        "{family} values of types {g} and {t} in one call; pass one type at a time"
                    )));
                }
            }
        }
        Ok(group)
    }

    fn unsupported_type(&self, vrs: &[u32], t: Fmi3Type, family: &str) -> ImportError {
        self.usage(format!(
            "value reference(s) {vrs:?} are {t}, which this host does not read or write as \
             {family}"
        ))
    }

    /// Real values (FMI 3.0: Float64 or Float32, one type per call) into `out`.
    pub fn get_real_into(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        if self.is_fmi2() {
            self.handle
                .check_lengths("fmi2GetReal", vrs.len(), out.len())?;
            self.call2("fmi2GetReal", |f, c| {
                // SAFETY: both slices have `vrs.len()` elements; `out` is writable.
                unsafe { (f.get_real)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
            })?;
            return Ok(());
        }
        self.handle
            .check_lengths("fmi3GetFloat64", vrs.len(), out.len())?;
        match self.fmi3_group(vrs, "Real")? {
            None => Ok(()),
            Some(Fmi3Type::Float64) => {
                self.call3("fmi3GetFloat64", |f, c| {
                    // SAFETY: both slices have `vrs.len()` elements (scalars); `out` is writable.
                    unsafe {
                        (f.get_float64)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
                    }
                })?;
                Ok(())
            }
            Some(Fmi3Type::Float32) => {
                let mut v = vec![0f32; vrs.len()];
                self.call3("fmi3GetFloat32", |f, c| {
                    // SAFETY: both buffers have `vrs.len()` elements; `v` is writable.
                    unsafe { (f.get_float32)(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) }
                })?;
                for (o, x) in out.iter_mut().zip(v) {
                    *o = f64::from(x);
                }
                Ok(())
            }
            Some(t) => Err(self.unsupported_type(vrs, t, "Real")),
        }
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        if self.is_fmi2() {
            self.handle
                .check_lengths("fmi2SetReal", vrs.len(), values.len())?;
            self.call2("fmi2SetReal", |f, c| {
                // SAFETY: both slices have `vrs.len()` elements.
                unsafe { (f.set_real)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
            })?;
            return Ok(());
        }
        self.handle
            .check_lengths("fmi3SetFloat64", vrs.len(), values.len())?;
        match self.fmi3_group(vrs, "Real")? {
            None => Ok(()),
            Some(Fmi3Type::Float64) => {
                self.call3("fmi3SetFloat64", |f, c| {
                    // SAFETY: both slices have `vrs.len()` elements.
                    unsafe {
                        (f.set_float64)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len())
                    }
                })?;
                Ok(())
            }
            Some(Fmi3Type::Float32) => {
                let v: Vec<f32> = values.iter().map(|&x| x as f32).collect();
                self.call3("fmi3SetFloat32", |f, c| {
                    // SAFETY: both slices have `vrs.len()` elements.
                    unsafe { (f.set_float32)(c, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) }
                })?;
                Ok(())
            }
            Some(t) => Err(self.unsupported_type(vrs, t, "Real")),
        }
    }

    /// Integer and Enumeration values (FMI 3.0: Int32, or Int64 and Enumeration, one type per
    /// call; a value outside the `i32` range is an error).
    pub fn get_integer(&mut self, vrs: &[u32]) -> Result<Vec<i32>> {
        let mut out = vec![0i32; vrs.len()];
        if self.is_fmi2() {
            self.call2("fmi2GetInteger", |f, c| {
                // SAFETY: both buffers have `vrs.len()` elements; `out` is writable.
                unsafe { (f.get_integer)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
            })?;
            return Ok(out);
        }
        match self.fmi3_group(vrs, "Integer")? {
            None => {}
            Some(Fmi3Type::Int32) => {
                self.call3("fmi3GetInt32", |f, c| {
                    // SAFETY: both buffers have `vrs.len()` elements; `out` is writable.
                    unsafe {
                        (f.get_int32)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
                    }
                })?;
            }
            Some(Fmi3Type::Int64 | Fmi3Type::Enumeration) => {
                let mut wide = vec![0i64; vrs.len()];
                self.call3("fmi3GetInt64", |f, c| {
                    // SAFETY: both buffers have `vrs.len()` elements; `wide` is writable.
                    unsafe {
                        (f.get_int64)(c, vrs.as_ptr(), vrs.len(), wide.as_mut_ptr(), wide.len())
                    }
                })?;
                for ((o, v), vr) in out.iter_mut().zip(wide).zip(vrs) {
                    *o = i32::try_from(v).map_err(|_| {
                        self.usage(format!(
                            "value reference {vr} holds {v}, outside the 32-bit range"
                        ))
                    })?;
                }
            }
            Some(t) => return Err(self.unsupported_type(vrs, t, "Integer")),
        }
        Ok(out)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        if self.is_fmi2() {
            self.handle
                .check_lengths("fmi2SetInteger", vrs.len(), values.len())?;
            self.call2("fmi2SetInteger", |f, c| {
                // SAFETY: both slices have `vrs.len()` elements.
                unsafe { (f.set_integer)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
            })?;
            return Ok(());
        }
        self.handle
            .check_lengths("fmi3SetInt32", vrs.len(), values.len())?;
        match self.fmi3_group(vrs, "Integer")? {
            None => {}
            Some(Fmi3Type::Int32) => {
                self.call3("fmi3SetInt32", |f, c| {
                    // SAFETY: both slices have `vrs.len()` elements.
                    unsafe {
                        (f.set_int32)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len())
                    }
                })?;
            }
            Some(Fmi3Type::Int64 | Fmi3Type::Enumeration) => {
                let wide: Vec<i64> = values.iter().map(|&v| i64::from(v)).collect();
                self.call3("fmi3SetInt64", |f, c| {
                    // SAFETY: both slices have `vrs.len()` elements.
                    unsafe { (f.set_int64)(c, vrs.as_ptr(), vrs.len(), wide.as_ptr(), wide.len()) }
                })?;
            }
            Some(t) => return Err(self.unsupported_type(vrs, t, "Integer")),
        }
        Ok(())
    }

    pub fn get_boolean(&mut self, vrs: &[u32]) -> Result<Vec<bool>> {
        if self.is_fmi2() {
            let mut out: Vec<c_int> = vec![0; vrs.len()];
            self.call2("fmi2GetBoolean", |f, c| {
                // SAFETY: both buffers have `vrs.len()` elements; `out` is writable.
                unsafe { (f.get_boolean)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
            })?;
            return Ok(out.into_iter().map(|b| b != 0).collect());
        }
        let mut out: Vec<u8> = vec![0; vrs.len()];
        self.call3("fmi3GetBoolean", |f, c| {
            // SAFETY: both buffers have `vrs.len()` elements; `out` is writable bytes, the
            // size and alignment of C bool.
            unsafe { (f.get_boolean)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) }
        })?;
        Ok(out.into_iter().map(flag).collect())
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<()> {
        if self.is_fmi2() {
            self.handle
                .check_lengths("fmi2SetBoolean", vrs.len(), values.len())?;
            let raw: Vec<c_int> = values.iter().map(|&b| fmi2_boolean(b)).collect();
            self.call2("fmi2SetBoolean", |f, c| {
                // SAFETY: both slices have `vrs.len()` elements.
                unsafe { (f.set_boolean)(c, vrs.as_ptr(), vrs.len(), raw.as_ptr()) }
            })?;
            return Ok(());
        }
        self.handle
            .check_lengths("fmi3SetBoolean", vrs.len(), values.len())?;
        self.call3("fmi3SetBoolean", |f, c| {
            // SAFETY: both slices have `vrs.len()` elements; Rust bool is C bool.
            unsafe { (f.set_boolean)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) }
        })?;
        Ok(())
    }

    /// Writes one variable; the value must match its type (an Integer may set a Real). Strings
    /// are not supported by this host.
    pub fn set_value(&mut self, var: &ScalarVariable, value: &Value) -> Result<()> {
        let vr = [var.value_reference];
        match (var.ty.base(), value) {
            (BaseType::Real, Value::Real(x)) => self.set_real(&vr, &[*x]),
            (BaseType::Real, Value::Integer(i)) => self.set_real(&vr, &[f64::from(*i)]),
            (BaseType::Integer, Value::Integer(i)) => self.set_integer(&vr, &[*i]),
            (BaseType::Boolean, Value::Boolean(b)) => self.set_boolean(&vr, &[*b]),
            _ => Err(self.usage(format!(
                "variable '{}' is {}; this host cannot set it to {value:?}",
                var.name, var.ty
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tables_list_every_model_exchange_function() {
        // Every ME function of the FMI 2.0 header except the nominals is resolved.
        for name in &crate::fmi2::MODEL_EXCHANGE_FUNCTIONS {
            if *name != "fmi2GetNominalsOfContinuousStates" {
                assert!(me2::REQUIRED_FUNCTIONS.contains(name), "{name}");
            }
        }
        for name in &crate::fmi3::OTHER_INTERFACE_FUNCTIONS {
            let wanted = !matches!(
                *name,
                "fmi3InstantiateScheduledExecution"
                    | "fmi3ActivateModelPartition"
                    | "fmi3GetNominalsOfContinuousStates"
            );
            assert_eq!(me3::REQUIRED_FUNCTIONS.contains(name), wanted, "{name}");
        }
        let mut all: Vec<&str> = me2::REQUIRED_FUNCTIONS
            .iter()
            .chain(me3::REQUIRED_FUNCTIONS)
            .copied()
            .collect();
        let n = all.len();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), n, "a function is listed twice");
    }

    #[test]
    fn event_info_has_the_c_layout() {
        // Five fmi2Boolean (int) then a double, aligned to 8.
        assert_eq!(std::mem::size_of::<Fmi2EventInfo>(), 5 * 4 + 4 + 8);
        assert_eq!(std::mem::offset_of!(Fmi2EventInfo, next_event_time), 24);
    }

    #[test]
    fn a_library_without_the_functions_is_reported_by_name() {
        // The test process itself exports no FMI function.
        let library: Library = libloading::os::unix::Library::this().into();
        // SAFETY: only looked up; nothing is found, so nothing is called.
        let missing = unsafe { me2::Functions::resolve(&library) }.err().unwrap();
        assert_eq!(missing.len(), me2::REQUIRED_FUNCTIONS.len());
        assert_eq!(missing[0], "fmi2GetVersion");
    }
}

//! A safe API over one Co-Simulation instance of an FMI 2.0 or FMI 3.0 FMU.
//!
//! Every call checks the returned status: OK and Warning are success, anything else is an
//! [`ImportError::Call`] naming the function, the instance, the status and the messages the FMU
//! logged during the call. The FMI 2.0-shaped calls work for both versions, so that a master
//! written against them drives an FMI 3.0 FMU unchanged; the FMI 3.0 extras (early return,
//! Event Mode) are separate calls that an FMI 2.0 instance answers with a usage error.

use std::ffi::CString;
use std::ptr::NonNull;

use super::description::{BaseType, FmiVersion, ModelDescription, ScalarVariable, Value};
use super::error::{ImportError, Result};
use super::ffi::ValueReference;
use super::fmi3::{DiscreteStates, Instance3};
use super::instance_core::InstanceCore;
use super::instance2::Instance2;
use super::logger::LogMessage;

/// How an instance is created.
#[derive(Debug, Clone, Copy, Default)]
pub struct InstanceOptions {
    /// `visible` argument of fmi2Instantiate / fmi3InstantiateCoSimulation.
    pub visible: bool,
    /// `loggingOn` argument of the instantiate function.
    pub logging_on: bool,
    /// Print each message to stderr as it arrives (it is stored either way).
    pub echo_log: bool,
}

/// FMI 3.0 Co-Simulation modes chosen at instantiation. Both off (the default) behaves like
/// FMI 2.0; FMI 2.0 FMUs accept only the default.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CoSimulationOptions {
    /// `eventModeUsed`: the FMU stops at events (eventHandlingNeeded) and the importer runs
    /// Event Mode; needs `hasEventMode="true"`.
    pub event_mode_used: bool,
    /// `earlyReturnAllowed`: fmi3DoStep may stop before the end of the step.
    pub early_return_allowed: bool,
}

/// How one FMI 3.0 step ended (for FMI 2.0: always the full step, no event).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepOutcome {
    /// The FMU stopped before the end of the step (only with early return allowed).
    pub early_return: bool,
    /// Time the FMU reached: the end of the step unless it returned early.
    pub last_successful_time: f64,
    /// The FMU asked to end the simulation.
    pub terminate_simulation: bool,
    /// The FMU reported an event that needs Event Mode.
    pub event_handling_needed: bool,
    /// The event iteration run after the step (with Event Mode in use).
    pub event: Option<EventUpdate>,
}

/// The result of one event iteration (fmi3EnterEventMode, fmi3UpdateDiscreteStates until no
/// further update is needed, fmi3EnterStepMode).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventUpdate {
    /// Number of fmi3UpdateDiscreteStates calls.
    pub iterations: usize,
    pub terminate_simulation: bool,
    pub nominals_changed: bool,
    pub values_changed: bool,
    /// The next time event the FMU announced.
    pub next_event_time: Option<f64>,
}

/// A saved FMU state; free it with [`Instance::free_fmu_state`] (freeing the instance frees the
/// ones left over).
#[derive(Debug)]
#[must_use]
pub struct FmuState {
    pub(super) ptr: NonNull<std::ffi::c_void>,
}

pub(super) fn cstring(text: &str, what: &str, instance: &str) -> Result<CString> {
    CString::new(text).map_err(|_| ImportError::Usage {
        instance: instance.to_string(),
        message: format!("{what} contains a NUL character"),
    })
}

/// Both boxed: the instances hold their function tables (hundreds of bytes) and an `Instance`
/// is moved around by value.
enum Backend {
    Fmi2(Box<Instance2>),
    Fmi3(Box<Instance3>),
}

/// One FMU instance. Dropping it frees it (fmi2FreeInstance / fmi3FreeInstance).
pub struct Instance {
    backend: Backend,
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name())
            .field("model", &self.description().model_name)
            .field("fmi", &self.fmi_version())
            .finish()
    }
}

/// Forwards a call to whichever version the instance is.
macro_rules! forward {
    ($self:ident . $method:ident ( $($arg:expr),* )) => {
        match &mut $self.backend {
            Backend::Fmi2(i) => i.$method($($arg),*),
            Backend::Fmi3(i) => i.$method($($arg),*),
        }
    };
}

impl Instance {
    pub(super) fn fmi2(inner: Instance2) -> Instance {
        Instance {
            backend: Backend::Fmi2(Box::new(inner)),
        }
    }

    pub(super) fn fmi3(inner: Instance3) -> Instance {
        Instance {
            backend: Backend::Fmi3(Box::new(inner)),
        }
    }

    /// What both versions share (name, log, FMU state).
    fn core(&self) -> &InstanceCore {
        match &self.backend {
            Backend::Fmi2(i) => i.core(),
            Backend::Fmi3(i) => i.core(),
        }
    }

    fn core_mut(&mut self) -> &mut InstanceCore {
        match &mut self.backend {
            Backend::Fmi2(i) => i.core_mut(),
            Backend::Fmi3(i) => i.core_mut(),
        }
    }

    pub fn name(&self) -> &str {
        self.core().name()
    }

    pub fn description(&self) -> &ModelDescription {
        self.core().description()
    }

    /// The standard the instance's FMU follows.
    pub fn fmi_version(&self) -> FmiVersion {
        match self.backend {
            Backend::Fmi2(_) => FmiVersion::Fmi2,
            Backend::Fmi3(_) => FmiVersion::Fmi3,
        }
    }

    /// The FMI 3.0 modes the instance was created with (the default for FMI 2.0).
    pub fn co_simulation_options(&self) -> CoSimulationOptions {
        match &self.backend {
            Backend::Fmi2(_) => CoSimulationOptions::default(),
            Backend::Fmi3(i) => i.options(),
        }
    }

    /// All messages the FMU logged that are still kept (the most recent 200).
    pub fn log(&self) -> Vec<LogMessage> {
        self.core().log()
    }

    pub fn clear_log(&self) {
        self.core().sink().clear();
    }

    /// Print messages to stderr as they arrive.
    pub fn set_echo_log(&self, echo: bool) {
        self.core().sink().set_echo(echo);
    }

    fn usage(&self, message: impl Into<String>) -> ImportError {
        self.core().usage(message)
    }

    /// fmi2SetDebugLogging / fmi3SetDebugLogging; an empty `categories` means all categories.
    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Result<()> {
        forward!(self.set_debug_logging(logging_on, categories))
    }

    /// fmi2SetupExperiment; for FMI 3.0 the values are passed to fmi3EnterInitializationMode.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<()> {
        forward!(self.setup_experiment(tolerance, start_time, stop_time))
    }

    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        forward!(self.enter_initialization_mode())
    }

    /// Leaves Initialization Mode; an FMI 3.0 instance with Event Mode in use also runs the
    /// initial event iteration and enters Step Mode.
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        forward!(self.exit_initialization_mode())
    }

    pub fn terminate(&mut self) -> Result<()> {
        forward!(self.terminate())
    }

    pub fn reset(&mut self) -> Result<()> {
        forward!(self.reset())
    }

    /// A step from `current_time` over `step`, completed over the whole interval: an FMI 3.0
    /// FMU that returns early is stepped on from where it stopped (events in between handled
    /// when Event Mode is in use). A request of the FMU to terminate is an
    /// [`ImportError::Terminated`].
    pub fn do_step(
        &mut self,
        current_time: f64,
        step: f64,
        no_set_fmu_state_prior: bool,
    ) -> Result<()> {
        forward!(self.do_step(current_time, step, no_set_fmu_state_prior))
    }

    /// One step as the FMU reports it: early return and the time reached, termination request,
    /// and (with Event Mode in use) the event iteration that followed. For FMI 2.0 a plain
    /// fmi2DoStep that reached the end of the step.
    pub fn do_step_reporting(
        &mut self,
        current_time: f64,
        step: f64,
        no_set_fmu_state_prior: bool,
    ) -> Result<StepOutcome> {
        match &mut self.backend {
            Backend::Fmi2(i) => {
                i.do_step(current_time, step, no_set_fmu_state_prior)?;
                Ok(StepOutcome {
                    last_successful_time: current_time + step,
                    ..StepOutcome::default()
                })
            }
            Backend::Fmi3(i) => i.do_step_reporting(current_time, step, no_set_fmu_state_prior),
        }
    }

    /// fmi2CancelStep (only meaningful for asynchronous FMI 2.0 FMUs; FMI 3.0 has none).
    pub fn cancel_step(&mut self) -> Result<()> {
        match &mut self.backend {
            Backend::Fmi2(i) => i.cancel_step(),
            Backend::Fmi3(_) => Err(self.usage("FMI 3.0 has no fmi3CancelStep")),
        }
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime); for FMI 3.0 the lastSuccessfulTime of the
    /// last fmi3DoStep.
    pub fn last_successful_time(&mut self) -> Result<f64> {
        match &mut self.backend {
            Backend::Fmi2(i) => i.last_successful_time(),
            Backend::Fmi3(i) => Ok(i.last_successful_time()),
        }
    }

    /// Whether the FMU wants the simulation to end (fmi2GetBooleanStatus(fmi2Terminated); for
    /// FMI 3.0 any terminateSimulation it reported).
    pub fn terminated(&mut self) -> Result<bool> {
        match &mut self.backend {
            Backend::Fmi2(i) => i.terminated(),
            Backend::Fmi3(i) => Ok(i.terminated()),
        }
    }

    // ----- FMI 3.0 Event Mode -----

    fn fmi3_mut(&mut self, what: &str) -> Result<&mut Instance3> {
        match &mut self.backend {
            Backend::Fmi3(i) => Ok(i),
            Backend::Fmi2(i) => Err(i.core().usage(format!(
                "{what} is an FMI 3.0 function; this FMU is FMI 2.0"
            ))),
        }
    }

    /// fmi3EnterEventMode (needs Event Mode in use).
    pub fn enter_event_mode(&mut self) -> Result<()> {
        self.fmi3_mut("fmi3EnterEventMode")?.enter_event_mode()
    }

    /// One fmi3UpdateDiscreteStates call.
    pub fn update_discrete_states(&mut self) -> Result<DiscreteStates> {
        self.fmi3_mut("fmi3UpdateDiscreteStates")?
            .update_discrete_states()
    }

    /// fmi3EnterStepMode.
    pub fn enter_step_mode(&mut self) -> Result<()> {
        self.fmi3_mut("fmi3EnterStepMode")?.enter_step_mode()
    }

    /// The whole event iteration: enter Event Mode, update discrete states until no further
    /// update is needed, enter Step Mode (unless the FMU asked to terminate).
    pub fn handle_event(&mut self) -> Result<EventUpdate> {
        self.fmi3_mut("fmi3EnterEventMode")?.handle_event()
    }

    /// The next time event an FMI 3.0 FMU announced in its last event iteration.
    pub fn next_event_time(&self) -> Option<f64> {
        match &self.backend {
            Backend::Fmi2(_) => None,
            Backend::Fmi3(i) => i.next_event_time(),
        }
    }

    // ----- values by value reference -----

    /// Reals into `out` (same length as `vrs`); no allocation, for tight loops.
    pub fn get_real_into(&mut self, vrs: &[ValueReference], out: &mut [f64]) -> Result<()> {
        forward!(self.get_real_into(vrs, out))
    }

    pub fn get_real(&mut self, vrs: &[ValueReference]) -> Result<Vec<f64>> {
        let mut out = vec![0.0; vrs.len()];
        self.get_real_into(vrs, &mut out)?;
        Ok(out)
    }

    pub fn set_real(&mut self, vrs: &[ValueReference], values: &[f64]) -> Result<()> {
        forward!(self.set_real(vrs, values))
    }

    pub fn get_integer(&mut self, vrs: &[ValueReference]) -> Result<Vec<i32>> {
        forward!(self.get_integer(vrs))
    }

    pub fn set_integer(&mut self, vrs: &[ValueReference], values: &[i32]) -> Result<()> {
        forward!(self.set_integer(vrs, values))
    }

    pub fn get_boolean(&mut self, vrs: &[ValueReference]) -> Result<Vec<bool>> {
        forward!(self.get_boolean(vrs))
    }

    pub fn set_boolean(&mut self, vrs: &[ValueReference], values: &[bool]) -> Result<()> {
        forward!(self.set_boolean(vrs, values))
    }

    pub fn get_string(&mut self, vrs: &[ValueReference]) -> Result<Vec<String>> {
        forward!(self.get_string(vrs))
    }

    pub fn set_string(&mut self, vrs: &[ValueReference], values: &[&str]) -> Result<()> {
        forward!(self.set_string(vrs, values))
    }

    // ----- values by name -----

    /// The declared variable called `name`.
    pub fn variable(&self, name: &str) -> Result<&ScalarVariable> {
        let d = self.description();
        d.variable(name)
            .ok_or_else(|| self.usage(format!("model '{}' has no variable '{name}'", d.model_name)))
    }

    /// Reads a variable by name.
    pub fn get(&mut self, name: &str) -> Result<Value> {
        let v = self.variable(name)?;
        let vr = [v.value_reference];
        Ok(match v.ty.base() {
            BaseType::Real => Value::Real(self.get_real(&vr)?[0]),
            BaseType::Integer => Value::Integer(self.get_integer(&vr)?[0]),
            BaseType::Boolean => Value::Boolean(self.get_boolean(&vr)?[0]),
            BaseType::String => Value::String(self.get_string(&vr)?.remove(0)),
        })
    }

    /// Writes a variable by name; the value must match its type (an Integer may set a Real).
    pub fn set(&mut self, name: &str, value: &Value) -> Result<()> {
        let v = self.variable(name)?;
        let (ty, vr) = (v.ty, [v.value_reference]);
        match (ty.base(), value) {
            (BaseType::Real, Value::Real(x)) => self.set_real(&vr, &[*x]),
            (BaseType::Real, Value::Integer(i)) => self.set_real(&vr, &[f64::from(*i)]),
            (BaseType::Integer, Value::Integer(i)) => self.set_integer(&vr, &[*i]),
            (BaseType::Boolean, Value::Boolean(b)) => self.set_boolean(&vr, &[*b]),
            (BaseType::String, Value::String(s)) => self.set_string(&vr, &[s.as_str()]),
            _ => Err(self.usage(format!(
                "variable '{name}' is {ty}; cannot set it to {value:?}"
            ))),
        }
    }

    /// Writes a variable by name from text, parsed according to its type (an enumeration
    /// accepts item names).
    pub fn set_text(&mut self, name: &str, text: &str) -> Result<()> {
        let v = self.variable(name)?;
        let value = self
            .description()
            .parse_value(v, text)
            .map_err(|m| self.usage(m))?;
        self.set(name, &value)
    }

    // ----- FMU state -----

    /// Saves the FMU's state into a new state (fmi2GetFMUstate / fmi3GetFMUState).
    pub fn get_fmu_state(&mut self) -> Result<FmuState> {
        self.core_mut().get_fmu_state()
    }

    /// Saves the FMU's state, overwriting an existing state.
    pub fn update_fmu_state(&mut self, state: &mut FmuState) -> Result<()> {
        self.core_mut().update_fmu_state(state)
    }

    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<()> {
        self.core_mut().set_fmu_state(state)
    }

    pub fn free_fmu_state(&mut self, state: FmuState) -> Result<()> {
        self.core_mut().free_fmu_state(state)
    }

    /// The serialized form of `state`.
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> Result<Vec<u8>> {
        self.core_mut().serialize_fmu_state(state)
    }

    /// A new state from serialized bytes.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<FmuState> {
        self.core_mut().deserialize_fmu_state(bytes)
    }

    /// Frees the instance now (also done on drop); returns what the FMU logged while freeing.
    pub fn free(self) -> Vec<LogMessage> {
        let sink = self.core().sink();
        let mark = sink.mark();
        drop(self);
        sink.since(mark)
    }
}

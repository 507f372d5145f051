//! One Co-Simulation instance of an FMI 2.0 or FMI 3.0 FMU behind one safe API.
//!
//! Every call checks the returned status: OK and Warning are success, anything else is an
//! [`ImportError::Call`] naming the function, the instance, the status and the messages the FMU
//! logged during the call. The FMI 2.0-shaped calls work for both versions, so that a master
//! written against them drives an FMI 3.0 FMU unchanged; the FMI 3.0 extras (early return,
//! Event Mode) are separate calls that an FMI 2.0 instance answers with a usage error.

use crate::ValueReference;
use crate::description::{BaseType, FmiVersion, ModelDescription, ScalarVariable, Value};
use crate::error::{ImportError, Result};
use crate::fmi2::Fmi2Slave;
use crate::fmi3::Fmi3Slave;
use crate::handle::{FmuState, InstanceHandle};
use crate::log::LogMessage;
use crate::slave::{CoSimulationOptions, DiscreteStates, EventUpdate, Slave, StepOutcome};

/// Both boxed: the instances hold their function tables (hundreds of bytes) and an `Instance`
/// is moved around by value.
enum Backend {
    Fmi2(Box<Fmi2Slave>),
    Fmi3(Box<Fmi3Slave>),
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

impl Instance {
    pub(crate) fn fmi2(inner: Fmi2Slave) -> Instance {
        Instance {
            backend: Backend::Fmi2(Box::new(inner)),
        }
    }

    pub(crate) fn fmi3(inner: Fmi3Slave) -> Instance {
        Instance {
            backend: Backend::Fmi3(Box::new(inner)),
        }
    }

    /// The instance as the calls both versions offer.
    fn slave(&self) -> &dyn Slave {
        match &self.backend {
            Backend::Fmi2(i) => i.as_ref(),
            Backend::Fmi3(i) => i.as_ref(),
        }
    }

    fn slave_mut(&mut self) -> &mut dyn Slave {
        match &mut self.backend {
            Backend::Fmi2(i) => i.as_mut(),
            Backend::Fmi3(i) => i.as_mut(),
        }
    }

    /// What both versions share (name, log, FMU state).
    fn handle(&self) -> &InstanceHandle {
        self.slave().handle()
    }

    fn handle_mut(&mut self) -> &mut InstanceHandle {
        self.slave_mut().handle_mut()
    }

    pub fn name(&self) -> &str {
        self.handle().name()
    }

    pub fn description(&self) -> &ModelDescription {
        self.handle().description()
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
        self.slave().co_simulation_options()
    }

    /// All messages the FMU logged that are still kept (the most recent 200).
    pub fn log(&self) -> Vec<LogMessage> {
        self.handle().log()
    }

    pub fn clear_log(&self) {
        self.handle().sink().clear();
    }

    /// Print messages to stderr as they arrive.
    pub fn set_echo_log(&self, echo: bool) {
        self.handle().sink().set_echo(echo);
    }

    fn usage(&self, message: impl Into<String>) -> ImportError {
        self.handle().usage(message)
    }

    /// fmi2SetDebugLogging / fmi3SetDebugLogging; an empty `categories` means all categories.
    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Result<()> {
        self.slave_mut().set_debug_logging(logging_on, categories)
    }

    /// fmi2SetupExperiment; for FMI 3.0 the values are passed to fmi3EnterInitializationMode.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<()> {
        self.slave_mut()
            .setup_experiment(tolerance, start_time, stop_time)
    }

    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        self.slave_mut().enter_initialization_mode()
    }

    /// Leaves Initialization Mode; an FMI 3.0 instance with Event Mode in use also runs the
    /// initial event iteration and enters Step Mode.
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        self.slave_mut().exit_initialization_mode()
    }

    pub fn terminate(&mut self) -> Result<()> {
        self.slave_mut().terminate()
    }

    pub fn reset(&mut self) -> Result<()> {
        self.slave_mut().reset()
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
        self.slave_mut()
            .do_step(current_time, step, no_set_fmu_state_prior)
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
        self.slave_mut()
            .do_step_reporting(current_time, step, no_set_fmu_state_prior)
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
        self.slave_mut().last_successful_time()
    }

    /// Whether the FMU wants the simulation to end (fmi2GetBooleanStatus(fmi2Terminated); for
    /// FMI 3.0 any terminateSimulation it reported).
    pub fn terminated(&mut self) -> Result<bool> {
        self.slave_mut().terminated()
    }

    // ----- FMI 3.0 Event Mode -----

    fn fmi3_mut(&mut self, what: &str) -> Result<&mut Fmi3Slave> {
        match &mut self.backend {
            Backend::Fmi3(i) => Ok(i),
            Backend::Fmi2(i) => Err(i.handle().usage(format!(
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
        self.slave_mut().values().get_real_into(vrs, out)
    }

    pub fn get_real(&mut self, vrs: &[ValueReference]) -> Result<Vec<f64>> {
        let mut out = vec![0.0; vrs.len()];
        self.get_real_into(vrs, &mut out)?;
        Ok(out)
    }

    pub fn set_real(&mut self, vrs: &[ValueReference], values: &[f64]) -> Result<()> {
        self.slave_mut().values().set_real(vrs, values)
    }

    pub fn get_integer(&mut self, vrs: &[ValueReference]) -> Result<Vec<i32>> {
        self.slave_mut().values().get_integer(vrs)
    }

    pub fn set_integer(&mut self, vrs: &[ValueReference], values: &[i32]) -> Result<()> {
        self.slave_mut().values().set_integer(vrs, values)
    }

    pub fn get_boolean(&mut self, vrs: &[ValueReference]) -> Result<Vec<bool>> {
        self.slave_mut().values().get_boolean(vrs)
    }

    pub fn set_boolean(&mut self, vrs: &[ValueReference], values: &[bool]) -> Result<()> {
        self.slave_mut().values().set_boolean(vrs, values)
    }

    pub fn get_string(&mut self, vrs: &[ValueReference]) -> Result<Vec<String>> {
        self.slave_mut().values().get_string(vrs)
    }

    pub fn set_string(&mut self, vrs: &[ValueReference], values: &[&str]) -> Result<()> {
        self.slave_mut().values().set_string(vrs, values)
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
        self.handle_mut().get_fmu_state()
    }

    /// Saves the FMU's state, overwriting an existing state.
    pub fn update_fmu_state(&mut self, state: &mut FmuState) -> Result<()> {
        self.handle_mut().update_fmu_state(state)
    }

    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<()> {
        self.handle_mut().set_fmu_state(state)
    }

    pub fn free_fmu_state(&mut self, state: FmuState) -> Result<()> {
        self.handle_mut().free_fmu_state(state)
    }

    /// The serialized form of `state`.
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> Result<Vec<u8>> {
        self.handle_mut().serialize_fmu_state(state)
    }

    /// A new state from serialized bytes.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<FmuState> {
        self.handle_mut().deserialize_fmu_state(bytes)
    }

    /// Frees the instance now (also done on drop); returns what the FMU logged while freeing.
    pub fn free(self) -> Vec<LogMessage> {
        let sink = self.handle().sink();
        let mark = sink.mark();
        drop(self);
        sink.since(mark)
    }
}

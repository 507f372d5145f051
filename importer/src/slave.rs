//! What a Co-Simulation instance of either version offers: the options it is made with, the
//! results of its steps and event iterations, and the [`Slave`] trait (like fmpy's `FMU2Slave`
//! and `FMU3Slave`), which [`crate::fmi2::Fmi2Slave`] and [`crate::fmi3::Fmi3Slave`] implement
//! and [`crate::Instance`] drives without knowing the version.

use crate::error::Result;
use crate::handle::InstanceHandle;
use crate::values::Values;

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

/// What one fmi3UpdateDiscreteStates call reported.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteStates {
    pub discrete_states_need_update: bool,
    pub terminate_simulation: bool,
    pub nominals_of_continuous_states_changed: bool,
    pub values_of_continuous_states_changed: bool,
    pub next_event_time: Option<f64>,
}

/// The calls both versions' Co-Simulation instances offer, in FMI 2.0's shape: an FMI 3.0
/// instance passes the experiment of `setup_experiment` to fmi3EnterInitializationMode, reads
/// each variable with the getter of its exact type and runs the event iteration itself when
/// Event Mode is in use. Every call checks its status (OK and Warning are success).
pub(crate) trait Slave: Send {
    /// The handle, name, log and FMU-state calls.
    fn handle(&self) -> &InstanceHandle;
    fn handle_mut(&mut self) -> &mut InstanceHandle;
    /// The values by value reference, read as the version's Model Exchange instances do.
    fn values(&mut self) -> &mut dyn Values;
    /// The FMI 3.0 modes the instance was created with (the default for FMI 2.0).
    fn co_simulation_options(&self) -> CoSimulationOptions;

    fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Result<()>;
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<()>;
    fn enter_initialization_mode(&mut self) -> Result<()>;
    fn exit_initialization_mode(&mut self) -> Result<()>;
    fn terminate(&mut self) -> Result<()>;
    fn reset(&mut self) -> Result<()>;

    /// A step completed over the whole interval.
    fn do_step(&mut self, current_time: f64, step: f64, no_set_fmu_state_prior: bool)
    -> Result<()>;
    /// One step as the FMU reports it.
    fn do_step_reporting(
        &mut self,
        current_time: f64,
        step: f64,
        no_set_fmu_state_prior: bool,
    ) -> Result<StepOutcome>;
    /// The time the last step reached.
    fn last_successful_time(&mut self) -> Result<f64>;
    /// Whether the FMU asked to end the simulation.
    fn terminated(&mut self) -> Result<bool>;
}

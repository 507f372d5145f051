//! One FMI 3.0 Co-Simulation instance, the FMI 3.0 [`Slave`] behind [`crate::Instance`].
//!
//! It offers the FMI 2.0-shaped calls (so that every caller works unchanged) on top of the FMI
//! 3.0 ones: the experiment given to `setup_experiment` goes into fmi3EnterInitializationMode,
//! values are read with the getter of each variable's exact type, and with Event Mode in use the
//! event iteration after initialization and after a step that needs it runs automatically.

use std::ffi::c_int;
use std::sync::Arc;

use super::ffi::{Fmi3Instance as Fmi3Handle, Functions, NAMES};
use super::instance::{self, Fmi3Instance, flag, instantiate};
use super::logger;
use crate::description::ModelDescription;
use crate::error::{ImportError, Result, Status};
use crate::handle::{Experiment, InstanceHandle};
use crate::host::KeepAlive;
use crate::slave::{
    CoSimulationOptions, DiscreteStates, EventUpdate, InstanceOptions, Slave, StepOutcome,
};
use crate::values::shared_instance;

/// How many consecutive early returns without progress `do_step` tolerates before it reports
/// the FMU as stuck.
const MAX_STALLED_RETURNS: usize = 100;
/// Bound on fmi3UpdateDiscreteStates calls in one event iteration.
const MAX_EVENT_ITERATIONS: usize = 1000;

/// What fmi3InstantiateCoSimulation needs besides the instance's own settings.
pub struct Setup<'a> {
    pub binary: KeepAlive,
    pub functions: Functions,
    pub description: Arc<ModelDescription>,
    pub name: &'a str,
    /// Absolute path of the unpacked resources/ directory, with a trailing separator.
    pub resource_path: &'a str,
    pub options: InstanceOptions,
    pub co_simulation: CoSimulationOptions,
}

/// One FMI 3.0 Co-Simulation instance. Dropping it calls fmi3FreeInstance.
pub struct Fmi3Slave {
    // First, so that fmi3FreeInstance runs while the library exists.
    instance: Fmi3Instance,
    functions: Functions,
    experiment: Experiment,
    options: CoSimulationOptions,
    terminated: bool,
    last_successful_time: f64,
    next_event_time: Option<f64>,
    // Keeps the library loaded while the instance exists.
    _binary: KeepAlive,
}

impl std::fmt::Debug for Fmi3Slave {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.instance.handle().debug(f, "Fmi3Slave")
    }
}

impl Fmi3Slave {
    pub fn new(setup: Setup<'_>) -> Result<Fmi3Slave> {
        let Setup {
            binary,
            functions,
            description,
            name,
            resource_path,
            options,
            co_simulation,
        } = setup;
        let start = description.default_experiment.start_time.unwrap_or(0.0);
        let setup = instance::Setup {
            functions: functions.common,
            description,
            name,
            resources: resource_path,
            options,
        };
        let instance = Fmi3Instance::new(setup, NAMES.instantiate_co_simulation, |i| {
            // SAFETY: the strings live across the call and the environment as long as the
            // instance; no intermediate variables are requested (NULL, 0) and no
            // intermediate-update callback is given.
            unsafe {
                instantiate!(functions.instantiate_co_simulation, i;
                    co_simulation.event_mode_used,
                    co_simulation.early_return_allowed,
                    std::ptr::null(),
                    0,
                    i.environment,
                    Some(logger::callback()),
                    None,
                )
            }
        })?;
        Ok(Fmi3Slave {
            instance,
            functions,
            experiment: Experiment {
                tolerance: None,
                start,
                stop: None,
            },
            options: co_simulation,
            terminated: false,
            last_successful_time: start,
            next_event_time: None,
            _binary: binary,
        })
    }

    fn usage(&self, message: impl Into<String>) -> ImportError {
        self.instance.usage(message)
    }

    /// Runs one Co-Simulation call and turns its status into a `Result`.
    fn call(
        &mut self,
        function: &'static str,
        f: impl FnOnce(&Functions, Fmi3Handle) -> c_int,
    ) -> Result<Status> {
        let functions = &self.functions;
        self.instance.handle().call(function, |c| f(functions, c))
    }

    fn terminated_error(&self, function: &'static str, time: f64) -> ImportError {
        ImportError::Terminated {
            function,
            instance: self.instance.handle().name().to_string(),
            time,
            log: self.instance.handle().last_messages(5),
        }
    }

    /// One fmi3DoStep, as the FMU reports it, without event handling.
    fn raw_step(
        &mut self,
        current_time: f64,
        step: f64,
        no_set_fmu_state_prior: bool,
    ) -> Result<StepOutcome> {
        let (mut event, mut terminate, mut early) = (0u8, 0u8, 0u8);
        let mut last = current_time;
        let called = self.call(NAMES.do_step, |f, c| {
            // SAFETY: scalar arguments and four out pointers valid for the call.
            unsafe {
                (f.do_step)(
                    c,
                    current_time,
                    step,
                    no_set_fmu_state_prior,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                )
            }
        });
        if let Err(ImportError::Call {
            status: Status::Discard,
            ..
        }) = &called
        {
            // A discarded step says where it stopped: the time the states are consistent at.
            if last.is_finite() && last >= current_time && last <= current_time + step {
                self.last_successful_time = last;
            }
        }
        called?;
        let early_return = flag(early);
        if early_return && !self.options.early_return_allowed {
            return Err(self.usage(format!(
                "fmi3DoStep from t = {current_time:?} returned early (at t = {last:?}) although early return was not allowed"
            )));
        }
        let terminate_simulation = flag(terminate);
        // Unless it returned early or asked to terminate, the FMU reached the end of the step,
        // whatever it wrote.
        let last_successful_time = if early_return || terminate_simulation {
            last
        } else {
            current_time + step
        };
        self.last_successful_time = last_successful_time;
        self.terminated |= terminate_simulation;
        Ok(StepOutcome {
            early_return,
            last_successful_time,
            terminate_simulation,
            event_handling_needed: flag(event),
            event: None,
        })
    }

    /// The next time event the FMU announced in its last event iteration.
    pub fn next_event_time(&self) -> Option<f64> {
        self.next_event_time
    }

    fn require_event_mode(&self) -> Result<()> {
        if self.options.event_mode_used {
            Ok(())
        } else {
            Err(self.usage(
                "Event Mode was not requested at instantiation (CoSimulationOptions::event_mode_used)",
            ))
        }
    }

    pub fn enter_event_mode(&mut self) -> Result<()> {
        self.require_event_mode()?;
        self.instance.enter_event_mode()
    }

    /// One fmi3UpdateDiscreteStates call.
    pub fn update_discrete_states(&mut self) -> Result<DiscreteStates> {
        self.require_event_mode()?;
        let states = self.instance.update_discrete_states()?;
        self.terminated |= states.terminate_simulation;
        Ok(states)
    }

    pub fn enter_step_mode(&mut self) -> Result<()> {
        self.require_event_mode()?;
        let f = self.functions.enter_step_mode;
        self.instance.handle().call_plain(NAMES.enter_step_mode, f)
    }

    /// fmi3UpdateDiscreteStates until no further update is needed (or termination).
    fn iterate_discrete_states(&mut self) -> Result<EventUpdate> {
        let mut update = EventUpdate::default();
        loop {
            let s = self.update_discrete_states()?;
            update.iterations += 1;
            update.nominals_changed |= s.nominals_of_continuous_states_changed;
            update.values_changed |= s.values_of_continuous_states_changed;
            update.next_event_time = s.next_event_time;
            if s.terminate_simulation {
                update.terminate_simulation = true;
                break;
            }
            if !s.discrete_states_need_update {
                break;
            }
            if update.iterations >= MAX_EVENT_ITERATIONS {
                return Err(self.usage(format!(
                    "fmi3UpdateDiscreteStates still needs updates after {MAX_EVENT_ITERATIONS} iterations"
                )));
            }
        }
        self.next_event_time = update.next_event_time;
        Ok(update)
    }

    /// fmi3EnterEventMode, fmi3UpdateDiscreteStates until no new discrete states are needed,
    /// then fmi3EnterStepMode (unless the FMU asked to terminate).
    pub fn handle_event(&mut self) -> Result<EventUpdate> {
        self.enter_event_mode()?;
        let update = self.iterate_discrete_states()?;
        if !update.terminate_simulation {
            self.enter_step_mode()?;
        }
        Ok(update)
    }
}

impl Slave for Fmi3Slave {
    shared_instance!(instance);

    fn handle_mut(&mut self) -> &mut InstanceHandle {
        self.instance.handle_mut()
    }

    fn co_simulation_options(&self) -> CoSimulationOptions {
        self.options
    }

    fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Result<()> {
        self.instance.set_debug_logging(logging_on, categories)
    }

    /// FMI 3.0 has no fmi3SetupExperiment: the values are kept for
    /// fmi3EnterInitializationMode.
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<()> {
        self.experiment = Experiment {
            tolerance,
            start: start_time,
            stop: stop_time,
        };
        self.last_successful_time = start_time;
        Ok(())
    }

    fn enter_initialization_mode(&mut self) -> Result<()> {
        self.instance.enter_initialization_mode(self.experiment)
    }

    /// fmi3ExitInitializationMode; with Event Mode in use the FMU is then in Event Mode, so the
    /// event iteration runs and the instance enters Step Mode.
    fn exit_initialization_mode(&mut self) -> Result<()> {
        self.instance.exit_initialization_mode()?;
        if self.options.event_mode_used {
            let update = self.iterate_discrete_states()?;
            if update.terminate_simulation {
                self.terminated = true;
                return Err(
                    self.terminated_error("fmi3UpdateDiscreteStates", self.last_successful_time)
                );
            }
            self.enter_step_mode()?;
        }
        Ok(())
    }

    fn terminate(&mut self) -> Result<()> {
        self.instance.terminate()
    }

    fn reset(&mut self) -> Result<()> {
        self.instance.reset()?;
        self.terminated = false;
        self.next_event_time = None;
        self.last_successful_time = self.experiment.start;
        Ok(())
    }

    /// fmi3DoStep; with Event Mode in use an event the FMU reports is handled before this
    /// returns (the outcome's `event`).
    fn do_step_reporting(
        &mut self,
        current_time: f64,
        step: f64,
        no_set_fmu_state_prior: bool,
    ) -> Result<StepOutcome> {
        let mut outcome = self.raw_step(current_time, step, no_set_fmu_state_prior)?;
        if outcome.event_handling_needed
            && self.options.event_mode_used
            && !outcome.terminate_simulation
        {
            let update = self.handle_event()?;
            outcome.terminate_simulation |= update.terminate_simulation;
            outcome.event = Some(update);
        }
        Ok(outcome)
    }

    /// fmi3DoStep over the whole interval, as fmi2DoStep does: after an early return it steps
    /// on from the last time reached (handling events in between when Event Mode is used).
    fn do_step(
        &mut self,
        current_time: f64,
        step: f64,
        no_set_fmu_state_prior: bool,
    ) -> Result<()> {
        let target = current_time + step;
        let mut outcome = self.do_step_reporting(current_time, step, no_set_fmu_state_prior)?;
        let mut stalled = 0;
        let mut reached = current_time;
        while !outcome.terminate_simulation
            && outcome.early_return
            && outcome.last_successful_time < target
        {
            let t = outcome.last_successful_time;
            if t > reached {
                stalled = 0;
                reached = t;
            } else {
                stalled += 1;
                if stalled > MAX_STALLED_RETURNS {
                    return Err(self.usage(format!(
                        "fmi3DoStep keeps returning early at t = {t:?} without progress"
                    )));
                }
            }
            outcome = self.do_step_reporting(t, target - t, no_set_fmu_state_prior)?;
        }
        if outcome.terminate_simulation {
            return Err(self.terminated_error("fmi3DoStep", outcome.last_successful_time));
        }
        Ok(())
    }

    /// fmi3GetFloat64 cannot fail like fmi2GetRealStatus; the time is the one fmi3DoStep
    /// reported last (the end of the step unless it returned early).
    fn last_successful_time(&mut self) -> Result<f64> {
        Ok(self.last_successful_time)
    }

    /// Whether the FMU asked to end the simulation (terminateSimulation) so far.
    fn terminated(&mut self) -> Result<bool> {
        Ok(self.terminated)
    }
}

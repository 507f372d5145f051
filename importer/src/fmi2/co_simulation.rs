//! One FMI 2.0 Co-Simulation instance, the FMI 2.0 [`Slave`] behind [`crate::Instance`]: the
//! shared [`Fmi2Instance`] and the Co-Simulation calls.
//!
//! Every call checks the returned status: fmi2OK and fmi2Warning are success, anything else is
//! an [`ImportError::Call`](crate::ImportError::Call) naming the function, the instance, the
//! status and the messages the FMU logged during the call.

use std::ffi::c_int;
use std::sync::Arc;

use super::ffi::{
    FMI2_CO_SIMULATION, FMI2_LAST_SUCCESSFUL_TIME, FMI2_TERMINATED, Fmi2Boolean, Fmi2Component,
    Functions, NAMES, boolean,
};
use super::instance::{Fmi2Instance, Setup};
use crate::description::ModelDescription;
use crate::error::{Result, Status};
use crate::handle::{Experiment, InstanceHandle};
use crate::host::KeepAlive;
use crate::slave::{CoSimulationOptions, InstanceOptions, Slave, StepOutcome};
use crate::values::shared_instance;

/// One FMI 2.0 Co-Simulation instance. Dropping it calls fmi2FreeInstance.
pub struct Fmi2Slave {
    // First, so that fmi2FreeInstance runs while the library still exists.
    instance: Fmi2Instance,
    functions: Functions,
    // Keeps the library loaded while the instance exists.
    _binary: KeepAlive,
}

impl std::fmt::Debug for Fmi2Slave {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.instance.handle().debug(f, "Fmi2Slave")
    }
}

impl Fmi2Slave {
    pub(crate) fn new(
        binary: KeepAlive,
        functions: Functions,
        description: Arc<ModelDescription>,
        name: &str,
        resource_uri: &str,
        options: InstanceOptions,
    ) -> Result<Fmi2Slave> {
        let setup = Setup {
            functions: functions.common,
            description,
            name,
            resources: resource_uri,
            options,
        };
        let instance = Fmi2Instance::new(setup, FMI2_CO_SIMULATION)?;
        Ok(Fmi2Slave {
            instance,
            functions,
            _binary: binary,
        })
    }

    /// Runs one FMI call and turns its status into a `Result`.
    fn call(
        &mut self,
        function: &'static str,
        f: impl FnOnce(&Functions, Fmi2Component) -> c_int,
    ) -> Result<Status> {
        let functions = &self.functions;
        self.instance.handle().call(function, |c| f(functions, c))
    }

    /// fmi2CancelStep (only meaningful for asynchronous FMUs).
    pub fn cancel_step(&mut self) -> Result<()> {
        let f = self.functions.cancel_step;
        self.instance.handle().call_plain(NAMES.cancel_step, f)
    }
}

impl Slave for Fmi2Slave {
    shared_instance!(instance);

    fn handle_mut(&mut self) -> &mut InstanceHandle {
        self.instance.handle_mut()
    }

    fn co_simulation_options(&self) -> CoSimulationOptions {
        CoSimulationOptions::default()
    }

    fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Result<()> {
        self.instance.set_debug_logging(logging_on, categories)
    }

    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<()> {
        self.instance.setup_experiment(Experiment {
            tolerance,
            start: start_time,
            stop: stop_time,
        })
    }

    fn enter_initialization_mode(&mut self) -> Result<()> {
        self.instance.enter_initialization_mode()
    }

    fn exit_initialization_mode(&mut self) -> Result<()> {
        self.instance.exit_initialization_mode()
    }

    fn terminate(&mut self) -> Result<()> {
        self.instance.terminate()
    }

    fn reset(&mut self) -> Result<()> {
        self.instance.reset()
    }

    /// fmi2DoStep from `current_time` over `step`.
    fn do_step(
        &mut self,
        current_time: f64,
        step: f64,
        no_set_fmu_state_prior: bool,
    ) -> Result<()> {
        self.call(NAMES.do_step, |f, c| {
            // SAFETY: scalar arguments on a live component.
            unsafe { (f.do_step)(c, current_time, step, boolean(no_set_fmu_state_prior)) }
        })?;
        Ok(())
    }

    /// A plain fmi2DoStep that reached the end of the step.
    fn do_step_reporting(
        &mut self,
        current_time: f64,
        step: f64,
        no_set_fmu_state_prior: bool,
    ) -> Result<StepOutcome> {
        self.do_step(current_time, step, no_set_fmu_state_prior)?;
        Ok(StepOutcome {
            last_successful_time: current_time + step,
            ..StepOutcome::default()
        })
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    fn last_successful_time(&mut self) -> Result<f64> {
        let mut t = 0.0;
        self.call(NAMES.get_real_status, |f, c| {
            // SAFETY: `t` is a valid out pointer for the duration of the call.
            unsafe { (f.get_real_status)(c, FMI2_LAST_SUCCESSFUL_TIME, &mut t) }
        })?;
        Ok(t)
    }

    /// fmi2GetBooleanStatus(fmi2Terminated): the FMU wants the simulation to end.
    fn terminated(&mut self) -> Result<bool> {
        let mut b: Fmi2Boolean = 0;
        self.call(NAMES.get_boolean_status, |f, c| {
            // SAFETY: `b` is a valid out pointer for the duration of the call.
            unsafe { (f.get_boolean_status)(c, FMI2_TERMINATED, &mut b) }
        })?;
        Ok(b != 0)
    }
}

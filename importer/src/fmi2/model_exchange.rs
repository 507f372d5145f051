//! One FMI 2.0 Model Exchange instance, the FMI 2.0 [`ModelExchange`] behind
//! [`crate::model_exchange::MeInstance`]: the Model Exchange table (fmi2FunctionTypes.h), the
//! shared [`Fmi2Instance`] and the calls whose C signatures FMI 3.0 does not share.

use super::ffi::common;
use super::ffi::{
    FMI2_MODEL_EXCHANGE, Fmi2Boolean, Fmi2Component, Fmi2EventInfo, Fmi2Real, Fmi2Status, boolean,
};
use super::instance::{Fmi2Instance, Setup};
use crate::error::Result;
use crate::function_table::function_table;
use crate::handle::Experiment;
use crate::model_exchange::{
    IntegratorStep, Loading, ModelExchange, SharedCalls, completed_integrator_step, shared_calls,
};
use crate::slave::DiscreteStates;
use crate::values::shared_instance;

function_table! {
    "fmi2Functions.h", "Model Exchange";
    extends common;
    enter_event_mode = "fmi2EnterEventMode": fn(Fmi2Component) -> Fmi2Status;
    new_discrete_states = "fmi2NewDiscreteStates": fn(Fmi2Component, *mut Fmi2EventInfo) -> Fmi2Status;
    enter_continuous_time_mode = "fmi2EnterContinuousTimeMode": fn(Fmi2Component) -> Fmi2Status;
    completed_integrator_step = "fmi2CompletedIntegratorStep": fn(Fmi2Component, Fmi2Boolean, *mut Fmi2Boolean, *mut Fmi2Boolean) -> Fmi2Status;
    set_time = "fmi2SetTime": fn(Fmi2Component, Fmi2Real) -> Fmi2Status;
    set_continuous_states = "fmi2SetContinuousStates": fn(Fmi2Component, *const Fmi2Real, usize) -> Fmi2Status;
    get_derivatives = "fmi2GetDerivatives": fn(Fmi2Component, *mut Fmi2Real, usize) -> Fmi2Status;
    get_event_indicators = "fmi2GetEventIndicators": fn(Fmi2Component, *mut Fmi2Real, usize) -> Fmi2Status;
    get_continuous_states = "fmi2GetContinuousStates": fn(Fmi2Component, *mut Fmi2Real, usize) -> Fmi2Status;
}

/// One FMI 2.0 Model Exchange instance. Dropping it calls fmi2FreeInstance.
pub(crate) struct Fmi2Model {
    instance: Fmi2Instance,
    functions: Functions,
}

impl Fmi2Model {
    /// Resolves the table, checks fmi2GetVersion and instantiates as fmi2ModelExchange.
    ///
    /// # Safety
    /// `loading.library` follows fmi2Functions.h.
    pub unsafe fn new(loading: Loading<'_>) -> Result<Fmi2Model> {
        // SAFETY: the caller's guarantee.
        let table = unsafe { Functions::resolve(loading.library) };
        let functions = loading.checked(table, |f| f.get_version)?;
        let setup = Setup {
            functions: functions.common,
            description: loading.fmu.description.clone(),
            name: loading.name,
            resources: &loading.fmu.resource_uri(),
            options: loading.options,
        };
        let instance = Fmi2Instance::new(setup, FMI2_MODEL_EXCHANGE)?;
        Ok(Fmi2Model {
            instance,
            functions,
        })
    }
}

impl ModelExchange for Fmi2Model {
    shared_instance!(instance);

    fn shared_calls(&self) -> SharedCalls {
        shared_calls!(self.functions, NAMES, get_derivatives)
    }

    /// fmi2SetupExperiment, then fmi2EnterInitializationMode.
    fn enter_initialization_mode(&mut self, experiment: Experiment) -> Result<()> {
        self.instance.setup_experiment(experiment)?;
        self.instance.enter_initialization_mode()
    }

    /// fmi2NewDiscreteStates (its `newDiscreteStatesNeeded` is `discrete_states_need_update`).
    fn update_discrete_states(&mut self) -> Result<DiscreteStates> {
        let mut info = Fmi2EventInfo::default();
        let f = self.functions.new_discrete_states;
        // SAFETY: `info` is a valid fmi2EventInfo for the FMU to fill.
        self.handle()
            .call(NAMES.new_discrete_states, |c| unsafe { f(c, &mut info) })?;
        Ok(DiscreteStates {
            discrete_states_need_update: info.new_discrete_states_needed != 0,
            terminate_simulation: info.terminate_simulation != 0,
            nominals_of_continuous_states_changed: info.nominals_of_continuous_states_changed != 0,
            values_of_continuous_states_changed: info.values_of_continuous_states_changed != 0,
            next_event_time: (info.next_event_time_defined != 0).then_some(info.next_event_time),
        })
    }

    fn completed_integrator_step(
        &mut self,
        no_set_fmu_state_prior: bool,
    ) -> Result<IntegratorStep> {
        let f = self.functions.completed_integrator_step;
        let name = NAMES.completed_integrator_step;
        completed_integrator_step(self.handle(), name, f, boolean(no_set_fmu_state_prior))
    }

    /// FMI 2.0 has no call that reports the sizes.
    fn reported_sizes(&mut self) -> Result<Option<(usize, usize)>> {
        Ok(None)
    }
}

//! One FMI 3.0 Model Exchange instance, the FMI 3.0 [`ModelExchange`] behind
//! [`crate::model_exchange::MeInstance`]: the Model Exchange table (fmi3FunctionTypes.h), the
//! shared [`Fmi3Instance`] and the calls whose C signatures FMI 2.0 does not share.

use super::ffi::common;
use super::ffi::{Fmi3Instance as Fmi3Handle, Fmi3InstanceEnvironment, Fmi3LogMessageCallback};
use super::ffi::{Fmi3Status, Fmi3String, OutBool};
use super::instance::{Fmi3Instance, Setup, instantiate};
use super::logger;
use crate::error::Result;
use crate::function_table::function_table;
use crate::handle::Experiment;
use crate::model_exchange::{
    IntegratorStep, Loading, ModelExchange, SharedCalls, completed_integrator_step, shared_calls,
};
use crate::slave::DiscreteStates;
use crate::values::shared_instance;

function_table! {
    "fmi3Functions.h", "Model Exchange";
    extends common;
    instantiate_model_exchange = "fmi3InstantiateModelExchange": fn(Fmi3String, Fmi3String, Fmi3String, bool, bool, Fmi3InstanceEnvironment, Fmi3LogMessageCallback) -> Fmi3Handle;
    enter_continuous_time_mode = "fmi3EnterContinuousTimeMode": fn(Fmi3Handle) -> Fmi3Status;
    completed_integrator_step = "fmi3CompletedIntegratorStep": fn(Fmi3Handle, bool, *mut OutBool, *mut OutBool) -> Fmi3Status;
    set_time = "fmi3SetTime": fn(Fmi3Handle, f64) -> Fmi3Status;
    set_continuous_states = "fmi3SetContinuousStates": fn(Fmi3Handle, *const f64, usize) -> Fmi3Status;
    get_continuous_state_derivatives = "fmi3GetContinuousStateDerivatives": fn(Fmi3Handle, *mut f64, usize) -> Fmi3Status;
    get_event_indicators = "fmi3GetEventIndicators": fn(Fmi3Handle, *mut f64, usize) -> Fmi3Status;
    get_continuous_states = "fmi3GetContinuousStates": fn(Fmi3Handle, *mut f64, usize) -> Fmi3Status;
    get_number_of_event_indicators = "fmi3GetNumberOfEventIndicators": fn(Fmi3Handle, *mut usize) -> Fmi3Status;
    get_number_of_continuous_states = "fmi3GetNumberOfContinuousStates": fn(Fmi3Handle, *mut usize) -> Fmi3Status;
}

/// One FMI 3.0 Model Exchange instance. Dropping it calls fmi3FreeInstance.
pub(crate) struct Fmi3Model {
    instance: Fmi3Instance,
    functions: Functions,
}

impl Fmi3Model {
    /// Resolves the table, checks fmi3GetVersion and calls fmi3InstantiateModelExchange.
    ///
    /// # Safety
    /// `loading.library` follows fmi3Functions.h.
    pub unsafe fn new(loading: Loading<'_>) -> Result<Fmi3Model> {
        // SAFETY: the caller's guarantee.
        let table = unsafe { Functions::resolve(loading.library) };
        let functions = loading.checked(table, |f| f.get_version)?;
        let options = loading.options;
        let setup = Setup {
            functions: functions.common,
            description: loading.fmu.description.clone(),
            name: loading.name,
            resources: &loading.fmu.resource_path(),
            options,
        };
        let instance = Fmi3Instance::new(setup, NAMES.instantiate_model_exchange, |i| {
            // SAFETY: the strings live across the call and the environment as long as the
            // instance.
            unsafe {
                instantiate!(functions.instantiate_model_exchange, i;
                    i.environment,
                    Some(logger::callback()),
                )
            }
        })?;
        Ok(Fmi3Model {
            instance,
            functions,
        })
    }

    /// A call that writes one count.
    fn count(
        &self,
        function: &'static str,
        f: unsafe extern "C" fn(Fmi3Handle, *mut usize) -> Fmi3Status,
    ) -> Result<usize> {
        let mut n = 0usize;
        // SAFETY: `n` is a valid out pointer for the call.
        self.handle().call(function, |c| unsafe { f(c, &mut n) })?;
        Ok(n)
    }
}

impl ModelExchange for Fmi3Model {
    shared_instance!(instance);

    fn shared_calls(&self) -> SharedCalls {
        shared_calls!(self.functions, NAMES, get_continuous_state_derivatives)
    }

    fn enter_initialization_mode(&mut self, experiment: Experiment) -> Result<()> {
        self.instance.enter_initialization_mode(experiment)
    }

    fn update_discrete_states(&mut self) -> Result<DiscreteStates> {
        self.instance.update_discrete_states()
    }

    fn completed_integrator_step(
        &mut self,
        no_set_fmu_state_prior: bool,
    ) -> Result<IntegratorStep> {
        let f = self.functions.completed_integrator_step;
        let name = NAMES.completed_integrator_step;
        completed_integrator_step(self.handle(), name, f, no_set_fmu_state_prior)
    }

    /// fmi3GetNumberOfContinuousStates and fmi3GetNumberOfEventIndicators.
    fn reported_sizes(&mut self) -> Result<Option<(usize, usize)>> {
        let f = self.functions;
        let nx = self.count(
            NAMES.get_number_of_continuous_states,
            f.get_number_of_continuous_states,
        )?;
        let nz = self.count(
            NAMES.get_number_of_event_indicators,
            f.get_number_of_event_indicators,
        )?;
        Ok(Some((nx, nz)))
    }
}

//! One FMI 2.0 Co-Simulation instance, the FMI 2.0 [`Slave`] behind [`crate::Instance`].
//!
//! Every call checks the returned status: fmi2OK and fmi2Warning are success, anything else is
//! an [`ImportError::Call`] naming the function, the instance, the status and the messages the
//! FMU logged during the call.

use std::ffi::c_int;
use std::sync::Arc;

use super::ffi::{
    FMI2_CO_SIMULATION, FMI2_LAST_SUCCESSFUL_TIME, FMI2_TERMINATED, Fmi2Boolean,
    Fmi2CallbackFunctions, Fmi2Component, Fmi2String, Functions, boolean,
};
use super::logger::{self, LoggerEnv};
use crate::ValueReference;
use crate::description::ModelDescription;
use crate::error::{Result, Status};
use crate::handle::{InstanceHandle, Names, cstring};
use crate::host::KeepAlive;
use crate::log::LogSink;
use crate::slave::{CoSimulationOptions, InstanceOptions, Slave, StepOutcome};

/// The FMI 2.0 spelling of the names in messages.
static NAMES: Names = Names {
    get_fmu_state: "fmi2GetFMUstate",
    set_fmu_state: "fmi2SetFMUstate",
    free_fmu_state: "fmi2FreeFMUstate",
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize",
    serialize_fmu_state: "fmi2SerializeFMUstate",
    deserialize_fmu_state: "fmi2DeSerializeFMUstate",
    can_get_and_set_fmu_state: "canGetAndSetFMUstate",
    can_serialize_fmu_state: "canSerializeFMUstate",
};

/// One FMI 2.0 instance. Dropping it calls fmi2FreeInstance.
pub struct Fmi2Slave {
    // First, so that fmi2FreeInstance runs while the callbacks and the library still exist.
    handle: InstanceHandle,
    // Must outlive the component: the FMU may keep pointers to both.
    _callbacks: Box<Fmi2CallbackFunctions>,
    _env: Box<LoggerEnv>,
    functions: Functions,
    // Keeps the library loaded while the instance exists.
    _binary: KeepAlive,
}

// SAFETY: an FMI 2.0 instance may be used from any thread as long as calls are not concurrent;
// `&mut self` on every call guarantees that, and the log sink is behind a Mutex.
unsafe impl Send for Fmi2Slave {}

impl std::fmt::Debug for Fmi2Slave {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.handle.debug(f, "Fmi2Slave")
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
        let c_name = cstring(name, "instance name", name)?;
        let c_guid = cstring(&description.guid, "guid", name)?;
        let c_resources = cstring(resource_uri, "resource location", name)?;
        let sink = Arc::new(LogSink::new(options.echo_log));
        let mut env = Box::new(LoggerEnv::new(Arc::as_ptr(&sink)));
        let callbacks = Box::new(Fmi2CallbackFunctions {
            logger: Some(logger::host_logger()),
            allocate_memory: Some(logger::fmi_import_fmi2_allocate),
            free_memory: Some(logger::fmi_import_fmi2_free),
            step_finished: None,
            component_environment: (&mut *env as *mut LoggerEnv).cast(),
        });
        // SAFETY: all strings are NUL-terminated and live across the call; the callbacks and
        // the logger environment are boxed and kept by the instance for its whole life.
        let component = unsafe {
            (functions.instantiate)(
                c_name.as_ptr(),
                FMI2_CO_SIMULATION,
                c_guid.as_ptr(),
                c_resources.as_ptr(),
                &*callbacks,
                boolean(options.visible),
                boolean(options.logging_on),
            )
        };
        let handle = InstanceHandle::new(
            component,
            "fmi2Instantiate",
            name,
            description,
            sink,
            functions.shared(),
            &NAMES,
        )?;
        Ok(Fmi2Slave {
            handle,
            _callbacks: callbacks,
            _env: env,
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
        self.handle.call(function, |c| f(functions, c))
    }

    fn check_lengths(&self, function: &str, vrs: usize, values: usize) -> Result<()> {
        self.handle.check_lengths(function, vrs, values)
    }

    /// fmi2CancelStep (only meaningful for asynchronous FMUs).
    pub fn cancel_step(&mut self) -> Result<()> {
        self.call("fmi2CancelStep", |f, c| {
            // SAFETY: a live component, no other arguments.
            unsafe { (f.cancel_step)(c) }
        })?;
        Ok(())
    }
}

impl Slave for Fmi2Slave {
    fn co_simulation_options(&self) -> CoSimulationOptions {
        CoSimulationOptions::default()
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

    fn handle(&self) -> &InstanceHandle {
        &self.handle
    }

    fn handle_mut(&mut self) -> &mut InstanceHandle {
        &mut self.handle
    }

    /// fmi2SetDebugLogging; an empty `categories` means all categories.
    fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Result<()> {
        let ptrs = self.handle.c_strings(categories, "log category")?;
        self.call("fmi2SetDebugLogging", |f, c| {
            // SAFETY: `ptrs` holds `ptrs.len()` valid C strings that outlive the call.
            unsafe { (f.set_debug_logging)(c, boolean(logging_on), ptrs.len(), ptrs.as_ptr()) }
        })?;
        Ok(())
    }

    /// fmi2SetupExperiment.
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<()> {
        self.call("fmi2SetupExperiment", |f, c| {
            // SAFETY: scalar arguments on a live component.
            unsafe {
                (f.setup_experiment)(
                    c,
                    boolean(tolerance.is_some()),
                    tolerance.unwrap_or(0.0),
                    start_time,
                    boolean(stop_time.is_some()),
                    stop_time.unwrap_or(0.0),
                )
            }
        })?;
        Ok(())
    }

    fn enter_initialization_mode(&mut self) -> Result<()> {
        self.call("fmi2EnterInitializationMode", |f, c| {
            // SAFETY: a live component, no other arguments.
            unsafe { (f.enter_initialization_mode)(c) }
        })?;
        Ok(())
    }

    fn exit_initialization_mode(&mut self) -> Result<()> {
        self.call("fmi2ExitInitializationMode", |f, c| {
            // SAFETY: a live component, no other arguments.
            unsafe { (f.exit_initialization_mode)(c) }
        })?;
        Ok(())
    }

    fn terminate(&mut self) -> Result<()> {
        self.call("fmi2Terminate", |f, c| {
            // SAFETY: a live component, no other arguments.
            unsafe { (f.terminate)(c) }
        })?;
        Ok(())
    }

    fn reset(&mut self) -> Result<()> {
        self.call("fmi2Reset", |f, c| {
            // SAFETY: a live component, no other arguments.
            unsafe { (f.reset)(c) }
        })?;
        Ok(())
    }

    /// fmi2DoStep from `current_time` over `step`.
    fn do_step(
        &mut self,
        current_time: f64,
        step: f64,
        no_set_fmu_state_prior: bool,
    ) -> Result<()> {
        self.call("fmi2DoStep", |f, c| {
            // SAFETY: scalar arguments on a live component.
            unsafe { (f.do_step)(c, current_time, step, boolean(no_set_fmu_state_prior)) }
        })?;
        Ok(())
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    fn last_successful_time(&mut self) -> Result<f64> {
        let mut t = 0.0;
        self.call("fmi2GetRealStatus", |f, c| {
            // SAFETY: `t` is a valid out pointer for the duration of the call.
            unsafe { (f.get_real_status)(c, FMI2_LAST_SUCCESSFUL_TIME, &mut t) }
        })?;
        Ok(t)
    }

    /// fmi2GetBooleanStatus(fmi2Terminated): the FMU wants the simulation to end.
    fn terminated(&mut self) -> Result<bool> {
        let mut b: Fmi2Boolean = 0;
        self.call("fmi2GetBooleanStatus", |f, c| {
            // SAFETY: `b` is a valid out pointer for the duration of the call.
            unsafe { (f.get_boolean_status)(c, FMI2_TERMINATED, &mut b) }
        })?;
        Ok(b != 0)
    }

    // ----- values by value reference -----

    /// fmi2GetReal into `out` (same length as `vrs`); no allocation, for tight loops.
    fn get_real_into(&mut self, vrs: &[ValueReference], out: &mut [f64]) -> Result<()> {
        self.check_lengths("fmi2GetReal", vrs.len(), out.len())?;
        self.call("fmi2GetReal", |f, c| {
            // SAFETY: both slices have `vrs.len()` elements; `out` is writable.
            unsafe { (f.get_real)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
        })?;
        Ok(())
    }

    fn set_real(&mut self, vrs: &[ValueReference], values: &[f64]) -> Result<()> {
        self.check_lengths("fmi2SetReal", vrs.len(), values.len())?;
        self.call("fmi2SetReal", |f, c| {
            // SAFETY: both slices have `vrs.len()` elements.
            unsafe { (f.set_real)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
        })?;
        Ok(())
    }

    fn get_integer(&mut self, vrs: &[ValueReference]) -> Result<Vec<i32>> {
        let mut out = vec![0; vrs.len()];
        self.call("fmi2GetInteger", |f, c| {
            // SAFETY: both buffers have `vrs.len()` elements; `out` is writable.
            unsafe { (f.get_integer)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
        })?;
        Ok(out)
    }

    fn set_integer(&mut self, vrs: &[ValueReference], values: &[i32]) -> Result<()> {
        self.check_lengths("fmi2SetInteger", vrs.len(), values.len())?;
        self.call("fmi2SetInteger", |f, c| {
            // SAFETY: both slices have `vrs.len()` elements.
            unsafe { (f.set_integer)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
        })?;
        Ok(())
    }

    fn get_boolean(&mut self, vrs: &[ValueReference]) -> Result<Vec<bool>> {
        let mut out: Vec<Fmi2Boolean> = vec![0; vrs.len()];
        self.call("fmi2GetBoolean", |f, c| {
            // SAFETY: both buffers have `vrs.len()` elements; `out` is writable.
            unsafe { (f.get_boolean)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
        })?;
        Ok(out.into_iter().map(|b| b != 0).collect())
    }

    fn set_boolean(&mut self, vrs: &[ValueReference], values: &[bool]) -> Result<()> {
        self.check_lengths("fmi2SetBoolean", vrs.len(), values.len())?;
        let raw: Vec<Fmi2Boolean> = values.iter().map(|&b| boolean(b)).collect();
        self.call("fmi2SetBoolean", |f, c| {
            // SAFETY: both slices have `vrs.len()` elements.
            unsafe { (f.set_boolean)(c, vrs.as_ptr(), vrs.len(), raw.as_ptr()) }
        })?;
        Ok(())
    }

    fn get_string(&mut self, vrs: &[ValueReference]) -> Result<Vec<String>> {
        let mut ptrs: Vec<Fmi2String> = vec![std::ptr::null(); vrs.len()];
        self.call("fmi2GetString", |f, c| {
            // SAFETY: both buffers have `vrs.len()` elements; `ptrs` is writable.
            unsafe { (f.get_string)(c, vrs.as_ptr(), vrs.len(), ptrs.as_mut_ptr()) }
        })?;
        self.handle.copy_strings("fmi2GetString", vrs, ptrs)
    }

    fn set_string(&mut self, vrs: &[ValueReference], values: &[&str]) -> Result<()> {
        self.check_lengths("fmi2SetString", vrs.len(), values.len())?;
        let ptrs = self.handle.c_strings(values, "string value")?;
        self.call("fmi2SetString", |f, c| {
            // SAFETY: `ptrs` holds `vrs.len()` C strings that outlive the call.
            unsafe { (f.set_string)(c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) }
        })?;
        Ok(())
    }
}

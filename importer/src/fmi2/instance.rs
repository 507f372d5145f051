//! What an FMI 2.0 Co-Simulation and Model Exchange instance share: fmi2Instantiate with the
//! callbacks, the calls of the common table (set-up, initialization, termination) and the
//! values ([`Values`]). [`super::Fmi2Slave`] and [`super::model_exchange::Fmi2Model`] add their
//! interface's calls on top.

use std::ffi::c_int;
use std::sync::Arc;

use super::ffi::common::{Functions, NAMES};
use super::ffi::{
    Fmi2Boolean, Fmi2CallbackFunctions, Fmi2Component, Fmi2String, Fmi2Type, boolean,
};
use super::logger::{self, LoggerEnv};
use crate::ValueReference;
use crate::error::{Result, Status};
use crate::handle::{self, Experiment, InstanceHandle, Names, plain_calls};
use crate::values::Values;

/// The FMI 2.0 spelling of the FMU-state names in messages.
static STATE_NAMES: Names = Names {
    get_fmu_state: "fmi2GetFMUstate",
    set_fmu_state: "fmi2SetFMUstate",
    free_fmu_state: "fmi2FreeFMUstate",
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize",
    serialize_fmu_state: "fmi2SerializeFMUstate",
    deserialize_fmu_state: "fmi2DeSerializeFMUstate",
    can_get_and_set_fmu_state: "canGetAndSetFMUstate",
    can_serialize_fmu_state: "canSerializeFMUstate",
};

/// What fmi2Instantiate needs besides the interface's `fmi2Type`.
pub(crate) type Setup<'a> = handle::Setup<'a, Functions>;

/// One FMI 2.0 instance of either interface. Dropping it calls fmi2FreeInstance.
pub(crate) struct Fmi2Instance {
    // First, so that fmi2FreeInstance runs while the callbacks still exist.
    handle: InstanceHandle,
    // Must outlive the component: the FMU may keep pointers to both.
    _callbacks: Box<Fmi2CallbackFunctions>,
    _env: Box<LoggerEnv>,
    functions: Functions,
}

// SAFETY: an FMI 2.0 instance may be used from any thread as long as calls are not concurrent;
// `&mut self` on every call guarantees that, and the log sink is behind a Mutex.
unsafe impl Send for Fmi2Instance {}

impl Fmi2Instance {
    /// fmi2Instantiate as `kind` (fmi2ModelExchange or fmi2CoSimulation).
    pub fn new(setup: Setup<'_>, kind: Fmi2Type) -> Result<Fmi2Instance> {
        let strings = setup.strings("guid", "resource location")?;
        let sink = setup.sink();
        let (functions, options) = (setup.functions, setup.options);
        let mut env = Box::new(LoggerEnv::new(Arc::as_ptr(&sink)));
        let callbacks = logger::callbacks(&mut env);
        // SAFETY: all strings are NUL-terminated and live across the call; the callbacks and
        // the logger environment are boxed and kept by the instance for its whole life.
        let component = unsafe {
            (functions.instantiate)(
                strings.name.as_ptr(),
                kind,
                strings.token.as_ptr(),
                strings.resources.as_ptr(),
                &*callbacks,
                boolean(options.visible),
                boolean(options.logging_on),
            )
        };
        let handle = InstanceHandle::new(
            component,
            NAMES.instantiate,
            setup.name,
            setup.description,
            sink,
            functions.shared(),
            &STATE_NAMES,
        )?;
        Ok(Fmi2Instance {
            handle,
            _callbacks: callbacks,
            _env: env,
            functions,
        })
    }

    pub fn handle(&self) -> &InstanceHandle {
        &self.handle
    }

    pub fn handle_mut(&mut self) -> &mut InstanceHandle {
        &mut self.handle
    }

    /// Runs one FMI call and turns its status into a `Result`.
    pub fn call(
        &self,
        function: &'static str,
        f: impl FnOnce(&Functions, Fmi2Component) -> c_int,
    ) -> Result<Status> {
        let functions = &self.functions;
        self.handle.call(function, |c| f(functions, c))
    }

    /// fmi2SetDebugLogging; an empty `categories` means all categories.
    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Result<()> {
        let f = self.functions.set_debug_logging;
        self.handle
            .set_debug_logging(NAMES.set_debug_logging, f, boolean(logging_on), categories)
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, experiment: Experiment) -> Result<()> {
        let f = self.functions.setup_experiment;
        self.handle
            .call_with_experiment(NAMES.setup_experiment, f, boolean, experiment)
    }

    plain_calls!(
        enter_initialization_mode,
        exit_initialization_mode,
        terminate,
        reset,
    );

    fn check_lengths(&self, function: &str, vrs: usize, values: usize) -> Result<()> {
        self.handle.check_lengths(function, vrs, values)
    }
}

impl Values for Fmi2Instance {
    /// fmi2GetReal into `out` (same length as `vrs`); no allocation, for tight loops.
    fn get_real_into(&mut self, vrs: &[ValueReference], out: &mut [f64]) -> Result<()> {
        self.check_lengths(NAMES.get_real, vrs.len(), out.len())?;
        self.call(NAMES.get_real, |f, c| {
            // SAFETY: both slices have `vrs.len()` elements; `out` is writable.
            unsafe { (f.get_real)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
        })?;
        Ok(())
    }

    fn set_real(&mut self, vrs: &[ValueReference], values: &[f64]) -> Result<()> {
        self.check_lengths(NAMES.set_real, vrs.len(), values.len())?;
        self.call(NAMES.set_real, |f, c| {
            // SAFETY: both slices have `vrs.len()` elements.
            unsafe { (f.set_real)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
        })?;
        Ok(())
    }

    fn get_integer(&mut self, vrs: &[ValueReference]) -> Result<Vec<i32>> {
        let mut out = vec![0; vrs.len()];
        self.call(NAMES.get_integer, |f, c| {
            // SAFETY: both buffers have `vrs.len()` elements; `out` is writable.
            unsafe { (f.get_integer)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
        })?;
        Ok(out)
    }

    fn set_integer(&mut self, vrs: &[ValueReference], values: &[i32]) -> Result<()> {
        self.check_lengths(NAMES.set_integer, vrs.len(), values.len())?;
        self.call(NAMES.set_integer, |f, c| {
            // SAFETY: both slices have `vrs.len()` elements.
            unsafe { (f.set_integer)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
        })?;
        Ok(())
    }

    fn get_boolean(&mut self, vrs: &[ValueReference]) -> Result<Vec<bool>> {
        let mut out: Vec<Fmi2Boolean> = vec![0; vrs.len()];
        self.call(NAMES.get_boolean, |f, c| {
            // SAFETY: both buffers have `vrs.len()` elements; `out` is writable.
            unsafe { (f.get_boolean)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
        })?;
        Ok(out.into_iter().map(|b| b != 0).collect())
    }

    fn set_boolean(&mut self, vrs: &[ValueReference], values: &[bool]) -> Result<()> {
        self.check_lengths(NAMES.set_boolean, vrs.len(), values.len())?;
        let raw: Vec<Fmi2Boolean> = values.iter().map(|&b| boolean(b)).collect();
        self.call(NAMES.set_boolean, |f, c| {
            // SAFETY: both slices have `vrs.len()` elements.
            unsafe { (f.set_boolean)(c, vrs.as_ptr(), vrs.len(), raw.as_ptr()) }
        })?;
        Ok(())
    }

    fn get_string(&mut self, vrs: &[ValueReference]) -> Result<Vec<String>> {
        let mut ptrs: Vec<Fmi2String> = vec![std::ptr::null(); vrs.len()];
        self.call(NAMES.get_string, |f, c| {
            // SAFETY: both buffers have `vrs.len()` elements; `ptrs` is writable.
            unsafe { (f.get_string)(c, vrs.as_ptr(), vrs.len(), ptrs.as_mut_ptr()) }
        })?;
        self.handle.copy_strings(NAMES.get_string, vrs, ptrs)
    }

    fn set_string(&mut self, vrs: &[ValueReference], values: &[&str]) -> Result<()> {
        self.check_lengths(NAMES.set_string, vrs.len(), values.len())?;
        let ptrs = self.handle.c_strings(values, "string value")?;
        self.call(NAMES.set_string, |f, c| {
            // SAFETY: `ptrs` holds `vrs.len()` C strings that outlive the call.
            unsafe { (f.set_string)(c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) }
        })?;
        Ok(())
    }
}

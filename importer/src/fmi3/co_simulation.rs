//! One FMI 3.0 Co-Simulation instance, the FMI 3.0 [`Slave`] behind [`crate::Instance`].
//!
//! It offers the FMI 2.0-shaped calls (so that every caller works unchanged) on top of the FMI
//! 3.0 ones: the experiment given to `setup_experiment` goes into fmi3EnterInitializationMode,
//! values are read with the getter of each variable's exact type, and with Event Mode in use the
//! event iteration after initialization and after a step that needs it runs automatically.

use std::collections::HashMap;
use std::ffi::c_int;
use std::sync::Arc;

use super::ffi::{Fmi3Instance, Fmi3String, Functions, OutBool};
use super::logger::{self, LogEnv};
use crate::ValueReference;
use crate::description::{Fmi3Type, ModelDescription};
use crate::error::{ImportError, Result, Status};
use crate::handle::{InstanceHandle, Names, cstring};
use crate::host::KeepAlive;
use crate::log::LogSink;
use crate::slave::{
    CoSimulationOptions, DiscreteStates, EventUpdate, InstanceOptions, Slave, StepOutcome,
};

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

/// Start, stop and tolerance for fmi3EnterInitializationMode.
#[derive(Debug, Clone, Copy)]
struct Experiment {
    tolerance: Option<f64>,
    start: f64,
    stop: Option<f64>,
}

/// The FMI 3.0 spelling of the names in messages.
static NAMES: Names = Names {
    get_fmu_state: "fmi3GetFMUState",
    set_fmu_state: "fmi3SetFMUState",
    free_fmu_state: "fmi3FreeFMUState",
    serialized_fmu_state_size: "fmi3SerializedFMUStateSize",
    serialize_fmu_state: "fmi3SerializeFMUState",
    deserialize_fmu_state: "fmi3DeserializeFMUState",
    can_get_and_set_fmu_state: "canGetAndSetFMUState",
    can_serialize_fmu_state: "canSerializeFMUState",
};

/// One FMI 3.0 instance. Dropping it calls fmi3FreeInstance.
pub struct Fmi3Slave {
    // First, so that fmi3FreeInstance runs while the log environment and the library exist.
    handle: InstanceHandle,
    functions: Functions,
    /// The exact type of every value reference the description declares.
    types: HashMap<ValueReference, Fmi3Type>,
    /// No Float32 variable: every Real access is one fmi3GetFloat64/SetFloat64 call.
    reals_are_float64: bool,
    /// No integer variable other than Int32: every Integer access is one Int32 call.
    integers_are_int32: bool,
    experiment: Experiment,
    options: CoSimulationOptions,
    terminated: bool,
    last_successful_time: f64,
    next_event_time: Option<f64>,
    // Must outlive the instance: the FMU keeps a pointer to it.
    _env: Box<LogEnv>,
    // Keeps the library loaded while the instance exists.
    _binary: KeepAlive,
}

// SAFETY: an FMI 3.0 instance may be used from any thread as long as calls are not concurrent;
// `&mut self` on every call guarantees that, and the log sink is behind a Mutex.
unsafe impl Send for Fmi3Slave {}

impl std::fmt::Debug for Fmi3Slave {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.handle.debug(f, "Fmi3Slave")
    }
}

fn flag(b: OutBool) -> bool {
    b != 0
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
        let c_name = cstring(name, "instance name", name)?;
        let c_token = cstring(&description.guid, "instantiation token", name)?;
        let c_resources = cstring(resource_path, "resource path", name)?;
        let sink = Arc::new(LogSink::new(options.echo_log));
        let mut env = Box::new(LogEnv::new(Arc::as_ptr(&sink), name));
        // SAFETY: all strings are NUL-terminated and live across the call; the environment is
        // boxed and kept by the instance for its whole life; no intermediate variables are
        // requested (NULL, 0) and no intermediate-update callback is given.
        let instance = unsafe {
            (functions.instantiate_co_simulation)(
                c_name.as_ptr(),
                c_token.as_ptr(),
                c_resources.as_ptr(),
                options.visible,
                options.logging_on,
                co_simulation.event_mode_used,
                co_simulation.early_return_allowed,
                std::ptr::null(),
                0,
                (&mut *env as *mut LogEnv).cast(),
                Some(logger::callback()),
                None,
            )
        };
        let handle = InstanceHandle::new(
            instance,
            "fmi3InstantiateCoSimulation",
            name,
            description.clone(),
            sink,
            functions.shared(),
            &NAMES,
        )?;
        let mut types = HashMap::with_capacity(description.variables.len());
        for v in &description.variables {
            if let Some(t) = v.fmi3_type {
                types.insert(v.value_reference, t);
            }
        }
        let reals_are_float64 = !types.values().any(|t| *t == Fmi3Type::Float32);
        let integers_are_int32 = !types.values().any(|t| {
            matches!(
                t,
                Fmi3Type::Int8
                    | Fmi3Type::UInt8
                    | Fmi3Type::Int16
                    | Fmi3Type::UInt16
                    | Fmi3Type::UInt32
                    | Fmi3Type::Int64
                    | Fmi3Type::UInt64
                    | Fmi3Type::Enumeration
            )
        });
        let start = description.default_experiment.start_time.unwrap_or(0.0);
        Ok(Fmi3Slave {
            handle,
            functions,
            types,
            reals_are_float64,
            integers_are_int32,
            experiment: Experiment {
                tolerance: None,
                start,
                stop: None,
            },
            options: co_simulation,
            terminated: false,
            last_successful_time: start,
            next_event_time: None,
            _env: env,
            _binary: binary,
        })
    }

    fn usage(&self, message: impl Into<String>) -> ImportError {
        self.handle.usage(message)
    }

    /// Runs one FMI call and turns its status into a `Result`.
    fn call(
        &mut self,
        function: &'static str,
        f: impl FnOnce(&Functions, Fmi3Instance) -> c_int,
    ) -> Result<Status> {
        let functions = &self.functions;
        self.handle.call(function, |c| f(functions, c))
    }

    fn terminated_error(&self, function: &'static str, time: f64) -> ImportError {
        ImportError::Terminated {
            function,
            instance: self.handle.name().to_string(),
            time,
            log: self.handle.last_messages(5),
        }
    }

    fn check_lengths(&self, function: &str, vrs: usize, values: usize) -> Result<()> {
        self.handle.check_lengths(function, vrs, values)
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
        let called = self.call("fmi3DoStep", |f, c| {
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
        self.call("fmi3EnterEventMode", |f, c| {
            // SAFETY: a live instance, no other arguments.
            unsafe { (f.enter_event_mode)(c) }
        })?;
        Ok(())
    }

    /// One fmi3UpdateDiscreteStates call.
    pub fn update_discrete_states(&mut self) -> Result<DiscreteStates> {
        self.require_event_mode()?;
        let (mut again, mut terminate, mut nominals, mut values, mut defined) =
            (0u8, 0u8, 0u8, 0u8, 0u8);
        let mut next = 0.0;
        self.call("fmi3UpdateDiscreteStates", |f, c| {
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
        let states = DiscreteStates {
            discrete_states_need_update: flag(again),
            terminate_simulation: flag(terminate),
            nominals_of_continuous_states_changed: flag(nominals),
            values_of_continuous_states_changed: flag(values),
            next_event_time: flag(defined).then_some(next),
        };
        self.terminated |= states.terminate_simulation;
        Ok(states)
    }

    pub fn enter_step_mode(&mut self) -> Result<()> {
        self.require_event_mode()?;
        self.call("fmi3EnterStepMode", |f, c| {
            // SAFETY: a live instance, no other arguments.
            unsafe { (f.enter_step_mode)(c) }
        })?;
        Ok(())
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

    // ----- values by value reference -----

    fn type_of(&self, vr: ValueReference, default: Fmi3Type) -> Fmi3Type {
        self.types.get(&vr).copied().unwrap_or(default)
    }

    /// Positions in `vrs` grouped by exact type (unknown references get `default`); one group
    /// of `default` when the model is known to have no other type of the family.
    fn group(
        &self,
        vrs: &[ValueReference],
        default: Fmi3Type,
        all_default: bool,
    ) -> Vec<(Fmi3Type, Vec<usize>)> {
        if all_default {
            return vec![(default, (0..vrs.len()).collect())];
        }
        let mut groups: Vec<(Fmi3Type, Vec<usize>)> = Vec::new();
        for (i, &vr) in vrs.iter().enumerate() {
            let t = self.type_of(vr, default);
            match groups.iter_mut().find(|(g, _)| *g == t) {
                Some((_, list)) => list.push(i),
                None => groups.push((t, vec![i])),
            }
        }
        groups
    }

    fn get_float64_raw(&mut self, vrs: &[ValueReference], out: &mut [f64]) -> Result<()> {
        self.call("fmi3GetFloat64", |f, c| {
            // SAFETY: both slices have `vrs.len()` elements (scalars: nValues = nvr).
            unsafe { (f.get_float64)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) }
        })?;
        Ok(())
    }

    fn get_float32_raw(&mut self, vrs: &[ValueReference]) -> Result<Vec<f32>> {
        let mut out = vec![0f32; vrs.len()];
        self.call("fmi3GetFloat32", |f, c| {
            // SAFETY: both buffers have `vrs.len()` elements; `out` is writable.
            unsafe { (f.get_float32)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) }
        })?;
        Ok(out)
    }

    fn wrong_family(&self, vrs: &[ValueReference], t: Fmi3Type, family: &str) -> ImportError {
        self.usage(format!(
            "value reference(s) {vrs:?} are {t} variables, not {family}"
        ))
    }
}

impl Slave for Fmi3Slave {
    fn handle(&self) -> &InstanceHandle {
        &self.handle
    }

    fn handle_mut(&mut self) -> &mut InstanceHandle {
        &mut self.handle
    }

    fn co_simulation_options(&self) -> CoSimulationOptions {
        self.options
    }

    fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Result<()> {
        let ptrs = self.handle.c_strings(categories, "log category")?;
        self.call("fmi3SetDebugLogging", |f, c| {
            // SAFETY: `ptrs` holds `ptrs.len()` valid C strings that outlive the call.
            unsafe { (f.set_debug_logging)(c, logging_on, ptrs.len(), ptrs.as_ptr()) }
        })?;
        Ok(())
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
        let e = self.experiment;
        self.call("fmi3EnterInitializationMode", |f, c| {
            // SAFETY: scalar arguments on a live instance.
            unsafe {
                (f.enter_initialization_mode)(
                    c,
                    e.tolerance.is_some(),
                    e.tolerance.unwrap_or(0.0),
                    e.start,
                    e.stop.is_some(),
                    e.stop.unwrap_or(0.0),
                )
            }
        })?;
        Ok(())
    }

    /// fmi3ExitInitializationMode; with Event Mode in use the FMU is then in Event Mode, so the
    /// event iteration runs and the instance enters Step Mode.
    fn exit_initialization_mode(&mut self) -> Result<()> {
        self.call("fmi3ExitInitializationMode", |f, c| {
            // SAFETY: a live instance, no other arguments.
            unsafe { (f.exit_initialization_mode)(c) }
        })?;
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
        self.call("fmi3Terminate", |f, c| {
            // SAFETY: a live instance, no other arguments.
            unsafe { (f.terminate)(c) }
        })?;
        Ok(())
    }

    fn reset(&mut self) -> Result<()> {
        self.call("fmi3Reset", |f, c| {
            // SAFETY: a live instance, no other arguments.
            unsafe { (f.reset)(c) }
        })?;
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

    /// Float64 (and Float32) values into `out`; no allocation when the model has no Float32.
    fn get_real_into(&mut self, vrs: &[ValueReference], out: &mut [f64]) -> Result<()> {
        self.check_lengths("fmi3GetFloat64", vrs.len(), out.len())?;
        if self.reals_are_float64 {
            return self.get_float64_raw(vrs, out);
        }
        for (t, positions) in self.group(vrs, Fmi3Type::Float64, false) {
            let sub: Vec<ValueReference> = positions.iter().map(|&i| vrs[i]).collect();
            match t {
                Fmi3Type::Float32 => {
                    let values = self.get_float32_raw(&sub)?;
                    for (&i, v) in positions.iter().zip(values) {
                        out[i] = f64::from(v);
                    }
                }
                Fmi3Type::Float64 => {
                    let mut values = vec![0.0; sub.len()];
                    self.get_float64_raw(&sub, &mut values)?;
                    for (&i, v) in positions.iter().zip(values) {
                        out[i] = v;
                    }
                }
                other => return Err(self.wrong_family(&sub, other, "Real")),
            }
        }
        Ok(())
    }

    fn set_real(&mut self, vrs: &[ValueReference], values: &[f64]) -> Result<()> {
        self.check_lengths("fmi3SetFloat64", vrs.len(), values.len())?;
        let groups = self.group(vrs, Fmi3Type::Float64, self.reals_are_float64);
        for (t, positions) in groups {
            let sub: Vec<ValueReference> = positions.iter().map(|&i| vrs[i]).collect();
            match t {
                Fmi3Type::Float64 => {
                    let v: Vec<f64> = positions.iter().map(|&i| values[i]).collect();
                    self.call("fmi3SetFloat64", |f, c| {
                        // SAFETY: both slices have `sub.len()` elements.
                        unsafe { (f.set_float64)(c, sub.as_ptr(), sub.len(), v.as_ptr(), v.len()) }
                    })?;
                }
                Fmi3Type::Float32 => {
                    let v: Vec<f32> = positions.iter().map(|&i| values[i] as f32).collect();
                    self.call("fmi3SetFloat32", |f, c| {
                        // SAFETY: both slices have `sub.len()` elements.
                        unsafe { (f.set_float32)(c, sub.as_ptr(), sub.len(), v.as_ptr(), v.len()) }
                    })?;
                }
                other => return Err(self.wrong_family(&sub, other, "Real")),
            }
        }
        Ok(())
    }

    fn get_integer(&mut self, vrs: &[ValueReference]) -> Result<Vec<i32>> {
        let mut out = vec![0i32; vrs.len()];
        let groups = self.group(vrs, Fmi3Type::Int32, self.integers_are_int32);
        macro_rules! get_as {
            ($getter:ident, $name:literal, $t:ty, $sub:expr, $positions:expr) => {{
                let sub: &Vec<ValueReference> = $sub;
                let mut values: Vec<$t> = vec![Default::default(); sub.len()];
                self.call($name, |f, c| {
                    // SAFETY: both buffers have `sub.len()` elements; `values` is writable.
                    unsafe {
                        (f.$getter)(c, sub.as_ptr(), sub.len(), values.as_mut_ptr(), values.len())
                    }
                })?;
                for ((&i, v), vr) in $positions.iter().zip(values).zip(sub) {
                    out[i] = i32::try_from(v).map_err(|_| {
                        self.usage(format!(
                            "value reference {vr} holds {v}, outside the 32-bit range of get_integer"
                        ))
                    })?;
                }
            }};
        }
        for (t, positions) in groups {
            let sub: Vec<ValueReference> = positions.iter().map(|&i| vrs[i]).collect();
            match t {
                Fmi3Type::Int32 => {
                    let mut values = vec![0i32; sub.len()];
                    self.call("fmi3GetInt32", |f, c| {
                        // SAFETY: both buffers have `sub.len()` elements.
                        unsafe {
                            (f.get_int32)(
                                c,
                                sub.as_ptr(),
                                sub.len(),
                                values.as_mut_ptr(),
                                values.len(),
                            )
                        }
                    })?;
                    for (&i, v) in positions.iter().zip(values) {
                        out[i] = v;
                    }
                }
                Fmi3Type::Int8 => get_as!(get_int8, "fmi3GetInt8", i8, &sub, positions),
                Fmi3Type::UInt8 => get_as!(get_uint8, "fmi3GetUInt8", u8, &sub, positions),
                Fmi3Type::Int16 => get_as!(get_int16, "fmi3GetInt16", i16, &sub, positions),
                Fmi3Type::UInt16 => get_as!(get_uint16, "fmi3GetUInt16", u16, &sub, positions),
                Fmi3Type::UInt32 => get_as!(get_uint32, "fmi3GetUInt32", u32, &sub, positions),
                Fmi3Type::Int64 | Fmi3Type::Enumeration => {
                    get_as!(get_int64, "fmi3GetInt64", i64, &sub, positions)
                }
                Fmi3Type::UInt64 => get_as!(get_uint64, "fmi3GetUInt64", u64, &sub, positions),
                other => return Err(self.wrong_family(&sub, other, "Integer")),
            }
        }
        Ok(out)
    }

    fn set_integer(&mut self, vrs: &[ValueReference], values: &[i32]) -> Result<()> {
        self.check_lengths("fmi3SetInt32", vrs.len(), values.len())?;
        let groups = self.group(vrs, Fmi3Type::Int32, self.integers_are_int32);
        macro_rules! set_as {
            ($setter:ident, $name:literal, $t:ty, $sub:expr, $positions:expr) => {{
                let sub: &Vec<ValueReference> = $sub;
                let mut v: Vec<$t> = Vec::with_capacity(sub.len());
                for (&i, vr) in $positions.iter().zip(sub) {
                    v.push(<$t>::try_from(values[i]).map_err(|_| {
                        self.usage(format!(
                            "value {} does not fit value reference {vr} ({})",
                            values[i],
                            stringify!($t)
                        ))
                    })?);
                }
                self.call($name, |f, c| {
                    // SAFETY: both slices have `sub.len()` elements.
                    unsafe { (f.$setter)(c, sub.as_ptr(), sub.len(), v.as_ptr(), v.len()) }
                })?;
            }};
        }
        for (t, positions) in groups {
            let sub: Vec<ValueReference> = positions.iter().map(|&i| vrs[i]).collect();
            match t {
                Fmi3Type::Int32 => set_as!(set_int32, "fmi3SetInt32", i32, &sub, positions),
                Fmi3Type::Int8 => set_as!(set_int8, "fmi3SetInt8", i8, &sub, positions),
                Fmi3Type::UInt8 => set_as!(set_uint8, "fmi3SetUInt8", u8, &sub, positions),
                Fmi3Type::Int16 => set_as!(set_int16, "fmi3SetInt16", i16, &sub, positions),
                Fmi3Type::UInt16 => set_as!(set_uint16, "fmi3SetUInt16", u16, &sub, positions),
                Fmi3Type::UInt32 => set_as!(set_uint32, "fmi3SetUInt32", u32, &sub, positions),
                Fmi3Type::Int64 | Fmi3Type::Enumeration => {
                    set_as!(set_int64, "fmi3SetInt64", i64, &sub, positions)
                }
                Fmi3Type::UInt64 => set_as!(set_uint64, "fmi3SetUInt64", u64, &sub, positions),
                other => return Err(self.wrong_family(&sub, other, "Integer")),
            }
        }
        Ok(())
    }

    fn get_boolean(&mut self, vrs: &[ValueReference]) -> Result<Vec<bool>> {
        let mut out: Vec<OutBool> = vec![0; vrs.len()];
        self.call("fmi3GetBoolean", |f, c| {
            // SAFETY: both buffers have `vrs.len()` elements; `out` is writable bytes, the size
            // and alignment of C bool.
            unsafe { (f.get_boolean)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) }
        })?;
        Ok(out.into_iter().map(flag).collect())
    }

    fn set_boolean(&mut self, vrs: &[ValueReference], values: &[bool]) -> Result<()> {
        self.check_lengths("fmi3SetBoolean", vrs.len(), values.len())?;
        self.call("fmi3SetBoolean", |f, c| {
            // SAFETY: both slices have `vrs.len()` elements; Rust bool is C bool.
            unsafe { (f.set_boolean)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) }
        })?;
        Ok(())
    }

    fn get_string(&mut self, vrs: &[ValueReference]) -> Result<Vec<String>> {
        let mut ptrs: Vec<Fmi3String> = vec![std::ptr::null(); vrs.len()];
        self.call("fmi3GetString", |f, c| {
            // SAFETY: both buffers have `vrs.len()` elements; `ptrs` is writable.
            unsafe { (f.get_string)(c, vrs.as_ptr(), vrs.len(), ptrs.as_mut_ptr(), ptrs.len()) }
        })?;
        self.handle.copy_strings("fmi3GetString", vrs, ptrs)
    }

    fn set_string(&mut self, vrs: &[ValueReference], values: &[&str]) -> Result<()> {
        self.check_lengths("fmi3SetString", vrs.len(), values.len())?;
        let ptrs = self.handle.c_strings(values, "string value")?;
        self.call("fmi3SetString", |f, c| {
            // SAFETY: `ptrs` holds `vrs.len()` C strings that outlive the call.
            unsafe { (f.set_string)(c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr(), ptrs.len()) }
        })?;
        Ok(())
    }
}

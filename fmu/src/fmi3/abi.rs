//! The FMI 3.0 C ABI over [`Instance`]: pointer checks, conversions, panics caught.
//!
//! Each function here is called by the `#[unsafe(no_mangle)]` symbol that
//! [`crate::export_fmi3!`] emits for a model. They check what C can get wrong (NULL pointers
//! with a non-zero count, array sizes, a state pointer this instance never issued), map the
//! FMI 3.0 types onto the model's (Enumeration variables are Int64 in FMI 3.0 and `i32` in the
//! model; `fmi3Boolean` is a byte), serve the variables FMI 3.0 adds (`time`, the event
//! indicators) and leave every FMI rule to the instance. Every entry point runs inside
//! `catch_unwind`: a panic becomes `fmi3Error` with a logged message, never an abort of the
//! host.

use super::types::*;
use crate::description::{self, Fmi3Vars, Phase, type_name3};
use crate::ffi::{
    self, FmuStates, Wrapper, category_cstr, null_arg, slice, slice_mut, str_arg, to_cstring,
};
use crate::instance::{Api, Direction, Instance, Interface, Lifecycle, StepInfo};
use crate::log::{Category, LogSink, Status};
use crate::model::{Access, Model};
use std::ffi::{c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// What an `fmi3Instance` points to.
pub struct InstanceData<M: Model> {
    pub inst: Instance<M>,
    states: FmuStates<M>,
    vars: Fmi3Vars,
    /// Co-Simulation: the host's intermediate-update callback, if it gave one.
    intermediate_update: Fmi3IntermediateUpdateCallback,
    /// `instanceEnvironment`, kept as an address: it is only ever passed back to the host.
    env: usize,
}

impl<M: Model> Wrapper<M> for InstanceData<M> {
    fn instance(&mut self) -> &mut Instance<M> {
        &mut self.inst
    }
}

/// Forwards messages to the host's `logMessage` callback.
struct HostLogger {
    log: unsafe extern "C" fn(Fmi3InstanceEnvironment, Fmi3Status, Fmi3String, Fmi3String),
    env: usize,
}

/// Drops messages (the host passed no `logMessage`).
struct Silent;

impl LogSink for Silent {
    fn emit(&mut self, _: Status, _: Category, _: &str) {}
}

impl LogSink for HostLogger {
    fn emit(&mut self, status: Status, category: Category, message: &str) {
        let msg = to_cstring(message);
        // SAFETY: the callback was provided by the host at instantiation and must stay valid
        // for the instance's lifetime (FMI 3.0, fmi3LogMessageCallback); both strings are
        // NUL-terminated and alive for the call.
        unsafe {
            (self.log)(
                self.env as *mut c_void,
                status_code(status),
                category_cstr(category).as_ptr(),
                msg.as_ptr(),
            );
        }
    }
}

fn sink(log: Fmi3LogMessageCallback, env: Fmi3InstanceEnvironment) -> Box<dyn LogSink> {
    match log {
        Some(log) => Box::new(HostLogger {
            log,
            env: env as usize,
        }),
        None => Box::new(Silent),
    }
}

/// Runs `f` on the instance behind `c`, mapping a panic to `fmi3Error`.
///
/// # Safety
/// `c` must be NULL or a pointer returned by an instantiate function of `M` and not yet freed.
unsafe fn with<M: Model>(
    c: Fmi3Instance,
    call: &str,
    f: impl FnOnce(&mut InstanceData<M>) -> Status,
) -> Fmi3Status {
    // SAFETY: `c` per this function's contract.
    match unsafe { ffi::guarded(c, call, f) } {
        Some(s) => status_code(s),
        None => FMI3_ERROR,
    }
}

pub fn get_version() -> *const c_char {
    c"3.0".as_ptr()
}

/// What `fmi3InstantiateCoSimulation` adds to the common arguments.
pub struct CoSimulationOptions<'a> {
    pub event_mode_used: bool,
    pub early_return_allowed: bool,
    pub required_intermediate_variables: &'a [Fmi3ValueReference],
    pub intermediate_update: Fmi3IntermediateUpdateCallback,
}

/// The common part of the instantiate functions; `cs` is `None` for Model Exchange.
///
/// # Safety
/// Strings NUL-terminated or NULL; `log` NULL or a valid callback.
unsafe fn instantiate<M: Model>(
    call: &str,
    instance_name: Fmi3String,
    token: Fmi3String,
    logging_on: Fmi3Boolean,
    env: Fmi3InstanceEnvironment,
    log: Fmi3LogMessageCallback,
    cs: Option<CoSimulationOptions>,
) -> Fmi3Instance {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let refuse = |msg: String| {
            sink(log, env).emit(Status::Error, Category::StatusError, &msg);
            std::ptr::null_mut()
        };
        // SAFETY: instanceName is NULL or a NUL-terminated string (FMI contract).
        let name = match unsafe { str_arg(instance_name) } {
            Some(n) if !n.is_empty() => n,
            _ => return refuse(format!("{call}: instanceName is NULL, empty or not UTF-8")),
        };
        let expected = match description::checked_token::<M>() {
            Ok(t) => t,
            Err(msg) => {
                return refuse(format!("{call}: inconsistent model declarations: {msg}"));
            }
        };
        // SAFETY: instantiationToken is NULL or a NUL-terminated string (FMI contract).
        match unsafe { str_arg(token) } {
            Some(t) if t == expected => {}
            Some(t) => {
                return refuse(format!(
                    "{call}: instantiationToken \"{t}\" does not match this FMU's {expected}: the modelDescription.xml belongs to another build"
                ));
            }
            None => return refuse(format!("{call}: instantiationToken is NULL")),
        }
        let vars = match description::fmi3_vars::<M>() {
            Ok(v) => v,
            Err(msg) => {
                return refuse(format!("{call}: inconsistent model declarations: {msg}"));
            }
        };
        let interface = if cs.is_some() {
            Interface::CoSimulation
        } else {
            Interface::ModelExchange
        };
        if let Some(o) = &cs {
            if let Some(vr) = o.required_intermediate_variables.first() {
                return refuse(format!(
                    "{call}: requiredIntermediateVariables lists value reference {vr}, but no variable of {} has intermediateUpdate=\"true\"",
                    M::INFO.name
                ));
            }
        }
        let mut inst = match Instance::<M>::create(
            name,
            interface,
            Api::Fmi3,
            logging_on != FMI3_FALSE,
            sink(log, env),
        ) {
            Ok(i) => i,
            Err(msg) => {
                return refuse(format!("{call}: inconsistent model declarations: {msg}"));
            }
        };
        let intermediate_update = match &cs {
            Some(o) => {
                inst.set_co_simulation_options(o.event_mode_used, o.early_return_allowed);
                o.intermediate_update
            }
            None => None,
        };
        let wrapper = InstanceData {
            inst,
            states: FmuStates::default(),
            vars,
            intermediate_update,
            env: env as usize,
        };
        ffi::Handle::into_raw(wrapper, sink(log, env))
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi3InstantiateModelExchange`.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn instantiate_model_exchange<M: Model>(
    instance_name: Fmi3String,
    token: Fmi3String,
    _resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    env: Fmi3InstanceEnvironment,
    log: Fmi3LogMessageCallback,
) -> Fmi3Instance {
    // SAFETY: arguments per this function's contract.
    unsafe {
        instantiate::<M>(
            "fmi3InstantiateModelExchange",
            instance_name,
            token,
            logging_on,
            env,
            log,
            None,
        )
    }
}

/// `fmi3InstantiateCoSimulation`.
///
/// # Safety
/// FMI 3.0 pointer contract.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: Fmi3String,
    token: Fmi3String,
    _resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    event_mode_used: Fmi3Boolean,
    early_return_allowed: Fmi3Boolean,
    required: *const Fmi3ValueReference,
    n_required: usize,
    env: Fmi3InstanceEnvironment,
    log: Fmi3LogMessageCallback,
    intermediate_update: Fmi3IntermediateUpdateCallback,
) -> Fmi3Instance {
    let call = "fmi3InstantiateCoSimulation";
    // SAFETY: `required` holds n_required value references (FMI contract).
    let Some(required) = (unsafe { slice(required, n_required) }) else {
        sink(log, env).emit(
            Status::Error,
            Category::StatusError,
            &format!(
                "{call}: requiredIntermediateVariables is NULL but {n_required} were announced"
            ),
        );
        return std::ptr::null_mut();
    };
    let options = CoSimulationOptions {
        event_mode_used: event_mode_used != FMI3_FALSE,
        early_return_allowed: early_return_allowed != FMI3_FALSE,
        required_intermediate_variables: required,
        intermediate_update,
    };
    // SAFETY: arguments per this function's contract.
    unsafe {
        instantiate::<M>(
            call,
            instance_name,
            token,
            logging_on,
            env,
            log,
            Some(options),
        )
    }
}

/// `fmi3InstantiateScheduledExecution`: refused (the description has no
/// `<ScheduledExecution>`), with the reason logged.
pub fn instantiate_scheduled_execution<M: Model>(
    env: Fmi3InstanceEnvironment,
    log: Fmi3LogMessageCallback,
) -> Fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        sink(log, env).emit(
            Status::Error,
            Category::StatusError,
            &format!(
                "fmi3InstantiateScheduledExecution: {} does not support Scheduled Execution (its modelDescription.xml has no <ScheduledExecution>); instantiate it for Model Exchange or Co-Simulation",
                M::INFO.name
            ),
        );
    }));
    std::ptr::null_mut()
}

/// # Safety
/// `c` NULL or a live instance of `M`; it must not be used afterwards.
pub unsafe fn free_instance<M: Model>(c: Fmi3Instance) {
    // SAFETY: per this function's contract; instances are handles of `InstanceData<M>`.
    unsafe { ffi::free_handle::<InstanceData<M>>(c, "fmi3FreeInstance") }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi3Instance,
    logging_on: Fmi3Boolean,
    n: usize,
    categories: *const Fmi3String,
) -> Fmi3Status {
    let call = "fmi3SetDebugLogging";
    let on = logging_on != FMI3_FALSE;
    // SAFETY: categories holds n string pointers (FMI contract).
    let body = |w: &mut InstanceData<M>| unsafe {
        ffi::set_debug_logging(&mut w.inst, call, on, n, categories)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// `fmi3EnterInitializationMode`: the experiment (FMI 2.0's `fmi2SetupExperiment`) and the
/// mode change in one call.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: Fmi3Instance,
    tolerance_defined: Fmi3Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi3Boolean,
    stop_time: f64,
) -> Fmi3Status {
    let body = |w: &mut InstanceData<M>| {
        let s = w.inst.setup_experiment(
            (tolerance_defined != FMI3_FALSE).then_some(tolerance),
            start_time,
            (stop_time_defined != FMI3_FALSE).then_some(stop_time),
        );
        if s > Status::Warning {
            return s;
        }
        s.max(w.inst.enter_initialization_mode())
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, "fmi3EnterInitializationMode", body) }
}

/// Lifecycle calls without arguments.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn lifecycle_call<M: Model>(
    c: Fmi3Instance,
    call: &str,
    f: fn(&mut Instance<M>) -> Status,
) -> Fmi3Status {
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, |w| f(&mut w.inst)) }
}

/// A function of the standard this FMU exports but does not provide: `fmi3Error` with the
/// reason logged.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn unsupported<M: Model>(c: Fmi3Instance, call: &str, why: &str) -> Fmi3Status {
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, |w| w.inst.unsupported(call, why)) }
}

impl<M: Model> InstanceData<M> {
    /// What value reference `vr` is, for messages: `"m (value reference 0, Float64)"`.
    fn describe(&self, vr: u32) -> String {
        let layout = &self.vars.layout;
        let vars = self.inst.variables();
        if let Some(v) = vars.get(vr as usize) {
            format!(
                "{} (value reference {vr}, {})",
                v.name,
                type_name3(&v.access)
            )
        } else if let Some(i) = layout.derivative_of(vr) {
            let state = vars
                .get(layout.state_vrs[i] as usize)
                .map_or("?", |v| v.name);
            format!("der({state}) (value reference {vr}, Float64)")
        } else if vr == self.vars.time_vr {
            format!("{} (value reference {vr}, Float64)", self.vars.time_name)
        } else if let Some(i) = self.vars.indicator_of(vr) {
            format!(
                "{} (value reference {vr}, Float64)",
                self.vars.indicator_names[i]
            )
        } else {
            format!(
                "value reference {vr}, which is unknown (the model has {} variables)",
                self.vars.n_total()
            )
        }
    }

    /// Rejects value references that are not variables of the model at all, or that FMI 3.0
    /// adds (time, event indicators) for calls that do not serve those.
    fn check_declared(&mut self, call: &str, vrs: &[u32]) -> Result<(), Status> {
        let limit = self.vars.layout.n_total();
        if let Some(&vr) = vrs.iter().find(|&&vr| vr as usize >= limit) {
            let what = self.describe(vr);
            let msg = if (vr as usize) < self.vars.n_total() {
                format!("{call}: {what} cannot be accessed with this function")
            } else {
                format!("{call}: {what}")
            };
            return Err(self.inst.fail(Status::Error, msg));
        }
        Ok(())
    }

    fn check_counts(&mut self, call: &str, n_vr: usize, n_values: usize) -> Result<(), Status> {
        if n_vr == n_values {
            Ok(())
        } else {
            Err(self.inst.fail(
                Status::Error,
                format!(
                    "{call}: {n_vr} value references but nValues = {n_values} (every variable of this FMU is a scalar)"
                ),
            ))
        }
    }
}

/// The `(value references, values)` slices of a getter, after the count checks.
///
/// # Safety
/// FMI 3.0 pointer contract for `vr`/`n_vr` and `values`/`n_values`.
unsafe fn get_args<'a, M: Model, T>(
    w: &mut InstanceData<M>,
    call: &str,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *mut T,
    n_values: usize,
) -> Result<(&'a [u32], &'a mut [T]), Status> {
    w.check_counts(call, n_vr, n_values)?;
    // SAFETY: vr holds n_vr value references (FMI contract).
    let Some(vrs) = (unsafe { slice(vr, n_vr) }) else {
        return Err(null_arg(&mut w.inst, call, "valueReferences", n_vr));
    };
    // SAFETY: values has room for n_values values (FMI contract).
    let Some(out) = (unsafe { slice_mut(values, n_values) }) else {
        return Err(null_arg(&mut w.inst, call, "values", n_values));
    };
    Ok((vrs, out))
}

/// The `(value references, values)` slices of a setter, after the count checks.
///
/// # Safety
/// FMI 3.0 pointer contract for `vr`/`n_vr` and `values`/`n_values`.
unsafe fn set_args<'a, M: Model, T>(
    w: &mut InstanceData<M>,
    call: &str,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *const T,
    n_values: usize,
) -> Result<(&'a [u32], &'a [T]), Status> {
    w.check_counts(call, n_vr, n_values)?;
    // SAFETY: vr holds n_vr value references (FMI contract).
    let Some(vrs) = (unsafe { slice(vr, n_vr) }) else {
        return Err(null_arg(&mut w.inst, call, "valueReferences", n_vr));
    };
    // SAFETY: values holds n_values values (FMI contract).
    let Some(vals) = (unsafe { slice(values, n_values) }) else {
        return Err(null_arg(&mut w.inst, call, "values", n_values));
    };
    Ok((vrs, vals))
}

/// `fmi3GetFloat64`: declared Real variables and state derivatives through the instance;
/// `time` and the event indicators served here.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn get_float64<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *mut f64,
    n_values: usize,
) -> Fmi3Status {
    let call = "fmi3GetFloat64";
    let body = |w: &mut InstanceData<M>| {
        // SAFETY: pointer contract of this function.
        let (vrs, out) = match unsafe { get_args(w, call, vr, n_vr, values, n_values) } {
            Ok(a) => a,
            Err(s) => return s,
        };
        let limit = w.vars.layout.n_total();
        if vrs.iter().all(|&v| (v as usize) < limit) {
            return w.inst.get(vrs, out);
        }
        if let Some(&bad) = vrs.iter().find(|&&v| v as usize >= w.vars.n_total()) {
            let what = w.describe(bad);
            return w.inst.fail(Status::Error, format!("{call}: {what}"));
        }
        // Lifecycle check (and trace) of the instance's own getter, then the parts.
        let s = w.inst.get::<f64>(&[], &mut []);
        if s > Status::Warning {
            return s;
        }
        let (own, own_idx): (Vec<u32>, Vec<usize>) = vrs
            .iter()
            .enumerate()
            .filter(|(_, v)| (**v as usize) < limit)
            .map(|(i, v)| (*v, i))
            .unzip();
        let mut own_out = vec![0.0; own.len()];
        let s = w.inst.get(&own, &mut own_out);
        if s > Status::Warning {
            return s;
        }
        let mut z = Vec::new();
        if vrs.iter().any(|&v| w.vars.indicator_of(v).is_some()) {
            z = vec![0.0; w.vars.n_indicators];
            let si = w.inst.read_event_indicators(call, &mut z);
            if si > Status::Warning {
                return si;
            }
        }
        for (i, &k) in own_idx.iter().enumerate() {
            out[k] = own_out[i];
        }
        for (o, &v) in out.iter_mut().zip(vrs) {
            if v == w.vars.time_vr {
                *o = w.inst.time();
            } else if let Some(i) = w.vars.indicator_of(v) {
                *o = z[i];
            }
        }
        s
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn set_float64<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *const f64,
    n_values: usize,
) -> Fmi3Status {
    let call = "fmi3SetFloat64";
    let body = |w: &mut InstanceData<M>| {
        // SAFETY: pointer contract of this function.
        let (vrs, vals) = match unsafe { set_args(w, call, vr, n_vr, values, n_values) } {
            Ok(a) => a,
            Err(s) => return s,
        };
        if let Some(&v) = vrs.iter().find(|&&v| v as usize >= w.vars.layout.n_total()) {
            let what = w.describe(v);
            let msg = if v == w.vars.time_vr {
                format!(
                    "{call}: {what} is the independent variable; time is set with fmi3SetTime (Model Exchange) or advanced by fmi3DoStep"
                )
            } else if w.vars.indicator_of(v).is_some() {
                format!(
                    "{call}: {what} is an event indicator; it is computed by the model and cannot be set"
                )
            } else {
                format!("{call}: {what}")
            };
            return w.inst.fail(Status::Error, msg);
        }
        w.inst.set(vrs, vals)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// Whether value reference `vr` of `w` is an enumeration (FMI 3.0: accessed as Int64).
fn is_enumeration<M: Model>(w: &InstanceData<M>, vr: u32) -> bool {
    matches!(
        w.inst.variables().get(vr as usize).map(|v| &v.access),
        Some(Access::Enumeration(..))
    )
}

/// Integer (not enumeration) variables only: FMI 3.0 reads enumerations as Int64.
fn check_int32<M: Model>(w: &mut InstanceData<M>, call: &str, vrs: &[u32]) -> Result<(), Status> {
    w.check_declared(call, vrs)?;
    if let Some(&vr) = vrs.iter().find(|&&vr| is_enumeration(w, vr)) {
        let what = w.describe(vr);
        let io = if call.contains("Get") {
            "fmi3GetInt64"
        } else {
            "fmi3SetInt64"
        };
        return Err(w.inst.fail(
            Status::Error,
            format!("{call}: {what} is an enumeration; FMI 3.0 accesses enumerations with {io}"),
        ));
    }
    Ok(())
}

/// Enumeration variables only: the only Int64 variables of this FMU.
fn check_int64<M: Model>(w: &mut InstanceData<M>, call: &str, vrs: &[u32]) -> Result<(), Status> {
    w.check_declared(call, vrs)?;
    if let Some(&vr) = vrs.iter().find(|&&vr| !is_enumeration(w, vr)) {
        let what = w.describe(vr);
        return Err(w.inst.fail(
            Status::Error,
            format!("{call}: {what} is not an Enumeration; this FMU's only Int64-accessed variables are its enumerations"),
        ));
    }
    Ok(())
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn get_int32<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *mut i32,
    n_values: usize,
) -> Fmi3Status {
    let call = "fmi3GetInt32";
    let body = |w: &mut InstanceData<M>| {
        // SAFETY: pointer contract of this function.
        let (vrs, out) = match unsafe { get_args(w, call, vr, n_vr, values, n_values) } {
            Ok(a) => a,
            Err(s) => return s,
        };
        if let Err(s) = check_int32(w, call, vrs) {
            return s;
        }
        w.inst.get(vrs, out)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn set_int32<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *const i32,
    n_values: usize,
) -> Fmi3Status {
    let call = "fmi3SetInt32";
    let body = |w: &mut InstanceData<M>| {
        // SAFETY: pointer contract of this function.
        let (vrs, vals) = match unsafe { set_args(w, call, vr, n_vr, values, n_values) } {
            Ok(a) => a,
            Err(s) => return s,
        };
        if let Err(s) = check_int32(w, call, vrs) {
            return s;
        }
        w.inst.set(vrs, vals)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// `fmi3GetInt64`: the enumerations, widened from the model's `i32`.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn get_int64<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *mut i64,
    n_values: usize,
) -> Fmi3Status {
    let call = "fmi3GetInt64";
    let body = |w: &mut InstanceData<M>| {
        // SAFETY: pointer contract of this function.
        let (vrs, out) = match unsafe { get_args(w, call, vr, n_vr, values, n_values) } {
            Ok(a) => a,
            Err(s) => return s,
        };
        if let Err(s) = check_int64(w, call, vrs) {
            return s;
        }
        let mut narrow = vec![0i32; vrs.len()];
        let s = w.inst.get_as(call, vrs, &mut narrow);
        if s <= Status::Warning {
            for (o, &v) in out.iter_mut().zip(&narrow) {
                *o = i64::from(v);
            }
        }
        s
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// `fmi3SetInt64`: the enumerations, narrowed to the model's `i32` after a range check (the
/// instance then checks the value against the items).
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn set_int64<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *const i64,
    n_values: usize,
) -> Fmi3Status {
    let call = "fmi3SetInt64";
    let body = |w: &mut InstanceData<M>| {
        // SAFETY: pointer contract of this function.
        let (vrs, vals) = match unsafe { set_args(w, call, vr, n_vr, values, n_values) } {
            Ok(a) => a,
            Err(s) => return s,
        };
        if let Err(s) = check_int64(w, call, vrs) {
            return s;
        }
        let mut narrow = Vec::with_capacity(vals.len());
        for (&v, &r) in vals.iter().zip(vrs) {
            match i32::try_from(v) {
                Ok(x) => narrow.push(x),
                Err(_) => {
                    let what = w.describe(r);
                    let items = match w.inst.variables().get(r as usize).map(|v| &v.access) {
                        Some(Access::Enumeration(_, ty)) => ty
                            .items
                            .iter()
                            .map(|(n, val, _)| format!("{val} ({n})"))
                            .collect::<Vec<_>>()
                            .join(", "),
                        _ => String::new(),
                    };
                    return w.inst.fail(
                        Status::Error,
                        format!("{call}: value {v} for {what} is not an item of its enumeration: allowed are {items}"),
                    );
                }
            }
        }
        w.inst.set_as(call, vrs, &narrow)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn get_boolean<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *mut Fmi3Boolean,
    n_values: usize,
) -> Fmi3Status {
    let call = "fmi3GetBoolean";
    let body = |w: &mut InstanceData<M>| {
        // SAFETY: pointer contract of this function.
        let (vrs, out) = match unsafe { get_args(w, call, vr, n_vr, values, n_values) } {
            Ok(a) => a,
            Err(s) => return s,
        };
        if let Err(s) = w.check_declared(call, vrs) {
            return s;
        }
        let mut b = vec![false; vrs.len()];
        let s = w.inst.get(vrs, &mut b);
        if s <= Status::Warning {
            for (o, &v) in out.iter_mut().zip(&b) {
                *o = boolean(v);
            }
        }
        s
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn set_boolean<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *const Fmi3Boolean,
    n_values: usize,
) -> Fmi3Status {
    let call = "fmi3SetBoolean";
    let body = |w: &mut InstanceData<M>| {
        // SAFETY: pointer contract of this function.
        let (vrs, vals) = match unsafe { set_args(w, call, vr, n_vr, values, n_values) } {
            Ok(a) => a,
            Err(s) => return s,
        };
        if let Err(s) = w.check_declared(call, vrs) {
            return s;
        }
        let b: Vec<bool> = vals.iter().map(|&v| v != FMI3_FALSE).collect();
        w.inst.set(vrs, &b)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// Getters and setters of types the model has no variables of (Float32, the other integer
/// widths, String, Binary, Clock): nothing to do for `n == 0`, otherwise an error naming what
/// each value reference is.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn no_variables<M: Model>(
    c: Fmi3Instance,
    call: &str,
    direction: Direction,
    type_label: &str,
    vr: *const Fmi3ValueReference,
    n: usize,
) -> Fmi3Status {
    let body = |w: &mut InstanceData<M>| {
        // The state first: a call the state does not allow is refused even when empty.
        if let Err(s) = w.inst.require_values(call, direction) {
            return s;
        }
        // SAFETY: vr holds n value references (FMI contract).
        match unsafe { slice(vr, n) } {
            None => null_arg(&mut w.inst, call, "valueReferences", n),
            Some([]) => Status::Ok,
            Some(vrs) => {
                let what: Vec<String> = vrs.iter().map(|&v| w.describe(v)).collect();
                w.inst.fail(
                    Status::Error,
                    format!(
                        "{call}: {} has no {type_label} variables; asked for {}",
                        M::INFO.name,
                        what.join(", ")
                    ),
                )
            }
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn get_fmu_state<M: Model>(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    let call = "fmi3GetFMUState";
    // SAFETY: `state` NULL or a state slot (FMI contract).
    let body = |w: &mut InstanceData<M>| unsafe {
        ffi::get_fmu_state(&mut w.inst, &mut w.states, call, state)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn set_fmu_state<M: Model>(c: Fmi3Instance, state: Fmi3FmuState) -> Fmi3Status {
    let call = "fmi3SetFMUState";
    let body =
        |w: &mut InstanceData<M>| ffi::set_fmu_state(&mut w.inst, &mut w.states, call, state);
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn free_fmu_state<M: Model>(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    let call = "fmi3FreeFMUState";
    // SAFETY: `state` NULL or a state slot (FMI contract).
    let body = |w: &mut InstanceData<M>| unsafe {
        ffi::free_fmu_state(&mut w.inst, &mut w.states, call, state)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    size: *mut usize,
) -> Fmi3Status {
    let call = "fmi3SerializedFMUStateSize";
    // SAFETY: `size` NULL or writable (FMI contract).
    let body = |w: &mut InstanceData<M>| unsafe {
        ffi::serialized_fmu_state_size(&mut w.inst, &mut w.states, call, state, size)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    out: *mut Fmi3Byte,
    size: usize,
) -> Fmi3Status {
    let call = "fmi3SerializeFMUState";
    // SAFETY: `out` has room for `size` bytes (FMI contract).
    let body = |w: &mut InstanceData<M>| unsafe {
        ffi::serialize_fmu_state(&mut w.inst, &mut w.states, call, state, out, size)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Fmi3Instance,
    bytes: *const Fmi3Byte,
    size: usize,
    state: *mut Fmi3FmuState,
) -> Fmi3Status {
    let call = "fmi3DeserializeFMUState";
    // SAFETY: `bytes` holds `size` bytes, `state` NULL or a state slot (FMI contract).
    let body = |w: &mut InstanceData<M>| unsafe {
        ffi::deserialize_fmu_state(&mut w.inst, &mut w.states, call, bytes, size, state)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// `fmi3GetDirectionalDerivative` (`adjoint == false`) and `fmi3GetAdjointDerivative`.
///
/// # Safety
/// FMI 3.0 pointer contract.
#[allow(clippy::too_many_arguments)]
pub unsafe fn derivative<M: Model>(
    c: Fmi3Instance,
    adjoint: bool,
    unknowns: *const Fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const Fmi3ValueReference,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> Fmi3Status {
    let call = if adjoint {
        "fmi3GetAdjointDerivative"
    } else {
        "fmi3GetDirectionalDerivative"
    };
    let body = |w: &mut InstanceData<M>| {
        // Scalars only: seed and sensitivity have one entry per known (directional) or per
        // unknown (adjoint), and the other way round.
        let (want_seed, want_sens) = if adjoint {
            (n_unknowns, n_knowns)
        } else {
            (n_knowns, n_unknowns)
        };
        if n_seed != want_seed || n_sensitivity != want_sens {
            return w.inst.fail(
                Status::Error,
                format!(
                    "{call}: nSeed = {n_seed} and nSensitivity = {n_sensitivity}, but {n_unknowns} unknowns and {n_knowns} knowns need {want_seed} and {want_sens} (every variable is a scalar)"
                ),
            );
        }
        // SAFETY: the arrays hold the announced numbers of elements (FMI contract).
        let args = unsafe {
            (
                slice(unknowns, n_unknowns),
                slice(knowns, n_knowns),
                slice(seed, n_seed),
                slice_mut(sensitivity, n_sensitivity),
            )
        };
        match args {
            (Some(u), Some(k), Some(s), Some(out)) if adjoint => {
                w.inst.adjoint_derivative(u, k, s, out)
            }
            (Some(u), Some(k), Some(s), Some(out)) => w.inst.directional_derivative(u, k, s, out),
            _ => w.inst.fail(
                Status::Error,
                format!("{call}: an array argument is NULL but elements were announced"),
            ),
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// The phase whose dependency lists apply in the instance's current mode.
fn phase_of<M: Model>(w: &InstanceData<M>) -> Phase {
    match w.inst.lifecycle() {
        Lifecycle::Instantiated | Lifecycle::InitializationMode => Phase::Initialization,
        _ => Phase::Simulation,
    }
}

fn dependencies_of<M: Model>(
    w: &mut InstanceData<M>,
    call: &str,
    vr: u32,
) -> Result<Vec<u32>, Status> {
    let phase = phase_of(w);
    match description::fmi3_dependencies::<M>(vr, phase) {
        Some((deps, _)) => Ok(deps),
        None => {
            let what = w.describe(vr);
            let list = match phase {
                Phase::Initialization => {
                    "an <InitialUnknown> (the unknowns in Initialization Mode)"
                }
                Phase::Simulation => {
                    "an <Output>, <ContinuousStateDerivative> or <EventIndicator> (the unknowns after initialization)"
                }
            };
            Err(w.inst.fail(
                Status::Error,
                format!("{call}: {what} is not {list}, so it has no dependencies"),
            ))
        }
    }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn get_number_of_variable_dependencies<M: Model>(
    c: Fmi3Instance,
    vr: Fmi3ValueReference,
    n: *mut usize,
) -> Fmi3Status {
    let call = "fmi3GetNumberOfVariableDependencies";
    let body = |w: &mut InstanceData<M>| {
        if n.is_null() {
            return w
                .inst
                .fail(Status::Error, format!("{call}: nDependencies is NULL"));
        }
        match dependencies_of(w, call, vr) {
            Ok(deps) => {
                // SAFETY: non-NULL pointer to a size_t (FMI contract).
                unsafe { *n = deps.len() };
                Status::Ok
            }
            Err(s) => s,
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn get_variable_dependencies<M: Model>(
    c: Fmi3Instance,
    dependent: Fmi3ValueReference,
    element_indices_of_dependent: *mut usize,
    independents: *mut Fmi3ValueReference,
    element_indices_of_independents: *mut usize,
    kinds: *mut Fmi3DependencyKind,
    n: usize,
) -> Fmi3Status {
    let call = "fmi3GetVariableDependencies";
    let body = |w: &mut InstanceData<M>| {
        let deps = match dependencies_of(w, call, dependent) {
            Ok(d) => d,
            Err(s) => return s,
        };
        if n != deps.len() {
            return w.inst.fail(
                Status::Error,
                format!(
                    "{call}: nDependencies = {n}, but value reference {dependent} has {} (see fmi3GetNumberOfVariableDependencies)",
                    deps.len()
                ),
            );
        }
        // SAFETY: each array has room for n elements (FMI contract).
        let arrays = unsafe {
            (
                slice_mut(element_indices_of_dependent, n),
                slice_mut(independents, n),
                slice_mut(element_indices_of_independents, n),
                slice_mut(kinds, n),
            )
        };
        let (Some(ed), Some(ind), Some(ei), Some(k)) = arrays else {
            return w.inst.fail(
                Status::Error,
                format!("{call}: an array argument is NULL but {n} dependencies were announced"),
            );
        };
        for (i, &d) in deps.iter().enumerate() {
            // Scalars: element index 0 means the whole variable.
            ed[i] = 0;
            ind[i] = d;
            ei[i] = 0;
            k[i] = FMI3_DEPENDENT;
        }
        Status::Ok
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn update_discrete_states<M: Model>(
    c: Fmi3Instance,
    needs_update: *mut Fmi3Boolean,
    terminate: *mut Fmi3Boolean,
    nominals_changed: *mut Fmi3Boolean,
    values_changed: *mut Fmi3Boolean,
    next_defined: *mut Fmi3Boolean,
    next_time: *mut f64,
) -> Fmi3Status {
    let call = "fmi3UpdateDiscreteStates";
    let body = |w: &mut InstanceData<M>| {
        let any_null = needs_update.is_null()
            || terminate.is_null()
            || nominals_changed.is_null()
            || values_changed.is_null()
            || next_defined.is_null()
            || next_time.is_null();
        if any_null {
            return w
                .inst
                .fail(Status::Error, format!("{call}: an output argument is NULL"));
        }
        let (status, e) = w.inst.new_discrete_states();
        // SAFETY: all six are non-NULL and point to values the host owns (FMI contract).
        unsafe {
            *needs_update = boolean(e.new_discrete_states_needed);
            *terminate = boolean(e.terminate_simulation);
            *nominals_changed = boolean(e.nominals_of_continuous_states_changed);
            *values_changed = boolean(e.values_of_continuous_states_changed);
            *next_defined = boolean(e.next_event_time.is_some());
            *next_time = e.next_event_time.unwrap_or(0.0);
        }
        status
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn completed_integrator_step<M: Model>(
    c: Fmi3Instance,
    enter_event_mode: *mut Fmi3Boolean,
    terminate: *mut Fmi3Boolean,
) -> Fmi3Status {
    let call = "fmi3CompletedIntegratorStep";
    // SAFETY: both pointers NULL or writable (FMI contract).
    let body = |w: &mut InstanceData<M>| unsafe {
        ffi::completed_integrator_step(&mut w.inst, call, enter_event_mode, terminate, boolean)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn set_time<M: Model>(c: Fmi3Instance, t: f64) -> Fmi3Status {
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, "fmi3SetTime", |w| w.inst.set_time(t)) }
}

/// `fmi3SetContinuousStates`.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn real_array_in<M: Model>(
    c: Fmi3Instance,
    call: &str,
    x: *const f64,
    n: usize,
    f: fn(&mut Instance<M>, &[f64]) -> Status,
) -> Fmi3Status {
    // SAFETY: x holds n values (FMI contract).
    let body = |w: &mut InstanceData<M>| unsafe { ffi::real_array_in(&mut w.inst, call, x, n, f) };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// `fmi3GetContinuousStateDerivatives`, `fmi3GetEventIndicators`, `fmi3GetContinuousStates`,
/// `fmi3GetNominalsOfContinuousStates`.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn real_array_out<M: Model>(
    c: Fmi3Instance,
    call: &str,
    x: *mut f64,
    n: usize,
    f: fn(&mut Instance<M>, &mut [f64]) -> Status,
) -> Fmi3Status {
    // SAFETY: x has room for n values (FMI contract).
    let body = |w: &mut InstanceData<M>| unsafe { ffi::real_array_out(&mut w.inst, call, x, n, f) };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// `fmi3GetNumberOfEventIndicators` and `fmi3GetNumberOfContinuousStates`.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn get_number<M: Model>(
    c: Fmi3Instance,
    call: &str,
    value: usize,
    out: *mut usize,
) -> Fmi3Status {
    let body = |w: &mut InstanceData<M>| {
        if out.is_null() {
            return w.inst.fail(
                Status::Error,
                format!("{call}: the output argument is NULL"),
            );
        }
        // SAFETY: non-NULL pointer to a size_t (FMI contract).
        unsafe { *out = value };
        Status::Ok
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// The out-arguments of `fmi3DoStep`.
pub struct DoStepOut {
    pub event_handling_needed: *mut Fmi3Boolean,
    pub terminate_simulation: *mut Fmi3Boolean,
    pub early_return: *mut Fmi3Boolean,
    pub last_successful_time: *mut f64,
}

/// Events one `fmi3DoStep` continues past through the intermediate-update callback.
const MAX_CONTINUATIONS: usize = 10_000;

/// `fmi3DoStep`. With early return allowed the instance stops at the first located event; if
/// the host gave an intermediate-update callback, it is called there (with `canReturnEarly`),
/// and the step continues to its end unless the host asks for the early return.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn do_step<M: Model>(
    c: Fmi3Instance,
    current_communication_point: f64,
    communication_step_size: f64,
    out: DoStepOut,
) -> Fmi3Status {
    let call = "fmi3DoStep";
    let body = |w: &mut InstanceData<M>| {
        let any_null = out.event_handling_needed.is_null()
            || out.terminate_simulation.is_null()
            || out.early_return.is_null()
            || out.last_successful_time.is_null();
        if any_null {
            return w.inst.fail(
                Status::Error,
                format!("{call}: an output argument (eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime) is NULL"),
            );
        }
        let t_end = current_communication_point + communication_step_size;
        let (mut status, mut info) = w
            .inst
            .do_step_info(current_communication_point, communication_step_size);
        let mut total = info;
        // Each continuation is bounded by the engine's work budget; their number too, so that
        // events without end inside one step cannot keep the call going.
        let mut continuations = 0usize;
        while status <= Status::Warning && info.early_return && !info.work_exhausted {
            let Some(callback) = w.intermediate_update else {
                break;
            };
            continuations += 1;
            if continuations > MAX_CONTINUATIONS {
                status = status.max(w.inst.fail(
                    Status::Warning,
                    format!(
                        "{call}: returns early at t = {} after {MAX_CONTINUATIONS} events inside \
                         one step; call fmi3DoStep again to go on",
                        info.last_successful_time
                    ),
                ));
                break;
            }
            let mut requested = FMI3_FALSE;
            let mut requested_time = info.last_successful_time;
            // SAFETY: the callback was provided by the host at instantiation and must stay
            // valid for the instance's lifetime; both out-pointers are to live locals.
            unsafe {
                callback(
                    w.env as *mut c_void,
                    info.last_successful_time,
                    FMI3_FALSE,
                    FMI3_FALSE,
                    FMI3_TRUE,
                    FMI3_TRUE,
                    &mut requested,
                    &mut requested_time,
                );
            }
            if requested != FMI3_FALSE {
                break;
            }
            // The host lets the step go on: continue from the event to the step's end.
            let t = info.last_successful_time;
            let (s, next) = w.inst.do_step_info(t, t_end - t);
            status = status.max(s);
            info = next;
            total = StepInfo {
                event_handling_needed: total.event_handling_needed || next.event_handling_needed,
                terminate_simulation: total.terminate_simulation || next.terminate_simulation,
                early_return: next.early_return,
                work_exhausted: next.work_exhausted,
                last_successful_time: next.last_successful_time,
            };
        }
        // SAFETY: all four checked non-NULL; they point to values the host owns.
        unsafe {
            *out.event_handling_needed = boolean(total.event_handling_needed);
            *out.terminate_simulation = boolean(total.terminate_simulation);
            *out.early_return = boolean(total.early_return && status <= Status::Warning);
            *out.last_successful_time = w.inst.time();
        }
        status
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

//! The FMI 3.0 C ABI over [`Instance`]: pointer checks, conversions, panics caught.
//!
//! Each function here is called by the `#[unsafe(no_mangle)]` symbol that
//! [`crate::export_fmi3!`] emits for a model. They check what C can get wrong (NULL pointers
//! with a non-zero count, array sizes, a state pointer this instance never issued), convert
//! `fmi3Boolean` bytes, and pass the [`Call`] to the instance, which holds every FMI rule
//! (including FMI 3.0's own: the `time` and event-indicator variables, enumerations accessed
//! as Int64, the intermediate update inside a step). Every entry point runs inside
//! `catch_unwind`: a panic becomes `fmi3Error` with a logged message, never an abort of the
//! host.

use super::types::*;
use crate::description;
use crate::ffi::{
    self, FmuStates, Wrapper, category_cstr, null_arg, slice, slice_mut, str_arg, to_cstring,
};
use crate::instance::{Api, Call, Instance, Interface, Scalar, ValueType};
use crate::log::{Category, LogSink, Status};
use crate::model::Model;
use std::ffi::{c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// What an `fmi3Instance` points to.
pub struct InstanceData<M: Model> {
    pub inst: Instance<M>,
    states: FmuStates<M>,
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
    call: Call,
    f: impl FnOnce(&mut InstanceData<M>) -> Status,
) -> Fmi3Status {
    // SAFETY: `c` per this function's contract.
    match unsafe { ffi::guarded(c, call, Api::Fmi3, f) } {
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
    unsafe { ffi::free_handle::<InstanceData<M>>(c, Api::Fmi3) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi3Instance,
    logging_on: Fmi3Boolean,
    n: usize,
    categories: *const Fmi3String,
) -> Fmi3Status {
    let on = logging_on != FMI3_FALSE;
    // SAFETY: categories holds n string pointers (FMI contract).
    let body =
        |w: &mut InstanceData<M>| unsafe { ffi::set_debug_logging(&mut w.inst, on, n, categories) };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, Call::SetDebugLogging, body) }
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
        w.inst.enter_initialization_mode_with(
            (tolerance_defined != FMI3_FALSE).then_some(tolerance),
            start_time,
            (stop_time_defined != FMI3_FALSE).then_some(stop_time),
        )
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, Call::EnterInitializationMode, body) }
}

/// Lifecycle calls without arguments.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn lifecycle_call<M: Model>(
    c: Fmi3Instance,
    call: Call,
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
pub unsafe fn unsupported<M: Model>(c: Fmi3Instance, call: Call, why: &str) -> Fmi3Status {
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, |w| w.inst.unsupported(call, why)) }
}

/// The count check of the FMI 3.0 array calls: every variable of this FMU is a scalar.
fn check_counts<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    n_vr: usize,
    n_values: usize,
) -> Result<(), Status> {
    if n_vr == n_values {
        return Ok(());
    }
    let name = inst.name_of(call);
    Err(inst.fail(
        Status::Error,
        format!(
            "{name}: {n_vr} value references but nValues = {n_values} (every variable of this FMU is a scalar)"
        ),
    ))
}

/// The `(value references, values)` slices of a getter, after the count checks.
///
/// # Safety
/// FMI 3.0 pointer contract for `vr`/`n_vr` and `values`/`n_values`.
unsafe fn get_args<'a, M: Model, T>(
    w: &mut InstanceData<M>,
    call: Call,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *mut T,
    n_values: usize,
) -> Result<(&'a [u32], &'a mut [T]), Status> {
    check_counts(&mut w.inst, call, n_vr, n_values)?;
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
    call: Call,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *const T,
    n_values: usize,
) -> Result<(&'a [u32], &'a [T]), Status> {
    check_counts(&mut w.inst, call, n_vr, n_values)?;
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

/// A getter whose C type is the model's (Float64, Int32).
///
/// # Safety
/// FMI 3.0 pointer contract.
unsafe fn get_values<M: Model, T: Scalar>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *mut T,
    n_values: usize,
) -> Fmi3Status {
    let call = Call::Get(T::TYPE);
    let body = |w: &mut InstanceData<M>| {
        // SAFETY: pointer contract of this function.
        match unsafe { get_args(w, call, vr, n_vr, values, n_values) } {
            Ok((vrs, out)) => w.inst.get(vrs, out),
            Err(s) => s,
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// A setter whose C type is the model's (Float64, Int32).
///
/// # Safety
/// FMI 3.0 pointer contract.
unsafe fn set_values<M: Model, T: Scalar>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: *const T,
    n_values: usize,
) -> Fmi3Status {
    let call = Call::Set(T::TYPE);
    let body = |w: &mut InstanceData<M>| {
        // SAFETY: pointer contract of this function.
        match unsafe { set_args(w, call, vr, n_vr, values, n_values) } {
            Ok((vrs, vals)) => w.inst.set(vrs, vals),
            Err(s) => s,
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// `fmi3GetFloat64`: the declared Real variables, the state derivatives, `time` and the event
/// indicators.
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
    // SAFETY: pointer contract of this function.
    unsafe { get_values::<M, f64>(c, vr, n_vr, values, n_values) }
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
    // SAFETY: pointer contract of this function.
    unsafe { set_values::<M, f64>(c, vr, n_vr, values, n_values) }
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
    // SAFETY: pointer contract of this function.
    unsafe { get_values::<M, i32>(c, vr, n_vr, values, n_values) }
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
    // SAFETY: pointer contract of this function.
    unsafe { set_values::<M, i32>(c, vr, n_vr, values, n_values) }
}

/// `fmi3GetInt64`: the enumerations.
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
    let call = Call::Get(ValueType::Int64);
    let body = |w: &mut InstanceData<M>| {
        // SAFETY: pointer contract of this function.
        match unsafe { get_args(w, call, vr, n_vr, values, n_values) } {
            Ok((vrs, out)) => w.inst.get_int64(vrs, out),
            Err(s) => s,
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// `fmi3SetInt64`: the enumerations.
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
    let call = Call::Set(ValueType::Int64);
    let body = |w: &mut InstanceData<M>| {
        // SAFETY: pointer contract of this function.
        match unsafe { set_args(w, call, vr, n_vr, values, n_values) } {
            Ok((vrs, vals)) => w.inst.set_int64(vrs, vals),
            Err(s) => s,
        }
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
    let call = Call::Get(ValueType::Boolean);
    let body = |w: &mut InstanceData<M>| {
        // SAFETY: pointer contract of this function.
        let (vrs, out) = match unsafe { get_args(w, call, vr, n_vr, values, n_values) } {
            Ok(a) => a,
            Err(s) => return s,
        };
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
    let call = Call::Set(ValueType::Boolean);
    let body = |w: &mut InstanceData<M>| {
        // SAFETY: pointer contract of this function.
        let (vrs, vals) = match unsafe { set_args(w, call, vr, n_vr, values, n_values) } {
            Ok(a) => a,
            Err(s) => return s,
        };
        let b: Vec<bool> = vals.iter().map(|&v| v != FMI3_FALSE).collect();
        w.inst.set(vrs, &b)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// Getters and setters of types the model has no variables of (Float32, the other integer
/// widths, String, Binary, Clock).
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn no_variables<M: Model>(
    c: Fmi3Instance,
    call: Call,
    type_label: &str,
    vr: *const Fmi3ValueReference,
    n: usize,
) -> Fmi3Status {
    let body = |w: &mut InstanceData<M>| {
        // SAFETY: vr holds n value references (FMI contract).
        let vrs = unsafe { slice(vr, n) };
        w.inst.values_of_absent_type(call, type_label, vrs, n)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn get_fmu_state<M: Model>(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    let call = Call::GetFmuState;
    // SAFETY: `state` NULL or a state slot (FMI contract).
    let body =
        |w: &mut InstanceData<M>| unsafe { ffi::get_fmu_state(&mut w.inst, &mut w.states, state) };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn set_fmu_state<M: Model>(c: Fmi3Instance, state: Fmi3FmuState) -> Fmi3Status {
    let call = Call::SetFmuState;
    let body = |w: &mut InstanceData<M>| ffi::set_fmu_state(&mut w.inst, &mut w.states, state);
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn free_fmu_state<M: Model>(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    let call = Call::FreeFmuState;
    // SAFETY: `state` NULL or a state slot (FMI contract).
    let body =
        |w: &mut InstanceData<M>| unsafe { ffi::free_fmu_state(&mut w.inst, &mut w.states, state) };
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
    let call = Call::SerializedFmuStateSize;
    // SAFETY: `size` NULL or writable (FMI contract).
    let body = |w: &mut InstanceData<M>| unsafe {
        ffi::serialized_fmu_state_size(&mut w.inst, &mut w.states, state, size)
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
    let call = Call::SerializeFmuState;
    // SAFETY: `out` has room for `size` bytes (FMI contract).
    let body = |w: &mut InstanceData<M>| unsafe {
        ffi::serialize_fmu_state(&mut w.inst, &mut w.states, state, out, size)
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
    let call = Call::DeserializeFmuState;
    // SAFETY: `bytes` holds `size` bytes, `state` NULL or a state slot (FMI contract).
    let body = |w: &mut InstanceData<M>| unsafe {
        ffi::deserialize_fmu_state(&mut w.inst, &mut w.states, bytes, size, state)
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
        Call::GetAdjointDerivative
    } else {
        Call::GetDirectionalDerivative
    };
    let name = call.name(Api::Fmi3);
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
                    "{name}: nSeed = {n_seed} and nSensitivity = {n_sensitivity}, but {n_unknowns} unknowns and {n_knowns} knowns need {want_seed} and {want_sens} (every variable is a scalar)"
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
                format!("{name}: an array argument is NULL but elements were announced"),
            ),
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn get_number_of_variable_dependencies<M: Model>(
    c: Fmi3Instance,
    vr: Fmi3ValueReference,
    n: *mut usize,
) -> Fmi3Status {
    let call = Call::GetNumberOfVariableDependencies;
    let body = |w: &mut InstanceData<M>| {
        if n.is_null() {
            return w.inst.fail(
                Status::Error,
                "fmi3GetNumberOfVariableDependencies: nDependencies is NULL",
            );
        }
        match w.inst.variable_dependencies(call, vr) {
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
    let call = Call::GetVariableDependencies;
    let name = call.name(Api::Fmi3);
    let body = |w: &mut InstanceData<M>| {
        let deps = match w.inst.variable_dependencies(call, dependent) {
            Ok(d) => d,
            Err(s) => return s,
        };
        if n != deps.len() {
            return w.inst.fail(
                Status::Error,
                format!(
                    "{name}: nDependencies = {n}, but value reference {dependent} has {} (see fmi3GetNumberOfVariableDependencies)",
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
                format!("{name}: an array argument is NULL but {n} dependencies were announced"),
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
    let call = Call::UpdateDiscreteStates;
    let body = |w: &mut InstanceData<M>| {
        let any_null = needs_update.is_null()
            || terminate.is_null()
            || nominals_changed.is_null()
            || values_changed.is_null()
            || next_defined.is_null()
            || next_time.is_null();
        if any_null {
            return w.inst.fail(
                Status::Error,
                "fmi3UpdateDiscreteStates: an output argument is NULL",
            );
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
    let call = Call::CompletedIntegratorStep;
    // SAFETY: both pointers NULL or writable (FMI contract).
    let body = |w: &mut InstanceData<M>| unsafe {
        ffi::completed_integrator_step(&mut w.inst, enter_event_mode, terminate, boolean)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn set_time<M: Model>(c: Fmi3Instance, t: f64) -> Fmi3Status {
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, Call::SetTime, |w| w.inst.set_time(t)) }
}

/// `fmi3SetContinuousStates`.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn real_array_in<M: Model>(
    c: Fmi3Instance,
    call: Call,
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
    call: Call,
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
    call: Call,
    value: usize,
    out: *mut usize,
) -> Fmi3Status {
    let body = |w: &mut InstanceData<M>| {
        if let Err(s) = w.inst.require(call) {
            return s;
        }
        if out.is_null() {
            let name = call.name(Api::Fmi3);
            return w.inst.fail(
                Status::Error,
                format!("{name}: the output argument is NULL"),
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

/// `fmi3DoStep`. With early return allowed the instance stops at the first located event; if
/// the host gave an intermediate-update callback, it is called there (with `canReturnEarly`),
/// and the step continues to its end unless the host asks for the early return
/// ([`Instance::do_step_with_updates`]).
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn do_step<M: Model>(
    c: Fmi3Instance,
    current_communication_point: f64,
    communication_step_size: f64,
    out: DoStepOut,
) -> Fmi3Status {
    let body = |w: &mut InstanceData<M>| {
        let any_null = out.event_handling_needed.is_null()
            || out.terminate_simulation.is_null()
            || out.early_return.is_null()
            || out.last_successful_time.is_null();
        if any_null {
            return w.inst.fail(
                Status::Error,
                "fmi3DoStep: an output argument (eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime) is NULL",
            );
        }
        let (callback, env) = (w.intermediate_update, w.env);
        let mut intermediate = |t: f64| {
            let Some(callback) = callback else {
                return true;
            };
            let mut requested = FMI3_FALSE;
            let mut requested_time = t;
            // SAFETY: the callback was provided by the host at instantiation and must stay
            // valid for the instance's lifetime; both out-pointers are to live locals.
            unsafe {
                callback(
                    env as *mut c_void,
                    t,
                    FMI3_FALSE,
                    FMI3_FALSE,
                    FMI3_TRUE,
                    FMI3_TRUE,
                    &mut requested,
                    &mut requested_time,
                );
            }
            requested != FMI3_FALSE
        };
        let (status, total) = w.inst.do_step_with_updates(
            current_communication_point,
            communication_step_size,
            &mut intermediate,
        );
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
    unsafe { with::<M>(c, Call::DoStep, body) }
}

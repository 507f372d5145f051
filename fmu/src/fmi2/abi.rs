//! The FMI 2.0 C ABI over [`Instance`]: pointer checks, conversions, panics caught.
//!
//! Each function here is called by the `#[unsafe(no_mangle)]` symbol that [`crate::export_fmi2!`]
//! emits for a model. They check what C can get wrong (NULL pointers with a non-zero count, a
//! state pointer this instance never issued), convert to Rust slices and leave every FMI rule to
//! the instance. Every entry point runs inside `catch_unwind`: a panic in a model becomes
//! `fmi2Error` with a logged message, never an abort of the host.

use super::types::*;
use crate::description;
use crate::ffi::{
    self, FmuStates, Wrapper, category_cstr, null_arg, slice, slice_mut, str_arg, to_cstring,
};
use crate::instance::{Api, Call, Instance, Interface, StatusKind, ValueType};
use crate::log::{Category, LogSink, Status};
use crate::model::Model;
use std::ffi::{CString, c_char, c_void};
use std::panic::catch_unwind;

/// What an `fmi2Component` points to.
pub struct Fmi2Instance<M: Model> {
    pub inst: Instance<M>,
    states: FmuStates<M>,
}

impl<M: Model> Wrapper<M> for Fmi2Instance<M> {
    fn instance(&mut self) -> &mut Instance<M> {
        &mut self.inst
    }
}

/// Forwards messages to the host's logger callback.
#[derive(Clone)]
struct HostLogger {
    logger: unsafe extern "C" fn(
        Fmi2ComponentEnvironment,
        Fmi2String,
        Fmi2Status,
        Fmi2String,
        Fmi2String,
        ...
    ),
    /// `componentEnvironment`, kept as an address: it is only ever passed back to the host.
    env: usize,
    name: CString,
}

impl LogSink for HostLogger {
    fn emit(&mut self, status: Status, category: Category, message: &str) {
        let msg = to_cstring(message);
        // SAFETY: the logger was provided by the host in fmi2Instantiate and must stay valid for
        // the instance's lifetime (FMI 2.0, 2.1.5); every pointer passed is a NUL-terminated
        // string alive for the call, and the format "%s" consumes exactly one string argument.
        unsafe {
            (self.logger)(
                self.env as *mut c_void,
                self.name.as_ptr(),
                status_code(status),
                category_cstr(category).as_ptr(),
                c"%s".as_ptr(),
                msg.as_ptr(),
            );
        }
    }
}

/// Runs `f` on the instance behind `c`, mapping a panic to `fmi2Error`.
///
/// # Safety
/// `c` must be NULL or a pointer returned by `instantiate::<M>` and not yet freed.
unsafe fn with<M: Model>(
    c: Fmi2Component,
    call: Call,
    f: impl FnOnce(&mut Fmi2Instance<M>) -> Status,
) -> Fmi2Status {
    // SAFETY: `c` per this function's contract.
    match unsafe { ffi::guarded(c, call, Api::Fmi2, f) } {
        Some(s) => status_code(s),
        None => FMI2_ERROR,
    }
}

pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`.
///
/// # Safety
/// Pointers as the FMI 2.0 standard requires (strings NUL-terminated or NULL, `functions` NULL
/// or a valid `fmi2CallbackFunctions`).
pub unsafe fn instantiate<M: Model>(
    instance_name: Fmi2String,
    fmu_type: Fmi2Type,
    guid: Fmi2String,
    _resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let result = catch_unwind(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-NULL and, per the FMI contract, a valid struct; it is copied, not kept.
        let f = unsafe { &*functions };
        let Some(logger) = f.logger else {
            return std::ptr::null_mut();
        };
        // SAFETY: instanceName is NULL or a NUL-terminated string (FMI contract).
        let name = unsafe { str_arg(instance_name) }.unwrap_or("");
        let mut sink = HostLogger {
            logger,
            env: f.component_environment as usize,
            name: to_cstring(if name.is_empty() { "?" } else { name }),
        };
        let mut refuse = |msg: String| {
            sink.emit(Status::Error, Category::StatusError, &msg);
            std::ptr::null_mut()
        };
        if name.is_empty() {
            return refuse("fmi2Instantiate: instanceName is NULL or empty".into());
        }
        let interface = match fmu_type {
            FMI2_CO_SIMULATION => Interface::CoSimulation,
            FMI2_MODEL_EXCHANGE => Interface::ModelExchange,
            other => {
                return refuse(format!(
                    "fmi2Instantiate: fmuType {other} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
                ));
            }
        };
        let token = match description::checked_token::<M>() {
            Ok(t) => t,
            Err(msg) => {
                return refuse(format!(
                    "fmi2Instantiate: inconsistent model declarations: {msg}"
                ));
            }
        };
        // SAFETY: fmuGUID is NULL or a NUL-terminated string (FMI contract).
        match unsafe { str_arg(guid) } {
            Some(g) if g == token => {}
            Some(g) => {
                return refuse(format!(
                    "fmi2Instantiate: GUID \"{g}\" does not match this FMU's {token}: the modelDescription.xml belongs to another build"
                ));
            }
            None => return refuse("fmi2Instantiate: fmuGUID is NULL".into()),
        }
        let overlap_log = Box::new(sink.clone());
        let inst = match Instance::<M>::create(
            name,
            interface,
            Api::Fmi2,
            logging_on != FMI2_FALSE,
            Box::new(sink),
        ) {
            Ok(i) => i,
            Err(msg) => {
                // The sink moved into the failed constructor call; report through a new one.
                let mut s = HostLogger {
                    logger,
                    env: f.component_environment as usize,
                    name: to_cstring(name),
                };
                s.emit(
                    Status::Error,
                    Category::StatusError,
                    &format!("fmi2Instantiate: inconsistent model declarations: {msg}"),
                );
                return std::ptr::null_mut();
            }
        };
        let wrapper = Fmi2Instance {
            inst,
            states: FmuStates::default(),
        };
        ffi::Handle::into_raw(wrapper, overlap_log)
    });
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` NULL or a live instance of `M`; it must not be used afterwards.
pub unsafe fn free_instance<M: Model>(c: Fmi2Component) {
    // SAFETY: per this function's contract; instances are handles of `Fmi2Instance<M>`.
    unsafe { ffi::free_handle::<Fmi2Instance<M>>(c, Api::Fmi2) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    let on = logging_on != FMI2_FALSE;
    // SAFETY: categories holds n string pointers (FMI contract).
    let body =
        |w: &mut Fmi2Instance<M>| unsafe { ffi::set_debug_logging(&mut w.inst, on, n, categories) };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, Call::SetDebugLogging, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn setup_experiment<M: Model>(
    c: Fmi2Component,
    tolerance_defined: Fmi2Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi2Boolean,
    stop_time: f64,
) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        w.inst.setup_experiment(
            (tolerance_defined != FMI2_FALSE).then_some(tolerance),
            start_time,
            (stop_time_defined != FMI2_FALSE).then_some(stop_time),
        )
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, Call::SetupExperiment, body) }
}

/// Lifecycle calls without arguments.
///
/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn lifecycle_call<M: Model>(
    c: Fmi2Component,
    call: Call,
    f: fn(&mut Instance<M>) -> Status,
) -> Fmi2Status {
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, |w| f(&mut w.inst)) }
}

/// `fmi2GetReal`/`fmi2GetInteger`: values written straight into the caller's array.
///
/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn get_values<M: Model, T: crate::instance::Scalar>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut T,
) -> Fmi2Status {
    let call = Call::Get(T::TYPE);
    let body = |w: &mut Fmi2Instance<M>| {
        // SAFETY: vr holds n value references (FMI contract).
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null_arg(&mut w.inst, call, "vr", n);
        };
        // SAFETY: value has room for n values (FMI contract).
        let Some(out) = (unsafe { slice_mut(value, n) }) else {
            return null_arg(&mut w.inst, call, "value", n);
        };
        w.inst.get(vrs, out)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn set_values<M: Model, T: crate::instance::Scalar>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const T,
) -> Fmi2Status {
    let call = Call::Set(T::TYPE);
    let body = |w: &mut Fmi2Instance<M>| {
        // SAFETY: vr holds n value references (FMI contract).
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null_arg(&mut w.inst, call, "vr", n);
        };
        // SAFETY: value holds n values (FMI contract).
        let Some(vals) = (unsafe { slice(value, n) }) else {
            return null_arg(&mut w.inst, call, "value", n);
        };
        w.inst.set(vrs, vals)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn get_boolean<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    let call = Call::Get(ValueType::Boolean);
    let body = |w: &mut Fmi2Instance<M>| {
        // SAFETY: vr holds n value references (FMI contract).
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null_arg(&mut w.inst, call, "vr", n);
        };
        // SAFETY: value has room for n values (FMI contract).
        let Some(out) = (unsafe { slice_mut(value, n) }) else {
            return null_arg(&mut w.inst, call, "value", n);
        };
        // fmi2Boolean is an int: read into bools, on the stack for the usual short lists.
        let mut stack = [false; 16];
        let mut heap = Vec::new();
        let b: &mut [bool] = if n <= stack.len() {
            &mut stack[..n]
        } else {
            heap.resize(n, false);
            &mut heap
        };
        let s = w.inst.get(vrs, b);
        if s <= Status::Warning {
            for (o, &v) in out.iter_mut().zip(b.iter()) {
                *o = boolean(v);
            }
        }
        s
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn set_boolean<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const Fmi2Boolean,
) -> Fmi2Status {
    let call = Call::Set(ValueType::Boolean);
    let body = |w: &mut Fmi2Instance<M>| {
        // SAFETY: vr holds n value references (FMI contract).
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null_arg(&mut w.inst, call, "vr", n);
        };
        // SAFETY: value holds n values (FMI contract).
        let Some(vals) = (unsafe { slice(value, n) }) else {
            return null_arg(&mut w.inst, call, "value", n);
        };
        let b: Vec<bool> = vals.iter().map(|&v| v != FMI2_FALSE).collect();
        w.inst.set(vrs, &b)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// The models declare no String variables: any value reference is unknown.
///
/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn string_values<M: Model>(
    c: Fmi2Component,
    call: Call,
    vr: *const Fmi2ValueReference,
    n: usize,
) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        // The state first: a call the state does not allow is refused even when empty.
        if let Err(s) = w.inst.require(call) {
            return s;
        }
        // SAFETY: vr holds n value references (FMI contract).
        match unsafe { slice(vr, n) } {
            None => null_arg(&mut w.inst, call, "vr", n),
            Some([]) => Status::Ok,
            Some(vrs) => w.inst.fail(
                Status::Error,
                format!(
                    "{}: unknown value reference {} ({} has no String variables)",
                    call.name(Api::Fmi2),
                    vrs[0],
                    M::INFO.name
                ),
            ),
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn do_step<M: Model>(
    c: Fmi2Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: Fmi2Boolean,
) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        w.inst
            .do_step(current_communication_point, communication_step_size)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, Call::DoStep, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn get_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    let call = Call::GetFmuState;
    // SAFETY: `state` NULL or a state slot (FMI contract).
    let body =
        |w: &mut Fmi2Instance<M>| unsafe { ffi::get_fmu_state(&mut w.inst, &mut w.states, state) };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn set_fmu_state<M: Model>(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    let call = Call::SetFmuState;
    let body = |w: &mut Fmi2Instance<M>| ffi::set_fmu_state(&mut w.inst, &mut w.states, state);
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn free_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    let call = Call::FreeFmuState;
    // SAFETY: `state` NULL or a state slot (FMI contract).
    let body =
        |w: &mut Fmi2Instance<M>| unsafe { ffi::free_fmu_state(&mut w.inst, &mut w.states, state) };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    let call = Call::SerializedFmuStateSize;
    // SAFETY: `size` NULL or writable (FMI contract).
    let body = |w: &mut Fmi2Instance<M>| unsafe {
        ffi::serialized_fmu_state_size(&mut w.inst, &mut w.states, state, size)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    out: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    let call = Call::SerializeFmuState;
    // SAFETY: `out` has room for `size` bytes (FMI contract).
    let body = |w: &mut Fmi2Instance<M>| unsafe {
        ffi::serialize_fmu_state(&mut w.inst, &mut w.states, state, out.cast(), size)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    let call = Call::DeserializeFmuState;
    // SAFETY: `bytes` holds `size` bytes, `state` NULL or a state slot (FMI contract).
    let body = |w: &mut Fmi2Instance<M>| unsafe {
        ffi::deserialize_fmu_state(&mut w.inst, &mut w.states, bytes.cast(), size, state)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// A function of the standard this FMU exports but does not provide (Model Exchange, input and
/// output derivatives, asynchronous steps): `fmi2Error` with the reason logged.
///
/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn unsupported<M: Model>(c: Fmi2Component, call: Call, why: &str) -> Fmi2Status {
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, |w| w.inst.unsupported(call, why)) }
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` is the instance's time.
///
/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn get_real_status<M: Model>(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut f64,
) -> Fmi2Status {
    let call = Call::GetStatus(StatusKind::Real);
    let body = |w: &mut Fmi2Instance<M>| {
        if let Err(s) = w.inst.require(call) {
            return s;
        }
        if value.is_null() {
            return w
                .inst
                .fail(Status::Error, "fmi2GetRealStatus: value is NULL");
        }
        if kind != FMI2_LAST_SUCCESSFUL_TIME {
            return w.inst.fail(
                Status::Discard,
                format!("fmi2GetRealStatus: status kind {kind} has no Real value"),
            );
        }
        // SAFETY: non-NULL pointer to a double.
        unsafe { *value = w.inst.time() };
        Status::Ok
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` is always false (the models never ask to stop).
///
/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn get_boolean_status<M: Model>(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    let call = Call::GetStatus(StatusKind::Boolean);
    let body = |w: &mut Fmi2Instance<M>| {
        if let Err(s) = w.inst.require(call) {
            return s;
        }
        if value.is_null() {
            return w
                .inst
                .fail(Status::Error, "fmi2GetBooleanStatus: value is NULL");
        }
        if kind != FMI2_TERMINATED {
            return w.inst.fail(
                Status::Discard,
                format!("fmi2GetBooleanStatus: status kind {kind} has no Boolean value"),
            );
        }
        // SAFETY: non-NULL pointer to an fmi2Boolean.
        unsafe { *value = FMI2_FALSE };
        Status::Ok
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// Status queries that only make sense after an asynchronous `fmi2DoStep` (never returned).
///
/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn status_discard<M: Model>(c: Fmi2Component, kind: StatusKind) -> Fmi2Status {
    let call = Call::GetStatus(kind);
    let body = |w: &mut Fmi2Instance<M>| {
        if let Err(s) = w.inst.require(call) {
            return s;
        }
        let name = call.name(Api::Fmi2);
        w.inst.fail(
            Status::Discard,
            format!("{name}: fmi2DoStep never returns fmi2Pending, so there is no such status"),
        )
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// `fmi2SetContinuousStates` and the other calls taking one array of Reals.
///
/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn real_array_in<M: Model>(
    c: Fmi2Component,
    call: Call,
    x: *const Fmi2Real,
    n: usize,
    f: fn(&mut Instance<M>, &[f64]) -> Status,
) -> Fmi2Status {
    // SAFETY: x holds n values (FMI contract).
    let body = |w: &mut Fmi2Instance<M>| unsafe { ffi::real_array_in(&mut w.inst, call, x, n, f) };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// `fmi2GetDerivatives`, `fmi2GetEventIndicators`, `fmi2GetContinuousStates`,
/// `fmi2GetNominalsOfContinuousStates`.
///
/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn real_array_out<M: Model>(
    c: Fmi2Component,
    call: Call,
    x: *mut Fmi2Real,
    n: usize,
    f: fn(&mut Instance<M>, &mut [f64]) -> Status,
) -> Fmi2Status {
    // SAFETY: x has room for n values (FMI contract).
    let body = |w: &mut Fmi2Instance<M>| unsafe { ffi::real_array_out(&mut w.inst, call, x, n, f) };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn set_time<M: Model>(c: Fmi2Component, t: Fmi2Real) -> Fmi2Status {
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, Call::SetTime, |w| w.inst.set_time(t)) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn new_discrete_states<M: Model>(
    c: Fmi2Component,
    info: *mut Fmi2EventInfo,
) -> Fmi2Status {
    let call = Call::UpdateDiscreteStates;
    let body = |w: &mut Fmi2Instance<M>| {
        if info.is_null() {
            return w
                .inst
                .fail(Status::Error, "fmi2NewDiscreteStates: eventInfo is NULL");
        }
        let (status, e) = w.inst.new_discrete_states();
        let b = boolean;
        // SAFETY: non-NULL, points to an fmi2EventInfo the host owns (FMI contract).
        let out = unsafe { &mut *info };
        *out = Fmi2EventInfo {
            new_discrete_states_needed: b(e.new_discrete_states_needed),
            terminate_simulation: b(e.terminate_simulation),
            nominals_of_continuous_states_changed: b(e.nominals_of_continuous_states_changed),
            values_of_continuous_states_changed: b(e.values_of_continuous_states_changed),
            next_event_time_defined: b(e.next_event_time.is_some()),
            next_event_time: e.next_event_time.unwrap_or(0.0),
        };
        status
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn completed_integrator_step<M: Model>(
    c: Fmi2Component,
    enter_event_mode: *mut Fmi2Boolean,
    terminate: *mut Fmi2Boolean,
) -> Fmi2Status {
    let call = Call::CompletedIntegratorStep;
    // SAFETY: both pointers NULL or writable (FMI contract).
    let body = |w: &mut Fmi2Instance<M>| unsafe {
        ffi::completed_integrator_step(&mut w.inst, enter_event_mode, terminate, boolean)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn directional_derivative<M: Model>(
    c: Fmi2Component,
    unknowns: *const Fmi2ValueReference,
    n_unknowns: usize,
    knowns: *const Fmi2ValueReference,
    n_knowns: usize,
    dv_known: *const Fmi2Real,
    dv_unknown: *mut Fmi2Real,
) -> Fmi2Status {
    let call = Call::GetDirectionalDerivative;
    let body = |w: &mut Fmi2Instance<M>| {
        // SAFETY: the arrays hold the announced numbers of elements (FMI contract).
        let args = unsafe {
            (
                slice(unknowns, n_unknowns),
                slice(knowns, n_knowns),
                slice(dv_known, n_knowns),
                slice_mut(dv_unknown, n_unknowns),
            )
        };
        match args {
            (Some(u), Some(k), Some(dk), Some(du)) => w.inst.directional_derivative(u, k, dk, du),
            _ => w.inst.fail(
                Status::Error,
                "fmi2GetDirectionalDerivative: an array argument is NULL but elements were announced",
            ),
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

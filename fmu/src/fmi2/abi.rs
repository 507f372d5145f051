//! What FMI 2.0 alone has of the C ABI over [`Instance`]: its instance handle, its logger,
//! `fmi2Instantiate`, `fmi2SetupExperiment`, its String and status calls and its event info.
//! The calls both versions have are in [`crate::shared_abi`].
//!
//! Each function here is called by the `#[unsafe(no_mangle)]` symbol that [`crate::export_fmi2!`]
//! emits for a model. They check what C can get wrong (NULL pointers with a non-zero count),
//! convert and leave every FMI rule to the instance. Every entry point runs inside
//! `catch_unwind`: a panic in a model becomes `fmi2Error` with a logged message, never an
//! abort of the host.

use super::types::*;
use crate::ffi::{FmuStates, Wrapper, category_cstr, null_arg, slice, str_arg, to_cstring};
use crate::instance::{Api, Call, Instance, Interface, StatusKind};
use crate::log::{Category, LogSink, Status};
use crate::model::Model;
use crate::shared_abi::{self, create_instance, instance_name, on_instance};
use std::ffi::{CString, c_char, c_void};
use std::panic::catch_unwind;

/// What an `fmi2Component` points to.
pub struct Fmi2Instance<M: Model> {
    pub inst: Instance<M>,
    states: FmuStates<M>,
}

impl<M: Model> Wrapper for Fmi2Instance<M> {
    type Model = M;
    type Boolean = Fmi2Boolean;
    const API: Api = Api::Fmi2;
    fn parts(&mut self) -> (&mut Instance<M>, &mut FmuStates<M>) {
        (&mut self.inst, &mut self.states)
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
    instance_name_arg: Fmi2String,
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
        let shown = unsafe { str_arg(instance_name_arg) }.unwrap_or("");
        let sink = || HostLogger {
            logger,
            env: f.component_environment as usize,
            name: to_cstring(if shown.is_empty() { "?" } else { shown }),
        };
        let refuse = |msg: String| {
            sink().emit(Status::Error, Category::StatusError, &msg);
            std::ptr::null_mut()
        };
        let any = Call::Instantiate(Interface::CoSimulation);
        // SAFETY: instanceName is NULL or a NUL-terminated string (FMI contract).
        let name = match unsafe { instance_name(any, Api::Fmi2, instance_name_arg) } {
            Ok(n) => n,
            Err(msg) => return refuse(msg),
        };
        let interface = match fmu_type {
            FMI2_CO_SIMULATION => Interface::CoSimulation,
            FMI2_MODEL_EXCHANGE => Interface::ModelExchange,
            other => {
                return refuse(format!(
                    "{}: fmuType {other} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)",
                    any.name(Api::Fmi2)
                ));
            }
        };
        let call = Call::Instantiate(interface);
        let on = logging_on != FMI2_FALSE;
        // SAFETY: fmuGUID is NULL or a NUL-terminated string (FMI contract).
        let created = unsafe {
            create_instance::<M>(call, Api::Fmi2, (name, guid), on, Box::new(sink()), || {
                Ok(())
            })
        };
        match created {
            Ok(inst) => {
                let wrapper = Fmi2Instance {
                    inst,
                    states: FmuStates::default(),
                };
                crate::ffi::Handle::into_raw(wrapper, Box::new(sink()))
            }
            Err(msg) => refuse(msg),
        }
    });
    result.unwrap_or(std::ptr::null_mut())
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
    let body = |inst: &mut Instance<M>| {
        // The state first: a call the state does not allow is refused even when empty.
        if let Err(s) = inst.require(call) {
            return s;
        }
        // SAFETY: vr holds n value references (FMI contract).
        match unsafe { slice(vr, n) } {
            None => null_arg(inst, call, "vr", n),
            Some([]) => Status::Ok,
            Some(vrs) => inst.fail(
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
    unsafe { on_instance::<Fmi2Instance<M>>(c, call, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn do_step<M: Model>(
    c: Fmi2Component,
    current_communication_point: f64,
    communication_step_size: f64,
) -> Fmi2Status {
    let body =
        |inst: &mut Instance<M>| inst.do_step(current_communication_point, communication_step_size);
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<Fmi2Instance<M>>(c, Call::DoStep, body) }
}

/// What a status query can answer: the one status kind with a value of its type, and how the
/// instance gives that value.
pub type KnownStatus<M, T> = Option<(Fmi2StatusKind, fn(&Instance<M>) -> T)>;

/// The status queries: `fmi2GetRealStatus` (`fmi2LastSuccessfulTime` is the instance's time),
/// `fmi2GetBooleanStatus` (`fmi2Terminated` is always false: the models never ask to stop);
/// the others (`known` is `None`) only make sense after an asynchronous `fmi2DoStep`, which
/// this FMU never returns.
///
/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn status_query<M: Model, T>(
    c: Fmi2Component,
    query: StatusKind,
    kind: Fmi2StatusKind,
    value: *mut T,
    known: KnownStatus<M, T>,
) -> Fmi2Status {
    let call = Call::GetStatus(query);
    let body = |inst: &mut Instance<M>| {
        if let Err(s) = inst.require(call) {
            return s;
        }
        let name = call.name(Api::Fmi2);
        let Some((known_kind, read)) = known else {
            return inst.fail(
                Status::Discard,
                format!("{name}: fmi2DoStep never returns fmi2Pending, so there is no such status"),
            );
        };
        if value.is_null() {
            return inst.fail(Status::Error, format!("{name}: value is NULL"));
        }
        if kind != known_kind {
            return inst.fail(
                Status::Discard,
                format!("{name}: status kind {kind} has no {query:?} value"),
            );
        }
        // SAFETY: non-NULL pointer to a T (FMI contract).
        unsafe { *value = read(inst) };
        Status::Ok
    };
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<Fmi2Instance<M>>(c, call, body) }
}

/// `fmi2NewDiscreteStates`: the results in the host's `fmi2EventInfo`.
///
/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn new_discrete_states<M: Model>(
    c: Fmi2Component,
    info: *mut Fmi2EventInfo,
) -> Fmi2Status {
    let missing = info.is_null().then_some("eventInfo is NULL");
    let write = |e: &crate::instance::EventInfo| {
        let b = boolean;
        // SAFETY: non-NULL (else `missing`), points to an fmi2EventInfo the host owns (FMI
        // contract).
        let out = unsafe { &mut *info };
        *out = Fmi2EventInfo {
            new_discrete_states_needed: b(e.new_discrete_states_needed),
            terminate_simulation: b(e.terminate_simulation),
            nominals_of_continuous_states_changed: b(e.nominals_of_continuous_states_changed),
            values_of_continuous_states_changed: b(e.values_of_continuous_states_changed),
            next_event_time_defined: b(e.next_event_time.is_some()),
            next_event_time: e.next_event_time.unwrap_or(0.0),
        };
    };
    // SAFETY: `c` per this function's contract.
    unsafe { shared_abi::update_discrete_states::<Fmi2Instance<M>>(c, missing, write) }
}

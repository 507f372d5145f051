//! What FMI 3.0 alone has of the C ABI over [`Instance`]: its instance handle, its logger, the
//! instantiate functions, the Initialization Mode with the experiment, the types the models
//! have no variables of, the variable dependencies, its discrete-state update and `fmi3DoStep`
//! with the intermediate update. The calls both versions have are in [`crate::shared_abi`].
//!
//! Each function here is called by the `#[unsafe(no_mangle)]` symbol that
//! [`crate::export_fmi3!`] emits for a model. They check what C can get wrong (NULL pointers
//! with a non-zero count, array sizes), convert `fmi3Boolean` bytes, and pass the [`Call`] to
//! the instance, which holds every FMI rule
//! (including FMI 3.0's own: the `time` and event-indicator variables, enumerations accessed
//! as Int64, the intermediate update inside a step). Every entry point runs inside
//! `catch_unwind`: a panic becomes `fmi3Error` with a logged message, never an abort of the
//! host.

use super::types::*;
use crate::ffi::{self, FmuStates, Wrapper, category_cstr, slice, slice_mut, to_cstring};
use crate::instance::{Api, Call, Instance, Interface, ValueType};
use crate::log::{Category, LogSink, Status};
use crate::model::Model;
use crate::shared_abi::{self, create_instance, instance_name, on_instance, with};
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

impl<M: Model> Wrapper for InstanceData<M> {
    type Model = M;
    type Boolean = Fmi3Boolean;
    const API: Api = Api::Fmi3;
    fn parts(&mut self) -> (&mut Instance<M>, &mut FmuStates<M>) {
        (&mut self.inst, &mut self.states)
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
    instance_name_arg: Fmi3String,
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
        let interface = if cs.is_some() {
            Interface::CoSimulation
        } else {
            Interface::ModelExchange
        };
        let call = Call::Instantiate(interface);
        // SAFETY: instanceName is NULL or a NUL-terminated string (FMI contract).
        let name = match unsafe { instance_name(call, Api::Fmi3, instance_name_arg) } {
            Ok(n) => n,
            Err(msg) => return refuse(msg),
        };
        let check = || match cs
            .as_ref()
            .and_then(|o| o.required_intermediate_variables.first())
        {
            Some(vr) => Err(format!(
                "{}: requiredIntermediateVariables lists value reference {vr}, but no variable of {} has intermediateUpdate=\"true\"",
                call.name(Api::Fmi3),
                M::INFO.name
            )),
            None => Ok(()),
        };
        let on = logging_on != FMI3_FALSE;
        let args = (name, token);
        // SAFETY: instantiationToken is NULL or a NUL-terminated string (FMI contract).
        let created =
            unsafe { create_instance::<M>(call, Api::Fmi3, args, on, sink(log, env), check) };
        let mut inst = match created {
            Ok(i) => i,
            Err(msg) => return refuse(msg),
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
    unsafe { instantiate::<M>(instance_name, token, logging_on, env, log, None) }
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
    // SAFETY: `required` holds n_required value references (FMI contract).
    let Some(required) = (unsafe { slice(required, n_required) }) else {
        let call = Call::Instantiate(Interface::CoSimulation).name(Api::Fmi3);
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
    unsafe { instantiate::<M>(instance_name, token, logging_on, env, log, Some(options)) }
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
                "{}: {} does not support Scheduled Execution (its modelDescription.xml has no <ScheduledExecution>); instantiate it for Model Exchange or Co-Simulation",
                Call::InstantiateScheduledExecution.name(Api::Fmi3),
                M::INFO.name
            ),
        );
    }));
    std::ptr::null_mut()
}

/// `fmi3GetInt64`: the enumerations.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn get_int64<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: (*mut i64, usize),
) -> Fmi3Status {
    let call = Call::Get(ValueType::Int64);
    let f = Instance::<M>::get_int64;
    // SAFETY: per this function's contract.
    unsafe { shared_abi::get_values::<InstanceData<M>, _>(c, call, vr, n_vr, values, f) }
}

/// `fmi3SetInt64`: the enumerations.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn set_int64<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    values: (*const i64, usize),
) -> Fmi3Status {
    let call = Call::Set(ValueType::Int64);
    let f = Instance::<M>::set_int64;
    // SAFETY: per this function's contract.
    unsafe { shared_abi::set_values::<InstanceData<M>, _>(c, call, vr, n_vr, values, f) }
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
    let body = |inst: &mut Instance<M>| {
        // SAFETY: vr holds n value references (FMI contract).
        let vrs = unsafe { slice(vr, n) };
        inst.values_of_absent_type(call, type_label, vrs, n)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<InstanceData<M>>(c, call, body) }
}

/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn get_number_of_variable_dependencies<M: Model>(
    c: Fmi3Instance,
    vr: Fmi3ValueReference,
    n: *mut usize,
) -> Fmi3Status {
    let call = Call::GetNumberOfVariableDependencies;
    let body = |inst: &mut Instance<M>| {
        if n.is_null() {
            let name = call.name(Api::Fmi3);
            return inst.fail(Status::Error, format!("{name}: nDependencies is NULL"));
        }
        match inst.variable_dependencies(call, vr) {
            Ok(deps) => {
                // SAFETY: non-NULL pointer to a size_t (FMI contract).
                unsafe { *n = deps.len() };
                Status::Ok
            }
            Err(s) => s,
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<InstanceData<M>>(c, call, body) }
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
    let body = |inst: &mut Instance<M>| {
        let deps = match inst.variable_dependencies(call, dependent) {
            Ok(d) => d,
            Err(s) => return s,
        };
        if n != deps.len() {
            return inst.fail(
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
            return inst.fail(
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
    unsafe { on_instance::<InstanceData<M>>(c, call, body) }
}

/// `fmi3UpdateDiscreteStates`.
///
/// # Safety
/// FMI 3.0 pointer contract.
pub unsafe fn update_discrete_states<M: Model>(
    c: Fmi3Instance,
    flags: [*mut Fmi3Boolean; 5],
    next_time: *mut f64,
) -> Fmi3Status {
    let any_null = flags.iter().any(|p| p.is_null()) || next_time.is_null();
    let missing = any_null.then_some("an output argument is NULL");
    let write = |e: &crate::instance::EventInfo| {
        let [
            needs_update,
            terminate,
            nominals_changed,
            values_changed,
            next_defined,
        ] = flags;
        // SAFETY: all six are non-NULL (else `missing`) and point to values the host owns
        // (FMI contract).
        unsafe {
            *needs_update = boolean(e.new_discrete_states_needed);
            *terminate = boolean(e.terminate_simulation);
            *nominals_changed = boolean(e.nominals_of_continuous_states_changed);
            *values_changed = boolean(e.values_of_continuous_states_changed);
            *next_defined = boolean(e.next_event_time.is_some());
            *next_time = e.next_event_time.unwrap_or(0.0);
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { shared_abi::update_discrete_states::<InstanceData<M>>(c, missing, write) }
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
    let body = |inst: &mut Instance<M>| {
        if let Err(s) = inst.require(call) {
            return s;
        }
        if out.is_null() {
            let name = call.name(Api::Fmi3);
            return inst.fail(
                Status::Error,
                format!("{name}: the output argument is NULL"),
            );
        }
        // SAFETY: non-NULL pointer to a size_t (FMI contract).
        unsafe { *out = value };
        Status::Ok
    };
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<InstanceData<M>>(c, call, body) }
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
            let name = w.inst.name_of(Call::DoStep);
            return w.inst.fail(
                Status::Error,
                format!("{name}: an output argument (eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime) is NULL"),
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
    unsafe { with::<InstanceData<M>>(c, Call::DoStep, body) }
}

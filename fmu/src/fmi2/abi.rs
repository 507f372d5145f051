//! The FMI 2.0 C ABI over [`Instance`]: pointer checks, conversions, panics caught.
//!
//! Each function here is called by the `#[unsafe(no_mangle)]` symbol that [`crate::export_fmi2!`]
//! emits for a model. They check what C can get wrong (NULL pointers with a non-zero count, a
//! state pointer this instance never issued), convert to Rust slices and leave every FMI rule to
//! the instance. Every entry point runs inside `catch_unwind`: a panic in a model becomes
//! `fmi2Error` with a logged message, never an abort of the host.

use super::types::*;
use crate::description;
use crate::instance::{Api, Core, Instance, Interface, Lifecycle};
use crate::log::{Category, LogSink, Status};
use crate::model::Model;
use crate::snapshot;
use std::any::Any;
use std::ffi::{CStr, CString, c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// What an `fmi2Component` points to.
pub struct Fmi2Instance<M: Model> {
    pub inst: Instance<M>,
    /// FMU states handed out by this instance and not yet freed (addresses of `Box<Core<M>>`).
    states: Vec<usize>,
}

/// Forwards messages to the host's logger callback.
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

fn category_cstr(c: Category) -> &'static CStr {
    match c {
        Category::Events => c"logEvents",
        Category::StatusWarning => c"logStatusWarning",
        Category::StatusDiscard => c"logStatusDiscard",
        Category::StatusError => c"logStatusError",
        Category::StatusFatal => c"logStatusFatal",
        Category::All => c"logAll",
    }
}

fn to_cstring(s: &str) -> CString {
    CString::new(s.replace('\0', "\\0")).unwrap_or_default()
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

fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        format!("panic: {s}")
    } else if let Some(s) = payload.downcast_ref::<String>() {
        format!("panic: {s}")
    } else {
        "panic".to_string()
    }
}

/// Runs `f` on the instance behind `c`, mapping a panic to `fmi2Error`.
///
/// # Safety
/// `c` must be NULL or a pointer returned by `instantiate::<M>` and not yet freed.
unsafe fn with<M: Model>(
    c: Fmi2Component,
    call: &str,
    f: impl FnOnce(&mut Fmi2Instance<M>) -> Status,
) -> Fmi2Status {
    if c.is_null() {
        return FMI2_ERROR;
    }
    let p = c.cast::<Fmi2Instance<M>>();
    // SAFETY: per this function's contract `p` is a live instance created by `instantiate`, and
    // FMI allows only one call at a time per instance, so this is the only reference.
    let result = catch_unwind(AssertUnwindSafe(|| f(unsafe { &mut *p })));
    match result {
        Ok(s) => status_code(s),
        Err(payload) => {
            let what = panic_message(payload.as_ref());
            // SAFETY: as above; the reference used inside the closure is gone.
            let w = unsafe { &mut *p };
            let s = catch_unwind(AssertUnwindSafe(|| w.inst.poisoned(call, &what)));
            status_code(s.unwrap_or(Status::Error))
        }
    }
}

/// A slice from C's `(pointer, count)`; `(NULL, 0)` is legal and gives an empty slice.
///
/// # Safety
/// If non-NULL, `p` must point to `n` valid values for the duration of the call.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: non-NULL with n elements per this function's contract.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// # Safety
/// As [`slice`], and the memory must be writable and not aliased.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: non-NULL, n writable elements per this function's contract.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

fn null_arg<M: Model>(w: &mut Fmi2Instance<M>, call: &str, arg: &str, n: usize) -> Status {
    w.inst.fail(
        Status::Error,
        format!("{call}: {arg} is NULL but {n} values were announced"),
    )
}

/// # Safety
/// `s` must be NULL or a NUL-terminated string.
unsafe fn str_arg<'a>(s: *const c_char) -> Option<&'a str> {
    if s.is_null() {
        return None;
    }
    // SAFETY: non-NULL NUL-terminated string per this function's contract.
    unsafe { CStr::from_ptr(s) }.to_str().ok()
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
        let boxed = Box::new(Fmi2Instance {
            inst,
            states: Vec::new(),
        });
        Box::into_raw(boxed).cast::<c_void>()
    });
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` NULL or a live instance of `M`; it must not be used afterwards.
pub unsafe fn free_instance<M: Model>(c: Fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(|| {
        // SAFETY: created by Box::into_raw in `instantiate` and freed only here (FMI contract).
        let w = unsafe { Box::from_raw(c.cast::<Fmi2Instance<M>>()) };
        for &s in &w.states {
            // SAFETY: every registered state came from Box::into_raw of a Core<M>.
            drop(unsafe { Box::from_raw(s as *mut Core<M>) });
        }
    });
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        // SAFETY: categories holds n string pointers (FMI contract).
        let Some(cats) = (unsafe { slice(categories, n) }) else {
            return null_arg(w, "fmi2SetDebugLogging", "categories", n);
        };
        let mut names = Vec::with_capacity(n);
        for &p in cats {
            // SAFETY: each entry is a NUL-terminated string (FMI contract) or NULL.
            match unsafe { str_arg(p) } {
                Some(s) => names.push(s),
                None => {
                    return w.inst.fail(
                        Status::Error,
                        "fmi2SetDebugLogging: a category is NULL or not UTF-8",
                    );
                }
            }
        }
        w.inst.set_debug_logging(logging_on != FMI2_FALSE, &names)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, "fmi2SetDebugLogging", body) }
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
    unsafe { with::<M>(c, "fmi2SetupExperiment", body) }
}

/// Lifecycle calls without arguments.
///
/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn lifecycle_call<M: Model>(
    c: Fmi2Component,
    call: &str,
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
    call: &str,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut T,
) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        // SAFETY: vr holds n value references (FMI contract).
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null_arg(w, call, "vr", n);
        };
        // SAFETY: value has room for n values (FMI contract).
        let Some(out) = (unsafe { slice_mut(value, n) }) else {
            return null_arg(w, call, "value", n);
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
    call: &str,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const T,
) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        // SAFETY: vr holds n value references (FMI contract).
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null_arg(w, call, "vr", n);
        };
        // SAFETY: value holds n values (FMI contract).
        let Some(vals) = (unsafe { slice(value, n) }) else {
            return null_arg(w, call, "value", n);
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
    let body = |w: &mut Fmi2Instance<M>| {
        // SAFETY: vr holds n value references (FMI contract).
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null_arg(w, "fmi2GetBoolean", "vr", n);
        };
        // SAFETY: value has room for n values (FMI contract).
        let Some(out) = (unsafe { slice_mut(value, n) }) else {
            return null_arg(w, "fmi2GetBoolean", "value", n);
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
                *o = if v { FMI2_TRUE } else { FMI2_FALSE };
            }
        }
        s
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, "fmi2GetBoolean", body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn set_boolean<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const Fmi2Boolean,
) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        // SAFETY: vr holds n value references (FMI contract).
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null_arg(w, "fmi2SetBoolean", "vr", n);
        };
        // SAFETY: value holds n values (FMI contract).
        let Some(vals) = (unsafe { slice(value, n) }) else {
            return null_arg(w, "fmi2SetBoolean", "value", n);
        };
        let b: Vec<bool> = vals.iter().map(|&v| v != FMI2_FALSE).collect();
        w.inst.set(vrs, &b)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, "fmi2SetBoolean", body) }
}

/// The models declare no String variables: any value reference is unknown.
///
/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn string_values<M: Model>(
    c: Fmi2Component,
    call: &str,
    vr: *const Fmi2ValueReference,
    n: usize,
) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        // SAFETY: vr holds n value references (FMI contract).
        match unsafe { slice(vr, n) } {
            None => null_arg(w, call, "vr", n),
            Some([]) => Status::Ok,
            Some(vrs) => w.inst.fail(
                Status::Error,
                format!(
                    "{call}: unknown value reference {} ({} has no String variables)",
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
    unsafe { with::<M>(c, "fmi2DoStep", body) }
}

impl<M: Model> Fmi2Instance<M> {
    fn issue(&mut self, core: Core<M>) -> Fmi2FmuState {
        let p = Box::into_raw(Box::new(core));
        self.states.push(p as usize);
        p.cast::<c_void>()
    }

    /// The state behind `s`, if this instance issued it and it was not freed.
    fn state_mut(&mut self, s: Fmi2FmuState) -> Option<&mut Core<M>> {
        if s.is_null() || !self.states.contains(&(s as usize)) {
            return None;
        }
        // SAFETY: registered addresses come from Box::into_raw of a Core<M> and stay valid
        // until fmi2FreeFMUstate removes them.
        Some(unsafe { &mut *s.cast::<Core<M>>() })
    }

    fn unknown_state(&mut self, call: &str) -> Status {
        self.inst.fail(
            Status::Error,
            format!(
                "{call}: the FMU state pointer was not issued by this instance or was already freed"
            ),
        )
    }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn get_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        if state.is_null() {
            return w
                .inst
                .fail(Status::Error, "fmi2GetFMUstate: FMUstate is NULL");
        }
        let core = match w.inst.get_state() {
            Ok(core) => core,
            Err(s) => return s,
        };
        // SAFETY: `state` is a valid pointer to an FMUstate slot (checked non-NULL).
        let slot = unsafe { &mut *state };
        if slot.is_null() {
            *slot = w.issue(core);
        } else if let Some(existing) = w.state_mut(*slot) {
            *existing = core;
        } else {
            return w.unknown_state("fmi2GetFMUstate");
        }
        Status::Ok
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, "fmi2GetFMUstate", body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn set_fmu_state<M: Model>(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        let Some(core) = w.state_mut(state).map(|s| s.clone()) else {
            return w.unknown_state("fmi2SetFMUstate");
        };
        w.inst.set_state(&core)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, "fmi2SetFMUstate", body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn free_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        if state.is_null() {
            return Status::Ok;
        }
        // SAFETY: non-NULL pointer to an FMUstate slot.
        let slot = unsafe { &mut *state };
        if slot.is_null() {
            return Status::Ok;
        }
        let addr = *slot as usize;
        let Some(pos) = w.states.iter().position(|&s| s == addr) else {
            return w.unknown_state("fmi2FreeFMUstate");
        };
        w.states.swap_remove(pos);
        // SAFETY: the address was registered, so it came from Box::into_raw of a Core<M>.
        drop(unsafe { Box::from_raw(addr as *mut Core<M>) });
        *slot = std::ptr::null_mut();
        Status::Ok
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, "fmi2FreeFMUstate", body) }
}

fn serialized<M: Model>(
    w: &mut Fmi2Instance<M>,
    call: &str,
    state: Fmi2FmuState,
) -> Result<Vec<u8>, Status> {
    w.inst.require_serialization(call)?;
    let token = w.inst.token().to_owned();
    let Some(core) = w.state_mut(state) else {
        return Err(w.unknown_state(call));
    };
    snapshot::serialize(&token, core)
        .map_err(|m| w.inst.fail(Status::Error, format!("{call}: {m}")))
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        if size.is_null() {
            return w
                .inst
                .fail(Status::Error, "fmi2SerializedFMUstateSize: size is NULL");
        }
        match serialized(w, "fmi2SerializedFMUstateSize", state) {
            Ok(bytes) => {
                // SAFETY: non-NULL pointer to a size_t (FMI contract).
                unsafe { *size = bytes.len() };
                Status::Ok
            }
            Err(s) => s,
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, "fmi2SerializedFMUstateSize", body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    out: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        let bytes = match serialized(w, "fmi2SerializeFMUstate", state) {
            Ok(b) => b,
            Err(s) => return s,
        };
        if size != bytes.len() {
            return w.inst.fail(
                Status::Error,
                format!(
                    "fmi2SerializeFMUstate: size {size} differs from fmi2SerializedFMUstateSize = {}",
                    bytes.len()
                ),
            );
        }
        // SAFETY: `out` has room for `size` bytes (FMI contract).
        let Some(dst) = (unsafe { slice_mut(out.cast::<u8>(), size) }) else {
            return null_arg(w, "fmi2SerializeFMUstate", "serializedState", size);
        };
        dst.copy_from_slice(&bytes);
        Status::Ok
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, "fmi2SerializeFMUstate", body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        if let Err(s) = w.inst.require_serialization("fmi2DeSerializeFMUstate") {
            return s;
        }
        if state.is_null() {
            return w
                .inst
                .fail(Status::Error, "fmi2DeSerializeFMUstate: FMUstate is NULL");
        }
        // SAFETY: `bytes` holds `size` bytes (FMI contract).
        let Some(src) = (unsafe { slice(bytes.cast::<u8>(), size) }) else {
            return null_arg(w, "fmi2DeSerializeFMUstate", "serializedState", size);
        };
        let core = match snapshot::deserialize::<M>(w.inst.token(), src) {
            Ok(core) => core,
            Err(m) => {
                return w
                    .inst
                    .fail(Status::Error, format!("fmi2DeSerializeFMUstate: {m}"));
            }
        };
        if core.lifecycle == Lifecycle::Fatal {
            return w.inst.fail(
                Status::Error,
                "fmi2DeSerializeFMUstate: the state was taken in the fatal state",
            );
        }
        // SAFETY: non-NULL pointer to an FMUstate slot.
        let slot = unsafe { &mut *state };
        if slot.is_null() {
            *slot = w.issue(core);
        } else if let Some(existing) = w.state_mut(*slot) {
            *existing = core;
        } else {
            return w.unknown_state("fmi2DeSerializeFMUstate");
        }
        Status::Ok
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, "fmi2DeSerializeFMUstate", body) }
}

/// A function of the standard this FMU exports but does not provide (Model Exchange, input and
/// output derivatives, asynchronous steps): `fmi2Error` with the reason logged.
///
/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn unsupported<M: Model>(c: Fmi2Component, call: &str, why: &str) -> Fmi2Status {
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
    let body = |w: &mut Fmi2Instance<M>| {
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
    unsafe { with::<M>(c, "fmi2GetRealStatus", body) }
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
    let body = |w: &mut Fmi2Instance<M>| {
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
    unsafe { with::<M>(c, "fmi2GetBooleanStatus", body) }
}

/// Status queries that only make sense after an asynchronous `fmi2DoStep` (never returned).
///
/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn status_discard<M: Model>(c: Fmi2Component, call: &str) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        w.inst.fail(
            Status::Discard,
            format!("{call}: fmi2DoStep never returns fmi2Pending, so there is no such status"),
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
    call: &str,
    x: *const Fmi2Real,
    n: usize,
    f: fn(&mut Instance<M>, &[f64]) -> Status,
) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        // SAFETY: x holds n values (FMI contract).
        let Some(v) = (unsafe { slice(x, n) }) else {
            return null_arg(w, call, "the array", n);
        };
        f(&mut w.inst, v)
    };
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
    call: &str,
    x: *mut Fmi2Real,
    n: usize,
    f: fn(&mut Instance<M>, &mut [f64]) -> Status,
) -> Fmi2Status {
    let body = |w: &mut Fmi2Instance<M>| {
        // SAFETY: x has room for n values (FMI contract).
        let Some(v) = (unsafe { slice_mut(x, n) }) else {
            return null_arg(w, call, "the array", n);
        };
        f(&mut w.inst, v)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn set_time<M: Model>(c: Fmi2Component, t: Fmi2Real) -> Fmi2Status {
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, "fmi2SetTime", |w| w.inst.set_time(t)) }
}

/// # Safety
/// FMI 2.0 pointer contract.
pub unsafe fn new_discrete_states<M: Model>(
    c: Fmi2Component,
    info: *mut Fmi2EventInfo,
) -> Fmi2Status {
    let call = "fmi2NewDiscreteStates";
    let body = |w: &mut Fmi2Instance<M>| {
        if info.is_null() {
            return w
                .inst
                .fail(Status::Error, format!("{call}: eventInfo is NULL"));
        }
        let (status, e) = w.inst.new_discrete_states();
        let b = |v: bool| if v { FMI2_TRUE } else { FMI2_FALSE };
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
    let call = "fmi2CompletedIntegratorStep";
    let body = |w: &mut Fmi2Instance<M>| {
        if enter_event_mode.is_null() || terminate.is_null() {
            return w.inst.fail(
                Status::Error,
                format!("{call}: enterEventMode or terminateSimulation is NULL"),
            );
        }
        let (status, enter, term) = w.inst.completed_integrator_step();
        // SAFETY: both non-NULL and writable (FMI contract).
        unsafe {
            *enter_event_mode = if enter { FMI2_TRUE } else { FMI2_FALSE };
            *terminate = if term { FMI2_TRUE } else { FMI2_FALSE };
        }
        status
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
    let call = "fmi2GetDirectionalDerivative";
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
                format!("{call}: an array argument is NULL but elements were announced"),
            ),
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<M>(c, call, body) }
}

//! What the FMI 2.0 and FMI 3.0 C ABI layers share: turning C's pointers into Rust values,
//! catching panics at the boundary, the FMU-state registry and the calls whose bodies do not
//! depend on the FMI version.
//!
//! Messages name calls and arguments as the instance's FMI version does
//! ([`Instance::name_of`]).
//!
//! No FMI call touches thread-local storage unless it catches a panic (std's panic count is
//! thread-local). An FMU is loaded with `dlopen`, so its thread-locals are dynamic TLS, and on
//! aarch64 Linux glibc 2.34 to 2.38 without the fix for its bug 29039 the first such access
//! after the host has unloaded other libraries can compute a wrong address and crash the host.
//! The exporter therefore keeps std's hashed collections (seeded from thread-local keys) and
//! thread handles out of every path; `harness/tests/no_thread_local_storage.rs` shows that no
//! call of a packaged FMU reaches `__tls_get_addr`.

use crate::instance::{Api, Call, Core, Instance, Lifecycle};
use crate::log::{Category, LogSink, Status};
use crate::model::Model;
use crate::snapshot;
use std::any::Any;
use std::cell::UnsafeCell;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::marker::PhantomData;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

/// The C status code of `s`: `fmi2Status` and `fmi3Status` enumerate the same codes in the
/// same order.
pub const fn status_code(s: Status) -> c_int {
    s.code()
}

/// The name of a log category as the host knows it (the same in both versions).
pub fn category_cstr(c: Category) -> &'static CStr {
    match c {
        Category::Events => c"logEvents",
        Category::StatusWarning => c"logStatusWarning",
        Category::StatusDiscard => c"logStatusDiscard",
        Category::StatusError => c"logStatusError",
        Category::StatusFatal => c"logStatusFatal",
        Category::All => c"logAll",
    }
}

/// A C string of `s`; an interior NUL is written as `\0` so that no message is cut short.
pub fn to_cstring(s: &str) -> CString {
    CString::new(s.replace('\0', "\\0")).unwrap_or_default()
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

/// What an FMI instance handle of one version points to: the instance, the FMU states it
/// issued and what the version's C layer keeps beside them; with the version's C boolean.
pub trait Wrapper {
    type Model: Model;
    /// `fmi2Boolean` (an `int`) or `fmi3Boolean` (a byte).
    type Boolean: CBoolean;
    /// The version, for the names in messages.
    const API: Api;
    fn parts(&mut self) -> (&mut Instance<Self::Model>, &mut FmuStates<Self::Model>);
}

/// A C boolean: `fmi2Boolean` is an `int`, `fmi3Boolean` a byte (C `bool`, read as `u8` so
/// that a host passing another non-zero byte cannot create an invalid Rust `bool`).
pub trait CBoolean: Copy {
    fn of(b: bool) -> Self;
    /// Whether a C boolean from the host is true (any non-zero value is).
    fn is_true(self) -> bool;
}

impl CBoolean for c_int {
    fn of(b: bool) -> c_int {
        c_int::from(b)
    }
    fn is_true(self) -> bool {
        self != 0
    }
}

impl CBoolean for u8 {
    fn of(b: bool) -> u8 {
        u8::from(b)
    }
    fn is_true(self) -> bool {
        self != 0
    }
}

/// What an FMI instance handle points to: the wrapper, and beside it what a call may use while
/// another call of the same instance is still running. That happens when the host calls into
/// the instance from a callback the instance is running (FMI 3.0's intermediate update, either
/// version's logger) or from a second thread at the same time; the standard allows neither
/// (FMI 3.0 Intermediate Update Mode with neither getting nor setting allowed), and the
/// instance must not be touched then: the outer call holds it.
pub struct Handle<W> {
    /// A call of this instance is running.
    busy: AtomicBool,
    /// Reports a refused overlapping call (the instance's own logger belongs to the outer call).
    overlap_log: Mutex<Box<dyn LogSink>>,
    inner: UnsafeCell<W>,
}

impl<W> Handle<W> {
    /// The handle of a new instance, as the pointer the host receives.
    pub fn into_raw(inner: W, overlap_log: Box<dyn LogSink>) -> *mut c_void {
        let handle = Box::new(Handle {
            busy: AtomicBool::new(false),
            overlap_log: Mutex::new(overlap_log),
            inner: UnsafeCell::new(inner),
        });
        Box::into_raw(handle).cast::<c_void>()
    }

    /// Marks the instance busy; false (and the refusal logged) if it already was.
    #[inline]
    fn enter(&self, call: Call, api: Api) -> bool {
        if !self.busy.swap(true, Ordering::Acquire) {
            return true;
        }
        self.refuse_overlap(call, api);
        false
    }

    #[cold]
    #[inline(never)]
    fn refuse_overlap(&self, call: Call, api: Api) {
        if let Ok(mut log) = self.overlap_log.lock() {
            log.emit(
                Status::Error,
                Category::StatusError,
                &format!(
                    "{} was called while another call of this instance is still running \
                     (from inside a callback, such as the intermediate update or the logger, or \
                     from another thread): not allowed, the call is refused",
                    call.name(api)
                ),
            );
        }
    }

    fn leave(&self) {
        self.busy.store(false, Ordering::Release);
    }
}

/// Runs `f` on the `W` behind `c`, turning a panic into the error state of the instance with
/// the panic's message logged: a panic must not unwind into the host. A call that returns
/// `Error` leaves the instance in the error state too (see [`Instance::failed`]). `None` if `c` is NULL;
/// `Error` without touching the instance if another call of it is running.
///
/// # Safety
/// `c` must be NULL or a pointer from [`Handle::into_raw`] of a `W`, not yet freed.
pub unsafe fn guarded<W: Wrapper>(
    c: *mut c_void,
    call: Call,
    f: impl FnOnce(&mut W) -> Status,
) -> Option<Status> {
    let api = W::API;
    if c.is_null() {
        return None;
    }
    // SAFETY: per this function's contract `c` is a live handle; only a shared reference to it
    // is made here, which an overlapping call may hold too (the wrapper sits in an UnsafeCell).
    let handle = unsafe { &*c.cast::<Handle<W>>() };
    if !handle.enter(call, api) {
        return Some(Status::Error);
    }
    let p = handle.inner.get();
    // SAFETY: `busy` was set by this call, so no other reference to the wrapper exists until
    // `leave`.
    let result = catch_unwind(AssertUnwindSafe(|| f(unsafe { &mut *p })));
    let status = match result {
        Ok(Status::Error) => {
            // SAFETY: as above; the reference used inside the closure is gone.
            let w = unsafe { &mut *p };
            let _ = catch_unwind(AssertUnwindSafe(|| w.parts().0.failed()));
            Status::Error
        }
        Ok(s) => s,
        Err(payload) => {
            let what = panic_message(payload.as_ref());
            // SAFETY: as above; the reference used inside the closure is gone.
            let w = unsafe { &mut *p };
            let s = catch_unwind(AssertUnwindSafe(|| w.parts().0.poisoned(call, &what)));
            s.unwrap_or(Status::Error)
        }
    };
    handle.leave();
    Some(status)
}

/// Frees the `W` behind `c` (and with it the FMU states it issued); a panic is swallowed. A
/// free while another call of the instance runs (from its callback) is refused and logged.
///
/// # Safety
/// `c` NULL or a pointer from [`Handle::into_raw`] of a `W`; it must not be used afterwards.
pub unsafe fn free_handle<W>(c: *mut c_void, api: Api) {
    if c.is_null() {
        return;
    }
    // SAFETY: a live handle per this function's contract; shared reference as in `guarded`.
    let handle = unsafe { &*c.cast::<Handle<W>>() };
    if !handle.enter(Call::FreeInstance, api) {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: created by Handle::into_raw at instantiation, freed only here (FMI contract),
        // and no call of it is running.
        drop(unsafe { Box::from_raw(c.cast::<Handle<W>>()) });
    }));
}

/// A slice from C's `(pointer, count)`; `(NULL, 0)` is legal and gives an empty slice.
///
/// # Safety
/// If non-NULL, `p` must point to `n` valid values for the duration of the call.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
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
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: non-NULL, n writable elements per this function's contract.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// # Safety
/// `s` must be NULL or a NUL-terminated string.
pub unsafe fn str_arg<'a>(s: *const c_char) -> Option<&'a str> {
    if s.is_null() {
        return None;
    }
    // SAFETY: non-NULL NUL-terminated string per this function's contract.
    unsafe { CStr::from_ptr(s) }.to_str().ok()
}

/// The error for an array argument that is NULL although `n` values were announced.
pub fn null_arg<M: Model>(inst: &mut Instance<M>, call: Call, arg: &str, n: usize) -> Status {
    let call = inst.name_of(call);
    inst.fail(
        Status::Error,
        format!("{call}: {arg} is NULL but {n} values were announced"),
    )
}

/// `fmi2SetDebugLogging` / `fmi3SetDebugLogging`.
///
/// # Safety
/// `categories` NULL or `n` pointers, each NULL or a NUL-terminated string.
pub unsafe fn set_debug_logging<M: Model>(
    inst: &mut Instance<M>,
    logging_on: bool,
    n: usize,
    categories: *const *const c_char,
) -> Status {
    if let Err(s) = inst.require(Call::SetDebugLogging) {
        return s;
    }
    let call = inst.name_of(Call::SetDebugLogging);
    // SAFETY: categories holds n string pointers (this function's contract).
    let Some(cats) = (unsafe { slice(categories, n) }) else {
        return null_arg(inst, Call::SetDebugLogging, "categories", n);
    };
    let mut names = Vec::with_capacity(n);
    for &p in cats {
        // SAFETY: each entry is a NUL-terminated string or NULL (this function's contract).
        match unsafe { str_arg(p) } {
            Some(s) => names.push(s),
            None => {
                return inst.fail(
                    Status::Error,
                    format!("{call}: a category is NULL or not UTF-8"),
                );
            }
        }
    }
    inst.set_debug_logging(logging_on, &names)
}

/// The calls taking one array of Reals (`fmi2SetContinuousStates`, ...).
///
/// # Safety
/// `x` NULL or `n` values.
pub unsafe fn real_array_in<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    x: *const f64,
    n: usize,
    f: fn(&mut Instance<M>, &[f64]) -> Status,
) -> Status {
    // SAFETY: x holds n values (this function's contract).
    let Some(v) = (unsafe { slice(x, n) }) else {
        return null_arg(inst, call, "the array", n);
    };
    f(inst, v)
}

/// The calls filling one array of Reals (`fmi2GetDerivatives`, ...).
///
/// # Safety
/// `x` NULL or room for `n` values.
pub unsafe fn real_array_out<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    x: *mut f64,
    n: usize,
    f: fn(&mut Instance<M>, &mut [f64]) -> Status,
) -> Status {
    // SAFETY: x has room for n values (this function's contract).
    let Some(v) = (unsafe { slice_mut(x, n) }) else {
        return null_arg(inst, call, "the array", n);
    };
    f(inst, v)
}

/// `fmi2CompletedIntegratorStep` / `fmi3CompletedIntegratorStep`; `boolean` is the version's
/// C boolean of a `bool`.
///
/// # Safety
/// Both pointers NULL or writable.
pub unsafe fn completed_integrator_step<M: Model, B>(
    inst: &mut Instance<M>,
    enter_event_mode: *mut B,
    terminate: *mut B,
    boolean: fn(bool) -> B,
) -> Status {
    if enter_event_mode.is_null() || terminate.is_null() {
        let call = inst.name_of(Call::CompletedIntegratorStep);
        return inst.fail(
            Status::Error,
            format!("{call}: enterEventMode or terminateSimulation is NULL"),
        );
    }
    let (status, enter, term) = inst.completed_integrator_step();
    // SAFETY: both non-NULL and writable (this function's contract).
    unsafe {
        *enter_event_mode = boolean(enter);
        *terminate = boolean(term);
    }
    status
}

/// The FMU states an instance has handed out and not yet freed: a state pointer from the host
/// is used only if it is one of these, so a stale or foreign pointer is an error, not a crash.
pub struct FmuStates<M: Model> {
    /// Addresses of `Box<Core<M>>`.
    addrs: Vec<usize>,
    _core: PhantomData<Core<M>>,
}

impl<M: Model> Default for FmuStates<M> {
    fn default() -> Self {
        FmuStates {
            addrs: Vec::new(),
            _core: PhantomData,
        }
    }
}

impl<M: Model> Drop for FmuStates<M> {
    fn drop(&mut self) {
        for &s in &self.addrs {
            // SAFETY: every registered address came from Box::into_raw of a Core<M> and is
            // freed only here or in `free`, which unregisters it.
            drop(unsafe { Box::from_raw(s as *mut Core<M>) });
        }
    }
}

impl<M: Model> FmuStates<M> {
    fn issue(&mut self, core: Core<M>) -> *mut c_void {
        let p = Box::into_raw(Box::new(core));
        self.addrs.push(p as usize);
        p.cast::<c_void>()
    }

    /// The state behind `s`, if this instance issued it and it was not freed.
    fn get_mut(&mut self, s: *mut c_void) -> Option<&mut Core<M>> {
        if s.is_null() || !self.addrs.contains(&(s as usize)) {
            return None;
        }
        // SAFETY: registered addresses come from Box::into_raw of a Core<M> and stay valid
        // until `free` removes them.
        Some(unsafe { &mut *s.cast::<Core<M>>() })
    }

    /// Frees the state behind `s`; false if this instance did not issue it.
    fn free(&mut self, s: *mut c_void) -> bool {
        let addr = s as usize;
        let Some(pos) = self.addrs.iter().position(|&a| a == addr) else {
            return false;
        };
        self.addrs.swap_remove(pos);
        // SAFETY: the address was registered, so it came from Box::into_raw of a Core<M>.
        drop(unsafe { Box::from_raw(addr as *mut Core<M>) });
        true
    }

    /// Stores `core` in the slot: a new state if the slot is NULL, else overwrites the state
    /// the slot holds.
    fn store(
        &mut self,
        inst: &mut Instance<M>,
        call: &str,
        slot: &mut *mut c_void,
        core: Core<M>,
    ) -> Status {
        if slot.is_null() {
            *slot = self.issue(core);
        } else if let Some(existing) = self.get_mut(*slot) {
            *existing = core;
        } else {
            return unknown_state(inst, call);
        }
        Status::Ok
    }

    /// The serialized bytes of the state behind `state`.
    fn serialized(
        &mut self,
        inst: &mut Instance<M>,
        call: Call,
        state: *mut c_void,
    ) -> Result<Vec<u8>, Status> {
        inst.require_serialization(call)?;
        let call = inst.name_of(call);
        let token = inst.token().to_owned();
        let Some(core) = self.get_mut(state) else {
            return Err(unknown_state(inst, call));
        };
        snapshot::serialize(&token, core)
            .map_err(|m| inst.fail(Status::Error, format!("{call}: {m}")))
    }
}

fn unknown_state<M: Model>(inst: &mut Instance<M>, call: &str) -> Status {
    inst.fail(
        Status::Error,
        format!(
            "{call}: the FMU state pointer was not issued by this instance or was already freed"
        ),
    )
}

/// `fmi2GetFMUstate` / `fmi3GetFMUState`.
///
/// # Safety
/// `state` NULL or a valid pointer to a state slot.
pub unsafe fn get_fmu_state<M: Model>(
    inst: &mut Instance<M>,
    states: &mut FmuStates<M>,
    state: *mut *mut c_void,
) -> Status {
    let call_id = Call::GetFmuState;
    let call = inst.name_of(call_id);
    if state.is_null() {
        let arg = inst.api().fmu_state();
        return inst.fail(Status::Error, format!("{call}: {arg} is NULL"));
    }
    let core = match inst.get_state() {
        Ok(core) => core,
        Err(s) => return s,
    };
    // SAFETY: `state` is a valid pointer to an FMUstate slot (checked non-NULL).
    let slot = unsafe { &mut *state };
    states.store(inst, call, slot, core)
}

/// `fmi2SetFMUstate` / `fmi3SetFMUState`.
pub fn set_fmu_state<M: Model>(
    inst: &mut Instance<M>,
    states: &mut FmuStates<M>,
    state: *mut c_void,
) -> Status {
    let call_id = Call::SetFmuState;
    let call = inst.name_of(call_id);
    let Some(core) = states.get_mut(state).map(|s| s.clone()) else {
        return unknown_state(inst, call);
    };
    inst.set_state(&core)
}

/// `fmi2FreeFMUstate` / `fmi3FreeFMUState`.
///
/// # Safety
/// `state` NULL or a valid pointer to a state slot.
pub unsafe fn free_fmu_state<M: Model>(
    inst: &mut Instance<M>,
    states: &mut FmuStates<M>,
    state: *mut *mut c_void,
) -> Status {
    let call_id = Call::FreeFmuState;
    let call = inst.name_of(call_id);
    if state.is_null() {
        return Status::Ok;
    }
    // SAFETY: non-NULL pointer to an FMUstate slot (this function's contract).
    let slot = unsafe { &mut *state };
    if slot.is_null() {
        return Status::Ok;
    }
    if !states.free(*slot) {
        return unknown_state(inst, call);
    }
    *slot = std::ptr::null_mut();
    Status::Ok
}

/// `fmi2SerializedFMUstateSize` / `fmi3SerializedFMUStateSize`.
///
/// # Safety
/// `size` NULL or writable.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    inst: &mut Instance<M>,
    states: &mut FmuStates<M>,
    state: *mut c_void,
    size: *mut usize,
) -> Status {
    let call_id = Call::SerializedFmuStateSize;
    let call = inst.name_of(call_id);
    if size.is_null() {
        return inst.fail(Status::Error, format!("{call}: size is NULL"));
    }
    match states.serialized(inst, call_id, state) {
        Ok(bytes) => {
            // SAFETY: non-NULL pointer to a size_t (this function's contract).
            unsafe { *size = bytes.len() };
            Status::Ok
        }
        Err(s) => s,
    }
}

/// `fmi2SerializeFMUstate` / `fmi3SerializeFMUState`.
///
/// # Safety
/// `out` NULL or room for `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    inst: &mut Instance<M>,
    states: &mut FmuStates<M>,
    state: *mut c_void,
    out: *mut u8,
    size: usize,
) -> Status {
    let call_id = Call::SerializeFmuState;
    let call = inst.name_of(call_id);
    let bytes = match states.serialized(inst, call_id, state) {
        Ok(b) => b,
        Err(s) => return s,
    };
    if size != bytes.len() {
        return inst.fail(
            Status::Error,
            format!(
                "{call}: size {size} differs from {} = {}",
                inst.name_of(Call::SerializedFmuStateSize),
                bytes.len()
            ),
        );
    }
    // SAFETY: `out` has room for `size` bytes (this function's contract).
    let Some(dst) = (unsafe { slice_mut(out, size) }) else {
        return null_arg(inst, call_id, "serializedState", size);
    };
    dst.copy_from_slice(&bytes);
    Status::Ok
}

/// `fmi2DeSerializeFMUstate` / `fmi3DeserializeFMUState`.
///
/// # Safety
/// `bytes` NULL or `size` bytes; `state` NULL or a valid pointer to a state slot.
pub unsafe fn deserialize_fmu_state<M: Model>(
    inst: &mut Instance<M>,
    states: &mut FmuStates<M>,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> Status {
    let call_id = Call::DeserializeFmuState;
    let call = inst.name_of(call_id);
    if let Err(s) = inst.require_serialization(call_id) {
        return s;
    }
    if state.is_null() {
        let arg = inst.api().fmu_state();
        return inst.fail(Status::Error, format!("{call}: {arg} is NULL"));
    }
    // SAFETY: `bytes` holds `size` bytes (this function's contract).
    let Some(src) = (unsafe { slice(bytes, size) }) else {
        return null_arg(inst, call_id, "serializedState", size);
    };
    let core = match snapshot::deserialize::<M>(inst.token(), src) {
        Ok(core) => core,
        Err(m) => return inst.fail(Status::Error, format!("{call}: {m}")),
    };
    if core.lifecycle == Lifecycle::Fatal {
        return inst.fail(
            Status::Error,
            format!("{call}: the state was taken in the fatal state"),
        );
    }
    // SAFETY: non-NULL pointer to an FMUstate slot (this function's contract).
    let slot = unsafe { &mut *state };
    states.store(inst, call, slot, core)
}

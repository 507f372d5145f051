//! The C ABI functions whose bodies FMI 2.0 and FMI 3.0 share, written once and generic over
//! the version's instance handle ([`Wrapper`]): the lifecycle calls without arguments, the
//! value access, the FMU-state calls, the Model Exchange arrays, the derivatives. The version
//! layers (`fmi2`, `fmi3`) keep only what differs: instantiation, the calls one version
//! alone has and the C signatures, which [`__fmi_shared_exports!`](crate::__fmi_shared_exports)
//! emits for the shared calls from the version's names and C types.
//!
//! Every function runs its body through [`ffi::guarded`]: NULL instances, overlapping calls
//! and panics never reach the instance or the host.

use crate::description;
use crate::ffi::{self, CBoolean, Wrapper, null_arg, slice, slice_mut, status_code, str_arg};
use crate::instance::{Api, Call, EventInfo, Instance, Scalar, ValueType};
use crate::log::{LogSink, Status};
use crate::model::Model;
use std::ffi::{c_char, c_int, c_void};

/// Runs `f` on the wrapper behind `c`; its status as the C code (`Error` for a NULL instance).
///
/// # Safety
/// `c` must be NULL or a pointer returned by an instantiate function of `W`, not yet freed.
pub unsafe fn with<W: Wrapper>(
    c: *mut c_void,
    call: Call,
    f: impl FnOnce(&mut W) -> Status,
) -> c_int {
    // SAFETY: `c` per this function's contract.
    let status = unsafe { ffi::guarded::<W>(c, call, f) };
    status_code(status.unwrap_or(Status::Error))
}

/// [`with`] for a body that needs only the instance.
///
/// # Safety
/// As [`with`].
pub unsafe fn on_instance<W: Wrapper>(
    c: *mut c_void,
    call: Call,
    f: impl FnOnce(&mut Instance<W::Model>) -> Status,
) -> c_int {
    // SAFETY: `c` per this function's contract.
    unsafe { with::<W>(c, call, |w| f(w.parts().0)) }
}

/// `fmi2FreeInstance` / `fmi3FreeInstance`.
///
/// # Safety
/// `c` NULL or a live instance of `W`; it must not be used afterwards.
pub unsafe fn free_instance<W: Wrapper>(c: *mut c_void) {
    // SAFETY: per this function's contract.
    unsafe { ffi::free_handle::<W>(c, W::API) }
}

/// `fmi2SetDebugLogging` / `fmi3SetDebugLogging`.
///
/// # Safety
/// As [`with`]; `categories` NULL or `n` pointers to NUL-terminated strings (FMI contract).
pub unsafe fn set_debug_logging<W: Wrapper>(
    c: *mut c_void,
    logging_on: W::Boolean,
    n: usize,
    categories: *const *const c_char,
) -> c_int {
    let on = logging_on.is_true();
    // SAFETY: categories holds n string pointers (this function's contract).
    let body =
        |inst: &mut Instance<W::Model>| unsafe { ffi::set_debug_logging(inst, on, n, categories) };
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<W>(c, Call::SetDebugLogging, body) }
}

/// `fmi2SetupExperiment`, and `fmi3EnterInitializationMode`, which carries the experiment
/// in FMI 3.0.
///
/// # Safety
/// As [`with`].
pub unsafe fn experiment<W: Wrapper>(
    c: *mut c_void,
    call: Call,
    (tolerance_defined, tolerance): (W::Boolean, f64),
    start_time: f64,
    (stop_time_defined, stop_time): (W::Boolean, f64),
) -> c_int {
    let tolerance = tolerance_defined.is_true().then_some(tolerance);
    let stop_time = stop_time_defined.is_true().then_some(stop_time);
    let body = |inst: &mut Instance<W::Model>| match call {
        Call::EnterInitializationMode => {
            inst.enter_initialization_mode_with(tolerance, start_time, stop_time)
        }
        _ => inst.setup_experiment(tolerance, start_time, stop_time),
    };
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<W>(c, call, body) }
}

/// A lifecycle call without arguments (`fmi2Terminate`, `fmi3EnterEventMode`, ...).
///
/// # Safety
/// As [`with`].
pub unsafe fn lifecycle<W: Wrapper>(
    c: *mut c_void,
    call: Call,
    f: fn(&mut Instance<W::Model>) -> Status,
) -> c_int {
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<W>(c, call, f) }
}

/// A function of the standard this FMU exports but does not provide: `Error` with the reason
/// logged.
///
/// # Safety
/// As [`with`].
pub unsafe fn unsupported<W: Wrapper>(c: *mut c_void, call: Call, why: &str) -> c_int {
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<W>(c, call, |inst| inst.unsupported(call, why)) }
}

/// `fmi2SetTime` / `fmi3SetTime`.
///
/// # Safety
/// As [`with`].
pub unsafe fn set_time<W: Wrapper>(c: *mut c_void, t: f64) -> c_int {
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<W>(c, Call::SetTime, |inst| inst.set_time(t)) }
}

/// The calls taking one array of Reals (`fmi2SetContinuousStates`, ...).
///
/// # Safety
/// As [`with`]; `x` NULL or `n` values (FMI contract).
pub unsafe fn real_array_in<W: Wrapper>(
    c: *mut c_void,
    call: Call,
    x: *const f64,
    n: usize,
    f: fn(&mut Instance<W::Model>, &[f64]) -> Status,
) -> c_int {
    // SAFETY: x holds n values (this function's contract).
    let body = |inst: &mut Instance<W::Model>| unsafe { ffi::real_array_in(inst, call, x, n, f) };
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<W>(c, call, body) }
}

/// The calls filling one array of Reals (`fmi2GetDerivatives`, ...).
///
/// # Safety
/// As [`with`]; `x` NULL or room for `n` values (FMI contract).
pub unsafe fn real_array_out<W: Wrapper>(
    c: *mut c_void,
    call: Call,
    x: *mut f64,
    n: usize,
    f: fn(&mut Instance<W::Model>, &mut [f64]) -> Status,
) -> c_int {
    // SAFETY: x has room for n values (this function's contract).
    let body = |inst: &mut Instance<W::Model>| unsafe { ffi::real_array_out(inst, call, x, n, f) };
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<W>(c, call, body) }
}

/// `fmi2CompletedIntegratorStep` / `fmi3CompletedIntegratorStep`.
///
/// # Safety
/// As [`with`]; both pointers NULL or writable (FMI contract).
pub unsafe fn completed_integrator_step<W: Wrapper>(
    c: *mut c_void,
    enter_event_mode: *mut W::Boolean,
    terminate: *mut W::Boolean,
) -> c_int {
    // SAFETY: both pointers NULL or writable (this function's contract).
    let body = |inst: &mut Instance<W::Model>| unsafe {
        ffi::completed_integrator_step(inst, enter_event_mode, terminate, CBoolean::of)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<W>(c, Call::CompletedIntegratorStep, body) }
}

/// `fmi2NewDiscreteStates` / `fmi3UpdateDiscreteStates`: `missing` names the NULL output
/// argument, if one is; `write` hands the results to the host's arguments.
///
/// # Safety
/// As [`with`].
pub unsafe fn update_discrete_states<W: Wrapper>(
    c: *mut c_void,
    missing: Option<&str>,
    write: impl FnOnce(&EventInfo),
) -> c_int {
    let call = Call::UpdateDiscreteStates;
    let body = |inst: &mut Instance<W::Model>| {
        if let Some(what) = missing {
            let name = inst.name_of(call);
            return inst.fail(Status::Error, format!("{name}: {what}"));
        }
        let (status, e) = inst.new_discrete_states();
        write(&e);
        status
    };
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<W>(c, call, body) }
}

/// The count check of the array calls: every variable of this FMU is a scalar, so there are
/// as many values as value references (FMI 2.0 has no count of values: it passes `n_vr`).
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

/// The `(value references, values)` of a get or set call, after the count check.
///
/// # Safety
/// `vr` NULL or `n_vr` value references, `values` NULL or `n_values` values (FMI contract).
unsafe fn value_args<'a, M: Model, T>(
    inst: &mut Instance<M>,
    call: Call,
    vr: *const u32,
    n_vr: usize,
    values: *mut T,
    n_values: usize,
) -> Result<(&'a [u32], &'a mut [T]), Status> {
    check_counts(inst, call, n_vr, n_values)?;
    let (vr_arg, values_arg) = inst.api().value_args();
    // SAFETY: vr holds n_vr value references (this function's contract).
    let Some(vrs) = (unsafe { slice(vr, n_vr) }) else {
        return Err(null_arg(inst, call, vr_arg, n_vr));
    };
    // SAFETY: values holds n_values values (this function's contract); a setter's values are
    // only read.
    let Some(vals) = (unsafe { slice_mut(values, n_values) }) else {
        return Err(null_arg(inst, call, values_arg, n_values));
    };
    Ok((vrs, vals))
}

/// The instance's method reading values of the C type `T`.
pub type Getter<M, T> = fn(&mut Instance<M>, &[u32], &mut [T]) -> Status;
/// The instance's method writing values of the C type `T`.
pub type Setter<M, T> = fn(&mut Instance<M>, &[u32], &[T]) -> Status;

/// A getter whose C type the instance reads directly (`fmi2GetReal`, `fmi3GetInt64`, ...).
///
/// # Safety
/// As [`with`]; `vr` NULL or `n_vr` value references, `values` NULL or room for `n_values`.
pub unsafe fn get_values<W: Wrapper, T>(
    c: *mut c_void,
    call: Call,
    vr: *const u32,
    n_vr: usize,
    (values, n_values): (*mut T, usize),
    f: Getter<W::Model, T>,
) -> c_int {
    let body = |inst: &mut Instance<W::Model>| {
        // SAFETY: pointer contract of this function.
        match unsafe { value_args(inst, call, vr, n_vr, values, n_values) } {
            Ok((vrs, out)) => f(inst, vrs, out),
            Err(s) => s,
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<W>(c, call, body) }
}

/// A setter whose C type the instance takes directly (`fmi2SetReal`, `fmi3SetInt64`, ...).
///
/// # Safety
/// As [`with`]; `vr` NULL or `n_vr` value references, `values` NULL or `n_values` values.
pub unsafe fn set_values<W: Wrapper, T>(
    c: *mut c_void,
    call: Call,
    vr: *const u32,
    n_vr: usize,
    (values, n_values): (*const T, usize),
    f: Setter<W::Model, T>,
) -> c_int {
    let body = |inst: &mut Instance<W::Model>| {
        // SAFETY: pointer contract of this function; the values are only read.
        match unsafe { value_args(inst, call, vr, n_vr, values.cast_mut(), n_values) } {
            Ok((vrs, vals)) => f(inst, vrs, vals),
            Err(s) => s,
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<W>(c, call, body) }
}

/// `fmi2GetReal`/`fmi2GetInteger`, `fmi3GetFloat64`/`fmi3GetInt32`.
///
/// # Safety
/// As [`get_values`].
pub unsafe fn get_scalars<W: Wrapper, T: Scalar>(
    c: *mut c_void,
    vr: *const u32,
    n_vr: usize,
    values: (*mut T, usize),
) -> c_int {
    // SAFETY: per this function's contract.
    unsafe { get_values::<W, T>(c, Call::Get(T::TYPE), vr, n_vr, values, Instance::get) }
}

/// `fmi2SetReal`/`fmi2SetInteger`, `fmi3SetFloat64`/`fmi3SetInt32`.
///
/// # Safety
/// As [`set_values`].
pub unsafe fn set_scalars<W: Wrapper, T: Scalar>(
    c: *mut c_void,
    vr: *const u32,
    n_vr: usize,
    values: (*const T, usize),
) -> c_int {
    // SAFETY: per this function's contract.
    unsafe { set_values::<W, T>(c, Call::Set(T::TYPE), vr, n_vr, values, Instance::set) }
}

/// `fmi2GetBoolean` / `fmi3GetBoolean`: read as `bool`s, then written as the version's C
/// boolean.
///
/// # Safety
/// As [`get_values`].
pub unsafe fn get_booleans<W: Wrapper<Boolean = B>, B: CBoolean>(
    c: *mut c_void,
    vr: *const u32,
    n_vr: usize,
    values: (*mut B, usize),
) -> c_int {
    let read = |inst: &mut Instance<W::Model>, vrs: &[u32], out: &mut [B]| {
        // On the stack for the usual short lists.
        let mut stack = [false; 16];
        let mut heap = Vec::new();
        let b: &mut [bool] = if vrs.len() <= stack.len() {
            &mut stack[..vrs.len()]
        } else {
            heap.resize(vrs.len(), false);
            &mut heap
        };
        let s = inst.get(vrs, b);
        if s <= Status::Warning {
            for (o, &v) in out.iter_mut().zip(b.iter()) {
                *o = B::of(v);
            }
        }
        s
    };
    let call = Call::Get(ValueType::Boolean);
    // SAFETY: per this function's contract.
    unsafe { get_values::<W, B>(c, call, vr, n_vr, values, read) }
}

/// `fmi2SetBoolean` / `fmi3SetBoolean`: any non-zero C boolean is true.
///
/// # Safety
/// As [`set_values`].
pub unsafe fn set_booleans<W: Wrapper<Boolean = B>, B: CBoolean>(
    c: *mut c_void,
    vr: *const u32,
    n_vr: usize,
    values: (*const B, usize),
) -> c_int {
    let write = |inst: &mut Instance<W::Model>, vrs: &[u32], vals: &[B]| {
        let b: Vec<bool> = vals.iter().map(|v| v.is_true()).collect();
        inst.set(vrs, &b)
    };
    let call = Call::Set(ValueType::Boolean);
    // SAFETY: per this function's contract.
    unsafe { set_values::<W, B>(c, call, vr, n_vr, values, write) }
}

/// `fmi2GetDirectionalDerivative` (whose seed and sensitivity counts are the knowns' and the
/// unknowns'), `fmi3GetDirectionalDerivative` and, with `adjoint`, `fmi3GetAdjointDerivative`.
///
/// # Safety
/// As [`with`]; each array NULL or holding its announced number of elements (FMI contract).
#[allow(clippy::too_many_arguments)]
pub unsafe fn derivative<W: Wrapper>(
    c: *mut c_void,
    adjoint: bool,
    (unknowns, n_unknowns): (*const u32, usize),
    (knowns, n_knowns): (*const u32, usize),
    (seed, n_seed): (*const f64, usize),
    (sensitivity, n_sensitivity): (*mut f64, usize),
) -> c_int {
    let call = if adjoint {
        Call::GetAdjointDerivative
    } else {
        Call::GetDirectionalDerivative
    };
    let body = |inst: &mut Instance<W::Model>| {
        let name = inst.name_of(call);
        // Scalars only: seed and sensitivity have one entry per known (directional) or per
        // unknown (adjoint), and the other way round.
        let (want_seed, want_sens) = if adjoint {
            (n_unknowns, n_knowns)
        } else {
            (n_knowns, n_unknowns)
        };
        if n_seed != want_seed || n_sensitivity != want_sens {
            return inst.fail(
                Status::Error,
                format!(
                    "{name}: nSeed = {n_seed} and nSensitivity = {n_sensitivity}, but {n_unknowns} unknowns and {n_knowns} knowns need {want_seed} and {want_sens} (every variable is a scalar)"
                ),
            );
        }
        // SAFETY: the arrays hold the announced numbers of elements (this function's contract).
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
                inst.adjoint_derivative(u, k, s, out)
            }
            (Some(u), Some(k), Some(s), Some(out)) => inst.directional_derivative(u, k, s, out),
            _ => inst.fail(
                Status::Error,
                format!("{name}: an array argument is NULL but elements were announced"),
            ),
        }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { on_instance::<W>(c, call, body) }
}

/// `fmi2GetFMUstate` / `fmi3GetFMUState`.
///
/// # Safety
/// As [`with`]; `state` NULL or a state slot (FMI contract).
pub unsafe fn get_fmu_state<W: Wrapper>(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    let body = |w: &mut W| {
        let (inst, states) = w.parts();
        // SAFETY: `state` NULL or a state slot (this function's contract).
        unsafe { ffi::get_fmu_state(inst, states, state) }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<W>(c, Call::GetFmuState, body) }
}

/// `fmi2SetFMUstate` / `fmi3SetFMUState`.
///
/// # Safety
/// As [`with`].
pub unsafe fn set_fmu_state<W: Wrapper>(c: *mut c_void, state: *mut c_void) -> c_int {
    let body = |w: &mut W| {
        let (inst, states) = w.parts();
        ffi::set_fmu_state(inst, states, state)
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<W>(c, Call::SetFmuState, body) }
}

/// `fmi2FreeFMUstate` / `fmi3FreeFMUState`.
///
/// # Safety
/// As [`with`]; `state` NULL or a state slot (FMI contract).
pub unsafe fn free_fmu_state<W: Wrapper>(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    let body = |w: &mut W| {
        let (inst, states) = w.parts();
        // SAFETY: `state` NULL or a state slot (this function's contract).
        unsafe { ffi::free_fmu_state(inst, states, state) }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<W>(c, Call::FreeFmuState, body) }
}

/// `fmi2SerializedFMUstateSize` / `fmi3SerializedFMUStateSize`.
///
/// # Safety
/// As [`with`]; `size` NULL or writable (FMI contract).
pub unsafe fn serialized_fmu_state_size<W: Wrapper>(
    c: *mut c_void,
    state: *mut c_void,
    size: *mut usize,
) -> c_int {
    let body = |w: &mut W| {
        let (inst, states) = w.parts();
        // SAFETY: `size` NULL or writable (this function's contract).
        unsafe { ffi::serialized_fmu_state_size(inst, states, state, size) }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<W>(c, Call::SerializedFmuStateSize, body) }
}

/// `fmi2SerializeFMUstate` / `fmi3SerializeFMUState`; `B` is the version's byte type.
///
/// # Safety
/// As [`with`]; `out` NULL or room for `size` bytes (FMI contract).
pub unsafe fn serialize_fmu_state<W: Wrapper, B>(
    c: *mut c_void,
    state: *mut c_void,
    out: *mut B,
    size: usize,
) -> c_int {
    let body = |w: &mut W| {
        let (inst, states) = w.parts();
        // SAFETY: `out` has room for `size` bytes (this function's contract).
        unsafe { ffi::serialize_fmu_state(inst, states, state, out.cast(), size) }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<W>(c, Call::SerializeFmuState, body) }
}

/// `fmi2DeSerializeFMUstate` / `fmi3DeserializeFMUState`; `B` is the version's byte type.
///
/// # Safety
/// As [`with`]; `bytes` NULL or `size` bytes, `state` NULL or a state slot (FMI contract).
pub unsafe fn deserialize_fmu_state<W: Wrapper, B>(
    c: *mut c_void,
    bytes: *const B,
    size: usize,
    state: *mut *mut c_void,
) -> c_int {
    let body = |w: &mut W| {
        let (inst, states) = w.parts();
        // SAFETY: `bytes` holds `size` bytes, `state` NULL or a state slot (this function's
        // contract).
        unsafe { ffi::deserialize_fmu_state(inst, states, bytes.cast(), size, state) }
    };
    // SAFETY: `c` per this function's contract.
    unsafe { with::<W>(c, Call::DeserializeFmuState, body) }
}

/// Emits the `extern "C"` functions both versions have, each only its C signature over the
/// function of [`crate::shared_abi`] of its kind, under the name `$version` (`fmi2` or `fmi3`)
/// gives it. The invoking module defines `M` (the model), `W` (its [`Wrapper`]) and passes the
/// version's C types: instance, status, boolean, string, byte, FMU state.
///
/// The table is the one list of these calls with both versions' names side by side (Rust
/// macros cannot build identifiers, and the names differ irregularly: `fmi2GetFMUstate` and
/// `fmi3GetFMUState`, `fmi2GetDerivatives` and `fmi3GetContinuousStateDerivatives`).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_shared_exports {
    ($version:ident, $types:tt) => {
        $crate::__fmi_shared_exports!(@pick $version, $types;
            debug_logging(SetDebugLogging): fmi2SetDebugLogging fmi3SetDebugLogging;
            free_instance(FreeInstance): fmi2FreeInstance fmi3FreeInstance;
            experiment(SetupExperiment): fmi2SetupExperiment fmi3EnterInitializationMode;
            lifecycle(ExitInitializationMode, exit_initialization_mode):
                fmi2ExitInitializationMode fmi3ExitInitializationMode;
            lifecycle(Terminate, terminate): fmi2Terminate fmi3Terminate;
            lifecycle(Reset, reset): fmi2Reset fmi3Reset;
            lifecycle(EnterEventMode, enter_event_mode): fmi2EnterEventMode fmi3EnterEventMode;
            lifecycle(EnterContinuousTimeMode, enter_continuous_time_mode):
                fmi2EnterContinuousTimeMode fmi3EnterContinuousTimeMode;
            set_time(SetTime): fmi2SetTime fmi3SetTime;
            completed_integrator_step(CompletedIntegratorStep):
                fmi2CompletedIntegratorStep fmi3CompletedIntegratorStep;
            array_in(SetContinuousStates, set_continuous_states):
                fmi2SetContinuousStates fmi3SetContinuousStates;
            array_out(GetDerivatives, get_derivatives):
                fmi2GetDerivatives fmi3GetContinuousStateDerivatives;
            array_out(GetEventIndicators, get_event_indicators):
                fmi2GetEventIndicators fmi3GetEventIndicators;
            array_out(GetContinuousStates, get_continuous_states):
                fmi2GetContinuousStates fmi3GetContinuousStates;
            array_out(GetNominals, get_nominals):
                fmi2GetNominalsOfContinuousStates fmi3GetNominalsOfContinuousStates;
            get_state(GetFmuState): fmi2GetFMUstate fmi3GetFMUState;
            set_state(SetFmuState): fmi2SetFMUstate fmi3SetFMUState;
            free_state(FreeFmuState): fmi2FreeFMUstate fmi3FreeFMUState;
            state_size(SerializedFmuStateSize):
                fmi2SerializedFMUstateSize fmi3SerializedFMUStateSize;
            serialize(SerializeFmuState): fmi2SerializeFMUstate fmi3SerializeFMUState;
            deserialize(DeserializeFmuState): fmi2DeSerializeFMUstate fmi3DeserializeFMUState;
        );
    };
    (@pick fmi2, $types:tt; $($kind:ident $args:tt: $fmi2:ident $fmi3:ident;)*) => {
        $($crate::__fmi_shared_exports!(@emit $types; $kind $args $fmi2);)*
    };
    (@pick fmi3, $types:tt; $($kind:ident $args:tt: $fmi2:ident $fmi3:ident;)*) => {
        $($crate::__fmi_shared_exports!(@emit $types; $kind $args $fmi3);)*
    };
    (@emit ($inst:ty, $status:ty, $b:ty, $str:ty, $byte:ty, $state:ty); debug_logging($call:ident) $name:ident) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $inst, on: $b, n: usize, cats: *const $str) -> $status {
            // SAFETY: arguments as the standard requires of the caller.
            unsafe { $crate::shared_abi::set_debug_logging::<W>(c, on, n, cats) }
        }
    };
    (@emit ($inst:ty, $($t:ty),*); free_instance($call:ident) $name:ident) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $inst) {
            // SAFETY: arguments as the standard requires of the caller.
            unsafe { $crate::shared_abi::free_instance::<W>(c) }
        }
    };
    (@emit ($inst:ty, $status:ty, $b:ty, $($t:ty),*); experiment($call:ident) $name:ident) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $inst, tol_def: $b, tol: f64, start: f64, stop_def: $b, stop: f64) -> $status {
            // FMI 3.0 enters Initialization Mode with the experiment.
            let call = $crate::instance::Call::$call.in_version(<W as $crate::ffi::Wrapper>::API);
            // SAFETY: arguments as the standard requires of the caller.
            unsafe { $crate::shared_abi::experiment::<W>(c, call, (tol_def, tol), start, (stop_def, stop)) }
        }
    };
    (@emit ($inst:ty, $status:ty, $($t:ty),*); lifecycle($call:ident, $method:ident) $name:ident) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $inst) -> $status {
            let (call, f) = ($crate::instance::Call::$call, $crate::instance::Instance::<M>::$method);
            // SAFETY: arguments as the standard requires of the caller.
            unsafe { $crate::shared_abi::lifecycle::<W>(c, call, f) }
        }
    };
    (@emit ($inst:ty, $status:ty, $($t:ty),*); set_time($call:ident) $name:ident) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $inst, t: f64) -> $status {
            // SAFETY: arguments as the standard requires of the caller.
            unsafe { $crate::shared_abi::set_time::<W>(c, t) }
        }
    };
    (@emit ($inst:ty, $status:ty, $b:ty, $($t:ty),*); completed_integrator_step($call:ident) $name:ident) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $inst, _no_set_prior: $b, enter: *mut $b, terminate: *mut $b) -> $status {
            // SAFETY: arguments as the standard requires of the caller.
            unsafe { $crate::shared_abi::completed_integrator_step::<W>(c, enter, terminate) }
        }
    };
    (@emit ($inst:ty, $status:ty, $($t:ty),*); array_in($call:ident, $method:ident) $name:ident) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $inst, x: *const f64, n: usize) -> $status {
            let (call, f) = ($crate::instance::Call::$call, $crate::instance::Instance::<M>::$method);
            // SAFETY: arguments as the standard requires of the caller.
            unsafe { $crate::shared_abi::real_array_in::<W>(c, call, x, n, f) }
        }
    };
    (@emit ($inst:ty, $status:ty, $($t:ty),*); array_out($call:ident, $method:ident) $name:ident) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $inst, x: *mut f64, n: usize) -> $status {
            let (call, f) = ($crate::instance::Call::$call, $crate::instance::Instance::<M>::$method);
            // SAFETY: arguments as the standard requires of the caller.
            unsafe { $crate::shared_abi::real_array_out::<W>(c, call, x, n, f) }
        }
    };
    (@emit ($inst:ty, $status:ty, $b:ty, $str:ty, $byte:ty, $state:ty); get_state($call:ident) $name:ident) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $inst, s: *mut $state) -> $status {
            // SAFETY: arguments as the standard requires of the caller.
            unsafe { $crate::shared_abi::get_fmu_state::<W>(c, s) }
        }
    };
    (@emit ($inst:ty, $status:ty, $b:ty, $str:ty, $byte:ty, $state:ty); set_state($call:ident) $name:ident) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $inst, s: $state) -> $status {
            // SAFETY: arguments as the standard requires of the caller.
            unsafe { $crate::shared_abi::set_fmu_state::<W>(c, s) }
        }
    };
    (@emit ($inst:ty, $status:ty, $b:ty, $str:ty, $byte:ty, $state:ty); free_state($call:ident) $name:ident) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $inst, s: *mut $state) -> $status {
            // SAFETY: arguments as the standard requires of the caller.
            unsafe { $crate::shared_abi::free_fmu_state::<W>(c, s) }
        }
    };
    (@emit ($inst:ty, $status:ty, $b:ty, $str:ty, $byte:ty, $state:ty); state_size($call:ident) $name:ident) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $inst, s: $state, size: *mut usize) -> $status {
            // SAFETY: arguments as the standard requires of the caller.
            unsafe { $crate::shared_abi::serialized_fmu_state_size::<W>(c, s, size) }
        }
    };
    (@emit ($inst:ty, $status:ty, $b:ty, $str:ty, $byte:ty, $state:ty); serialize($call:ident) $name:ident) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $inst, s: $state, bytes: *mut $byte, size: usize) -> $status {
            // SAFETY: arguments as the standard requires of the caller.
            unsafe { $crate::shared_abi::serialize_fmu_state::<W, $byte>(c, s, bytes, size) }
        }
    };
    (@emit ($inst:ty, $status:ty, $b:ty, $str:ty, $byte:ty, $state:ty); deserialize($call:ident) $name:ident) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: $inst, bytes: *const $byte, size: usize, s: *mut $state) -> $status {
            // SAFETY: arguments as the standard requires of the caller.
            unsafe { $crate::shared_abi::deserialize_fmu_state::<W, $byte>(c, bytes, size, s) }
        }
    };
}

/// Emits exported getters and setters, each over the function `$f` (of [`crate::shared_abi`]
/// or the version's layer): FMI 2.0's take no count of values (`$nv` absent), FMI 3.0's do.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_values {
    ($inst:ty, $status:ty; $($name:ident = $f:path => ($values:ty $(, $nv:ident)?)),* $(,)?) => {
        $(
            #[unsafe(no_mangle)]
            #[allow(unused_variables)]
            pub unsafe extern "C" fn $name(c: $inst, vr: *const u32, n: usize, v: $values $(, $nv: usize)?) -> $status {
                let n_values = n;
                $(let n_values = $nv;)?
                // SAFETY: arguments as the standard requires of the caller.
                unsafe { $f(c, vr, n, (v, n_values)) }
            }
        )*
    };
}

/// The instance name the host passed, which must be a non-empty UTF-8 string.
///
/// # Safety
/// `name` NULL or a NUL-terminated string (FMI contract).
pub unsafe fn instance_name<'a>(
    call: Call,
    api: Api,
    name: *const c_char,
) -> Result<&'a str, String> {
    // SAFETY: per this function's contract.
    match unsafe { str_arg(name) } {
        Some(n) if !n.is_empty() => Ok(n),
        _ => Err(format!(
            "{}: instanceName is NULL, empty or not UTF-8",
            call.name(api)
        )),
    }
}

/// What every instantiate function does once it has the instance's name: the host's token
/// compared with the declarations', the version's own checks (`check`), then the instance.
/// `Err` is the message to log.
///
/// # Safety
/// `token` NULL or a NUL-terminated string (FMI contract).
pub unsafe fn create_instance<M: Model>(
    call: Call,
    api: Api,
    (name, token): (&str, *const c_char),
    logging_on: bool,
    sink: Box<dyn LogSink>,
    check: impl FnOnce() -> Result<(), String>,
) -> Result<Instance<M>, String> {
    let Call::Instantiate(interface) = call else {
        return Err(format!("{}: not an instantiate function", call.name(api)));
    };
    let call = call.name(api);
    let expected = description::checked_token::<M>()
        .map_err(|msg| format!("{call}: inconsistent model declarations: {msg}"))?;
    let arg = api.token_arg();
    // SAFETY: per this function's contract.
    match unsafe { str_arg(token) } {
        Some(t) if t == expected => {}
        Some(t) => {
            return Err(format!(
                "{call}: {arg} \"{t}\" does not match this FMU's {expected}: the modelDescription.xml belongs to another build"
            ));
        }
        None => return Err(format!("{call}: {arg} is NULL")),
    }
    check()?;
    Instance::<M>::create(name, interface, api, logging_on, sink)
        .map_err(|msg| format!("{call}: inconsistent model declarations: {msg}"))
}

/// Emits exported functions this FMU does not provide: `Error` with the reason logged.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_unsupported {
    ($inst:ty, $status:ty; $($name:ident = $call:ident($($arg:ident : $ty:ty),*), $why:literal;)*) => {
        $(
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $name(c: $inst, $($arg: $ty),*) -> $status {
                $(let _ = $arg;)*
                // SAFETY: arguments as the standard requires of the caller.
                unsafe { $crate::shared_abi::unsupported::<W>(c, $crate::instance::Call::$call, $why) }
            }
        )*
    };
}

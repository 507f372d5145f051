//! FMI 2.0 Model Exchange and Co-Simulation: the C ABI.
//!
//! [`export_fmi2!`](crate::export_fmi2) emits every function of `fmi2Functions.h` for one model,
//! each a thin `extern "C"` shim over [`abi`]. A model crate invokes it only in its FMU build
//! (behind its `export` feature): two crates exporting the same `fmi2DoStep` symbol cannot link
//! into one binary.

pub mod abi;
pub mod types;

/// Names of every function in `fmi2Functions.h` (FMI 2.0.x), which each FMU exports.
pub use fmi_common::fmi2::FUNCTIONS;

/// One exported function taking a single array of Reals (the Model Exchange state calls).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_real_array {
    ($name:ident, $call:ident, $f:ident, $array:ty, $method:path) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: Fmi2Component, x: $array, n: usize) -> Fmi2Status {
            // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
            unsafe { abi::$f::<M>(c, Call::$call, x, n, $method) }
        }
    };
}

/// Emits the FMI 2.0 C ABI for the model type `$model` (implementing [`crate::Model`]).
///
/// ```ignore
/// #[cfg(feature = "export")]
/// fmu::export_fmi2!(Thrower);
/// ```
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        mod __fmi2_exports {
            use super::*;
            use ::std::ffi::{c_char, c_void};
            use $crate::fmi2::abi;
            use $crate::fmi2::types::*;
            use $crate::instance::{Call, Instance, StatusKind, ValueType};
            type M = $model;

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                abi::get_types_platform()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                abi::get_version()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: Fmi2Component,
                on: Fmi2Boolean,
                n: usize,
                cats: *const Fmi2String,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::set_debug_logging::<M>(c, on, n, cats) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: Fmi2String,
                ty: Fmi2Type,
                guid: Fmi2String,
                res: Fmi2String,
                f: *const Fmi2CallbackFunctions,
                visible: Fmi2Boolean,
                logging: Fmi2Boolean,
            ) -> Fmi2Component {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::instantiate::<M>(name, ty, guid, res, f, visible, logging) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::free_instance::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: Fmi2Component,
                tol_def: Fmi2Boolean,
                tol: f64,
                start: f64,
                stop_def: Fmi2Boolean,
                stop: f64,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::setup_experiment::<M>(c, tol_def, tol, start, stop_def, stop) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe {
                    abi::lifecycle_call::<M>(
                        c,
                        Call::EnterInitializationMode,
                        Instance::enter_initialization_mode,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe {
                    abi::lifecycle_call::<M>(
                        c,
                        Call::ExitInitializationMode,
                        Instance::exit_initialization_mode,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::lifecycle_call::<M>(c, Call::Terminate, Instance::terminate) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::lifecycle_call::<M>(c, Call::Reset, Instance::reset) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut Fmi2Real,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::get_values::<M, f64>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut Fmi2Integer,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::get_values::<M, i32>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut Fmi2Boolean,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::get_boolean::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                _v: *mut Fmi2String,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::string_values::<M>(c, Call::Get(ValueType::String), vr, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const Fmi2Real,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::set_values::<M, f64>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const Fmi2Integer,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::set_values::<M, i32>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const Fmi2Boolean,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::set_boolean::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                _v: *const Fmi2String,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::string_values::<M>(c, Call::Set(ValueType::String), vr, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: Fmi2Component,
                s: *mut *mut c_void,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::get_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: Fmi2Component,
                s: *mut c_void,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::set_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: Fmi2Component,
                s: *mut *mut c_void,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::free_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: Fmi2Component,
                s: *mut c_void,
                size: *mut usize,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::serialized_fmu_state_size::<M>(c, s, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: Fmi2Component,
                s: *mut c_void,
                bytes: *mut Fmi2Byte,
                size: usize,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::serialize_fmu_state::<M>(c, s, bytes, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: Fmi2Component,
                bytes: *const Fmi2Byte,
                size: usize,
                s: *mut *mut c_void,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::deserialize_fmu_state::<M>(c, bytes, size, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: Fmi2Component,
                unknowns: *const Fmi2ValueReference,
                n_unknowns: usize,
                knowns: *const Fmi2ValueReference,
                n_knowns: usize,
                dv_known: *const Fmi2Real,
                dv_unknown: *mut Fmi2Real,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe {
                    abi::directional_derivative::<M>(
                        c, unknowns, n_unknowns, knowns, n_knowns, dv_known, dv_unknown,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe {
                    abi::lifecycle_call::<M>(c, Call::EnterEventMode, Instance::enter_event_mode)
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
                c: Fmi2Component,
                info: *mut Fmi2EventInfo,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::new_discrete_states::<M>(c, info) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe {
                    abi::lifecycle_call::<M>(
                        c,
                        Call::EnterContinuousTimeMode,
                        Instance::enter_continuous_time_mode,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: Fmi2Component,
                _no_set_prior: Fmi2Boolean,
                enter_event_mode: *mut Fmi2Boolean,
                terminate: *mut Fmi2Boolean,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::completed_integrator_step::<M>(c, enter_event_mode, terminate) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetTime(c: Fmi2Component, t: Fmi2Real) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::set_time::<M>(c, t) }
            }
            $crate::__fmi2_real_array!(
                fmi2SetContinuousStates,
                SetContinuousStates,
                real_array_in,
                *const Fmi2Real,
                Instance::set_continuous_states
            );
            $crate::__fmi2_real_array!(
                fmi2GetDerivatives,
                GetDerivatives,
                real_array_out,
                *mut Fmi2Real,
                Instance::get_derivatives
            );
            $crate::__fmi2_real_array!(
                fmi2GetEventIndicators,
                GetEventIndicators,
                real_array_out,
                *mut Fmi2Real,
                Instance::get_event_indicators
            );
            $crate::__fmi2_real_array!(
                fmi2GetContinuousStates,
                GetContinuousStates,
                real_array_out,
                *mut Fmi2Real,
                Instance::get_continuous_states
            );
            $crate::__fmi2_real_array!(
                fmi2GetNominalsOfContinuousStates,
                GetNominals,
                real_array_out,
                *mut Fmi2Real,
                Instance::get_nominals
            );
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: Fmi2Component,
                _vr: *const Fmi2ValueReference,
                _n: usize,
                _order: *const Fmi2Integer,
                _v: *const Fmi2Real,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe {
                    abi::unsupported::<M>(
                        c,
                        Call::SetInputDerivatives,
                        "canInterpolateInputs is false: inputs are held over each step",
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: Fmi2Component,
                _vr: *const Fmi2ValueReference,
                _n: usize,
                _order: *const Fmi2Integer,
                _v: *mut Fmi2Real,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe {
                    abi::unsupported::<M>(
                        c,
                        Call::GetOutputDerivatives,
                        "maxOutputDerivativeOrder is 0",
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(
                c: Fmi2Component,
                t: Fmi2Real,
                h: Fmi2Real,
                no_prior: Fmi2Boolean,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::do_step::<M>(c, t, h, no_prior) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe {
                    abi::unsupported::<M>(
                        c,
                        Call::CancelStep,
                        "fmi2DoStep always completes synchronously",
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: Fmi2Component,
                _kind: Fmi2StatusKind,
                _v: *mut Fmi2Status,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::status_discard::<M>(c, StatusKind::Status) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: Fmi2Component,
                kind: Fmi2StatusKind,
                v: *mut Fmi2Real,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::get_real_status::<M>(c, kind, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: Fmi2Component,
                _kind: Fmi2StatusKind,
                _v: *mut Fmi2Integer,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::status_discard::<M>(c, StatusKind::Integer) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: Fmi2Component,
                kind: Fmi2StatusKind,
                v: *mut Fmi2Boolean,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::get_boolean_status::<M>(c, kind, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: Fmi2Component,
                _kind: Fmi2StatusKind,
                _v: *mut Fmi2String,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::status_discard::<M>(c, StatusKind::String) }
            }
        }
    };
}

//! FMI 3.0 Model Exchange and Co-Simulation: the C ABI.
//!
//! [`export_fmi3!`](crate::export_fmi3) emits every function of `fmi3Functions.h` for one model,
//! each a thin `extern "C"` shim over [`abi`]; [`export_fmi!`](crate::export_fmi) emits both
//! the FMI 2.0 and the FMI 3.0 functions, so one shared object serves both FMUs of a model
//! (their symbol names never collide). A model crate invokes it only in its FMU build (behind
//! its `export` feature): two crates exporting the same symbol cannot link into one binary.
//!
//! The functions are tested through these symbols, in-process, in `fmu/tests/fmi3_abi.rs`.

pub mod abi;
pub mod types;

/// Names of every function in `fmi3Functions.h` (FMI 3.0.x), which each FMU exports.
pub use fmi_common::fmi3::FUNCTIONS;

/// Emits the FMI 2.0 and the FMI 3.0 C ABI for the model type `$model`.
///
/// ```ignore
/// #[cfg(feature = "export")]
/// fmu::export_fmi!(Thrower);
/// ```
#[macro_export]
macro_rules! export_fmi {
    ($model:ty) => {
        $crate::export_fmi2!($model);
        $crate::export_fmi3!($model);
    };
}

/// One exported getter or setter of a type the model has no variables of.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_no_variables {
    ($name:ident, $call:expr, $label:literal, ($($arg:ident : $ty:ty),*)) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            c: Fmi3Instance,
            vr: *const Fmi3ValueReference,
            n: usize,
            $($arg: $ty),*
        ) -> Fmi3Status {
            $(let _ = $arg;)*
            // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
            unsafe {
                abi::no_variables::<M>(c, $call, $label, vr, n)
            }
        }
    };
}

/// One exported getter or setter of a type the model has variables of, over `abi::$f`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_values {
    ($name:ident, $f:ident, $values:ty) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            c: Fmi3Instance,
            vr: *const Fmi3ValueReference,
            n: usize,
            v: $values,
            nv: usize,
        ) -> Fmi3Status {
            // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
            unsafe { abi::$f::<M>(c, vr, n, v, nv) }
        }
    };
}

/// One exported call taking or filling one array of Reals, over `abi::$f` and the instance's
/// `$method`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_real_array {
    ($name:ident, $call:ident, $f:ident, $array:ty, $method:path) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: Fmi3Instance, x: $array, n: usize) -> Fmi3Status {
            // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
            unsafe { abi::$f::<M>(c, Call::$call, x, n, $method) }
        }
    };
}

/// One exported function this FMU does not provide: `fmi3Error` with the reason logged.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_unsupported {
    ($name:ident, $call:ident, $why:literal, ($($arg:ident : $ty:ty),*)) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: Fmi3Instance, $($arg: $ty),*) -> Fmi3Status {
            $(let _ = $arg;)*
            // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
            unsafe { abi::unsupported::<M>(c, Call::$call, $why) }
        }
    };
}

/// Emits the FMI 3.0 C ABI for the model type `$model` (implementing [`crate::Model`]).
///
/// ```ignore
/// #[cfg(feature = "export")]
/// fmu::export_fmi3!(Thrower);
/// ```
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        mod __fmi3_exports {
            use super::*;
            use ::std::ffi::c_char;
            use $crate::fmi3::abi;
            use $crate::fmi3::types::*;
            use $crate::instance::{Call, ClockTiming, Instance, ValueType};
            type M = $model;

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                abi::get_version()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                c: Fmi3Instance,
                on: Fmi3Boolean,
                n: usize,
                cats: *const Fmi3String,
            ) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::set_debug_logging::<M>(c, on, n, cats) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: Fmi3String,
                token: Fmi3String,
                resources: Fmi3String,
                visible: Fmi3Boolean,
                logging: Fmi3Boolean,
                env: Fmi3InstanceEnvironment,
                log: Fmi3LogMessageCallback,
            ) -> Fmi3Instance {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe {
                    abi::instantiate_model_exchange::<M>(
                        name, token, resources, visible, logging, env, log,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: Fmi3String,
                token: Fmi3String,
                resources: Fmi3String,
                visible: Fmi3Boolean,
                logging: Fmi3Boolean,
                event_mode_used: Fmi3Boolean,
                early_return_allowed: Fmi3Boolean,
                required: *const Fmi3ValueReference,
                n_required: usize,
                env: Fmi3InstanceEnvironment,
                log: Fmi3LogMessageCallback,
                intermediate: Fmi3IntermediateUpdateCallback,
            ) -> Fmi3Instance {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe {
                    abi::instantiate_co_simulation::<M>(
                        name,
                        token,
                        resources,
                        visible,
                        logging,
                        event_mode_used,
                        early_return_allowed,
                        required,
                        n_required,
                        env,
                        log,
                        intermediate,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi3InstantiateScheduledExecution(
                _name: Fmi3String,
                _token: Fmi3String,
                _resources: Fmi3String,
                _visible: Fmi3Boolean,
                _logging: Fmi3Boolean,
                env: Fmi3InstanceEnvironment,
                log: Fmi3LogMessageCallback,
                _clock_update: Fmi3ClockUpdateCallback,
                _lock: Fmi3LockPreemptionCallback,
                _unlock: Fmi3UnlockPreemptionCallback,
            ) -> Fmi3Instance {
                abi::instantiate_scheduled_execution::<M>(env, log)
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3FreeInstance(c: Fmi3Instance) {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::free_instance::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                c: Fmi3Instance,
                tol_def: Fmi3Boolean,
                tol: f64,
                start: f64,
                stop_def: Fmi3Boolean,
                stop: f64,
            ) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::enter_initialization_mode::<M>(c, tol_def, tol, start, stop_def, stop) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Fmi3Instance) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe {
                    abi::lifecycle_call::<M>(
                        c,
                        Call::ExitInitializationMode,
                        Instance::exit_initialization_mode,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: Fmi3Instance) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe {
                    abi::lifecycle_call::<M>(c, Call::EnterEventMode, Instance::enter_event_mode)
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3Terminate(c: Fmi3Instance) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::lifecycle_call::<M>(c, Call::Terminate, Instance::terminate) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3Reset(c: Fmi3Instance) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::lifecycle_call::<M>(c, Call::Reset, Instance::reset) }
            }

            $crate::__fmi3_no_variables!(fmi3GetFloat32, Call::Get(ValueType::Float32), "Float32", (_v: *mut f32, _nv: usize));
            $crate::__fmi3_values!(fmi3GetFloat64, get_float64, *mut f64);
            $crate::__fmi3_no_variables!(fmi3GetInt8, Call::Get(ValueType::Int8), "Int8", (_v: *mut i8, _nv: usize));
            $crate::__fmi3_no_variables!(fmi3GetUInt8, Call::Get(ValueType::UInt8), "UInt8", (_v: *mut u8, _nv: usize));
            $crate::__fmi3_no_variables!(fmi3GetInt16, Call::Get(ValueType::Int16), "Int16", (_v: *mut i16, _nv: usize));
            $crate::__fmi3_no_variables!(fmi3GetUInt16, Call::Get(ValueType::UInt16), "UInt16", (_v: *mut u16, _nv: usize));
            $crate::__fmi3_values!(fmi3GetInt32, get_int32, *mut i32);
            $crate::__fmi3_no_variables!(fmi3GetUInt32, Call::Get(ValueType::UInt32), "UInt32", (_v: *mut u32, _nv: usize));
            $crate::__fmi3_values!(fmi3GetInt64, get_int64, *mut i64);
            $crate::__fmi3_no_variables!(fmi3GetUInt64, Call::Get(ValueType::UInt64), "UInt64", (_v: *mut u64, _nv: usize));
            $crate::__fmi3_values!(fmi3GetBoolean, get_boolean, *mut Fmi3Boolean);
            $crate::__fmi3_no_variables!(fmi3GetString, Call::Get(ValueType::String), "String", (_v: *mut Fmi3String, _nv: usize));
            $crate::__fmi3_no_variables!(
                fmi3GetBinary, Call::Get(ValueType::Binary),
                "Binary",
                (_sizes: *mut usize, _v: *mut *const Fmi3Byte, _nv: usize)
            );
            $crate::__fmi3_no_variables!(fmi3GetClock, Call::Get(ValueType::Clock), "Clock", (_v: *mut Fmi3Boolean));
            $crate::__fmi3_no_variables!(fmi3SetFloat32, Call::Set(ValueType::Float32), "Float32", (_v: *const f32, _nv: usize));
            $crate::__fmi3_values!(fmi3SetFloat64, set_float64, *const f64);
            $crate::__fmi3_no_variables!(fmi3SetInt8, Call::Set(ValueType::Int8), "Int8", (_v: *const i8, _nv: usize));
            $crate::__fmi3_no_variables!(fmi3SetUInt8, Call::Set(ValueType::UInt8), "UInt8", (_v: *const u8, _nv: usize));
            $crate::__fmi3_no_variables!(fmi3SetInt16, Call::Set(ValueType::Int16), "Int16", (_v: *const i16, _nv: usize));
            $crate::__fmi3_no_variables!(fmi3SetUInt16, Call::Set(ValueType::UInt16), "UInt16", (_v: *const u16, _nv: usize));
            $crate::__fmi3_values!(fmi3SetInt32, set_int32, *const i32);
            $crate::__fmi3_no_variables!(fmi3SetUInt32, Call::Set(ValueType::UInt32), "UInt32", (_v: *const u32, _nv: usize));
            $crate::__fmi3_values!(fmi3SetInt64, set_int64, *const i64);
            $crate::__fmi3_no_variables!(fmi3SetUInt64, Call::Set(ValueType::UInt64), "UInt64", (_v: *const u64, _nv: usize));
            $crate::__fmi3_values!(fmi3SetBoolean, set_boolean, *const Fmi3Boolean);
            $crate::__fmi3_no_variables!(fmi3SetString, Call::Set(ValueType::String), "String", (_v: *const Fmi3String, _nv: usize));
            $crate::__fmi3_no_variables!(
                fmi3SetBinary, Call::Set(ValueType::Binary),
                "Binary",
                (_sizes: *const usize, _v: *const *const Fmi3Byte, _nv: usize)
            );
            $crate::__fmi3_no_variables!(fmi3SetClock, Call::Set(ValueType::Clock), "Clock", (_v: *const Fmi3Boolean));

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
                c: Fmi3Instance,
                vr: Fmi3ValueReference,
                n: *mut usize,
            ) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::get_number_of_variable_dependencies::<M>(c, vr, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                c: Fmi3Instance,
                dependent: Fmi3ValueReference,
                element_dependent: *mut usize,
                independents: *mut Fmi3ValueReference,
                element_independents: *mut usize,
                kinds: *mut Fmi3DependencyKind,
                n: usize,
            ) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe {
                    abi::get_variable_dependencies::<M>(
                        c,
                        dependent,
                        element_dependent,
                        independents,
                        element_independents,
                        kinds,
                        n,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFMUState(
                c: Fmi3Instance,
                s: *mut Fmi3FmuState,
            ) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::get_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFMUState(c: Fmi3Instance, s: Fmi3FmuState) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::set_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3FreeFMUState(
                c: Fmi3Instance,
                s: *mut Fmi3FmuState,
            ) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::free_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                c: Fmi3Instance,
                s: Fmi3FmuState,
                size: *mut usize,
            ) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::serialized_fmu_state_size::<M>(c, s, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                c: Fmi3Instance,
                s: Fmi3FmuState,
                bytes: *mut Fmi3Byte,
                size: usize,
            ) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::serialize_fmu_state::<M>(c, s, bytes, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                c: Fmi3Instance,
                bytes: *const Fmi3Byte,
                size: usize,
                s: *mut Fmi3FmuState,
            ) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::deserialize_fmu_state::<M>(c, bytes, size, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
                c: Fmi3Instance,
                unknowns: *const Fmi3ValueReference,
                n_unknowns: usize,
                knowns: *const Fmi3ValueReference,
                n_knowns: usize,
                seed: *const f64,
                n_seed: usize,
                sensitivity: *mut f64,
                n_sensitivity: usize,
            ) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe {
                    abi::derivative::<M>(
                        c, false, unknowns, n_unknowns, knowns, n_knowns, seed, n_seed,
                        sensitivity, n_sensitivity,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(
                c: Fmi3Instance,
                unknowns: *const Fmi3ValueReference,
                n_unknowns: usize,
                knowns: *const Fmi3ValueReference,
                n_knowns: usize,
                seed: *const f64,
                n_seed: usize,
                sensitivity: *mut f64,
                n_sensitivity: usize,
            ) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe {
                    abi::derivative::<M>(
                        c, true, unknowns, n_unknowns, knowns, n_knowns, seed, n_seed,
                        sensitivity, n_sensitivity,
                    )
                }
            }
            $crate::__fmi3_unsupported!(
                fmi3EnterConfigurationMode,
                EnterConfigurationMode,
                "the model has no structural parameters",
                ()
            );
            $crate::__fmi3_unsupported!(
                fmi3ExitConfigurationMode,
                ExitConfigurationMode,
                "the model has no structural parameters, so it is never in Configuration Mode",
                ()
            );
            $crate::__fmi3_no_variables!(
                fmi3GetIntervalDecimal, Call::GetTiming(ClockTiming::IntervalDecimal),
                "Clock",
                (_intervals: *mut f64, _qualifiers: *mut Fmi3IntervalQualifier)
            );
            $crate::__fmi3_no_variables!(
                fmi3GetIntervalFraction, Call::GetTiming(ClockTiming::IntervalFraction),
                "Clock",
                (
                    _counters: *mut u64,
                    _resolutions: *mut u64,
                    _qualifiers: *mut Fmi3IntervalQualifier
                )
            );
            $crate::__fmi3_no_variables!(fmi3GetShiftDecimal, Call::GetTiming(ClockTiming::ShiftDecimal), "Clock", (_shifts: *mut f64));
            $crate::__fmi3_no_variables!(
                fmi3GetShiftFraction, Call::GetTiming(ClockTiming::ShiftFraction),
                "Clock",
                (_counters: *mut u64, _resolutions: *mut u64)
            );
            $crate::__fmi3_no_variables!(fmi3SetIntervalDecimal, Call::SetTiming(ClockTiming::IntervalDecimal), "Clock", (_intervals: *const f64));
            $crate::__fmi3_no_variables!(
                fmi3SetIntervalFraction, Call::SetTiming(ClockTiming::IntervalFraction),
                "Clock",
                (_counters: *const u64, _resolutions: *const u64)
            );
            $crate::__fmi3_no_variables!(fmi3SetShiftDecimal, Call::SetTiming(ClockTiming::ShiftDecimal), "Clock", (_shifts: *const f64));
            $crate::__fmi3_no_variables!(
                fmi3SetShiftFraction, Call::SetTiming(ClockTiming::ShiftFraction),
                "Clock",
                (_counters: *const u64, _resolutions: *const u64)
            );
            $crate::__fmi3_unsupported!(
                fmi3EvaluateDiscreteStates,
                EvaluateDiscreteStates,
                "providesEvaluateDiscreteStates is false",
                ()
            );
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                c: Fmi3Instance,
                needs_update: *mut Fmi3Boolean,
                terminate: *mut Fmi3Boolean,
                nominals_changed: *mut Fmi3Boolean,
                values_changed: *mut Fmi3Boolean,
                next_defined: *mut Fmi3Boolean,
                next_time: *mut f64,
            ) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe {
                    abi::update_discrete_states::<M>(
                        c,
                        needs_update,
                        terminate,
                        nominals_changed,
                        values_changed,
                        next_defined,
                        next_time,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: Fmi3Instance) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe {
                    abi::lifecycle_call::<M>(
                        c,
                        Call::EnterContinuousTimeMode,
                        Instance::enter_continuous_time_mode,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
                c: Fmi3Instance,
                _no_set_prior: Fmi3Boolean,
                enter_event_mode: *mut Fmi3Boolean,
                terminate: *mut Fmi3Boolean,
            ) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::completed_integrator_step::<M>(c, enter_event_mode, terminate) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetTime(c: Fmi3Instance, t: f64) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::set_time::<M>(c, t) }
            }
            $crate::__fmi3_real_array!(fmi3SetContinuousStates, SetContinuousStates, real_array_in, *const f64, Instance::set_continuous_states);
            $crate::__fmi3_real_array!(fmi3GetContinuousStateDerivatives, GetDerivatives, real_array_out, *mut f64, Instance::get_derivatives);
            $crate::__fmi3_real_array!(fmi3GetEventIndicators, GetEventIndicators, real_array_out, *mut f64, Instance::get_event_indicators);
            $crate::__fmi3_real_array!(fmi3GetContinuousStates, GetContinuousStates, real_array_out, *mut f64, Instance::get_continuous_states);
            $crate::__fmi3_real_array!(fmi3GetNominalsOfContinuousStates, GetNominals, real_array_out, *mut f64, Instance::get_nominals);
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
                c: Fmi3Instance,
                n: *mut usize,
            ) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe {
                    abi::get_number::<M>(
                        c,
                        Call::GetNumberOfEventIndicators,
                        <M as $crate::Model>::N_EVENT_INDICATORS,
                        n,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
                c: Fmi3Instance,
                n: *mut usize,
            ) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe {
                    abi::get_number::<M>(
                        c,
                        Call::GetNumberOfContinuousStates,
                        <M as $crate::Model>::N_STATES,
                        n,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterStepMode(c: Fmi3Instance) -> Fmi3Status {
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::lifecycle_call::<M>(c, Call::EnterStepMode, Instance::enter_step_mode) }
            }
            $crate::__fmi3_unsupported!(
                fmi3GetOutputDerivatives,
                GetOutputDerivatives,
                "maxOutputDerivativeOrder is 0",
                (
                    _vr: *const Fmi3ValueReference,
                    _n: usize,
                    _orders: *const i32,
                    _v: *mut f64,
                    _nv: usize
                )
            );
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3DoStep(
                c: Fmi3Instance,
                t: f64,
                h: f64,
                _no_set_prior: Fmi3Boolean,
                event_handling_needed: *mut Fmi3Boolean,
                terminate_simulation: *mut Fmi3Boolean,
                early_return: *mut Fmi3Boolean,
                last_successful_time: *mut f64,
            ) -> Fmi3Status {
                let out = abi::DoStepOut {
                    event_handling_needed,
                    terminate_simulation,
                    early_return,
                    last_successful_time,
                };
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::do_step::<M>(c, t, h, out) }
            }
            $crate::__fmi3_unsupported!(
                fmi3ActivateModelPartition,
                ActivateModelPartition,
                "the FMU does not support Scheduled Execution",
                (_clock: Fmi3ValueReference, _t: f64)
            );
        }
    };
}

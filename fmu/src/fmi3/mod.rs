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
    ($name:ident, $call:expr, $label:expr, ($($arg:ident : $ty:ty),*)) => {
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

/// The exported getter and setter of each value type the model has no variables of.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_absent_values {
    ($($t:ident: $get:ident($get_ty:ty), $set:ident($set_ty:ty);)*) => {
        $(
            $crate::__fmi3_no_variables!($get, Call::Get(ValueType::$t), stringify!($t), (_v: $get_ty, _nv: usize));
            $crate::__fmi3_no_variables!($set, Call::Set(ValueType::$t), stringify!($t), (_v: $set_ty, _nv: usize));
        )*
    };
}

/// The exported `fmi3GetDirectionalDerivative` and `fmi3GetAdjointDerivative`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_derivatives {
    ($($name:ident = $adjoint:literal),*) => {
        $(
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $name(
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
                let (u, k) = ((unknowns, n_unknowns), (knowns, n_knowns));
                let (s, out) = ((seed, n_seed), (sensitivity, n_sensitivity));
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { $crate::shared_abi::derivative::<W>(c, $adjoint, u, k, s, out) }
            }
        )*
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
            use $crate::shared_abi;
            type M = $model;
            type W = abi::InstanceData<M>;

            $crate::__fmi_shared_exports!(fmi3, (Fmi3Instance, Fmi3Status, Fmi3Boolean, Fmi3String, Fmi3Byte, Fmi3FmuState));
            $crate::__fmi_shared_exports!(@emit (Fmi3Instance, Fmi3Status, Fmi3Boolean, Fmi3String, Fmi3Byte, Fmi3FmuState);
                lifecycle(EnterStepMode, enter_step_mode) fmi3EnterStepMode);
            $crate::__fmi_values!(Fmi3Instance, Fmi3Status;
                fmi3GetFloat64 = shared_abi::get_scalars::<W, f64> => (*mut f64, nv),
                fmi3GetInt32 = shared_abi::get_scalars::<W, i32> => (*mut i32, nv),
                fmi3GetInt64 = abi::get_int64::<M> => (*mut i64, nv),
                fmi3GetBoolean = shared_abi::get_booleans::<W, Fmi3Boolean> => (*mut Fmi3Boolean, nv),
                fmi3SetFloat64 = shared_abi::set_scalars::<W, f64> => (*const f64, nv),
                fmi3SetInt32 = shared_abi::set_scalars::<W, i32> => (*const i32, nv),
                fmi3SetInt64 = abi::set_int64::<M> => (*const i64, nv),
                fmi3SetBoolean = shared_abi::set_booleans::<W, Fmi3Boolean> => (*const Fmi3Boolean, nv),
            );

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                abi::get_version()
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

            $crate::__fmi3_absent_values!(
                Float32: fmi3GetFloat32(*mut f32), fmi3SetFloat32(*const f32);
                Int8: fmi3GetInt8(*mut i8), fmi3SetInt8(*const i8);
                UInt8: fmi3GetUInt8(*mut u8), fmi3SetUInt8(*const u8);
                Int16: fmi3GetInt16(*mut i16), fmi3SetInt16(*const i16);
                UInt16: fmi3GetUInt16(*mut u16), fmi3SetUInt16(*const u16);
                UInt32: fmi3GetUInt32(*mut u32), fmi3SetUInt32(*const u32);
                UInt64: fmi3GetUInt64(*mut u64), fmi3SetUInt64(*const u64);
                String: fmi3GetString(*mut Fmi3String), fmi3SetString(*const Fmi3String);
            );
            $crate::__fmi3_no_variables!(
                fmi3GetBinary, Call::Get(ValueType::Binary),
                "Binary",
                (_sizes: *mut usize, _v: *mut *const Fmi3Byte, _nv: usize)
            );
            $crate::__fmi3_no_variables!(fmi3GetClock, Call::Get(ValueType::Clock), "Clock", (_v: *mut Fmi3Boolean));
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
            $crate::__fmi3_derivatives!(fmi3GetDirectionalDerivative = false, fmi3GetAdjointDerivative = true);
            $crate::__fmi_unsupported!(Fmi3Instance, Fmi3Status;
                fmi3EnterConfigurationMode = EnterConfigurationMode(), "the model has no structural parameters";
            );
            $crate::__fmi_unsupported!(Fmi3Instance, Fmi3Status;
                fmi3ExitConfigurationMode = ExitConfigurationMode(), "the model has no structural parameters, so it is never in Configuration Mode";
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
            $crate::__fmi_unsupported!(Fmi3Instance, Fmi3Status;
                fmi3EvaluateDiscreteStates = EvaluateDiscreteStates(), "providesEvaluateDiscreteStates is false";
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
                let flags = [needs_update, terminate, nominals_changed, values_changed, next_defined];
                // SAFETY: arguments as the FMI 3.0 standard requires of the caller.
                unsafe { abi::update_discrete_states::<M>(c, flags, next_time) }
            }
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
            $crate::__fmi_unsupported!(Fmi3Instance, Fmi3Status;
                fmi3GetOutputDerivatives = GetOutputDerivatives(_vr: *const Fmi3ValueReference, _n: usize, _orders: *const i32, _v: *mut f64, _nv: usize), "maxOutputDerivativeOrder is 0";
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
            $crate::__fmi_unsupported!(Fmi3Instance, Fmi3Status;
                fmi3ActivateModelPartition = ActivateModelPartition(_clock: Fmi3ValueReference, _t: f64), "the FMU does not support Scheduled Execution";
            );
        }
    };
}

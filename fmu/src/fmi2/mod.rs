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

/// The exported status queries, each over [`abi::status_query`] with the status kind it can
/// answer and how, if any.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_status_queries {
    ($($name:ident = $query:ident($ty:ty) $(, $known:ident => $read:expr)?;)*) => {
        $(
            #[unsafe(no_mangle)]
            #[allow(unused_variables)]
            pub unsafe extern "C" fn $name(c: Fmi2Component, kind: Fmi2StatusKind, v: *mut $ty) -> Fmi2Status {
                let known: abi::KnownStatus<M, $ty> = None;
                $(let known: abi::KnownStatus<M, $ty> = Some(($known, $read));)?
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::status_query::<M, $ty>(c, StatusKind::$query, kind, v, known) }
            }
        )*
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
            use ::std::ffi::c_char;
            use $crate::fmi2::abi;
            use $crate::fmi2::types::*;
            use $crate::instance::{Call, StatusKind, ValueType};
            use $crate::shared_abi;
            type M = $model;
            type W = abi::Fmi2Instance<M>;

            $crate::__fmi_shared_exports!(fmi2, (Fmi2Component, Fmi2Status, Fmi2Boolean, Fmi2String, Fmi2Byte, Fmi2FmuState));
            $crate::__fmi_shared_exports!(@emit (Fmi2Component, Fmi2Status, Fmi2Boolean, Fmi2String, Fmi2Byte, Fmi2FmuState);
                lifecycle(EnterInitializationMode, enter_initialization_mode) fmi2EnterInitializationMode);
            $crate::__fmi_values!(Fmi2Component, Fmi2Status;
                fmi2GetReal = shared_abi::get_scalars::<W, Fmi2Real> => (*mut Fmi2Real),
                fmi2GetInteger = shared_abi::get_scalars::<W, Fmi2Integer> => (*mut Fmi2Integer),
                fmi2GetBoolean = shared_abi::get_booleans::<W, Fmi2Boolean> => (*mut Fmi2Boolean),
                fmi2SetReal = shared_abi::set_scalars::<W, Fmi2Real> => (*const Fmi2Real),
                fmi2SetInteger = shared_abi::set_scalars::<W, Fmi2Integer> => (*const Fmi2Integer),
                fmi2SetBoolean = shared_abi::set_booleans::<W, Fmi2Boolean> => (*const Fmi2Boolean),
            );

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                abi::get_types_platform()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                abi::get_version()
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
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: Fmi2Component,
                unknowns: *const Fmi2ValueReference,
                n_unknowns: usize,
                knowns: *const Fmi2ValueReference,
                n_knowns: usize,
                dv_known: *const Fmi2Real,
                dv_unknown: *mut Fmi2Real,
            ) -> Fmi2Status {
                let (u, k) = ((unknowns, n_unknowns), (knowns, n_knowns));
                let (seed, sensitivity) = ((dv_known, n_knowns), (dv_unknown, n_unknowns));
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { shared_abi::derivative::<W>(c, false, u, k, seed, sensitivity) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
                c: Fmi2Component,
                info: *mut Fmi2EventInfo,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::new_discrete_states::<M>(c, info) }
            }
            $crate::__fmi_unsupported!(Fmi2Component, Fmi2Status;
                fmi2SetRealInputDerivatives = SetInputDerivatives(
                    _vr: *const Fmi2ValueReference, _n: usize, _order: *const Fmi2Integer, _v: *const Fmi2Real
                ), "canInterpolateInputs is false: inputs are held over each step";
                fmi2GetRealOutputDerivatives = GetOutputDerivatives(
                    _vr: *const Fmi2ValueReference, _n: usize, _order: *const Fmi2Integer, _v: *mut Fmi2Real
                ), "maxOutputDerivativeOrder is 0";
                fmi2CancelStep = CancelStep(), "fmi2DoStep always completes synchronously";
            );
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(
                c: Fmi2Component,
                t: Fmi2Real,
                h: Fmi2Real,
                _no_prior: Fmi2Boolean,
            ) -> Fmi2Status {
                // SAFETY: arguments as the FMI 2.0 standard requires of the caller.
                unsafe { abi::do_step::<M>(c, t, h) }
            }
            $crate::__fmi2_status_queries!(
                fmi2GetStatus = Status(Fmi2Status);
                fmi2GetRealStatus = Real(Fmi2Real), FMI2_LAST_SUCCESSFUL_TIME => |inst| inst.time();
                fmi2GetIntegerStatus = Integer(Fmi2Integer);
                fmi2GetBooleanStatus = Boolean(Fmi2Boolean), FMI2_TERMINATED => |_| FMI2_FALSE;
                fmi2GetStringStatus = String(Fmi2String);
            );
        }
    };
}

//! FMI 3.0: the C types of `fmi3PlatformTypes.h` and `fmi3FunctionTypes.h`, and the names of
//! the functions of `fmi3Functions.h`.
//!
//! `fmi3Boolean` is C `bool` (one byte). A side that receives one reads it as `u8` and compares
//! with zero, so that another non-zero byte from a broken peer cannot make an invalid Rust `bool`.

use std::ffi::{c_char, c_int, c_void};

pub type Fmi3Instance = *mut c_void;
pub type Fmi3InstanceEnvironment = *mut c_void;
pub type Fmi3FmuState = *mut c_void;
pub type Fmi3String = *const c_char;
pub type Fmi3Boolean = u8;
pub type Fmi3Byte = u8;
pub type Fmi3ValueReference = u32;
/// `fmi3Status`, `fmi3DependencyKind` and `fmi3IntervalQualifier` are C enums: `int` on the
/// supported platforms.
pub type Fmi3Status = c_int;
pub type Fmi3DependencyKind = c_int;
pub type Fmi3IntervalQualifier = c_int;

pub const FMI3_OK: Fmi3Status = 0;
pub const FMI3_WARNING: Fmi3Status = 1;
pub const FMI3_DISCARD: Fmi3Status = 2;
pub const FMI3_ERROR: Fmi3Status = 3;
pub const FMI3_FATAL: Fmi3Status = 4;

pub const FMI3_TRUE: Fmi3Boolean = 1;
pub const FMI3_FALSE: Fmi3Boolean = 0;

/// `fmi3Dependent`: no particular structure.
pub const FMI3_DEPENDENT: Fmi3DependencyKind = 5;

/// `fmi3LogMessageCallback`; not variadic in FMI 3.0.
pub type Fmi3LogMessageCallbackFn =
    unsafe extern "C" fn(Fmi3InstanceEnvironment, Fmi3Status, Fmi3String, Fmi3String);
/// The logger as instantiation takes it, where it may be NULL.
pub type Fmi3LogMessageCallback = Option<Fmi3LogMessageCallbackFn>;

/// `fmi3IntermediateUpdateCallback`.
pub type Fmi3IntermediateUpdateCallbackFn = unsafe extern "C" fn(
    Fmi3InstanceEnvironment,
    f64,
    Fmi3Boolean,
    Fmi3Boolean,
    Fmi3Boolean,
    Fmi3Boolean,
    *mut Fmi3Boolean,
    *mut f64,
);
pub type Fmi3IntermediateUpdateCallback = Option<Fmi3IntermediateUpdateCallbackFn>;

pub type Fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(Fmi3InstanceEnvironment)>;
pub type Fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
pub type Fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

pub fn boolean(b: bool) -> Fmi3Boolean {
    if b { FMI3_TRUE } else { FMI3_FALSE }
}

/// The functions of `fmi3Functions.h` every FMU has, including the three instantiate functions.
pub const COMMON_FUNCTIONS: [&str; 61] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
];

/// The Model Exchange functions of `fmi3Functions.h` (besides fmi3InstantiateModelExchange).
pub const MODEL_EXCHANGE_FUNCTIONS: [&str; 10] = [
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
];

/// The Co-Simulation functions of `fmi3Functions.h` (besides fmi3InstantiateCoSimulation).
pub const CO_SIMULATION_FUNCTIONS: [&str; 3] = [
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
];

/// The Scheduled Execution functions of `fmi3Functions.h` (besides
/// fmi3InstantiateScheduledExecution).
pub const SCHEDULED_EXECUTION_FUNCTIONS: [&str; 1] = ["fmi3ActivateModelPartition"];

/// Every function of `fmi3Functions.h` (FMI 3.0.x) in the header's order, which each FMU of
/// this project exports.
pub const FUNCTIONS: [&str; 75] = crate::concat(&[
    &COMMON_FUNCTIONS,
    &MODEL_EXCHANGE_FUNCTIONS,
    &CO_SIMULATION_FUNCTIONS,
    &SCHEDULED_EXECUTION_FUNCTIONS,
]);

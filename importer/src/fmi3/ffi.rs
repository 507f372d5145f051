//! The tables of FMI 3.0 functions resolved from an FMU's shared library, typed with the C types
//! of `fmi_common::fmi3`: the functions every FMU exports ([`common`], without the
//! instantiate functions) and the Co-Simulation table, which extends them.
//!
//! `fmi3Boolean` is C `bool`; out-arguments the FMU writes are received as `u8`
//! ([`OutBool`]) so that a byte other than 0 or 1 from a broken FMU is not undefined behaviour
//! on the Rust side. Booleans the importer passes in are Rust `bool`s.

pub use fmi_common::fmi3::*;

use crate::function_table::function_table;

/// An `fmi3Boolean` written by the FMU.
pub type OutBool = Fmi3Boolean;

pub(crate) type Vrs = *const Fmi3ValueReference;

/// The functions of `fmi3Functions.h` every FMU exports, except the instantiate functions,
/// which belong to the interface tables.
pub mod common {
    use super::*;
    use crate::function_table::function_table;

    function_table! {
        "fmi3Functions.h", "common";
        get_version = "fmi3GetVersion": fn() -> Fmi3String;
        set_debug_logging = "fmi3SetDebugLogging": fn(Fmi3Instance, bool, usize, *const Fmi3String) -> Fmi3Status;
        free_instance = "fmi3FreeInstance": fn(Fmi3Instance);
        enter_initialization_mode = "fmi3EnterInitializationMode": fn(Fmi3Instance, bool, f64, f64, bool, f64) -> Fmi3Status;
        exit_initialization_mode = "fmi3ExitInitializationMode": fn(Fmi3Instance) -> Fmi3Status;
        enter_event_mode = "fmi3EnterEventMode": fn(Fmi3Instance) -> Fmi3Status;
        terminate = "fmi3Terminate": fn(Fmi3Instance) -> Fmi3Status;
        reset = "fmi3Reset": fn(Fmi3Instance) -> Fmi3Status;
        get_float32 = "fmi3GetFloat32": fn(Fmi3Instance, Vrs, usize, *mut f32, usize) -> Fmi3Status;
        get_float64 = "fmi3GetFloat64": fn(Fmi3Instance, Vrs, usize, *mut f64, usize) -> Fmi3Status;
        get_int8 = "fmi3GetInt8": fn(Fmi3Instance, Vrs, usize, *mut i8, usize) -> Fmi3Status;
        get_uint8 = "fmi3GetUInt8": fn(Fmi3Instance, Vrs, usize, *mut u8, usize) -> Fmi3Status;
        get_int16 = "fmi3GetInt16": fn(Fmi3Instance, Vrs, usize, *mut i16, usize) -> Fmi3Status;
        get_uint16 = "fmi3GetUInt16": fn(Fmi3Instance, Vrs, usize, *mut u16, usize) -> Fmi3Status;
        get_int32 = "fmi3GetInt32": fn(Fmi3Instance, Vrs, usize, *mut i32, usize) -> Fmi3Status;
        get_uint32 = "fmi3GetUInt32": fn(Fmi3Instance, Vrs, usize, *mut u32, usize) -> Fmi3Status;
        get_int64 = "fmi3GetInt64": fn(Fmi3Instance, Vrs, usize, *mut i64, usize) -> Fmi3Status;
        get_uint64 = "fmi3GetUInt64": fn(Fmi3Instance, Vrs, usize, *mut u64, usize) -> Fmi3Status;
        get_boolean = "fmi3GetBoolean": fn(Fmi3Instance, Vrs, usize, *mut OutBool, usize) -> Fmi3Status;
        get_string = "fmi3GetString": fn(Fmi3Instance, Vrs, usize, *mut Fmi3String, usize) -> Fmi3Status;
        get_binary = "fmi3GetBinary": fn(Fmi3Instance, Vrs, usize, *mut usize, *mut *const u8, usize) -> Fmi3Status;
        get_clock = "fmi3GetClock": fn(Fmi3Instance, Vrs, usize, *mut OutBool) -> Fmi3Status;
        set_float32 = "fmi3SetFloat32": fn(Fmi3Instance, Vrs, usize, *const f32, usize) -> Fmi3Status;
        set_float64 = "fmi3SetFloat64": fn(Fmi3Instance, Vrs, usize, *const f64, usize) -> Fmi3Status;
        set_int8 = "fmi3SetInt8": fn(Fmi3Instance, Vrs, usize, *const i8, usize) -> Fmi3Status;
        set_uint8 = "fmi3SetUInt8": fn(Fmi3Instance, Vrs, usize, *const u8, usize) -> Fmi3Status;
        set_int16 = "fmi3SetInt16": fn(Fmi3Instance, Vrs, usize, *const i16, usize) -> Fmi3Status;
        set_uint16 = "fmi3SetUInt16": fn(Fmi3Instance, Vrs, usize, *const u16, usize) -> Fmi3Status;
        set_int32 = "fmi3SetInt32": fn(Fmi3Instance, Vrs, usize, *const i32, usize) -> Fmi3Status;
        set_uint32 = "fmi3SetUInt32": fn(Fmi3Instance, Vrs, usize, *const u32, usize) -> Fmi3Status;
        set_int64 = "fmi3SetInt64": fn(Fmi3Instance, Vrs, usize, *const i64, usize) -> Fmi3Status;
        set_uint64 = "fmi3SetUInt64": fn(Fmi3Instance, Vrs, usize, *const u64, usize) -> Fmi3Status;
        set_boolean = "fmi3SetBoolean": fn(Fmi3Instance, Vrs, usize, *const bool, usize) -> Fmi3Status;
        set_string = "fmi3SetString": fn(Fmi3Instance, Vrs, usize, *const Fmi3String, usize) -> Fmi3Status;
        set_binary = "fmi3SetBinary": fn(Fmi3Instance, Vrs, usize, *const usize, *const *const u8, usize) -> Fmi3Status;
        set_clock = "fmi3SetClock": fn(Fmi3Instance, Vrs, usize, *const bool) -> Fmi3Status;
        get_number_of_variable_dependencies = "fmi3GetNumberOfVariableDependencies": fn(Fmi3Instance, Fmi3ValueReference, *mut usize) -> Fmi3Status;
        get_variable_dependencies = "fmi3GetVariableDependencies": fn(Fmi3Instance, Fmi3ValueReference, *mut usize, *mut Fmi3ValueReference, *mut usize, *mut Fmi3DependencyKind, usize) -> Fmi3Status;
        get_fmu_state = "fmi3GetFMUState": fn(Fmi3Instance, *mut Fmi3FmuState) -> Fmi3Status;
        set_fmu_state = "fmi3SetFMUState": fn(Fmi3Instance, Fmi3FmuState) -> Fmi3Status;
        free_fmu_state = "fmi3FreeFMUState": fn(Fmi3Instance, *mut Fmi3FmuState) -> Fmi3Status;
        serialized_fmu_state_size = "fmi3SerializedFMUStateSize": fn(Fmi3Instance, Fmi3FmuState, *mut usize) -> Fmi3Status;
        serialize_fmu_state = "fmi3SerializeFMUState": fn(Fmi3Instance, Fmi3FmuState, *mut Fmi3Byte, usize) -> Fmi3Status;
        deserialize_fmu_state = "fmi3DeserializeFMUState": fn(Fmi3Instance, *const Fmi3Byte, usize, *mut Fmi3FmuState) -> Fmi3Status;
        get_directional_derivative = "fmi3GetDirectionalDerivative": fn(Fmi3Instance, Vrs, usize, Vrs, usize, *const f64, usize, *mut f64, usize) -> Fmi3Status;
        get_adjoint_derivative = "fmi3GetAdjointDerivative": fn(Fmi3Instance, Vrs, usize, Vrs, usize, *const f64, usize, *mut f64, usize) -> Fmi3Status;
        enter_configuration_mode = "fmi3EnterConfigurationMode": fn(Fmi3Instance) -> Fmi3Status;
        exit_configuration_mode = "fmi3ExitConfigurationMode": fn(Fmi3Instance) -> Fmi3Status;
        get_interval_decimal = "fmi3GetIntervalDecimal": fn(Fmi3Instance, Vrs, usize, *mut f64, *mut Fmi3IntervalQualifier) -> Fmi3Status;
        get_interval_fraction = "fmi3GetIntervalFraction": fn(Fmi3Instance, Vrs, usize, *mut u64, *mut u64, *mut Fmi3IntervalQualifier) -> Fmi3Status;
        get_shift_decimal = "fmi3GetShiftDecimal": fn(Fmi3Instance, Vrs, usize, *mut f64) -> Fmi3Status;
        get_shift_fraction = "fmi3GetShiftFraction": fn(Fmi3Instance, Vrs, usize, *mut u64, *mut u64) -> Fmi3Status;
        set_interval_decimal = "fmi3SetIntervalDecimal": fn(Fmi3Instance, Vrs, usize, *const f64) -> Fmi3Status;
        set_interval_fraction = "fmi3SetIntervalFraction": fn(Fmi3Instance, Vrs, usize, *const u64, *const u64) -> Fmi3Status;
        set_shift_decimal = "fmi3SetShiftDecimal": fn(Fmi3Instance, Vrs, usize, *const f64) -> Fmi3Status;
        set_shift_fraction = "fmi3SetShiftFraction": fn(Fmi3Instance, Vrs, usize, *const u64, *const u64) -> Fmi3Status;
        evaluate_discrete_states = "fmi3EvaluateDiscreteStates": fn(Fmi3Instance) -> Fmi3Status;
        update_discrete_states = "fmi3UpdateDiscreteStates": fn(Fmi3Instance, *mut OutBool, *mut OutBool, *mut OutBool, *mut OutBool, *mut OutBool, *mut f64) -> Fmi3Status;
    }
}

function_table! {
    "fmi3Functions.h", "Co-Simulation";
    extends common;
    instantiate_co_simulation = "fmi3InstantiateCoSimulation": fn(Fmi3String, Fmi3String, Fmi3String, bool, bool, bool, bool, Vrs, usize, Fmi3InstanceEnvironment, Fmi3LogMessageCallback, Fmi3IntermediateUpdateCallback) -> Fmi3Instance;
    enter_step_mode = "fmi3EnterStepMode": fn(Fmi3Instance) -> Fmi3Status;
    get_output_derivatives = "fmi3GetOutputDerivatives": fn(Fmi3Instance, Vrs, usize, *const i32, *mut f64, usize) -> Fmi3Status;
    do_step = "fmi3DoStep": fn(Fmi3Instance, f64, f64, bool, *mut OutBool, *mut OutBool, *mut OutBool, *mut f64) -> Fmi3Status;
}

/// Functions of the other interfaces (Model Exchange, Scheduled Execution). A Co-Simulation
/// FMU need not export them, so they are only reported, never required.
pub const OTHER_INTERFACE_FUNCTIONS: [&str; 13] = fmi_common::concat(&[
    &[
        "fmi3InstantiateModelExchange",
        "fmi3InstantiateScheduledExecution",
    ],
    &MODEL_EXCHANGE_FUNCTIONS,
    &SCHEDULED_EXECUTION_FUNCTIONS,
]);

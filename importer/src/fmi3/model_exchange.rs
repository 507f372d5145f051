//! The FMI 3.0 functions a Model Exchange host calls (fmi3FunctionTypes.h). Booleans the FMU
//! writes are received as `u8`, so that a byte other than 0 or 1 is not undefined behaviour.

use super::ffi::Fmi3LogMessageCallbackFn;
use crate::function_table::function_table;
use crate::handle::{Handle, StatePtr};
use std::ffi::{c_char, c_int, c_void};

type Vrs = *const u32;

function_table! {
    "fmi3Functions.h", "Model Exchange host's";
    get_version = "fmi3GetVersion": fn() -> *const c_char;
    instantiate_model_exchange = "fmi3InstantiateModelExchange": fn(*const c_char, *const c_char, *const c_char, bool, bool, *mut c_void, Option<Fmi3LogMessageCallbackFn>) -> Handle;
    free_instance = "fmi3FreeInstance": fn(Handle);
    enter_initialization_mode = "fmi3EnterInitializationMode": fn(Handle, bool, f64, f64, bool, f64) -> c_int;
    exit_initialization_mode = "fmi3ExitInitializationMode": fn(Handle) -> c_int;
    terminate = "fmi3Terminate": fn(Handle) -> c_int;
    get_float32 = "fmi3GetFloat32": fn(Handle, Vrs, usize, *mut f32, usize) -> c_int;
    get_float64 = "fmi3GetFloat64": fn(Handle, Vrs, usize, *mut f64, usize) -> c_int;
    get_int32 = "fmi3GetInt32": fn(Handle, Vrs, usize, *mut i32, usize) -> c_int;
    get_int64 = "fmi3GetInt64": fn(Handle, Vrs, usize, *mut i64, usize) -> c_int;
    get_boolean = "fmi3GetBoolean": fn(Handle, Vrs, usize, *mut u8, usize) -> c_int;
    set_float32 = "fmi3SetFloat32": fn(Handle, Vrs, usize, *const f32, usize) -> c_int;
    set_float64 = "fmi3SetFloat64": fn(Handle, Vrs, usize, *const f64, usize) -> c_int;
    set_int32 = "fmi3SetInt32": fn(Handle, Vrs, usize, *const i32, usize) -> c_int;
    set_int64 = "fmi3SetInt64": fn(Handle, Vrs, usize, *const i64, usize) -> c_int;
    set_boolean = "fmi3SetBoolean": fn(Handle, Vrs, usize, *const bool, usize) -> c_int;
    get_fmu_state = "fmi3GetFMUState": fn(Handle, *mut StatePtr) -> c_int;
    set_fmu_state = "fmi3SetFMUState": fn(Handle, StatePtr) -> c_int;
    free_fmu_state = "fmi3FreeFMUState": fn(Handle, *mut StatePtr) -> c_int;
    serialized_fmu_state_size = "fmi3SerializedFMUStateSize": fn(Handle, StatePtr, *mut usize) -> c_int;
    serialize_fmu_state = "fmi3SerializeFMUState": fn(Handle, StatePtr, *mut u8, usize) -> c_int;
    deserialize_fmu_state = "fmi3DeserializeFMUState": fn(Handle, *const u8, usize, *mut StatePtr) -> c_int;
    enter_event_mode = "fmi3EnterEventMode": fn(Handle) -> c_int;
    update_discrete_states = "fmi3UpdateDiscreteStates": fn(Handle, *mut u8, *mut u8, *mut u8, *mut u8, *mut u8, *mut f64) -> c_int;
    enter_continuous_time_mode = "fmi3EnterContinuousTimeMode": fn(Handle) -> c_int;
    completed_integrator_step = "fmi3CompletedIntegratorStep": fn(Handle, bool, *mut u8, *mut u8) -> c_int;
    set_time = "fmi3SetTime": fn(Handle, f64) -> c_int;
    set_continuous_states = "fmi3SetContinuousStates": fn(Handle, *const f64, usize) -> c_int;
    get_continuous_states = "fmi3GetContinuousStates": fn(Handle, *mut f64, usize) -> c_int;
    get_continuous_state_derivatives = "fmi3GetContinuousStateDerivatives": fn(Handle, *mut f64, usize) -> c_int;
    get_event_indicators = "fmi3GetEventIndicators": fn(Handle, *mut f64, usize) -> c_int;
    get_number_of_continuous_states = "fmi3GetNumberOfContinuousStates": fn(Handle, *mut usize) -> c_int;
    get_number_of_event_indicators = "fmi3GetNumberOfEventIndicators": fn(Handle, *mut usize) -> c_int;
}

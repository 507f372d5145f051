//! The FMI 2.0 functions a Model Exchange host calls (fmi2FunctionTypes.h).

use super::ffi::{Fmi2CallbackFunctions, Fmi2EventInfo};
use crate::function_table::function_table;
use crate::handle::{Handle, StatePtr};
use std::ffi::{c_char, c_int};

type Vrs = *const u32;

function_table! {
    "fmi2Functions.h", "Model Exchange host's";
    get_version = "fmi2GetVersion": fn() -> *const c_char;
    instantiate = "fmi2Instantiate": fn(*const c_char, c_int, *const c_char, *const c_char, *const Fmi2CallbackFunctions, c_int, c_int) -> Handle;
    free_instance = "fmi2FreeInstance": fn(Handle);
    setup_experiment = "fmi2SetupExperiment": fn(Handle, c_int, f64, f64, c_int, f64) -> c_int;
    enter_initialization_mode = "fmi2EnterInitializationMode": fn(Handle) -> c_int;
    exit_initialization_mode = "fmi2ExitInitializationMode": fn(Handle) -> c_int;
    terminate = "fmi2Terminate": fn(Handle) -> c_int;
    get_real = "fmi2GetReal": fn(Handle, Vrs, usize, *mut f64) -> c_int;
    get_integer = "fmi2GetInteger": fn(Handle, Vrs, usize, *mut c_int) -> c_int;
    get_boolean = "fmi2GetBoolean": fn(Handle, Vrs, usize, *mut c_int) -> c_int;
    set_real = "fmi2SetReal": fn(Handle, Vrs, usize, *const f64) -> c_int;
    set_integer = "fmi2SetInteger": fn(Handle, Vrs, usize, *const c_int) -> c_int;
    set_boolean = "fmi2SetBoolean": fn(Handle, Vrs, usize, *const c_int) -> c_int;
    get_fmu_state = "fmi2GetFMUstate": fn(Handle, *mut StatePtr) -> c_int;
    set_fmu_state = "fmi2SetFMUstate": fn(Handle, StatePtr) -> c_int;
    free_fmu_state = "fmi2FreeFMUstate": fn(Handle, *mut StatePtr) -> c_int;
    serialized_fmu_state_size = "fmi2SerializedFMUstateSize": fn(Handle, StatePtr, *mut usize) -> c_int;
    serialize_fmu_state = "fmi2SerializeFMUstate": fn(Handle, StatePtr, *mut u8, usize) -> c_int;
    deserialize_fmu_state = "fmi2DeSerializeFMUstate": fn(Handle, *const u8, usize, *mut StatePtr) -> c_int;
    enter_event_mode = "fmi2EnterEventMode": fn(Handle) -> c_int;
    new_discrete_states = "fmi2NewDiscreteStates": fn(Handle, *mut Fmi2EventInfo) -> c_int;
    enter_continuous_time_mode = "fmi2EnterContinuousTimeMode": fn(Handle) -> c_int;
    completed_integrator_step = "fmi2CompletedIntegratorStep": fn(Handle, c_int, *mut c_int, *mut c_int) -> c_int;
    set_time = "fmi2SetTime": fn(Handle, f64) -> c_int;
    set_continuous_states = "fmi2SetContinuousStates": fn(Handle, *const f64, usize) -> c_int;
    get_continuous_states = "fmi2GetContinuousStates": fn(Handle, *mut f64, usize) -> c_int;
    get_derivatives = "fmi2GetDerivatives": fn(Handle, *mut f64, usize) -> c_int;
    get_event_indicators = "fmi2GetEventIndicators": fn(Handle, *mut f64, usize) -> c_int;
}

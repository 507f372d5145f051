//! The tables of FMI 2.0 functions resolved from an FMU's shared library, typed with the C types
//! of `fmi_common::fmi2`: the functions every FMU exports ([`common`]) and the Co-Simulation
//! table, which extends them. `fmi2Byte` (C `char`) is taken as `u8`, the same in the C ABI, so
//! that the FMU-state functions have the signature of their FMI 3.0 counterparts.

pub use fmi_common::fmi2::*;

use crate::function_table::function_table;

/// The functions of `fmi2Functions.h` every FMU exports, whatever its interface.
pub mod common {
    use super::*;
    use crate::function_table::function_table;

    function_table! {
        "fmi2Functions.h", "common";
        get_types_platform = "fmi2GetTypesPlatform": fn() -> Fmi2String;
        get_version = "fmi2GetVersion": fn() -> Fmi2String;
        set_debug_logging = "fmi2SetDebugLogging": fn(Fmi2Component, Fmi2Boolean, usize, *const Fmi2String) -> Fmi2Status;
        instantiate = "fmi2Instantiate": fn(Fmi2String, Fmi2Type, Fmi2String, Fmi2String, *const Fmi2CallbackFunctions, Fmi2Boolean, Fmi2Boolean) -> Fmi2Component;
        free_instance = "fmi2FreeInstance": fn(Fmi2Component);
        setup_experiment = "fmi2SetupExperiment": fn(Fmi2Component, Fmi2Boolean, Fmi2Real, Fmi2Real, Fmi2Boolean, Fmi2Real) -> Fmi2Status;
        enter_initialization_mode = "fmi2EnterInitializationMode": fn(Fmi2Component) -> Fmi2Status;
        exit_initialization_mode = "fmi2ExitInitializationMode": fn(Fmi2Component) -> Fmi2Status;
        terminate = "fmi2Terminate": fn(Fmi2Component) -> Fmi2Status;
        reset = "fmi2Reset": fn(Fmi2Component) -> Fmi2Status;
        get_real = "fmi2GetReal": fn(Fmi2Component, *const Fmi2ValueReference, usize, *mut Fmi2Real) -> Fmi2Status;
        get_integer = "fmi2GetInteger": fn(Fmi2Component, *const Fmi2ValueReference, usize, *mut Fmi2Integer) -> Fmi2Status;
        get_boolean = "fmi2GetBoolean": fn(Fmi2Component, *const Fmi2ValueReference, usize, *mut Fmi2Boolean) -> Fmi2Status;
        get_string = "fmi2GetString": fn(Fmi2Component, *const Fmi2ValueReference, usize, *mut Fmi2String) -> Fmi2Status;
        set_real = "fmi2SetReal": fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2Real) -> Fmi2Status;
        set_integer = "fmi2SetInteger": fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2Integer) -> Fmi2Status;
        set_boolean = "fmi2SetBoolean": fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2Boolean) -> Fmi2Status;
        set_string = "fmi2SetString": fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2String) -> Fmi2Status;
        get_fmu_state = "fmi2GetFMUstate": fn(Fmi2Component, *mut Fmi2FmuState) -> Fmi2Status;
        set_fmu_state = "fmi2SetFMUstate": fn(Fmi2Component, Fmi2FmuState) -> Fmi2Status;
        free_fmu_state = "fmi2FreeFMUstate": fn(Fmi2Component, *mut Fmi2FmuState) -> Fmi2Status;
        serialized_fmu_state_size = "fmi2SerializedFMUstateSize": fn(Fmi2Component, Fmi2FmuState, *mut usize) -> Fmi2Status;
        serialize_fmu_state = "fmi2SerializeFMUstate": fn(Fmi2Component, Fmi2FmuState, *mut u8, usize) -> Fmi2Status;
        deserialize_fmu_state = "fmi2DeSerializeFMUstate": fn(Fmi2Component, *const u8, usize, *mut Fmi2FmuState) -> Fmi2Status;
        get_directional_derivative = "fmi2GetDirectionalDerivative": fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2ValueReference, usize, *const Fmi2Real, *mut Fmi2Real) -> Fmi2Status;
    }
}

function_table! {
    "fmi2Functions.h", "Co-Simulation";
    extends common;
    set_real_input_derivatives = "fmi2SetRealInputDerivatives": fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2Integer, *const Fmi2Real) -> Fmi2Status;
    get_real_output_derivatives = "fmi2GetRealOutputDerivatives": fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2Integer, *mut Fmi2Real) -> Fmi2Status;
    do_step = "fmi2DoStep": fn(Fmi2Component, Fmi2Real, Fmi2Real, Fmi2Boolean) -> Fmi2Status;
    cancel_step = "fmi2CancelStep": fn(Fmi2Component) -> Fmi2Status;
    get_status = "fmi2GetStatus": fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Status) -> Fmi2Status;
    get_real_status = "fmi2GetRealStatus": fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Real) -> Fmi2Status;
    get_integer_status = "fmi2GetIntegerStatus": fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Integer) -> Fmi2Status;
    get_boolean_status = "fmi2GetBooleanStatus": fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Boolean) -> Fmi2Status;
    get_string_status = "fmi2GetStringStatus": fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2String) -> Fmi2Status;
}

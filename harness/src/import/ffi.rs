//! The FMI 2.0 C types and the table of functions resolved from an FMU's shared library.
//! `fmi2Byte` (C `char`) is taken as `u8`, the same in the C ABI, so that the FMU-state
//! functions have the signature of their FMI 3.0 counterparts.

use std::ffi::{c_char, c_int, c_void};

use super::function_table::function_table;

pub type Component = *mut c_void;
pub type ComponentEnvironment = *mut c_void;
pub type FmuStatePtr = *mut c_void;
pub type ValueReference = u32;
pub type Fmi2Status = c_int;
pub type Fmi2Boolean = c_int;
pub type Fmi2Real = f64;
pub type Fmi2Integer = c_int;
pub type Fmi2String = *const c_char;

pub const FMI2_TRUE: Fmi2Boolean = 1;
pub const FMI2_FALSE: Fmi2Boolean = 0;
/// `fmi2Type` value for Co-Simulation.
pub const FMI2_CO_SIMULATION: c_int = 1;
/// `fmi2StatusKind` values.
pub const FMI2_LAST_SUCCESSFUL_TIME: c_int = 2;
pub const FMI2_TERMINATED: c_int = 3;

pub fn fmi2_bool(b: bool) -> Fmi2Boolean {
    if b { FMI2_TRUE } else { FMI2_FALSE }
}

pub type LoggerFn =
    unsafe extern "C" fn(ComponentEnvironment, Fmi2String, Fmi2Status, Fmi2String, Fmi2String, ...);

/// `fmi2CallbackFunctions`, laid out as in fmi2FunctionTypes.h.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(ComponentEnvironment, Fmi2Status)>,
    pub component_environment: ComponentEnvironment,
}

function_table! {
    "fmi2Functions.h";
    get_types_platform = "fmi2GetTypesPlatform": fn() -> *const c_char;
    get_version = "fmi2GetVersion": fn() -> *const c_char;
    set_debug_logging = "fmi2SetDebugLogging": fn(Component, Fmi2Boolean, usize, *const Fmi2String) -> Fmi2Status;
    instantiate = "fmi2Instantiate": fn(Fmi2String, c_int, Fmi2String, Fmi2String, *const CallbackFunctions, Fmi2Boolean, Fmi2Boolean) -> Component;
    free_instance = "fmi2FreeInstance": fn(Component);
    setup_experiment = "fmi2SetupExperiment": fn(Component, Fmi2Boolean, Fmi2Real, Fmi2Real, Fmi2Boolean, Fmi2Real) -> Fmi2Status;
    enter_initialization_mode = "fmi2EnterInitializationMode": fn(Component) -> Fmi2Status;
    exit_initialization_mode = "fmi2ExitInitializationMode": fn(Component) -> Fmi2Status;
    terminate = "fmi2Terminate": fn(Component) -> Fmi2Status;
    reset = "fmi2Reset": fn(Component) -> Fmi2Status;
    get_real = "fmi2GetReal": fn(Component, *const ValueReference, usize, *mut Fmi2Real) -> Fmi2Status;
    get_integer = "fmi2GetInteger": fn(Component, *const ValueReference, usize, *mut Fmi2Integer) -> Fmi2Status;
    get_boolean = "fmi2GetBoolean": fn(Component, *const ValueReference, usize, *mut Fmi2Boolean) -> Fmi2Status;
    get_string = "fmi2GetString": fn(Component, *const ValueReference, usize, *mut Fmi2String) -> Fmi2Status;
    set_real = "fmi2SetReal": fn(Component, *const ValueReference, usize, *const Fmi2Real) -> Fmi2Status;
    set_integer = "fmi2SetInteger": fn(Component, *const ValueReference, usize, *const Fmi2Integer) -> Fmi2Status;
    set_boolean = "fmi2SetBoolean": fn(Component, *const ValueReference, usize, *const Fmi2Boolean) -> Fmi2Status;
    set_string = "fmi2SetString": fn(Component, *const ValueReference, usize, *const Fmi2String) -> Fmi2Status;
    get_fmu_state = "fmi2GetFMUstate": fn(Component, *mut FmuStatePtr) -> Fmi2Status;
    set_fmu_state = "fmi2SetFMUstate": fn(Component, FmuStatePtr) -> Fmi2Status;
    free_fmu_state = "fmi2FreeFMUstate": fn(Component, *mut FmuStatePtr) -> Fmi2Status;
    serialized_fmu_state_size = "fmi2SerializedFMUstateSize": fn(Component, FmuStatePtr, *mut usize) -> Fmi2Status;
    serialize_fmu_state = "fmi2SerializeFMUstate": fn(Component, FmuStatePtr, *mut u8, usize) -> Fmi2Status;
    deserialize_fmu_state = "fmi2DeSerializeFMUstate": fn(Component, *const u8, usize, *mut FmuStatePtr) -> Fmi2Status;
    get_directional_derivative = "fmi2GetDirectionalDerivative": fn(Component, *const ValueReference, usize, *const ValueReference, usize, *const Fmi2Real, *mut Fmi2Real) -> Fmi2Status;
    set_real_input_derivatives = "fmi2SetRealInputDerivatives": fn(Component, *const ValueReference, usize, *const Fmi2Integer, *const Fmi2Real) -> Fmi2Status;
    get_real_output_derivatives = "fmi2GetRealOutputDerivatives": fn(Component, *const ValueReference, usize, *const Fmi2Integer, *mut Fmi2Real) -> Fmi2Status;
    do_step = "fmi2DoStep": fn(Component, Fmi2Real, Fmi2Real, Fmi2Boolean) -> Fmi2Status;
    cancel_step = "fmi2CancelStep": fn(Component) -> Fmi2Status;
    get_status = "fmi2GetStatus": fn(Component, c_int, *mut Fmi2Status) -> Fmi2Status;
    get_real_status = "fmi2GetRealStatus": fn(Component, c_int, *mut Fmi2Real) -> Fmi2Status;
    get_integer_status = "fmi2GetIntegerStatus": fn(Component, c_int, *mut Fmi2Integer) -> Fmi2Status;
    get_boolean_status = "fmi2GetBooleanStatus": fn(Component, c_int, *mut Fmi2Boolean) -> Fmi2Status;
    get_string_status = "fmi2GetStringStatus": fn(Component, c_int, *mut Fmi2String) -> Fmi2Status;
}

/// The Model Exchange functions of fmi2Functions.h. A Co-Simulation-only FMU need not export
/// them, so they are only reported, never required.
pub const MODEL_EXCHANGE_FUNCTIONS: &[&str] = &[
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

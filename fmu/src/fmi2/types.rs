//! The C types of `fmi2TypesPlatform.h` and `fmi2FunctionTypes.h` this layer needs.

pub use crate::ffi::status_code;
use crate::log::Status;
use std::ffi::{c_char, c_int, c_void};

pub type Fmi2Component = *mut c_void;
pub type Fmi2ComponentEnvironment = *mut c_void;
pub type Fmi2FmuState = *mut c_void;
pub type Fmi2String = *const c_char;
pub type Fmi2Real = f64;
pub type Fmi2Integer = c_int;
pub type Fmi2Boolean = c_int;
pub type Fmi2Byte = c_char;
pub type Fmi2ValueReference = u32;
pub type Fmi2Status = c_int;
pub type Fmi2Type = c_int;
pub type Fmi2StatusKind = c_int;

pub const FMI2_OK: Fmi2Status = status_code(Status::Ok);
pub const FMI2_WARNING: Fmi2Status = status_code(Status::Warning);
pub const FMI2_DISCARD: Fmi2Status = status_code(Status::Discard);
pub const FMI2_ERROR: Fmi2Status = status_code(Status::Error);
pub const FMI2_FATAL: Fmi2Status = status_code(Status::Fatal);

pub const FMI2_MODEL_EXCHANGE: Fmi2Type = 0;
pub const FMI2_CO_SIMULATION: Fmi2Type = 1;

pub const FMI2_TRUE: Fmi2Boolean = 1;
pub const FMI2_FALSE: Fmi2Boolean = 0;

pub const FMI2_DO_STEP_STATUS: Fmi2StatusKind = 0;
pub const FMI2_PENDING_STATUS: Fmi2StatusKind = 1;
pub const FMI2_LAST_SUCCESSFUL_TIME: Fmi2StatusKind = 2;
pub const FMI2_TERMINATED: Fmi2StatusKind = 3;

/// The host's logger: C-variadic. Calling one is stable Rust; it is always called with the
/// format `"%s"` so that a `%` in a message cannot be misread.
pub type Fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        Fmi2ComponentEnvironment,
        Fmi2String,
        Fmi2Status,
        Fmi2String,
        Fmi2String,
        ...
    ),
>;

#[repr(C)]
pub struct Fmi2CallbackFunctions {
    pub logger: Fmi2CallbackLogger,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status)>,
    pub component_environment: Fmi2ComponentEnvironment,
}

#[repr(C)]
pub struct Fmi2EventInfo {
    pub new_discrete_states_needed: Fmi2Boolean,
    pub terminate_simulation: Fmi2Boolean,
    pub nominals_of_continuous_states_changed: Fmi2Boolean,
    pub values_of_continuous_states_changed: Fmi2Boolean,
    pub next_event_time_defined: Fmi2Boolean,
    pub next_event_time: Fmi2Real,
}

pub fn boolean(b: bool) -> Fmi2Boolean {
    if b { FMI2_TRUE } else { FMI2_FALSE }
}

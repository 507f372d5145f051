//! The C types of `fmi3PlatformTypes.h` and `fmi3FunctionTypes.h` this layer needs.
//!
//! `fmi3Boolean` is C `bool` (one byte). It is read as `u8` and compared with zero, so that a
//! host passing another non-zero byte cannot create an invalid Rust `bool`.

pub use crate::ffi::status_code;
use crate::log::Status;
use std::ffi::{c_char, c_int, c_void};

pub type Fmi3Instance = *mut c_void;
pub type Fmi3InstanceEnvironment = *mut c_void;
pub type Fmi3FmuState = *mut c_void;
pub type Fmi3String = *const c_char;
pub type Fmi3Boolean = u8;
pub type Fmi3Byte = u8;
pub type Fmi3ValueReference = u32;
/// `fmi3Status` and `fmi3DependencyKind` are C enums: `int` on the supported platforms.
pub type Fmi3Status = c_int;
pub type Fmi3DependencyKind = c_int;
pub type Fmi3IntervalQualifier = c_int;

pub const FMI3_OK: Fmi3Status = status_code(Status::Ok);
pub const FMI3_WARNING: Fmi3Status = status_code(Status::Warning);
pub const FMI3_DISCARD: Fmi3Status = status_code(Status::Discard);
pub const FMI3_ERROR: Fmi3Status = status_code(Status::Error);
pub const FMI3_FATAL: Fmi3Status = status_code(Status::Fatal);

pub const FMI3_TRUE: Fmi3Boolean = 1;
pub const FMI3_FALSE: Fmi3Boolean = 0;

/// `fmi3Dependent`: no particular structure (the only kind this exporter declares).
pub const FMI3_DEPENDENT: Fmi3DependencyKind = 5;

/// The host's logger; not variadic in FMI 3.0.
pub type Fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(Fmi3InstanceEnvironment, Fmi3Status, Fmi3String, Fmi3String)>;

/// `fmi3IntermediateUpdateCallback`.
pub type Fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        Fmi3InstanceEnvironment,
        f64,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut f64,
    ),
>;

pub type Fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(Fmi3InstanceEnvironment)>;
pub type Fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
pub type Fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

pub fn boolean(b: bool) -> Fmi3Boolean {
    if b { FMI3_TRUE } else { FMI3_FALSE }
}

//! The C types of `fmi3PlatformTypes.h` and `fmi3FunctionTypes.h` this layer needs, declared
//! once for the exporter and the importer in `fmi_common`.
//!
//! `fmi3Boolean` is C `bool` (one byte). It is read as `u8` and compared with zero, so that a
//! host passing another non-zero byte cannot create an invalid Rust `bool`.

pub use crate::ffi::status_code;
pub use fmi_common::fmi3::{
    FMI3_DEPENDENT, FMI3_DISCARD, FMI3_ERROR, FMI3_FALSE, FMI3_FATAL, FMI3_OK, FMI3_TRUE,
    FMI3_WARNING, Fmi3Boolean, Fmi3Byte, Fmi3ClockUpdateCallback, Fmi3DependencyKind, Fmi3FmuState,
    Fmi3Instance, Fmi3InstanceEnvironment, Fmi3IntermediateUpdateCallback, Fmi3IntervalQualifier,
    Fmi3LockPreemptionCallback, Fmi3LogMessageCallback, Fmi3Status, Fmi3String,
    Fmi3UnlockPreemptionCallback, Fmi3ValueReference, boolean,
};

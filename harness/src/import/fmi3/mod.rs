//! The FMI 3.0 Co-Simulation half of the importer: the C ABI of fmi3Functions.h, the log
//! callback and the instance behind [`super::Instance`] for FMI 3.0 FMUs.

pub mod ffi;
pub mod instance;
mod logger;

pub use ffi::{Functions, OTHER_INTERFACE_FUNCTIONS, REQUIRED_FUNCTIONS};
pub use instance::{DiscreteStates, Instance3, Setup};
/// The log callback and its environment, shared with the Model Exchange host.
pub(crate) use logger::{LogEnv, callback as log_callback};

//! FMI 3.0: the function tables (Co-Simulation, Model Exchange), the log callback and the
//! Co-Simulation slave.

mod co_simulation;
pub mod ffi;
pub mod logger;
pub(crate) mod model_exchange;

pub use co_simulation::{Fmi3Slave, Setup};
pub use ffi::{Functions, OTHER_INTERFACE_FUNCTIONS, REQUIRED_FUNCTIONS};
pub use logger::{LogEnv, callback as log_callback};

//! FMI 3.0: the function tables (common, Co-Simulation, Model Exchange), the log callback, the
//! part of an instance both interfaces share and the Co-Simulation slave and Model Exchange
//! model built on it.

mod co_simulation;
pub mod ffi;
pub(crate) mod instance;
pub mod logger;
pub(crate) mod model_exchange;

pub use co_simulation::{Fmi3Slave, Setup};
pub use ffi::{Functions, OTHER_INTERFACE_FUNCTIONS, REQUIRED_FUNCTIONS};
pub use logger::{LogEnv, callback as log_callback};

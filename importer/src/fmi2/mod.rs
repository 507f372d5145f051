//! FMI 2.0: the function tables (Co-Simulation, Model Exchange), the variadic logger and the
//! Co-Simulation slave.

mod co_simulation;
pub mod ffi;
pub mod logger;
pub(crate) mod model_exchange;

pub use co_simulation::Fmi2Slave;
pub use ffi::{Functions, MODEL_EXCHANGE_FUNCTIONS, REQUIRED_FUNCTIONS};

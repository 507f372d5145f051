//! FMI 2.0: the function table, the variadic logger and the Co-Simulation slave.

mod co_simulation;
pub mod ffi;
pub mod logger;

pub use co_simulation::Fmi2Slave;
pub use ffi::{Functions, MODEL_EXCHANGE_FUNCTIONS, REQUIRED_FUNCTIONS};

//! FMI 2.0: the function tables (common, Co-Simulation, Model Exchange), the variadic logger, the
//! part of an instance both interfaces share and the Co-Simulation slave and Model Exchange
//! model built on it.

mod co_simulation;
pub mod ffi;
pub(crate) mod instance;
pub mod logger;
pub(crate) mod model_exchange;

pub use co_simulation::Fmi2Slave;
pub use ffi::{Functions, MODEL_EXCHANGE_FUNCTIONS, REQUIRED_FUNCTIONS};

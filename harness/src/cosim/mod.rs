//! `harness cosim`: co-simulation of connected FMUs described by a TOML system file.

mod master;
mod order;
pub mod system;

pub use master::cosimulate;
pub use system::{Algorithm, SystemFile};

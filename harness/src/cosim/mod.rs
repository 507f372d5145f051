//! `harness cosim`: co-simulation of connected FMUs described by a TOML system file or an SSP
//! package ([`crate::ssp`]), both read into a [`SystemFile`].

mod master;
mod order;
pub mod system;

pub use master::cosimulate;
pub use system::{Algorithm, SystemFile};

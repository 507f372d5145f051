//! The vocabulary of the FMI standard that both sides of the C ABI use: the exporter (`fmu`),
//! which implements the functions, and the importer (`fmi_import`), which calls them.
//!
//! Declaring the C types and the function names once means that both sides cannot drift apart
//! from each other; tests of both check their signatures against the standard's headers
//! ([`headers`]).

pub mod c_type;
pub mod fmi2;
pub mod fmi3;
pub mod headers;
mod names;
mod status;
mod variable;

pub use names::concat;
pub use status::Status;
pub use variable::{Causality, Initial, Variability};

//! elastic-fmu's model-independent FMI exporter.
//!
//! A model crate implements [`Model`] (physics and one declaration of its variables) and calls
//! [`export_fmi!`] (the FMI 2.0 and 3.0 C ABIs) in its FMU build; everything FMI —
//! modelDescription.xml, the C ABI, the state machine, logging, FMU state snapshots, solvers with
//! event location and packaging — lives here, once, for all models.

pub mod description;
#[cfg(any(feature = "package", test))]
pub mod documentation;
pub mod enumeration;
pub mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod group;
pub mod instance;
pub mod layout;
pub mod log;
pub mod math;
pub mod model;
#[cfg(any(feature = "package", test))]
pub mod package;
pub mod platform;
pub mod shared_abi;
pub mod snapshot;
pub mod solve;
pub mod testing;
pub mod units;

pub use group::{Group, Lens};
pub use model::*;

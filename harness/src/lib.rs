//! The elastic-fmu harness: simulation and co-simulation of FMUs through the FMI 2.0 and 3.0
//! importer (crate `fmi_import`, here as [`import`]; Co-Simulation, and Model Exchange through a
//! host loop), packaging of the project's models (registered in [`registry`]), verification
//! against closed forms, the papers' figures and benchmarks.

pub mod bench;
pub mod binary_deps;
pub mod c_fmu;
pub mod compare;
pub mod compat;
pub mod cosim;
pub mod cross;
pub mod figures;
#[cfg(feature = "fuzz")]
pub mod fuzz;
pub mod import;
pub mod info;
pub mod input;
pub mod isolate;
pub mod me_loop;
pub mod package;
pub mod platforms;
pub mod registry;
pub mod reproduce;
pub mod results;
pub mod simulate;
pub mod ssp;
pub mod state_file;
pub mod verify;

//! The elastic-fmu harness: simulation of single FMUs and systems through the importer (crate
//! `fmi_import`, here as [`import`]), packaging of the project's models, verification against
//! closed forms and benchmarks.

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

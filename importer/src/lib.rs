//! The FMI 2.0 and FMI 3.0 importer: open an FMU, read its description, load its binary and
//! drive instances through one safe API, whatever the version.
//!
//! The layers, each using only those above it:
//! - [`error`], [`log`], [`archive`], [`host`], [`description`]: what the versions share
//!   (errors, the FMU's messages, unzipping, loading a library, the model description);
//! - `handle` and [`slave`]: an instance handle with the FMU-state calls, and the `Slave`
//!   trait, the calls both versions' Co-Simulation instances offer (like fmpy's `FMU2Slave`
//!   and `FMU3Slave`);
//! - [`fmi2`] and [`fmi3`]: each version's C function tables (Co-Simulation, Model Exchange),
//!   logger and Co-Simulation slave;
//! - [`Binary`], [`Instance`] (one Co-Simulation instance of either version), [`Fmu`] and the
//!   [`model_exchange`] instance on top.
//!
//! The C types and function names come from `fmi_common`, which the exporter (`fmu`) uses too;
//! `tests/headers.rs` checks the function tables against the standard's headers.

pub mod archive;
mod binary;
mod co_simulation;
pub mod description;
mod error;
pub mod fmi2;
pub mod fmi3;
mod fmu_file;
mod function_table;
mod handle;
pub mod host;
pub mod log;
pub mod model_exchange;
pub mod slave;
mod values;

pub use binary::Binary;
pub use co_simulation::Instance;
pub use description::{
    BaseType, Causality, DescriptionError, Fmi3Type, FmiVersion, Initial, ModelDescription,
    ScalarVariable, Value, Variability, VariableType,
};
pub use error::{ImportError, Result, Status};
pub use fmu_file::Fmu;
pub use handle::FmuState;
pub use host::{HOST, file_uri, open_library};
pub use log::LogMessage;
pub use slave::{CoSimulationOptions, DiscreteStates, EventUpdate, InstanceOptions, StepOutcome};

/// A value reference, `fmi2ValueReference` / `fmi3ValueReference` (both `unsigned int`).
pub type ValueReference = u32;

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;

    fn set<'a>(lists: &[&[&'a str]]) -> BTreeSet<&'a str> {
        lists.iter().flat_map(|l| l.iter().copied()).collect()
    }

    #[test]
    fn the_fmi2_table_holds_the_common_and_co_simulation_functions() {
        use fmi_common::fmi2;
        assert_eq!(
            set(&[crate::fmi2::REQUIRED_FUNCTIONS]),
            set(&[&fmi2::COMMON_FUNCTIONS, &fmi2::CO_SIMULATION_FUNCTIONS])
        );
        assert_eq!(crate::fmi2::REQUIRED_FUNCTIONS.len(), 34);
    }

    #[test]
    fn the_fmi3_table_and_the_other_interfaces_make_the_header() {
        use fmi_common::fmi3;
        let table = set(&[crate::fmi3::REQUIRED_FUNCTIONS]);
        let other = set(&[&crate::fmi3::OTHER_INTERFACE_FUNCTIONS]);
        assert!(table.is_disjoint(&other));
        assert_eq!(&table | &other, set(&[&fmi3::FUNCTIONS]));
        assert_eq!(crate::fmi3::REQUIRED_FUNCTIONS.len(), 62);
    }
}

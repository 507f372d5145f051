//! The FMU importer (crate `fmi_import`) under the name the harness's modules use.

pub use fmi_import::*;

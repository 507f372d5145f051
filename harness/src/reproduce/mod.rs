//! `harness reproduce <model>`: the papers' figures and tables, computed by co-simulating the
//! FMUs, written as CSV and PNG into `docs/figures/`. The reproductions come from the models'
//! entries in [`crate::registry`].

use std::path::PathBuf;

/// What a reproduction may use.
#[derive(Debug, Clone)]
pub struct Context {
    /// Workspace root.
    pub root: PathBuf,
    /// `target/fmus`: the packaged models.
    pub fmus: PathBuf,
    /// `docs/figures`: where the CSV and PNG files go.
    pub figures: PathBuf,
}

/// A model's figures and tables.
pub struct Reproduction {
    /// The name given on the command line.
    pub model: &'static str,
    pub what: &'static str,
    /// Writes the files and returns a printable summary (numbers to compare with the paper).
    pub run: fn(&Context) -> Result<String, String>,
}

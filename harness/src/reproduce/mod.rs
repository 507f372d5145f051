//! `harness reproduce <model>`: the papers' figures and tables, computed by co-simulating the
//! FMUs, written as CSV and PNG into `docs/figures/`. Each model adds one module here.

pub mod thrower;
pub mod viscoelastic;
pub mod vsa_arm;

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

/// Every reproduction `harness reproduce` knows.
pub const REPRODUCTIONS: &[Reproduction] = &[
    Reproduction {
        model: "thrower",
        what: "Fig. 5-9 of Vejdani & Hurst: stiffness sweeps of Thrower.fmu",
        run: thrower::run,
    },
    Reproduction {
        model: viscoelastic::MODEL,
        what: viscoelastic::WHAT,
        run: viscoelastic::run,
    },
    Reproduction {
        model: "vsa_arm",
        what: vsa_arm::WHAT,
        run: vsa_arm::run,
    },
    // --- model reproductions go here ---
];

/// Finds the reproduction for `model` or says which exist.
pub fn find(model: &str) -> Result<&'static Reproduction, String> {
    REPRODUCTIONS
        .iter()
        .find(|r| r.model == model)
        .ok_or_else(|| {
            let known: Vec<&str> = REPRODUCTIONS.iter().map(|r| r.model).collect();
            format!(
                "no reproduction for {model}; known: {}",
                if known.is_empty() {
                    "none yet".to_string()
                } else {
                    known.join(", ")
                }
            )
        })
}

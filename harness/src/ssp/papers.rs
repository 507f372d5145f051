//! The connected systems of the papers as SSP packages, written by `harness package` into
//! `target/ssp/` with the FMI 2.0 FMUs it packaged.

use std::path::{Path, PathBuf};

use crate::cosim::SystemFile;

/// The example system files (relative to the workspace root) shipped as `.ssp`.
pub const PAPER_SYSTEMS: [&str; 2] = [
    "docs/examples/joint_with_excitation.toml",
    "docs/examples/vsa_arm.toml",
];

/// Writes `<root>/target/ssp/<name>.ssp` for each of [`PAPER_SYSTEMS`]; their FMU paths point
/// into `<root>/target/fmus`. Returns the written paths.
pub fn write_paper_systems(root: &Path) -> Result<Vec<PathBuf>, String> {
    let out_dir = root.join("target").join("ssp");
    let mut written = Vec::new();
    for rel in PAPER_SYSTEMS {
        let toml = root.join(rel);
        let system = SystemFile::read(&toml)?;
        let stem = toml
            .file_stem()
            .map_or("system".into(), |s| s.to_string_lossy().into_owned());
        let out = out_dir.join(format!("{stem}.ssp"));
        super::write_ssp(&system, &out).map_err(|e| format!("writing {}: {e}", out.display()))?;
        written.push(out);
    }
    Ok(written)
}

//! A tiny FMI 2.0 Co-Simulation FMU written in C (tests/c_fmu/), built on demand with the
//! system C compiler. It exercises the importer independently of the project's own exporter,
//! in the test suite and in `harness verify`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Source of the FMU's binary.
pub const DAHLQUIST_C: &str = include_str!("../tests/c_fmu/dahlquist.c");
/// Its hand-written model description.
pub const DAHLQUIST_XML: &str = include_str!("../tests/c_fmu/modelDescription.xml");

/// Variations used by the error-path tests.
#[derive(Debug, Clone, Default)]
pub struct Variant {
    /// Leave `fmi2CancelStep` out of the binary.
    pub omit_cancel_step: bool,
    /// Do not put the binary into the archive.
    pub omit_binary: bool,
    /// Replace the model description.
    pub xml: Option<String>,
}

/// Writes a zip archive with the given `(name, bytes)` entries.
pub fn write_zip(out: &Path, entries: &[(&str, &[u8])]) -> Result<(), String> {
    let file =
        std::fs::File::create(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, bytes) in entries {
        zip.start_file(*name, options)
            .map_err(|e| format!("cannot add {name} to {}: {e}", out.display()))?;
        zip.write_all(bytes)
            .map_err(|e| format!("cannot write {name} to {}: {e}", out.display()))?;
    }
    zip.finish()
        .map_err(|e| format!("cannot finish {}: {e}", out.display()))?;
    Ok(())
}

/// Compiles the C model into `dir/<name>.so` with `cc` (or `$CC`).
pub fn compile(dir: &Path, name: &str, defines: &[&str]) -> Result<PathBuf, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let src = dir.join("dahlquist.c");
    std::fs::write(&src, DAHLQUIST_C)
        .map_err(|e| format!("cannot write {}: {e}", src.display()))?;
    let so = dir.join(format!("{name}.so"));
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let mut cmd = Command::new(&compiler);
    cmd.args(["-shared", "-fPIC", "-O2", "-o"])
        .arg(&so)
        .arg(&src);
    for d in defines {
        cmd.arg(format!("-D{d}"));
    }
    let out = cmd
        .output()
        .map_err(|e| format!("cannot run the C compiler '{compiler}': {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "compiling {} failed: {}",
            src.display(),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(so)
}

/// Builds `dir/<file_name>` (an .fmu) from the C model and its description, varied by `variant`.
pub fn build_dahlquist(dir: &Path, file_name: &str, variant: &Variant) -> Result<PathBuf, String> {
    let defines: &[&str] = if variant.omit_cancel_step {
        &["OMIT_CANCEL_STEP"]
    } else {
        &[]
    };
    let so_name = if variant.omit_cancel_step {
        "dahlquist-no-cancel"
    } else {
        "dahlquist"
    };
    let so = compile(&dir.join("build"), so_name, defines)?;
    let binary = std::fs::read(&so).map_err(|e| format!("cannot read {}: {e}", so.display()))?;
    let xml = variant.xml.as_deref().unwrap_or(DAHLQUIST_XML);
    let mut entries: Vec<(&str, &[u8])> = vec![("modelDescription.xml", xml.as_bytes())];
    if !variant.omit_binary {
        entries.push(("binaries/linux64/dahlquist.so", &binary));
    }
    let out = dir.join(file_name);
    write_zip(&out, &entries)?;
    Ok(out)
}

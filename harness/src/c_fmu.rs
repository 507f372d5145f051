//! Tiny Co-Simulation FMUs written in C, built on demand with the system C compiler: an FMI 2.0
//! one (tests/c_fmu/) and an FMI 3.0 one (tests/c_fmu3/). They exercise the importer
//! independently of the project's own exporter, in the test suite and in `harness verify`.
//! A third (tests/c_fmu_vej/) is ViscoElasticJoint's exact step written by hand, the anchor
//! `harness bench` times the Rust FMUs against; and the bench's C host is compiled here too.
//!
//! A harness cross-built for another platform (run under wine or qemu) has no C compiler
//! there: with `HARNESS_PREBUILT_C_FMUS=<dir>` the binaries are taken from
//! `<dir>/<name>.<so|dll>`, compiled beforehand by [`cross_compile`] on the build machine.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The FMI 2.0 types the FMI 2.0 C FMUs include, written next to each source compiled.
pub const FMI2_TYPES_H: &str = include_str!("../tests/c_fmu/fmi2_types.h");
/// Source of the FMU's binary.
pub const DAHLQUIST_C: &str = include_str!("../tests/c_fmu/dahlquist.c");
/// Its hand-written model description.
pub const DAHLQUIST_XML: &str = include_str!("../tests/c_fmu/modelDescription.xml");

/// Source of the hand-written ViscoElasticJoint (the benchmark's anchor).
pub const VISCOELASTIC_JOINT_C: &str = include_str!("../tests/c_fmu_vej/viscoelastic_joint.c");
/// Its hand-written model description (the Rust FMU's names, value references and defaults).
pub const VISCOELASTIC_JOINT_XML: &str = include_str!("../tests/c_fmu_vej/modelDescription.xml");
/// Its `modelIdentifier`.
pub const VISCOELASTIC_JOINT_ID: &str = "viscoelastic_joint_c";

/// Variations used by the error-path tests.
#[derive(Debug, Clone, Default)]
pub struct Variant {
    /// Leave `fmi2CancelStep` out of the binary.
    pub omit_cancel_step: bool,
    /// Let each step's result depend on a count kept outside the FMU state (a planted defect:
    /// a restored state does not continue bit-identically in another instance).
    pub hidden_state: bool,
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

/// The platform the harness runs on, whose binaries the C FMUs carry.
const HOST: fmu::platform::Platform = match fmu::platform::host() {
    Some(p) => p,
    None => fmu::platform::X86_64_LINUX,
};

/// The environment variable naming a folder of prebuilt C FMU binaries.
pub const PREBUILT_ENV: &str = "HARNESS_PREBUILT_C_FMUS";

/// Compiles the FMI 2.0 C model into `dir/<name>.so` with `cc` (or `$CC`).
pub fn compile(dir: &Path, name: &str, defines: &[&str]) -> Result<PathBuf, String> {
    compile_source(dir, "dahlquist.c", DAHLQUIST_C, name, defines)
}

/// Compiles the C FMU binaries `harness verify` needs for `platform` with `compiler` into
/// `dir` (for [`PREBUILT_ENV`]); returns the written files.
pub fn cross_compile(
    dir: &Path,
    compiler: &[String],
    platform: &fmu::platform::Platform,
) -> Result<Vec<PathBuf>, String> {
    let so = build_with(
        dir,
        "dahlquist.c",
        DAHLQUIST_C,
        "dahlquist",
        &[],
        compiler,
        platform.extension,
    )?;
    Ok(vec![so])
}

/// Builds `dir/<file_name>` (an .fmu) from the hand-written ViscoElasticJoint, compiled with
/// `-O2` like the other C FMUs.
pub fn build_viscoelastic_joint_c(dir: &Path, file_name: &str) -> Result<PathBuf, String> {
    let so = compile_source(
        &dir.join("build-vej"),
        "viscoelastic_joint.c",
        VISCOELASTIC_JOINT_C,
        VISCOELASTIC_JOINT_ID,
        &[],
    )?;
    let binary = std::fs::read(&so).map_err(|e| format!("cannot read {}: {e}", so.display()))?;
    let at = HOST.binary_entry(false, VISCOELASTIC_JOINT_ID);
    let out = dir.join(file_name);
    write_zip(
        &out,
        &[
            ("modelDescription.xml", VISCOELASTIC_JOINT_XML.as_bytes()),
            (&at, &binary),
        ],
    )?;
    Ok(out)
}

/// Compiles the C program `source` (written to `dir/<file>`) into the executable `dir/<name>`
/// with `cc` (or `$CC`) at `-O2`, linked with `libs`.
pub fn compile_program(
    dir: &Path,
    file: &str,
    source: &str,
    name: &str,
    libs: &[&str],
) -> Result<PathBuf, String> {
    let exe = dir.join(name);
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let libs: Vec<String> = libs.iter().map(|l| l.to_string()).collect();
    run_compiler(dir, file, source, &exe, &[compiler], &["-O2"], &libs)?;
    Ok(exe)
}

/// Writes `source` to `dir/<file>` and compiles it into `dir/<name>.so` (or takes the prebuilt
/// binary of [`PREBUILT_ENV`]).
fn compile_source(
    dir: &Path,
    file: &str,
    source: &str,
    name: &str,
    defines: &[&str],
) -> Result<PathBuf, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    if let Some(prebuilt) = std::env::var_os(PREBUILT_ENV) {
        let path = Path::new(&prebuilt).join(format!("{name}.{}", HOST.extension));
        return if path.is_file() {
            Ok(path)
        } else {
            Err(format!(
                "{PREBUILT_ENV} is set but {} is missing (variants other than the default \
                 need the C compiler)",
                path.display()
            ))
        };
    }
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    build_with(
        dir,
        file,
        source,
        name,
        defines,
        &[compiler],
        HOST.extension,
    )
}

/// Compiles `source` with `compiler` (a command and its leading arguments) into
/// `dir/<name>.<extension>`.
fn build_with(
    dir: &Path,
    file: &str,
    source: &str,
    name: &str,
    defines: &[&str],
    compiler: &[String],
    extension: &str,
) -> Result<PathBuf, String> {
    let so = dir.join(format!("{name}.{extension}"));
    let mut extra = vec!["-lm".to_string()];
    extra.extend(defines.iter().map(|d| format!("-D{d}")));
    run_compiler(
        dir,
        file,
        source,
        &so,
        compiler,
        &["-shared", "-fPIC", "-O2"],
        &extra,
    )?;
    Ok(so)
}

/// Writes `source` to `dir/<file>` (and [`FMI2_TYPES_H`] next to it) and runs `compiler` (a
/// command and its leading arguments) with `flags`, `-o out`, the source and `extra`.
fn run_compiler(
    dir: &Path,
    file: &str,
    source: &str,
    out: &Path,
    compiler: &[String],
    flags: &[&str],
    extra: &[String],
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let src = dir.join(file);
    std::fs::write(&src, source).map_err(|e| format!("cannot write {}: {e}", src.display()))?;
    let header = dir.join("fmi2_types.h");
    std::fs::write(&header, FMI2_TYPES_H)
        .map_err(|e| format!("cannot write {}: {e}", header.display()))?;
    let (program, leading) = compiler.split_first().ok_or("no C compiler given")?;
    let compiler = compiler.join(" ");
    let result = Command::new(program)
        .args(leading)
        .args(flags)
        .arg("-o")
        .arg(out)
        .arg(&src)
        .args(extra)
        .output()
        .map_err(|e| format!("cannot run the C compiler '{compiler}': {e}"))?;
    if !result.status.success() {
        return Err(format!(
            "compiling {} failed: {}",
            src.display(),
            String::from_utf8_lossy(&result.stderr)
        ));
    }
    Ok(())
}

/// Builds `dir/<file_name>` (an .fmu) from the C model and its description, varied by `variant`.
pub fn build_dahlquist(dir: &Path, file_name: &str, variant: &Variant) -> Result<PathBuf, String> {
    let (defines, so_name): (&[&str], &str) = match (variant.omit_cancel_step, variant.hidden_state)
    {
        (true, false) => (&["OMIT_CANCEL_STEP"], "dahlquist-no-cancel"),
        (false, true) => (&["HIDDEN_STATE"], "dahlquist-hidden-state"),
        (true, true) => (
            &["OMIT_CANCEL_STEP", "HIDDEN_STATE"],
            "dahlquist-no-cancel-hidden-state",
        ),
        (false, false) => (&[], "dahlquist"),
    };
    let so = compile(&dir.join("build"), so_name, defines)?;
    let binary = std::fs::read(&so).map_err(|e| format!("cannot read {}: {e}", so.display()))?;
    let xml = variant.xml.as_deref().unwrap_or(DAHLQUIST_XML);
    let mut entries: Vec<(&str, &[u8])> = vec![("modelDescription.xml", xml.as_bytes())];
    let at = HOST.binary_entry(false, "dahlquist");
    if !variant.omit_binary {
        entries.push((&at, &binary));
    }
    let out = dir.join(file_name);
    write_zip(&out, &entries)?;
    Ok(out)
}

/// Source of the FMI 3.0 FMU's binary.
pub const DECAY3_C: &str = include_str!("../tests/c_fmu3/decay3.c");
/// Its hand-written FMI 3.0 model description.
pub const DECAY3_XML: &str = include_str!("../tests/c_fmu3/modelDescription.xml");

/// Variations of the FMI 3.0 FMU used by the error-path tests.
#[derive(Debug, Clone, Default)]
pub struct Variant3 {
    /// Leave the required `fmi3EvaluateDiscreteStates` out of the binary.
    pub omit_evaluate_discrete_states: bool,
    /// Do not put the binary into the archive.
    pub omit_binary: bool,
    /// Put the binary where FMI 2.0 has it (e.g. binaries/linux64) instead of FMI 3.0's
    /// folder (binaries/x86_64-linux).
    pub fmi2_platform_dir: bool,
    /// Replace the model description.
    pub xml: Option<String>,
}

/// Builds `dir/<file_name>` (an FMI 3.0 .fmu) from the C model and its description.
pub fn build_decay3(dir: &Path, file_name: &str, variant: &Variant3) -> Result<PathBuf, String> {
    let (defines, so_name): (&[&str], &str) = if variant.omit_evaluate_discrete_states {
        (&["OMIT_EVALUATE_DISCRETE_STATES"], "decay3-incomplete")
    } else {
        (&[], "decay3")
    };
    let so = compile_source(&dir.join("build3"), "decay3.c", DECAY3_C, so_name, defines)?;
    let binary = std::fs::read(&so).map_err(|e| format!("cannot read {}: {e}", so.display()))?;
    let xml = variant.xml.as_deref().unwrap_or(DECAY3_XML);
    let mut entries: Vec<(&str, &[u8])> = vec![("modelDescription.xml", xml.as_bytes())];
    let at = HOST.binary_entry(!variant.fmi2_platform_dir, "decay3");
    if !variant.omit_binary {
        entries.push((&at, &binary));
    }
    let out = dir.join(file_name);
    write_zip(&out, &entries)?;
    Ok(out)
}

//! A loaded FMU binary: the shared library with the function table of its FMI version resolved.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use libloading::Library;

use crate::archive::ExtractedDir;
use crate::description::{FmiVersion, ModelDescription};
use crate::error::{ImportError, Result};
use crate::host::{HOST, open_library};
use crate::{fmi2, fmi3, function_table};

/// The binaries/ folder for the platform the importer runs on, e.g. `linux64` in FMI 2.0 and
/// `x86_64-linux` in 3.0 ([`fmu::platform`]).
pub(crate) fn platform_dir(fmi: FmiVersion) -> &'static str {
    HOST.dir(fmi == FmiVersion::Fmi3)
}

/// The Co-Simulation model identifier, which names the binary.
pub(crate) fn model_identifier(description: &ModelDescription) -> &str {
    description
        .co_simulation
        .as_ref()
        .map_or("", |cs| cs.model_identifier.as_str())
}

/// Where the binary for this platform sits inside the FMU unpacked in `dir`.
pub(crate) fn binary_path(dir: &Path, description: &ModelDescription) -> PathBuf {
    dir.join("binaries")
        .join(platform_dir(description.fmi))
        .join(format!(
            "{}.{}",
            model_identifier(description),
            HOST.extension
        ))
}

/// The function table of either version.
#[derive(Clone, Copy)]
#[allow(clippy::large_enum_variant)] // one per loaded binary, copied once per instance
pub(crate) enum Api {
    Fmi2(fmi2::Functions),
    Fmi3(fmi3::Functions),
}

/// A loaded FMU binary with every required function resolved.
pub struct Binary {
    pub(crate) api: Api,
    /// Functions of other interfaces the binary does not export (allowed for a CS-only FMU):
    /// Model Exchange for FMI 2.0; Model Exchange and Scheduled Execution for FMI 3.0.
    missing_model_exchange: Vec<String>,
    version: String,
    path: PathBuf,
    // Declared after the functions so that it is unloaded only when nothing can call them; the
    // directory goes last.
    _library: Library,
    _dir: Arc<ExtractedDir>,
}

impl Binary {
    /// Loads the binary of the FMU `source` unpacked in `dir`, whose description is `description`.
    pub(crate) fn load(
        source: &Path,
        dir: &Arc<ExtractedDir>,
        description: &ModelDescription,
    ) -> Result<Binary> {
        let path = binary_path(dir.path(), description);
        let source = source.to_path_buf();
        let platform = platform_dir(description.fmi);
        let model_identifier = model_identifier(description);
        let ext = HOST.extension;
        if !path.is_file() {
            let present = list_binaries(dir.path(), platform);
            return Err(ImportError::Binary {
                path: source,
                message: format!(
                    "binaries/{platform}/{}.{ext} (from modelIdentifier=\"{}\") is not in the archive; it contains {}",
                    model_identifier,
                    model_identifier,
                    if present.is_empty() {
                        format!("no binaries/{platform}/*.{ext}")
                    } else {
                        present.join(", ")
                    }
                ),
            });
        }
        let library = open_library(&path).map_err(|e| ImportError::Binary {
            path: source.clone(),
            message: format!("cannot load {}: {e}", path.display()),
        })?;
        let (api, version_ptr, expected, other) = match description.fmi {
            FmiVersion::Fmi2 => {
                // SAFETY: the library is an FMI 2.0 binary by the FMU's contract; the symbols
                // are typed as in fmi2FunctionTypes.h.
                let functions = resolved(
                    unsafe { fmi2::Functions::resolve(&library) },
                    &path,
                    "FMI 2.0",
                )?;
                // SAFETY: fmi2GetVersion takes no arguments and returns a static string.
                let version = unsafe { (functions.get_version)() };
                (
                    Api::Fmi2(functions),
                    version,
                    ("2.", "fmi2GetVersion", "2.0"),
                    &fmi2::MODEL_EXCHANGE_FUNCTIONS[..],
                )
            }
            FmiVersion::Fmi3 => {
                // SAFETY: the description says FMI 3.0, so the library follows
                // fmi3FunctionTypes.h and the symbols are typed as there.
                let functions = resolved(
                    unsafe { fmi3::Functions::resolve(&library) },
                    &path,
                    "FMI 3.0",
                )?;
                // SAFETY: fmi3GetVersion takes no arguments and returns a static string.
                let version = unsafe { (functions.get_version)() };
                (
                    Api::Fmi3(functions),
                    version,
                    ("3.", "fmi3GetVersion", "3.0"),
                    &fmi3::OTHER_INTERFACE_FUNCTIONS[..],
                )
            }
        };
        let version = if version_ptr.is_null() {
            String::new()
        } else {
            // SAFETY: non-NULL pointer to the FMU's static, NUL-terminated version string.
            unsafe { std::ffi::CStr::from_ptr(version_ptr) }
                .to_string_lossy()
                .into_owned()
        };
        let (prefix, function, wanted) = expected;
        if !version.starts_with(prefix) {
            return Err(ImportError::Binary {
                path: source,
                message: format!("{function} returned \"{version}\", expected \"{wanted}\""),
            });
        }
        let missing_model_exchange = function_table::missing_symbols(&library, other);
        Ok(Binary {
            api,
            missing_model_exchange,
            version,
            path,
            _library: library,
            _dir: dir.clone(),
        })
    }

    /// The string fmi2GetVersion / fmi3GetVersion returned.
    pub fn version(&self) -> &str {
        &self.version
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn missing_model_exchange_functions(&self) -> &[String] {
        &self.missing_model_exchange
    }
}

/// A resolved function table, or the names it lacks as [`ImportError::MissingFunctions`].
fn resolved<T>(
    table: std::result::Result<T, Vec<String>>,
    path: &Path,
    standard: &'static str,
) -> Result<T> {
    table.map_err(|names| ImportError::MissingFunctions {
        path: path.to_path_buf(),
        standard,
        names,
    })
}

fn list_binaries(dir: &Path, platform: &str) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir.join("binaries").join(platform)) else {
        return Vec::new();
    };
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .map(|e| format!("binaries/{platform}/{}", e.file_name().to_string_lossy()))
        .collect();
    names.sort();
    names
}

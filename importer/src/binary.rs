//! A loaded FMU binary: the shared library with the function table of its FMI version resolved.

use std::ffi::c_char;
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
        let binary_error = |message: String| ImportError::Binary {
            path: source.clone(),
            message,
        };
        let (api, version, other) = match description.fmi {
            FmiVersion::Fmi2 => {
                // SAFETY: an FMI 2.0 binary by the description; typed as fmi2FunctionTypes.h.
                let f = resolved(
                    unsafe { fmi2::Functions::resolve(&library) },
                    &path,
                    "FMI 2.0",
                )?;
                let version =
                    checked_version(f.get_version, description.fmi).map_err(binary_error)?;
                (Api::Fmi2(f), version, &fmi2::MODEL_EXCHANGE_FUNCTIONS[..])
            }
            FmiVersion::Fmi3 => {
                // SAFETY: an FMI 3.0 binary by the description; typed as fmi3FunctionTypes.h.
                let f = resolved(
                    unsafe { fmi3::Functions::resolve(&library) },
                    &path,
                    "FMI 3.0",
                )?;
                let version =
                    checked_version(f.get_version, description.fmi).map_err(binary_error)?;
                (Api::Fmi3(f), version, &fmi3::OTHER_INTERFACE_FUNCTIONS[..])
            }
        };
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

/// The string fmi2GetVersion / fmi3GetVersion returned, or why it is not the version's.
pub(crate) fn checked_version(
    get_version: unsafe extern "C" fn() -> *const c_char,
    fmi: FmiVersion,
) -> std::result::Result<String, String> {
    // SAFETY: the GetVersion functions take no arguments and return a static string.
    let p = unsafe { get_version() };
    let version = if p.is_null() {
        String::new()
    } else {
        // SAFETY: non-NULL pointer to the FMU's static, NUL-terminated version string.
        unsafe { std::ffi::CStr::from_ptr(p) }
            .to_string_lossy()
            .into_owned()
    };
    let (prefix, function, wanted) = match fmi {
        FmiVersion::Fmi2 => ("2.", "fmi2GetVersion", "2.0"),
        FmiVersion::Fmi3 => ("3.", "fmi3GetVersion", "3.0"),
    };
    if version.starts_with(prefix) {
        Ok(version)
    } else {
        Err(format!(
            "{function} returned \"{version}\", expected \"{wanted}\""
        ))
    }
}

/// A resolved function table, or the names it lacks as [`ImportError::MissingFunctions`].
pub(crate) fn resolved<T>(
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

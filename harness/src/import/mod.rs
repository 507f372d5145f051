//! The FMI 2.0 and FMI 3.0 Co-Simulation importer: open an FMU, read its description, load its
//! binary and drive instances through one safe API, whatever the version.
//!
//! `unsafe` code of the harness lives in this module (the C ABI layer) and in the fuzzer's raw
//! calls (`crate::fuzz`), which reuses its loading, unzipping and logging.

pub(crate) mod archive;
pub mod description;
mod error;
pub(crate) mod ffi;
pub mod fmi3;
mod function_table;
mod instance;
mod instance2;
mod instance_core;
pub(crate) mod logger;
pub mod model_exchange;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use libloading::Library;

pub use description::{
    BaseType, Causality, DescriptionError, Fmi3Type, FmiVersion, Initial, ModelDescription,
    ScalarVariable, Value, Variability, VariableType,
};
pub use error::{ImportError, Result, Status};
pub use ffi::{MODEL_EXCHANGE_FUNCTIONS, REQUIRED_FUNCTIONS};
pub use fmi3::DiscreteStates;
pub use instance::{
    CoSimulationOptions, EventUpdate, FmuState, Instance, InstanceOptions, StepOutcome,
};
pub use logger::LogMessage;

use archive::ExtractedDir;

/// An opened FMU: unpacked and with a checked model description. The binary is loaded on the
/// first instantiation (or [`Fmu::load`]), so `info` works without it.
pub struct Fmu {
    source: PathBuf,
    dir: Arc<ExtractedDir>,
    description: Arc<ModelDescription>,
    binary: Mutex<Option<Arc<Binary>>>,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("source", &self.source)
            .field("model", &self.description.model_name)
            .finish()
    }
}

impl Fmu {
    /// Unzips `path` and parses its modelDescription.xml (FMI 2.0 or 3.0, by its
    /// `fmiVersion`). The FMU must provide Co-Simulation.
    pub fn open(path: impl AsRef<Path>) -> Result<Fmu> {
        let source = path.as_ref().to_path_buf();
        let dir = ExtractedDir::unpack(&source)?;
        let xml_path = dir.path().join("modelDescription.xml");
        let xml = std::fs::read(&xml_path).map_err(|e| ImportError::Xml {
            path: source.clone(),
            message: format!("cannot read modelDescription.xml from the archive: {e}"),
        })?;
        let xml = String::from_utf8(xml).map_err(|e| ImportError::Xml {
            path: source.clone(),
            message: format!("not UTF-8: {e}"),
        })?;
        let description = ModelDescription::parse(&xml).map_err(|e| match e {
            DescriptionError::Xml(message) => ImportError::Xml {
                path: source.clone(),
                message,
            },
            DescriptionError::Inconsistent(message) => ImportError::Description {
                path: source.clone(),
                message,
            },
        })?;
        if description.co_simulation.is_none() {
            return Err(ImportError::Description {
                path: source,
                message: "the FMU does not provide Co-Simulation (no <CoSimulation> element)"
                    .into(),
            });
        }
        Ok(Fmu {
            source,
            dir: Arc::new(dir),
            description: Arc::new(description),
            binary: Mutex::new(None),
        })
    }

    pub fn description(&self) -> &ModelDescription {
        &self.description
    }

    /// The file this FMU was opened from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// The directory the FMU is unpacked in (removed when the last user is dropped).
    pub fn unpacked_dir(&self) -> &Path {
        self.dir.path()
    }

    pub fn model_identifier(&self) -> &str {
        self.description
            .co_simulation
            .as_ref()
            .map_or("", |cs| cs.model_identifier.as_str())
    }

    /// The standard the FMU follows.
    pub fn fmi_version(&self) -> FmiVersion {
        self.description.fmi
    }

    /// The binaries/ folder for the platform the harness runs on, e.g. `linux64` in FMI 2.0
    /// and `x86_64-linux` in 3.0 ([`fmu::platform`]).
    pub fn platform_dir(&self) -> &'static str {
        HOST.dir(self.description.fmi == FmiVersion::Fmi3)
    }

    /// Where the binary for this platform sits inside the unpacked FMU.
    pub fn binary_path(&self) -> PathBuf {
        self.dir
            .path()
            .join("binaries")
            .join(self.platform_dir())
            .join(format!("{}.{}", self.model_identifier(), HOST.extension))
    }

    /// `file://` URI of the unpacked `resources/` directory, for fmi2Instantiate.
    pub fn resource_uri(&self) -> String {
        file_uri(&self.dir.path().join("resources"))
    }

    /// Absolute path of the unpacked `resources/` directory with a trailing separator, as
    /// fmi3InstantiateCoSimulation takes it.
    pub fn resource_path(&self) -> String {
        let mut p = self
            .dir
            .path()
            .join("resources")
            .to_string_lossy()
            .into_owned();
        p.push(std::path::MAIN_SEPARATOR);
        p
    }

    /// Loads the binary and resolves its functions (once; later calls return the same).
    pub fn load(&self) -> Result<Arc<Binary>> {
        let mut slot = self.binary.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(b) = slot.as_ref() {
            return Ok(b.clone());
        }
        let binary = Arc::new(Binary::load(self)?);
        *slot = Some(binary.clone());
        Ok(binary)
    }

    /// Creates a Co-Simulation instance named `name` (for FMI 3.0 without Event Mode and
    /// early return, which is how an FMI 2.0 instance behaves).
    pub fn instantiate(&self, name: &str, options: InstanceOptions) -> Result<Instance> {
        self.instantiate_with(name, options, CoSimulationOptions::default())
    }

    /// Creates a Co-Simulation instance with the FMI 3.0 modes in `co_simulation`. Event Mode
    /// needs `hasEventMode="true"`; an FMI 2.0 FMU accepts only the default modes.
    pub fn instantiate_with(
        &self,
        name: &str,
        options: InstanceOptions,
        co_simulation: CoSimulationOptions,
    ) -> Result<Instance> {
        let usage = |message: String| ImportError::Usage {
            instance: name.to_string(),
            message,
        };
        let cs = self.description.co_simulation.as_ref();
        if co_simulation.event_mode_used && !cs.is_some_and(|c| c.has_event_mode) {
            return Err(usage(format!(
                "model '{}' has no Event Mode in Co-Simulation (hasEventMode is not \"true\"{})",
                self.description.model_name,
                if self.description.fmi == FmiVersion::Fmi2 {
                    "; FMI 2.0 has none"
                } else {
                    ""
                }
            )));
        }
        if co_simulation.early_return_allowed && self.description.fmi == FmiVersion::Fmi2 {
            return Err(usage(
                "early return from a step is an FMI 3.0 feature; this FMU is FMI 2.0".into(),
            ));
        }
        let binary = self.load()?;
        match binary.api {
            Api::Fmi2(functions) => Ok(Instance::fmi2(instance2::Instance2::new(
                binary.clone(),
                functions,
                self.description.clone(),
                name,
                &self.resource_uri(),
                options,
            )?)),
            Api::Fmi3(functions) => Ok(Instance::fmi3(fmi3::Instance3::new(fmi3::Setup {
                binary: binary.clone(),
                functions,
                description: self.description.clone(),
                name,
                resource_path: &self.resource_path(),
                options,
                co_simulation,
            })?)),
        }
    }
}

/// The function table of either version.
#[derive(Clone, Copy)]
#[allow(clippy::large_enum_variant)] // one per loaded binary, copied once per instance
enum Api {
    Fmi2(ffi::Functions),
    Fmi3(fmi3::Functions),
}

/// A loaded FMU binary with every required function resolved.
pub struct Binary {
    api: Api,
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
    fn load(fmu: &Fmu) -> Result<Binary> {
        let path = fmu.binary_path();
        let source = fmu.source.clone();
        let platform = fmu.platform_dir();
        let ext = HOST.extension;
        if !path.is_file() {
            let present = list_binaries(fmu.dir.path(), platform);
            return Err(ImportError::Binary {
                path: source,
                message: format!(
                    "binaries/{platform}/{}.{ext} (from modelIdentifier=\"{}\") is not in the archive; it contains {}",
                    fmu.model_identifier(),
                    fmu.model_identifier(),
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
        let (api, version_ptr, expected, other) = match fmu.description.fmi {
            FmiVersion::Fmi2 => {
                // SAFETY: the library is an FMI 2.0 binary by the FMU's contract; the symbols
                // are typed as in fmi2FunctionTypes.h.
                let functions = resolved(
                    unsafe { ffi::Functions::resolve(&library) },
                    &path,
                    "FMI 2.0",
                )?;
                // SAFETY: fmi2GetVersion takes no arguments and returns a static string.
                let version = unsafe { (functions.get_version)() };
                (
                    Api::Fmi2(functions),
                    version,
                    ("2.", "fmi2GetVersion", "2.0"),
                    MODEL_EXCHANGE_FUNCTIONS,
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
                    fmi3::OTHER_INTERFACE_FUNCTIONS,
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
            _dir: fmu.dir.clone(),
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

/// Loads a shared library the way FMI importers do on its platform.
#[cfg(unix)]
pub(crate) fn open_library(path: &Path) -> std::result::Result<Library, libloading::Error> {
    // SAFETY: loading a shared library runs its initialisers; running the FMU's code is what
    // an importer is for. RTLD_NOW reports unresolved symbols here rather than mid-run.
    let library = unsafe {
        libloading::os::unix::Library::open(
            Some(path),
            libloading::os::unix::RTLD_NOW | libloading::os::unix::RTLD_LOCAL,
        )
    }?;
    Ok(library.into())
}

/// Loads a shared library the way FMI importers do on its platform.
#[cfg(windows)]
pub(crate) fn open_library(path: &Path) -> std::result::Result<Library, libloading::Error> {
    // SAFETY: as on Unix, loading runs the DLL's initialisers. LOAD_WITH_ALTERED_SEARCH_PATH
    // resolves the DLL's own dependencies from its folder first, as the FMI standard advises.
    let library = unsafe {
        libloading::os::windows::Library::load_with_flags(
            path,
            libloading::os::windows::LOAD_WITH_ALTERED_SEARCH_PATH,
        )
    }?;
    Ok(library.into())
}

/// The platform the harness was compiled for: its FMUs' binaries are the ones it loads.
pub(crate) const HOST: fmu::platform::Platform = match fmu::platform::host() {
    Some(p) => p,
    None => fmu::platform::X86_64_LINUX,
};

/// `file:///...` with the characters a URI cannot hold percent-encoded (on Windows,
/// `file:///C:/dir/...`).
pub(crate) fn file_uri(path: &Path) -> String {
    uri_of(&path.to_string_lossy(), cfg!(windows))
}

/// [`file_uri`] of a path's text; `windows`: `\\` separates, a drive letter starts it, and a
/// `\\?\` verbatim prefix is dropped.
fn uri_of(text: &str, windows: bool) -> String {
    let mut out = String::from("file://");
    let text = if windows {
        let t = text
            .strip_prefix(r"\\?\")
            .unwrap_or(text)
            .replace('\\', "/");
        if t.starts_with('/') {
            t
        } else {
            format!("/{t}")
        }
    } else {
        text.to_string()
    };
    for b in text.bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~:".contains(&b) {
            out.push(char::from(b));
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_are_percent_encoded() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/ü")),
            "file:///tmp/a%20b/%C3%BC"
        );
        assert_eq!(
            uri_of(r"C:\Users\a b\resources", true),
            "file:///C:/Users/a%20b/resources"
        );
        assert_eq!(uri_of(r"\\?\C:\x", true), "file:///C:/x");
        assert_eq!(uri_of(r"/tmp/a\b", false), "file:///tmp/a%5Cb");
    }

    #[test]
    fn the_required_list_has_every_common_and_co_simulation_function() {
        // 25 common + 9 Co-Simulation functions in fmi2Functions.h; with the 10 Model Exchange
        // ones that is the standard's 44.
        assert_eq!(REQUIRED_FUNCTIONS.len(), 34);
        assert_eq!(
            REQUIRED_FUNCTIONS.len() + MODEL_EXCHANGE_FUNCTIONS.len(),
            44
        );
    }

    #[test]
    fn the_fmi3_tables_cover_every_function_of_the_header() {
        // fmi3Functions.h declares 75 functions: 62 common and Co-Simulation ones, 13 of Model
        // Exchange and Scheduled Execution (incl. their instantiate functions).
        assert_eq!(fmi3::REQUIRED_FUNCTIONS.len(), 62);
        assert_eq!(
            fmi3::REQUIRED_FUNCTIONS.len() + fmi3::OTHER_INTERFACE_FUNCTIONS.len(),
            75
        );
        let mut all: Vec<&str> = fmi3::REQUIRED_FUNCTIONS.to_vec();
        all.extend(fmi3::OTHER_INTERFACE_FUNCTIONS);
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), 75);
    }
}

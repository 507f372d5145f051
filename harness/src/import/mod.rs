//! The FMI 2.0 Co-Simulation importer: open an FMU, read its description, load its binary and
//! drive instances through a safe API.
//!
//! `unsafe` code of the harness lives only in this module (the C ABI layer).

mod archive;
pub mod description;
mod error;
mod ffi;
mod instance;
mod logger;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use libloading::Library;

pub use description::{
    BaseType, Causality, DescriptionError, Initial, ModelDescription, ScalarVariable, Value,
    Variability, VariableType,
};
pub use error::{ImportError, Result, Status};
pub use ffi::{MODEL_EXCHANGE_FUNCTIONS, REQUIRED_FUNCTIONS};
pub use instance::{FmuState, Instance, InstanceOptions};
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
    /// Unzips `path` and parses its modelDescription.xml. The FMU must provide Co-Simulation.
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

    pub fn model_identifier(&self) -> &str {
        self.description
            .co_simulation
            .as_ref()
            .map_or("", |cs| cs.model_identifier.as_str())
    }

    /// Where the binary for this platform sits inside the unpacked FMU.
    pub fn binary_path(&self) -> PathBuf {
        self.dir
            .path()
            .join("binaries")
            .join("linux64")
            .join(format!("{}.so", self.model_identifier()))
    }

    /// `file://` URI of the unpacked `resources/` directory, for fmi2Instantiate.
    pub fn resource_uri(&self) -> String {
        file_uri(&self.dir.path().join("resources"))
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

    /// Creates a Co-Simulation instance named `name`.
    pub fn instantiate(&self, name: &str, options: InstanceOptions) -> Result<Instance> {
        let binary = self.load()?;
        Instance::new(
            binary,
            self.description.clone(),
            name,
            &self.resource_uri(),
            options,
        )
    }
}

/// A loaded FMU binary with every required function resolved.
pub struct Binary {
    functions: ffi::Functions,
    /// Model Exchange functions the binary does not export (allowed for a CS-only FMU).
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
        if !path.is_file() {
            let present = list_binaries(fmu.dir.path());
            return Err(ImportError::Binary {
                path: source,
                message: format!(
                    "binaries/linux64/{}.so (from modelIdentifier=\"{}\") is not in the archive; it contains {}",
                    fmu.model_identifier(),
                    fmu.model_identifier(),
                    if present.is_empty() {
                        "no binaries/linux64/*.so".to_string()
                    } else {
                        present.join(", ")
                    }
                ),
            });
        }
        // SAFETY: loading a shared library runs its initialisers; running the FMU's code is what
        // an importer is for. RTLD_NOW reports unresolved symbols here rather than mid-run.
        let library = unsafe {
            libloading::os::unix::Library::open(
                Some(&path),
                libloading::os::unix::RTLD_NOW | libloading::os::unix::RTLD_LOCAL,
            )
        }
        .map_err(|e| ImportError::Binary {
            path: source.clone(),
            message: format!("cannot load {}: {e}", path.display()),
        })?;
        let library: Library = library.into();
        // SAFETY: the library is an FMI 2.0 binary by the FMU's contract; the symbols are typed
        // as in fmi2FunctionTypes.h.
        let functions = unsafe { ffi::Functions::resolve(&library) }.map_err(|names| {
            ImportError::MissingFunctions {
                path: path.clone(),
                names,
            }
        })?;
        // SAFETY: fmi2GetVersion takes no arguments and returns a static NUL-terminated string.
        let version_ptr = unsafe { (functions.get_version)() };
        let version = if version_ptr.is_null() {
            String::new()
        } else {
            // SAFETY: non-NULL pointer to the FMU's static version string.
            unsafe { std::ffi::CStr::from_ptr(version_ptr) }
                .to_string_lossy()
                .into_owned()
        };
        if !version.starts_with("2.") {
            return Err(ImportError::Binary {
                path: source,
                message: format!("fmi2GetVersion returned \"{version}\", expected \"2.0\""),
            });
        }
        let missing_model_exchange = ffi::missing_symbols(&library, MODEL_EXCHANGE_FUNCTIONS);
        Ok(Binary {
            functions,
            missing_model_exchange,
            version,
            path,
            _library: library,
            _dir: fmu.dir.clone(),
        })
    }

    /// The string fmi2GetVersion returned.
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

fn list_binaries(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir.join("binaries").join("linux64")) else {
        return Vec::new();
    };
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .map(|e| format!("binaries/linux64/{}", e.file_name().to_string_lossy()))
        .collect();
    names.sort();
    names
}

/// `file:///...` with the characters a URI cannot hold percent-encoded.
fn file_uri(path: &Path) -> String {
    let mut out = String::from("file://");
    for b in path.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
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
}

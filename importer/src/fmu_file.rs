//! An opened FMU: the unpacked archive and its checked model description, the binary loaded on
//! demand, and the Co-Simulation instances made from it.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use crate::archive::ExtractedDir;
use crate::binary::{self, Api, Binary};
use crate::co_simulation::Instance;
use crate::description::{DescriptionError, FmiVersion, ModelDescription};
use crate::error::{ImportError, Result};
use crate::fmi2::Fmi2Slave;
use crate::fmi3::{self, Fmi3Slave};
use crate::host::file_uri;
use crate::slave::{CoSimulationOptions, InstanceOptions};

/// An opened FMU: unpacked and with a checked model description. The binary is loaded on the
/// first instantiation (or [`Fmu::load`]), so `info` works without it.
pub struct Fmu {
    source: PathBuf,
    pub(crate) dir: Arc<ExtractedDir>,
    pub(crate) description: Arc<ModelDescription>,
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
        binary::model_identifier(&self.description)
    }

    /// The standard the FMU follows.
    pub fn fmi_version(&self) -> FmiVersion {
        self.description.fmi
    }

    /// The binaries/ folder for the platform the importer runs on, e.g. `linux64` in FMI 2.0
    /// and `x86_64-linux` in 3.0 ([`fmu::platform`]).
    pub fn platform_dir(&self) -> &'static str {
        binary::platform_dir(self.description.fmi)
    }

    /// Where the binary for this platform sits inside the unpacked FMU.
    pub fn binary_path(&self) -> PathBuf {
        binary::binary_path(self.dir.path(), &self.description)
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
        let binary = Arc::new(Binary::load(&self.source, &self.dir, &self.description)?);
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
            Api::Fmi2(functions) => Ok(Instance::fmi2(Fmi2Slave::new(
                binary.clone(),
                functions,
                self.description.clone(),
                name,
                &self.resource_uri(),
                options,
            )?)),
            Api::Fmi3(functions) => Ok(Instance::fmi3(Fmi3Slave::new(fmi3::Setup {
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

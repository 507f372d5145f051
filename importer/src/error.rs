//! Errors of the importer: each says what failed and where (file, function, instance).

use std::fmt;
use std::path::PathBuf;

pub use fmi_common::Status;

use crate::log::LogMessage;

/// Everything that can go wrong while opening, loading or driving an FMU.
#[derive(Debug)]
pub enum ImportError {
    /// Reading or writing a file or directory failed.
    Io {
        action: String,
        path: PathBuf,
        source: std::io::Error,
    },
    /// The FMU is not a readable zip archive.
    Archive { path: PathBuf, message: String },
    /// modelDescription.xml is missing or not well-formed / not matching the schema.
    Xml { path: PathBuf, message: String },
    /// modelDescription.xml parses but contradicts itself or the standard.
    Description { path: PathBuf, message: String },
    /// The shared library is missing or cannot be loaded.
    Binary { path: PathBuf, message: String },
    /// The shared library lacks required FMI functions.
    MissingFunctions {
        path: PathBuf,
        /// "FMI 2.0" or "FMI 3.0".
        standard: &'static str,
        names: Vec<String>,
    },
    /// fmi2Instantiate or fmi3InstantiateCoSimulation returned NULL.
    Instantiate {
        function: &'static str,
        instance: String,
        model: String,
        log: Vec<LogMessage>,
    },
    /// An FMI function returned a status other than fmi2OK/fmi2Warning.
    Call {
        function: &'static str,
        instance: String,
        status: Status,
        log: Vec<LogMessage>,
    },
    /// A request the FMU's description does not allow (unknown name, wrong type, bad value).
    Usage { instance: String, message: String },
    /// An FMI 3.0 FMU asked to end the simulation (terminateSimulation) during a step or an
    /// event iteration; `time` is the last time it reached.
    Terminated {
        function: &'static str,
        instance: String,
        time: f64,
        log: Vec<LogMessage>,
    },
}

impl ImportError {
    /// The FMI status of a failed call, if the error is one.
    pub fn status(&self) -> Option<Status> {
        match self {
            ImportError::Call { status, .. } => Some(*status),
            _ => None,
        }
    }
}

fn write_log(f: &mut fmt::Formatter<'_>, log: &[LogMessage]) -> fmt::Result {
    if log.is_empty() {
        return Ok(());
    }
    write!(f, "; last messages logged by the FMU:")?;
    for m in log {
        write!(f, "\n  {m}")?;
    }
    Ok(())
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImportError::Io {
                action,
                path,
                source,
            } => write!(f, "{action} {}: {source}", path.display()),
            ImportError::Archive { path, message } => {
                write!(
                    f,
                    "{} is not a valid FMU archive: {message}",
                    path.display()
                )
            }
            ImportError::Xml { path, message } => write!(
                f,
                "modelDescription.xml of {} cannot be read: {message}",
                path.display()
            ),
            ImportError::Description { path, message } => write!(
                f,
                "modelDescription.xml of {} is inconsistent: {message}",
                path.display()
            ),
            ImportError::Binary { path, message } => {
                write!(f, "binary of {}: {message}", path.display())
            }
            ImportError::MissingFunctions {
                path,
                standard,
                names,
            } => write!(
                f,
                "binary {} does not export the required {standard} function(s): {}",
                path.display(),
                names.join(", ")
            ),
            ImportError::Instantiate {
                function,
                instance,
                model,
                log,
            } => {
                write!(
                    f,
                    "{function} returned NULL for instance '{instance}' of model '{model}'"
                )?;
                write_log(f, log)
            }
            ImportError::Call {
                function,
                instance,
                status,
                log,
            } => {
                let prefix = if function.starts_with("fmi3") {
                    "fmi3"
                } else {
                    "fmi2"
                };
                write!(
                    f,
                    "{function} on instance '{instance}' returned {}",
                    status.name_in(prefix)
                )?;
                write_log(f, log)
            }
            ImportError::Terminated {
                function,
                instance,
                time,
                log,
            } => {
                write!(
                    f,
                    "instance '{instance}' asked to terminate the simulation in {function} at t = {time:?}"
                )?;
                write_log(f, log)
            }
            ImportError::Usage { instance, message } => {
                write!(f, "instance '{instance}': {message}")
            }
        }
    }
}

impl std::error::Error for ImportError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ImportError::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

pub type Result<T, E = ImportError> = std::result::Result<T, E>;

//! The system file (TOML) of `harness cosim`, and the in-memory system that an SSP package
//! ([`crate::ssp`]) is read into as well.
//!
//! ```toml
//! record = ["joint.q", "excitation.u"]   # optional; default: every output of every FMU
//!
//! [experiment]
//! start = 0.0          # optional, default 0
//! stop = 2.0
//! step = 1e-3          # communication step
//! tolerance = 1e-8     # optional, passed to fmi2SetupExperiment
//! algorithm = "jacobi" # or "gauss-seidel"
//!
//! [[fmu]]
//! name = "joint"                           # instance name; variables are "joint.<var>"
//! path = "../target/fmus/Joint.fmu"        # relative to the system file
//! parameters = { k = 100.0, mode = "on" }  # set before initialization
//! events = ["nextSwitchTime"]              # outputs announcing the next event instant
//!
//! [[connection]]
//! from = "excitation.u"                    # an output
//! to = "joint.tau"                         # an input of the same base type
//!
//! [[input]]                                # an unconnected input fed from a CSV file
//! to = "joint.load"
//! csv = "load.csv"
//! column = "load"                          # optional, default: the input's name
//! interpolation = "linear"                 # or "hold"
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Deserialize;

use crate::import::archive::ExtractedDir;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// Every FMU steps from the inputs of the same communication point.
    #[default]
    Jacobi,
    /// FMUs step in file order; each sees the outputs its predecessors just computed.
    GaussSeidel,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Interpolation {
    #[default]
    Linear,
    Hold,
}

impl Algorithm {
    /// The name the system files use.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Jacobi => "jacobi",
            Algorithm::GaussSeidel => "gauss-seidel",
        }
    }

    pub fn from_name(name: &str) -> Option<Algorithm> {
        [Algorithm::Jacobi, Algorithm::GaussSeidel]
            .into_iter()
            .find(|a| a.name() == name)
    }
}

impl Interpolation {
    /// The name the system files use.
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Linear => "linear",
            Interpolation::Hold => "hold",
        }
    }

    pub fn from_name(name: &str) -> Option<Interpolation> {
        [Interpolation::Linear, Interpolation::Hold]
            .into_iter()
            .find(|i| i.name() == name)
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    pub start: Option<f64>,
    pub stop: f64,
    pub step: f64,
    pub tolerance: Option<f64>,
    #[serde(default)]
    pub algorithm: Algorithm,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuSpec {
    pub name: String,
    pub path: PathBuf,
    #[serde(default)]
    pub parameters: BTreeMap<String, toml::Value>,
    #[serde(default)]
    pub events: Vec<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectionSpec {
    pub from: String,
    pub to: String,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputSpec {
    pub to: String,
    pub csv: PathBuf,
    pub column: Option<String>,
    #[serde(default)]
    pub interpolation: Interpolation,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemFile {
    pub experiment: Experiment,
    #[serde(rename = "fmu")]
    pub fmus: Vec<FmuSpec>,
    #[serde(rename = "connection", default)]
    pub connections: Vec<ConnectionSpec>,
    #[serde(rename = "input", default)]
    pub inputs: Vec<InputSpec>,
    pub record: Option<Vec<String>>,
    /// Directory that relative paths are resolved against.
    #[serde(skip)]
    pub base_dir: PathBuf,
    /// The unpacked SSP package that `base_dir` points into, kept as long as the system is.
    #[serde(skip)]
    pub(crate) unpacked: Option<Arc<ExtractedDir>>,
}

impl SystemFile {
    pub fn parse(text: &str, base_dir: &Path) -> Result<SystemFile, String> {
        let mut s: SystemFile = toml::from_str(text).map_err(|e| e.to_string())?;
        s.base_dir = base_dir.to_path_buf();
        Ok(s)
    }

    pub fn read(path: &Path) -> Result<SystemFile, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read system file {}: {e}", path.display()))?;
        let base = path.parent().unwrap_or(Path::new("."));
        SystemFile::parse(&text, base).map_err(|e| format!("system file {}: {e}", path.display()))
    }

    /// `path` made absolute against the system file's directory.
    pub fn resolve(&self, path: &Path) -> PathBuf {
        if path.is_absolute() {
            path.to_path_buf()
        } else {
            self.base_dir.join(path)
        }
    }
}

/// A parameter value from TOML as the text `Instance::set_text` parses.
pub fn value_text(name: &str, v: &toml::Value) -> Result<String, String> {
    match v {
        toml::Value::Float(x) => Ok(format!("{x:?}")),
        toml::Value::Integer(i) => Ok(i.to_string()),
        toml::Value::Boolean(b) => Ok(b.to_string()),
        toml::Value::String(s) => Ok(s.clone()),
        other => Err(format!(
            "parameter '{name}': {} is not a number, Boolean or string",
            other.type_str()
        )),
    }
}

/// Splits `"instance.variable"` at the first dot.
pub fn split_port(port: &str) -> Result<(&str, &str), String> {
    port.split_once('.')
        .filter(|(a, b)| !a.is_empty() && !b.is_empty())
        .ok_or_else(|| format!("'{port}' is not of the form instance.variable"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_a_complete_system() {
        let s = SystemFile::parse(
            r#"
            record = ["a.x"]
            [experiment]
            stop = 1.0
            step = 0.1
            algorithm = "gauss-seidel"
            [[fmu]]
            name = "a"
            path = "a.fmu"
            parameters = { k = 2, x0 = 1.5, on = true, mode = "fast" }
            events = ["next"]
            [[connection]]
            from = "a.x"
            to = "b.u"
            [[input]]
            to = "a.u"
            csv = "in.csv"
            interpolation = "hold"
            "#,
            Path::new("/sys"),
        )
        .unwrap();
        assert_eq!(s.experiment.algorithm, Algorithm::GaussSeidel);
        assert_eq!(s.fmus[0].events, ["next"]);
        assert_eq!(s.resolve(&s.fmus[0].path), Path::new("/sys/a.fmu"));
        assert_eq!(s.inputs[0].interpolation, Interpolation::Hold);
        let p = &s.fmus[0].parameters;
        assert_eq!(value_text("k", &p["k"]).unwrap(), "2");
        assert_eq!(value_text("x0", &p["x0"]).unwrap(), "1.5");
        assert_eq!(value_text("on", &p["on"]).unwrap(), "true");
        assert_eq!(value_text("mode", &p["mode"]).unwrap(), "fast");
    }

    #[test]
    fn rejects_unknown_keys_and_bad_ports() {
        let e = SystemFile::parse(
            "[experiment]\nstop = 1.0\nstep = 0.1\nstepsize = 2\n[[fmu]]\nname = \"a\"\npath = \"a\"\n",
            Path::new("."),
        )
        .unwrap_err();
        assert!(e.contains("stepsize"), "{e}");
        assert!(split_port("a.b.c").unwrap() == ("a", "b.c"));
        assert!(split_port("ab").is_err());
        assert!(split_port(".b").is_err());
    }
}

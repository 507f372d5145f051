//! SSP 1.0 (System Structure and Parameterization) for `harness cosim`: a `.ssp` package (a zip
//! with `SystemStructure.ssd` and the FMUs under `resources/`) or a bare `.ssd` next to its FMUs
//! is read into the same [`SystemFile`] a TOML system file gives, so one master runs both; and a
//! TOML system is written as a `.ssp`.
//!
//! SSP 1.0's DefaultExperiment holds only start and stop times. What else the master needs (the
//! communication step, tolerance, algorithm, the outputs announcing event instants, CSV inputs,
//! the recorded variables) goes into one `ssc:Annotation` of type [`ANNOTATION_TYPE`], which
//! other tools ignore, so that the harness runs a written package exactly as its TOML.

mod annotation;
mod papers;
mod read;
mod ssv;
mod write;
mod xml;

use std::path::Path;

use crate::cosim::SystemFile;

pub use papers::{PAPER_SYSTEMS, write_paper_systems};
pub use read::{parse_ssd, read_ssd, read_ssp};
pub use write::write_ssp;

/// Namespaces of SSP 1.0.
pub const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
pub const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
pub const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

/// The `type` of this harness's annotation (reverse domain notation, as SSP asks).
pub const ANNOTATION_TYPE: &str = "org.elastic-fmu.cosim";
/// The namespace of the annotation's content.
pub const NS_COSIM: &str = "urn:org.elastic-fmu:cosim";

/// A system read from any of the formats, with the warnings reading it gave.
#[derive(Debug)]
pub struct Loaded {
    pub system: SystemFile,
    pub warnings: Vec<String>,
}

/// Values given on the command line, replacing the file's.
#[derive(Debug, Clone, Copy, Default)]
pub struct Overrides {
    pub stop: Option<f64>,
    pub step: Option<f64>,
}

/// Reads a system by its extension: `.ssp`, `.ssd`, anything else as TOML.
pub fn load(path: &Path, overrides: Overrides) -> Result<Loaded, String> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let mut loaded = match ext.as_deref() {
        Some("ssp") => read_ssp(path, overrides)?,
        Some("ssd") => read_ssd(path, overrides)?,
        _ => Loaded {
            system: SystemFile::read(path)?,
            warnings: Vec::new(),
        },
    };
    if let Some(step) = overrides.step {
        loaded.system.experiment.step = step;
    }
    if let Some(stop) = overrides.stop {
        loaded.system.experiment.stop = stop;
    }
    Ok(loaded)
}

/// A Real as `xs:double` text that reads back to the same double.
fn double_text(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "INF" } else { "-INF" }.into()
    } else {
        format!("{x:?}")
    }
}

/// `xs:double` text as a Real (`INF`, `-INF`, `NaN` included).
fn parse_double(text: &str) -> Option<f64> {
    match text.trim() {
        "INF" | "+INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        t if t.chars().all(|c| c.is_ascii_digit() || "+-.eE".contains(c)) => t.parse().ok(),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn doubles_round_trip_through_their_text() {
        for x in [
            0.0,
            -0.0,
            1.0 / 3.0,
            1e-300,
            5e-324,
            f64::MAX,
            1e22,
            -2.5e-9,
        ] {
            let back = parse_double(&double_text(x)).unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{x:?}");
        }
        assert_eq!(double_text(f64::INFINITY), "INF");
        assert_eq!(parse_double("-INF"), Some(f64::NEG_INFINITY));
        assert!(parse_double("NaN").unwrap().is_nan());
        assert_eq!(parse_double("1E3"), Some(1000.0));
        assert_eq!(parse_double("inf"), None, "xs:double spells it INF");
        assert_eq!(parse_double("1,5"), None);
    }
}

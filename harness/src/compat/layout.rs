//! Where the compatibility information goes and the text files beside each FMU: the folder
//! layout of the FMI Cross-Check (`fmus/<FMI version>/<cs|me>/<platform>/<tool>/<tool
//! version>/<Model>/`, which fmpy's `validate_vendor_repo` walks), the options file and the
//! README.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use fmu::platform::Platform;

use super::experiments::Experiment;
use crate::import::FmiVersion;

/// The exporting tool, as the folder names it.
pub const TOOL: &str = "elastic-fmu";
/// Its version: the workspace's.
pub const TOOL_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Largest deviation of an importer's Co-Simulation run from the reference that the tests
/// accept, relative to each signal's range: the same binary under the same communication
/// points and inputs computes the same numbers, up to rounding.
pub const CS_TOLERANCE: f64 = 1e-9;
/// The same for Model Exchange under fmpy's CVode at `RelTol`: the reference is the FMU's own
/// solution (exact propagation or its integrator at `RelTol`, events located), which CVode
/// follows to a global error of some hundred times its local tolerance.
pub const ME_TOLERANCE: f64 = 1e-5;

/// The interface a folder holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

impl Interface {
    /// The folder name: `cs` or `me`.
    pub fn dir(self) -> &'static str {
        match self {
            Interface::CoSimulation => "cs",
            Interface::ModelExchange => "me",
        }
    }

    fn label(self) -> &'static str {
        match self {
            Interface::CoSimulation => "Co-Simulation",
            Interface::ModelExchange => "Model Exchange",
        }
    }
}

/// The platform's folder name. The Cross-Check names (`linux64`, `win64`) are FMI 2.0's binary
/// folders and serve both versions here, so that one vocabulary spans the tree; a platform the
/// Cross-Check does not name keeps its binary folder's name (`aarch64-linux`), and fmpy's
/// validation passes over it.
pub fn platform_dir(p: Platform) -> &'static str {
    p.fmi2_dir
}

/// `out/fmus/<version>/<cs|me>/<platform>/elastic-fmu/<tool version>/<model>`.
pub fn model_dir(
    out: &Path,
    version: FmiVersion,
    interface: Interface,
    platform: Platform,
    model: &str,
) -> PathBuf {
    out.join("fmus")
        .join(version.as_xml())
        .join(interface.dir())
        .join(platform_dir(platform))
        .join(TOOL)
        .join(TOOL_VERSION)
        .join(model)
}

/// `<Model>_ref.opt`: the experiment's times, the communication step and the tolerance, and
/// the optional `OutputIntervalLength` (the reference's row spacing).
pub fn options_file(e: &Experiment, rel_tol: f64) -> String {
    format!(
        "StartTime, 0.0\nStopTime, {:?}\nStepSize, {:?}\nRelTol, {rel_tol:?}\n\
         OutputIntervalLength, {:?}\n",
        e.stop, e.step, e.output_interval
    )
}

/// A tool the information was checked with.
#[derive(Debug, Clone, PartialEq)]
pub struct Tool {
    pub name: String,
    pub version: String,
}

/// The fmpy version the tests pin (`fmpy==X` in `tests/requirements.txt`).
pub fn pinned_fmpy(requirements: &str) -> Option<String> {
    requirements
        .lines()
        .map(str::trim)
        .find_map(|l| l.strip_prefix("fmpy=="))
        .map(|v| v.trim().to_string())
}

/// What the README of one folder says.
pub struct Readme<'a> {
    pub experiment: &'a Experiment,
    pub version: FmiVersion,
    pub interface: Interface,
    pub platform: Platform,
    /// Every platform the FMU has a binary for.
    pub platforms: &'a [Platform],
    pub rel_tol: f64,
    pub fmpy: &'a Tool,
}

impl Readme<'_> {
    pub fn text(&self) -> String {
        let e = self.experiment;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# {} (FMI {}, {}, {})\n",
            e.model,
            self.version.as_xml(),
            self.interface.label(),
            platform_dir(self.platform)
        );
        let all: Vec<&str> = self.platforms.iter().map(|p| platform_dir(*p)).collect();
        let _ = writeln!(
            s,
            "Exported by {TOOL} {TOOL_VERSION} (`harness package --compat`). The FMU carries \
             binaries for {}; this folder is for {}.\n",
            all.join(", "),
            self.platform.label
        );
        let _ = writeln!(s, "## Files\n");
        let _ = writeln!(
            s,
            "- `{m}.fmu`: the FMU, with its default parameters.\n\
             - `{m}_ref.opt`: start 0 s, stop {stop:?} s, communication step {step:?} s, \
             relative tolerance {tol:?}, reference rows every {oi:?} s.",
            m = e.model,
            stop = e.stop,
            step = e.step,
            tol = self.rel_tol,
            oi = e.output_interval,
        );
        if !e.excitation.is_empty() {
            let _ = writeln!(
                s,
                "- `{}_in.csv`: {}. Piecewise constant: each step is at a communication point \
                 and between two reference rows, so holding or interpolating the table gives \
                 the same values.",
                e.model, e.excitation
            );
        }
        let _ = writeln!(
            s,
            "- `{}_ref.csv`: the reference result, {} variables.\n",
            e.model,
            e.record.len()
        );
        let _ = writeln!(s, "## Tools\n");
        let _ = writeln!(s, "| tool | version | what |\n|---|---|---|");
        let _ = writeln!(
            s,
            "| {TOOL} harness | {TOOL_VERSION} | made the reference: the FMU's Co-Simulation \
             interface from the FMI {} FMU's Linux x86_64 binary, a `doStep` of StepSize from \
             each communication point, the inputs set at each point (the other platforms' \
             binaries give the same numbers to 1e-12, `harness check-platforms`) |",
            self.version.as_xml()
        );
        let how = match self.interface {
            Interface::CoSimulation => format!(
                "`simulate_fmu` (Co-Simulation, communication step = StepSize, the input file) \
                 reproduces the reference within {CS_TOLERANCE:e} of each signal's range"
            ),
            Interface::ModelExchange => format!(
                "`simulate_fmu` (Model Exchange, CVode at RelTol, the input file) reproduces \
                 the reference within {ME_TOLERANCE:e} of each signal's range"
            ),
        };
        let _ = writeln!(
            s,
            "| FMPy | {} | {how}; `fmpy.cross_check.validate_vendor_repo` finds no problem \
             (FMI 2.0; it passes over FMI 3.0) |",
            self.fmpy.version
        );
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_folders_follow_the_cross_check_layout() {
        let d = model_dir(
            Path::new("/out"),
            FmiVersion::Fmi2,
            Interface::CoSimulation,
            fmu::platform::X86_64_LINUX,
            "Thrower",
        );
        assert_eq!(
            d,
            Path::new("/out/fmus/2.0/cs/linux64/elastic-fmu")
                .join(TOOL_VERSION)
                .join("Thrower")
        );
        let d = model_dir(
            Path::new("/out"),
            FmiVersion::Fmi3,
            Interface::ModelExchange,
            fmu::platform::X86_64_WINDOWS,
            "VsaArm",
        );
        assert!(d.starts_with("/out/fmus/3.0/me/win64/elastic-fmu"));
        assert_eq!(platform_dir(fmu::platform::AARCH64_LINUX), "aarch64-linux");
    }

    #[test]
    fn the_options_file_has_the_required_keys() {
        let e = super::super::experiments::find("Thrower").unwrap();
        let text = options_file(e, 1e-10);
        let keys: Vec<(&str, f64)> = text
            .lines()
            .map(|l| {
                let (k, v) = l.split_once(',').unwrap();
                (k, v.trim().parse::<f64>().unwrap())
            })
            .collect();
        assert_eq!(
            keys,
            [
                ("StartTime", 0.0),
                ("StopTime", 0.5),
                ("StepSize", 1e-3),
                ("RelTol", 1e-10),
                ("OutputIntervalLength", 2e-3),
            ]
        );
    }

    #[test]
    fn the_fmpy_pin_is_read_from_the_requirements() {
        assert_eq!(
            pinned_fmpy("numpy>=1\n fmpy==0.3.32 \npytest\n"),
            Some("0.3.32".into())
        );
        assert_eq!(pinned_fmpy("fmpy>=0.3\n"), None);
        let root = crate::package::workspace_root();
        let text = std::fs::read_to_string(root.join("tests").join("requirements.txt")).unwrap();
        assert!(pinned_fmpy(&text).is_some());
    }
}

//! `harness package --compat`: the compatibility information fmi-standard.org's tools page
//! asks exporters for, in the FMI Cross-Check's layout. For every packaged FMU, each interface
//! it offers (Co-Simulation, Model Exchange) and each platform it has a binary for, a folder
//! with the FMU, `<Model>_ref.csv` (the harness's own run), `<Model>_in.csv` (for FMUs with
//! inputs), `<Model>_ref.opt` and a README naming the tools it was checked with.
//!
//! The reference is one Co-Simulation run per FMU (FMI 2.0 and 3.0 apart); the Model Exchange
//! folders carry the same solution, which an importer's integrator must reproduce.

pub mod csv;
pub mod experiments;
pub mod layout;

use std::path::{Path, PathBuf};

use experiments::Experiment;
use layout::{Interface, Readme, Tool};

use crate::import::{Causality, Fmu, VariableType};
use crate::input::InputTable;
use crate::results::ResultTable;
use crate::simulate::{SimulationOptions, simulate};

/// `target/compat` under `root`.
pub fn default_dir(root: &Path) -> PathBuf {
    root.join("target").join("compat")
}

/// The files of one FMU's folders, the same for each interface and platform.
pub struct Files {
    pub reference: String,
    pub input: Option<String>,
    pub options: String,
    pub rel_tol: f64,
}

/// Tolerance of the grid checks, relative to the step: times are sums of decimal steps.
const GRID_EPS: f64 = 1e-6;

fn on_grid(t: f64, h: f64) -> bool {
    let n = (t / h).round();
    (t - n * h).abs() <= GRID_EPS * h
}

/// Checks the experiment against the FMU: reference variables that are numeric outputs (at
/// most ten), an output interval that is a whole number of steps, and a stop time on it.
fn check_experiment(fmu: &Fmu, e: &Experiment) -> Result<(), String> {
    let d = fmu.description();
    if e.record.len() > csv::MAX_REFERENCE_VARIABLES {
        return Err(format!(
            "{}: {} reference variables, at most {} allowed",
            e.model,
            e.record.len(),
            csv::MAX_REFERENCE_VARIABLES
        ));
    }
    for name in e.record {
        let v = d
            .variable(name)
            .ok_or_else(|| format!("{}: no variable '{name}' to record", e.model))?;
        if v.causality != Causality::Output || v.ty == VariableType::String {
            return Err(format!(
                "{}: '{name}' is not a numeric output ({} {})",
                e.model, v.causality, v.ty
            ));
        }
    }
    let ratio = e.output_interval / e.step;
    if !(e.step > 0.0 && ratio >= 1.0 && on_grid(e.output_interval, e.step)) {
        return Err(format!(
            "{}: the output interval {} is not a whole number of steps {}",
            e.model, e.output_interval, e.step
        ));
    }
    if !on_grid(e.stop, e.output_interval) {
        return Err(format!(
            "{}: the stop time {} is not an output point (every {} s)",
            e.model, e.stop, e.output_interval
        ));
    }
    Ok(())
}

/// Checks an input table: exactly the FMU's inputs, piecewise constant, each step at a
/// communication point and off the output points (see [`experiments`]).
fn check_input(inputs: &[&str], e: &Experiment, t: &ResultTable) -> Result<(), String> {
    let mut want: Vec<&str> = inputs.to_vec();
    let mut have: Vec<&str> = t.names.iter().map(String::as_str).collect();
    want.sort_unstable();
    have.sort_unstable();
    if want != have {
        return Err(format!(
            "{}: the input file has columns {have:?}, the FMU the inputs {want:?}",
            e.model
        ));
    }
    if t.time.first() != Some(&0.0)
        || t.time
            .last()
            .is_none_or(|l| (l - e.stop).abs() > GRID_EPS * e.step)
    {
        return Err(format!(
            "{}: the input file must run from 0 to the stop time {}",
            e.model, e.stop
        ));
    }
    for (i, w) in t.time.windows(2).enumerate() {
        let jump = w[0] == w[1];
        if !jump && t.rows[i] != t.rows[i + 1] {
            return Err(format!(
                "{}: the input changes between {} and {} without a step (the table must be \
                 piecewise constant)",
                e.model, w[0], w[1]
            ));
        }
        if jump && (!on_grid(w[1], e.step) || on_grid(w[1], e.output_interval)) {
            return Err(format!(
                "{}: the input steps at {}, which must be a communication point (every {} s) \
                 and not an output point (every {} s)",
                e.model, w[1], e.step, e.output_interval
            ));
        }
    }
    Ok(())
}

/// The reference, input and options files of the FMU at `fmu`, from the harness's
/// Co-Simulation run of its experiment.
pub fn files(fmu: &Fmu, e: &Experiment) -> Result<Files, String> {
    check_experiment(fmu, e)?;
    let d = fmu.description();
    let inputs: Vec<&str> = d
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Input)
        .map(|v| v.name.as_str())
        .collect();
    let (input, table) = match (e.input)() {
        Some(t) => {
            check_input(&inputs, e, &t)?;
            let text = csv::to_csv(&t).map_err(|m| format!("{}_in.csv: {m}", e.model))?;
            // The run reads the very file the folder gets.
            let table = InputTable::parse(&text)
                .map_err(|m| format!("{}_in.csv as written: {m}", e.model))?;
            (Some(text), Some(table))
        }
        None if inputs.is_empty() => (None, None),
        None => {
            return Err(format!(
                "{}: the FMU has inputs but the experiment gives none",
                e.model
            ));
        }
    };
    let rel_tol = e
        .tolerance
        .or(d.default_experiment.tolerance)
        .unwrap_or(1e-6);
    let run = simulate(
        fmu,
        &SimulationOptions {
            start: Some(0.0),
            stop: e.stop,
            step: e.step,
            tolerance: Some(rel_tol),
            set: Vec::new(),
            input: table,
            record: Some(e.record.iter().map(|s| s.to_string()).collect()),
            echo_log: false,
        },
    )
    .map_err(|m| format!("the reference run of {}: {m}", e.model))?;
    let sampled = csv::sample(&run, 0.0, e.output_interval);
    let rows = (e.stop / e.output_interval).round() as usize + 1;
    if sampled.time.len() != rows {
        return Err(format!(
            "{}: the reference has {} rows, expected {rows} (0 to {} every {})",
            e.model,
            sampled.time.len(),
            e.stop,
            e.output_interval
        ));
    }
    let reference = csv::to_csv(&sampled).map_err(|m| format!("{}_ref.csv: {m}", e.model))?;
    Ok(Files {
        reference,
        input,
        options: layout::options_file(e, rel_tol),
        rel_tol,
    })
}

fn write_file(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// One folder: the FMU copied in, the files and the README.
fn write_folder(
    dir: &Path,
    fmu: &Path,
    model: &str,
    f: &Files,
    readme: &str,
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let copy = dir.join(format!("{model}.fmu"));
    std::fs::copy(fmu, &copy)
        .map_err(|e| format!("cannot copy {} to {}: {e}", fmu.display(), copy.display()))?;
    write_file(&dir.join(format!("{model}_ref.csv")), &f.reference)?;
    write_file(&dir.join(format!("{model}_ref.opt")), &f.options)?;
    if let Some(input) = &f.input {
        write_file(&dir.join(format!("{model}_in.csv")), input)?;
    }
    write_file(&dir.join("README.md"), readme)
}

/// The platforms whose binary the opened FMU carries.
fn platforms_of(fmu: &Fmu) -> Vec<fmu::platform::Platform> {
    let fmi3 = fmu.fmi_version() == crate::import::FmiVersion::Fmi3;
    fmu::platform::ALL
        .into_iter()
        .filter(|p| {
            fmu.unpacked_dir()
                .join(p.binary_entry(fmi3, fmu.model_identifier()))
                .is_file()
        })
        .collect()
}

/// Removes this tool's folders from an earlier run under `out/fmus` (other tools' are kept).
fn remove_previous(out: &Path) -> Result<(), String> {
    let fmus = out.join("fmus");
    let level = |dir: &Path| -> Vec<PathBuf> {
        std::fs::read_dir(dir)
            .map(|r| {
                r.flatten()
                    .map(|e| e.path())
                    .filter(|p| p.is_dir())
                    .collect()
            })
            .unwrap_or_default()
    };
    for version in level(&fmus) {
        for interface in level(&version) {
            for platform in level(&interface) {
                let ours = platform.join(layout::TOOL);
                if ours.is_dir() {
                    std::fs::remove_dir_all(&ours)
                        .map_err(|e| format!("cannot remove {}: {e}", ours.display()))?;
                }
            }
        }
    }
    Ok(())
}

/// Writes the compatibility information of `fmus` (packaged model FMUs, either version) under
/// `out`, replacing this tool's folders of an earlier run; returns the folders written.
pub fn write(root: &Path, fmus: &[PathBuf], out: &Path) -> Result<Vec<PathBuf>, String> {
    let requirements = root.join("tests").join("requirements.txt");
    let pins = std::fs::read_to_string(&requirements)
        .map_err(|e| format!("cannot read {}: {e}", requirements.display()))?;
    let fmpy = Tool {
        name: "FMPy".into(),
        version: layout::pinned_fmpy(&pins)
            .ok_or_else(|| format!("{} pins no fmpy version", requirements.display()))?,
    };
    remove_previous(out)?;
    let mut written = Vec::new();
    for path in fmus {
        let fmu = Fmu::open(path).map_err(|e| e.to_string())?;
        let model = fmu.description().model_name.clone();
        let e = experiments::find(&model).ok_or_else(|| {
            format!("{model} has no compatibility experiment (its entry in harness/src/registry/)")
        })?;
        let f = files(&fmu, e)?;
        let d = fmu.description();
        let interfaces = [
            (d.co_simulation.is_some(), Interface::CoSimulation),
            (
                d.model_exchange_identifier.is_some(),
                Interface::ModelExchange,
            ),
        ];
        let platforms = platforms_of(&fmu);
        for (_, interface) in interfaces.into_iter().filter(|(has, _)| *has) {
            for &platform in &platforms {
                let dir = layout::model_dir(out, fmu.fmi_version(), interface, platform, &model);
                let readme = Readme {
                    experiment: e,
                    version: fmu.fmi_version(),
                    interface,
                    platform,
                    platforms: &platforms,
                    rel_tol: f.rel_tol,
                    fmpy: &fmpy,
                };
                write_folder(&dir, path, &model, &f, &readme.text())?;
                written.push(dir);
            }
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::experiments::staircase;
    use super::*;

    fn joint() -> &'static Experiment {
        experiments::find("ViscoElasticJoint").unwrap()
    }

    #[test]
    fn the_experiments_inputs_pass_their_own_checks() {
        for e in experiments::all() {
            if let Some(t) = (e.input)() {
                let names: Vec<&str> = t.names.iter().map(String::as_str).collect();
                check_input(&names, e, &t).unwrap();
            }
        }
    }

    #[test]
    fn an_input_step_on_an_output_point_is_rejected() {
        // 0.25 s is a communication point and an output point (every 2 ms).
        let t = staircase(&["u"], &[1.0], &[(0.25, &[2.0])], 1.0);
        let err = check_input(&["u"], joint(), &t).unwrap_err();
        assert!(
            err.contains("steps at 0.25") && err.contains("not an output point"),
            "{err}"
        );
        // 0.2505 s is between communication points.
        let t = staircase(&["u"], &[1.0], &[(0.2505, &[2.0])], 1.0);
        assert!(check_input(&["u"], joint(), &t).is_err());
        let t = staircase(&["u"], &[1.0], &[(0.251, &[2.0])], 1.0);
        check_input(&["u"], joint(), &t).unwrap();
    }

    #[test]
    fn an_input_must_be_piecewise_constant_and_name_the_fmus_inputs() {
        let mut t = staircase(&["u"], &[1.0], &[], 1.0);
        t.rows[1] = vec![2.0];
        let err = check_input(&["u"], joint(), &t).unwrap_err();
        assert!(err.contains("piecewise constant"), "{err}");
        let t = staircase(&["v"], &[1.0], &[], 1.0);
        let err = check_input(&["u"], joint(), &t).unwrap_err();
        assert!(err.contains("[\"v\"]") && err.contains("[\"u\"]"), "{err}");
        let t = staircase(&["u"], &[1.0], &[], 0.5);
        assert!(
            check_input(&["u"], joint(), &t)
                .unwrap_err()
                .contains("stop time")
        );
    }

    #[test]
    fn grid_points_tolerate_decimal_rounding() {
        assert!(on_grid(0.1 + 0.2, 0.1));
        assert!(on_grid(31.0 * 1e-3, 1e-3));
        assert!(!on_grid(0.0315, 1e-3));
        assert!(!on_grid(0.031, 2e-3));
    }
}

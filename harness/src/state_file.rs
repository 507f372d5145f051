//! `harness state save` / `harness state resume`: an FMU state serialized to a file by one
//! process (or one platform's binary) and continued by another.
//!
//! The file holds exactly the bytes of `fmi2SerializeFMUstate` / `fmi3SerializeFMUState`, so
//! that it can be handed to any importer; when it was taken is the caller's to keep (the
//! resume's `--from-step`). Both sides put communication point `k` at `start + k * step` and
//! step from it by the difference to the next point, as `harness simulate` does, so a resumed
//! run repeats an uninterrupted one call for call: an FMU integrates from the host's time by the
//! host's step, and a step of exactly `step` from `k * step` ends a few ulps away from
//! `(k + 1) * step`, which changes the last bits of what follows.

use std::path::Path;

use crate::import::{Fmu, Instance, InstanceOptions};
use crate::results::ResultTable;
use crate::simulate::{Recorder, recorded_variables};

/// `n` steps of size `step`, the first from communication point `first` (at
/// `start + first * step`).
#[derive(Debug, Clone)]
pub struct Steps {
    pub start: f64,
    pub step: f64,
    pub first: usize,
    pub n: usize,
}

impl Steps {
    fn check(&self) -> Result<(), String> {
        if !(self.step > 0.0 && self.step.is_finite() && self.start.is_finite()) {
            return Err(format!(
                "the step must be positive and finite and the start finite, got step {} from {}",
                self.step, self.start
            ));
        }
        if self.n > 100_000_000 || self.first > 100_000_000 {
            return Err(format!(
                "{} steps from step {} are too many (at most 1e8)",
                self.n, self.first
            ));
        }
        Ok(())
    }

    /// The time of the `k`-th communication point of this run.
    fn time(&self, k: usize) -> f64 {
        self.start + (self.first + k) as f64 * self.step
    }

    /// The step from the `k`-th communication point to the next.
    fn size(&self, k: usize) -> f64 {
        self.time(k + 1) - self.time(k)
    }
}

fn instance(fmu: &Fmu) -> Result<Instance, String> {
    fmu.instantiate(&fmu.description().model_name, InstanceOptions::default())
        .map_err(|e| e.to_string())
}

/// Initializes with `set`, takes `steps`, and writes the serialized state to `out`; returns the
/// time reached.
pub fn save(fmu: &Fmu, set: &[(String, String)], steps: &Steps, out: &Path) -> Result<f64, String> {
    steps.check()?;
    let e = |e: crate::import::ImportError| e.to_string();
    let mut inst = instance(fmu)?;
    inst.setup_experiment(None, steps.start, None).map_err(e)?;
    for (name, value) in set {
        inst.set_text(name, value)
            .map_err(|err| format!("--set {name}={value}: {err}"))?;
    }
    inst.enter_initialization_mode().map_err(e)?;
    inst.exit_initialization_mode().map_err(e)?;
    for k in 0..steps.n {
        inst.do_step(steps.time(k), steps.size(k), true)
            .map_err(|err| format!("step from t = {:?}: {err}", steps.time(k)))?;
    }
    let state = inst.get_fmu_state().map_err(e)?;
    let bytes = inst.serialize_fmu_state(&state).map_err(e)?;
    inst.free_fmu_state(state).map_err(e)?;
    std::fs::write(out, &bytes).map_err(|err| format!("cannot write {}: {err}", out.display()))?;
    Ok(steps.time(steps.n))
}

/// Restores the state in `file` into a new instance and takes `steps` from communication point
/// `steps.first` (where the state was saved), recording `record` (default: every output) at
/// that point and after each step.
pub fn resume(
    fmu: &Fmu,
    file: &Path,
    steps: &Steps,
    record: Option<&[String]>,
) -> Result<ResultTable, String> {
    steps.check()?;
    let e = |e: crate::import::ImportError| e.to_string();
    let bytes =
        std::fs::read(file).map_err(|err| format!("cannot read {}: {err}", file.display()))?;
    let mut recorder = Recorder::new(&recorded_variables(fmu, record)?)?;
    let mut table = ResultTable::new(recorder.names.clone(), recorder.kinds.clone());
    let mut inst = instance(fmu)?;
    inst.setup_experiment(None, steps.time(0), None)
        .map_err(e)?;
    inst.enter_initialization_mode().map_err(e)?;
    inst.exit_initialization_mode().map_err(e)?;
    let state = inst.deserialize_fmu_state(&bytes).map_err(e)?;
    inst.set_fmu_state(&state).map_err(e)?;
    inst.free_fmu_state(state).map_err(e)?;
    table.push(steps.time(0), recorder.read(&mut inst)?);
    for k in 0..steps.n {
        inst.do_step(steps.time(k), steps.size(k), true)
            .map_err(|err| format!("step from t = {:?}: {err}", steps.time(k)))?;
        table.push(steps.time(k + 1), recorder.read(&mut inst)?);
    }
    inst.terminate().map_err(e)?;
    Ok(table)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_steps_are_refused() {
        for (start, step, first, n) in [
            (0.0, 0.0, 0, 1),
            (0.0, -1.0, 0, 1),
            (0.0, f64::NAN, 0, 1),
            (f64::INFINITY, 1.0, 0, 1),
            (0.0, 1.0, 0, 100_000_001),
            (0.0, 1.0, 100_000_001, 1),
        ] {
            let s = Steps {
                start,
                step,
                first,
                n,
            };
            assert!(s.check().is_err(), "{s:?}");
        }
        let s = Steps {
            start: 0.0,
            step: 1e-3,
            first: 100,
            n: 10,
        };
        assert!(s.check().is_ok());
        // The same instants as an uninterrupted run from 0: 101 * 1e-3, not 0.1 + 1e-3.
        assert_eq!(s.time(1), 101.0 * 1e-3);
        assert_eq!(s.time(0), 100.0 * 1e-3);
        // Steps end on those instants: 101e-3 - 100e-3, not 1e-3.
        assert_eq!(s.size(0), 101.0 * 1e-3 - 100.0 * 1e-3);
        assert_ne!(s.size(0), 1e-3);
    }
}

//! The experiment behind each model's compatibility information: its times, the variables of
//! the reference result and the input that excites it.
//!
//! Inputs are piecewise constant, each step at a communication point that is not an output
//! point. Every importer then applies the same values over every communication step (whether
//! it holds or interpolates inputs), a Model Exchange importer meets the steps as input events,
//! and no reference row sits at a step, where outputs that depend directly on an input would
//! differ between masters that set the new inputs before recording and those that record first.

use crate::results::{ColumnKind, ResultTable};

/// One model's experiment; times in seconds.
#[derive(Debug, Clone, Copy)]
pub struct Experiment {
    pub model: &'static str,
    pub stop: f64,
    /// The communication step (`StepSize` of the options file).
    pub step: f64,
    /// Spacing of the reference result's rows, a whole multiple of `step`.
    pub output_interval: f64,
    /// The reference result's variables (outputs of the FMU).
    pub record: &'static [&'static str],
    /// What the input file does, for the README.
    pub excitation: &'static str,
    /// `RelTol`; `None`: the FMU's default. Tighter where the motion is sensitive to small
    /// errors, so that other integrators can follow the reference.
    pub tolerance: Option<f64>,
    /// The input table (every input of the FMU), or `None` for an FMU without inputs.
    pub input: fn() -> Option<ResultTable>,
}

/// A piecewise-constant table: `initial` from time 0, then each `(t, values)` from `t` on (a
/// row before and a row at each step, the FMI Cross-Check way of writing a jump), held to
/// `stop`.
pub fn staircase(
    names: &[&str],
    initial: &[f64],
    steps: &[(f64, &[f64])],
    stop: f64,
) -> ResultTable {
    let mut t = ResultTable::new(
        names.iter().map(|s| s.to_string()).collect(),
        vec![ColumnKind::Real; names.len()],
    );
    let mut current = initial.to_vec();
    t.push(0.0, current.clone());
    for (ts, values) in steps {
        t.push(*ts, current.clone());
        current = values.to_vec();
        t.push(*ts, current.clone());
    }
    t.push(stop, current);
    t
}

/// The input of an FMU without inputs.
pub fn no_input() -> Option<ResultTable> {
    None
}

/// Every model's experiment, each from its FMU's entry in [`crate::registry`], in the order of
/// [`crate::registry::models`].
pub fn all() -> Vec<&'static Experiment> {
    crate::registry::models()
        .iter()
        .filter_map(|e| e.experiment)
        .collect()
}

/// The experiment of `model`.
pub fn find(model: &str) -> Option<&'static Experiment> {
    crate::registry::models()
        .iter()
        .find(|e| e.model == model)
        .and_then(|e| e.experiment)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn staircase_writes_a_jump_as_two_rows() {
        let t = staircase(&["u"], &[1.0], &[(0.25, &[2.0])], 1.0);
        assert_eq!(t.time, vec![0.0, 0.25, 0.25, 1.0]);
        assert_eq!(t.column("u"), Some(vec![1.0, 1.0, 2.0, 2.0]));
    }

    #[test]
    fn every_registered_model_has_its_own_experiment() {
        let models = crate::registry::models();
        for e in &models {
            assert_eq!(find(e.model).map(|x| x.model), Some(e.model));
        }
        assert_eq!(all().len(), models.len());
        assert!(
            crate::registry::fixtures()
                .iter()
                .all(|e| e.experiment.is_none())
        );
    }

    #[test]
    fn every_input_changes() {
        // An excitation, not a constant: each model with inputs sees each of them step.
        for e in all() {
            let Some(t) = (e.input)() else { continue };
            for name in &t.names {
                let c = t.column(name).unwrap_or_default();
                assert!(
                    c.iter().any(|v| *v != c[0]),
                    "{}: input {name} never changes",
                    e.model
                );
            }
        }
    }
}

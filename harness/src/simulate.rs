//! Simulating one FMU with a fixed communication step: parameters from `--set`, inputs from a
//! CSV table, results for the recorded variables at every communication point.

use crate::import::{
    BaseType, Causality, Fmu, Instance, InstanceOptions, ScalarVariable, VariableType,
};
use crate::input::InputTable;
use crate::results::{ColumnKind, ResultTable};

#[derive(Debug, Clone, Default)]
pub struct SimulationOptions {
    /// Start time; default: the description's DefaultExperiment, else 0.
    pub start: Option<f64>,
    pub stop: f64,
    /// Communication step size.
    pub step: f64,
    pub tolerance: Option<f64>,
    /// `(name, value)` set before initialization.
    pub set: Vec<(String, String)>,
    pub input: Option<InputTable>,
    /// Variables to record; default: all outputs.
    pub record: Option<Vec<String>>,
    /// Print the FMU's log messages as they arrive.
    pub echo_log: bool,
}

/// Reads a set of numeric variables with one FMI call per base type.
pub struct Recorder {
    pub names: Vec<String>,
    pub kinds: Vec<ColumnKind>,
    real: (Vec<u32>, Vec<usize>),
    integer: (Vec<u32>, Vec<usize>),
    boolean: (Vec<u32>, Vec<usize>),
    buffer: Vec<f64>,
}

impl Recorder {
    pub fn new(variables: &[&ScalarVariable]) -> Result<Recorder, String> {
        let mut r = Recorder {
            names: Vec::new(),
            kinds: Vec::new(),
            real: (Vec::new(), Vec::new()),
            integer: (Vec::new(), Vec::new()),
            boolean: (Vec::new(), Vec::new()),
            buffer: Vec::new(),
        };
        for (j, v) in variables.iter().enumerate() {
            let (list, kind) = match v.ty.base() {
                BaseType::Real => (&mut r.real, ColumnKind::Real),
                BaseType::Integer => (&mut r.integer, ColumnKind::Integer),
                BaseType::Boolean => (&mut r.boolean, ColumnKind::Boolean),
                BaseType::String => {
                    return Err(format!(
                        "variable '{}' is a String and cannot be recorded in the CSV",
                        v.name
                    ));
                }
            };
            list.0.push(v.value_reference);
            list.1.push(j);
            r.names.push(v.name.clone());
            r.kinds.push(kind);
        }
        r.buffer = vec![0.0; r.real.0.len()];
        Ok(r)
    }

    /// Current values, in the recorder's column order.
    pub fn read(&mut self, inst: &mut Instance) -> Result<Vec<f64>, String> {
        let mut row = vec![0.0; self.names.len()];
        if !self.real.0.is_empty() {
            inst.get_real_into(&self.real.0, &mut self.buffer)
                .map_err(|e| e.to_string())?;
            for (&j, &v) in self.real.1.iter().zip(&self.buffer) {
                row[j] = v;
            }
        }
        if !self.integer.0.is_empty() {
            let values = inst
                .get_integer(&self.integer.0)
                .map_err(|e| e.to_string())?;
            for (&j, v) in self.integer.1.iter().zip(values) {
                row[j] = f64::from(v);
            }
        }
        if !self.boolean.0.is_empty() {
            let values = inst
                .get_boolean(&self.boolean.0)
                .map_err(|e| e.to_string())?;
            for (&j, v) in self.boolean.1.iter().zip(values) {
                row[j] = if v { 1.0 } else { 0.0 };
            }
        }
        Ok(row)
    }
}

/// An input column bound to the FMU variable it drives.
struct BoundInput {
    column: usize,
    value_reference: u32,
    base: BaseType,
}

fn bind_inputs(fmu: &Fmu, table: &InputTable) -> Result<Vec<BoundInput>, String> {
    let d = fmu.description();
    table
        .names
        .iter()
        .enumerate()
        .map(|(column, name)| {
            let v = d.variable(name).ok_or_else(|| {
                format!(
                    "input file column '{name}' is not a variable of {}",
                    d.model_name
                )
            })?;
            if v.causality != Causality::Input {
                return Err(format!(
                    "input file column '{name}' is a {} variable, not an input",
                    v.causality
                ));
            }
            if v.ty == VariableType::String {
                return Err(format!(
                    "input '{name}' is a String; CSV inputs are numeric"
                ));
            }
            Ok(BoundInput {
                column,
                value_reference: v.value_reference,
                base: v.ty.base(),
            })
        })
        .collect()
}

fn apply_inputs(
    inst: &mut Instance,
    table: &InputTable,
    inputs: &[BoundInput],
    t: f64,
) -> Result<(), String> {
    for i in inputs {
        let vr = [i.value_reference];
        let r = match i.base {
            BaseType::Real => inst.set_real(&vr, &[table.interpolate(i.column, t)]),
            BaseType::Integer => inst.set_integer(&vr, &[table.hold(i.column, t).round() as i32]),
            BaseType::Boolean => inst.set_boolean(&vr, &[table.hold(i.column, t) != 0.0]),
            BaseType::String => Ok(()),
        };
        r.map_err(|e| format!("at t = {t:?}: {e}"))?;
    }
    Ok(())
}

/// The variables to record: the named ones, or every output.
pub fn recorded_variables<'a>(
    fmu: &'a Fmu,
    record: Option<&[String]>,
) -> Result<Vec<&'a ScalarVariable>, String> {
    let d = fmu.description();
    match record {
        Some(names) => names
            .iter()
            .map(|n| {
                d.variable(n).ok_or_else(|| {
                    format!("cannot record '{n}': {} has no such variable", d.model_name)
                })
            })
            .collect(),
        None => Ok(d
            .output_variables()
            .filter(|v| v.ty != VariableType::String)
            .collect()),
    }
}

/// Number of communication steps from `start` to `stop` with step `h` (the last may be shorter).
pub fn step_count(start: f64, stop: f64, h: f64) -> usize {
    let n = ((stop - start) / h * (1.0 - 1e-12)).ceil();
    if n.is_finite() && n > 0.0 {
        n as usize
    } else {
        0
    }
}

/// Runs the experiment and returns the recorded values at every communication point.
pub fn simulate(fmu: &Fmu, opts: &SimulationOptions) -> Result<ResultTable, String> {
    let d = fmu.description();
    let start = opts
        .start
        .or(d.default_experiment.start_time)
        .unwrap_or(0.0);
    if !(opts.step > 0.0 && opts.step.is_finite()) {
        return Err(format!("the step size must be positive, got {}", opts.step));
    }
    if opts.stop.is_nan() || opts.stop < start {
        return Err(format!(
            "the stop time {} is before the start time {start}",
            opts.stop
        ));
    }
    let inputs = match &opts.input {
        Some(t) => bind_inputs(fmu, t)?,
        None => Vec::new(),
    };
    let mut recorder = Recorder::new(&recorded_variables(fmu, opts.record.as_deref())?)?;
    let mut table = ResultTable::new(recorder.names.clone(), recorder.kinds.clone());

    let mut inst = fmu
        .instantiate(
            &d.model_name,
            InstanceOptions {
                visible: false,
                logging_on: opts.echo_log,
                echo_log: opts.echo_log,
            },
        )
        .map_err(|e| e.to_string())?;
    inst.setup_experiment(opts.tolerance, start, Some(opts.stop))
        .map_err(|e| e.to_string())?;
    for (name, value) in &opts.set {
        inst.set_text(name, value)
            .map_err(|e| format!("--set {name}={value}: {e}"))?;
    }
    inst.enter_initialization_mode()
        .map_err(|e| e.to_string())?;
    if let Some(t) = &opts.input {
        apply_inputs(&mut inst, t, &inputs, start)?;
    }
    inst.exit_initialization_mode().map_err(|e| e.to_string())?;
    table.push(start, recorder.read(&mut inst)?);

    // Steps of the input file (a repeated time) get a communication point of their own, so that
    // they act at their instant and not at the next grid point.
    let step_instants = opts
        .input
        .as_ref()
        .map(InputTable::step_instants)
        .unwrap_or_default();
    let n = step_count(start, opts.stop, opts.step);
    for k in 0..n {
        let t0 = start + k as f64 * opts.step;
        let t_next = if k + 1 == n {
            opts.stop
        } else {
            start + (k + 1) as f64 * opts.step
        };
        let eps = 1e-12 * t_next.abs().max(1.0);
        let mut t = t0;
        for &ts in step_instants
            .iter()
            .filter(|&&ts| ts > t0 + eps && ts < t_next - eps)
        {
            inst.do_step(t, ts - t, true)
                .map_err(|e| format!("step from t = {t:?}: {e}"))?;
            if let Some(tab) = &opts.input {
                apply_inputs(&mut inst, tab, &inputs, ts)?;
            }
            table.push(ts, recorder.read(&mut inst)?);
            t = ts;
        }
        inst.do_step(t, t_next - t, true)
            .map_err(|e| format!("step from t = {t:?}: {e}"))?;
        // The inputs at t_next (held over the next step) before the row is recorded, so that a
        // row shows the inputs of its own time and the outputs that depend on them.
        if let Some(tab) = &opts.input {
            apply_inputs(&mut inst, tab, &inputs, t_next)?;
        }
        table.push(t_next, recorder.read(&mut inst)?);
    }
    inst.terminate().map_err(|e| e.to_string())?;
    Ok(table)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_count_covers_the_interval() {
        assert_eq!(step_count(0.0, 1.0, 0.1), 10);
        assert_eq!(step_count(0.0, 1.05, 0.1), 11);
        assert_eq!(step_count(0.0, 0.0, 0.1), 0);
        assert_eq!(step_count(0.0, 3.0, 1e-3), 3000);
    }
}

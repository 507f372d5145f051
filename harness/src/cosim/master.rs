//! The co-simulation master: instantiates the FMUs of a system, exchanges values along the
//! connections at every communication point and steps them (Jacobi or Gauss-Seidel), adding
//! communication points at the event instants the FMUs announce.

use super::order::{Link, evaluation_order};
use super::system::{Algorithm, Experiment, Interpolation, SystemFile, split_port, value_text};
use crate::import::{
    BaseType, Causality, Fmu, ImportError, Instance, InstanceOptions, ScalarVariable, VariableType,
};
use crate::input::InputTable;
use crate::results::ResultTable;
use crate::simulate::Recorder;

/// Announced instants closer than this to a communication point coincide with it.
const SAME_INSTANT: f64 = 1e-12;

struct Member {
    name: String,
    fmu: Fmu,
    instance: Instance,
    /// Value references of the Real outputs announcing event instants.
    events: Vec<u32>,
}

struct Connection {
    from: (usize, u32),
    to: (usize, u32),
    base: BaseType,
    label: String,
}

/// Each member's recorder with its `instance.variable` column names.
type Recorders = Vec<(Recorder, Vec<String>)>;

struct CsvInput {
    member: usize,
    value_reference: u32,
    base: BaseType,
    table: InputTable,
    column: usize,
    interpolation: Interpolation,
}

fn err(e: ImportError) -> String {
    e.to_string()
}

/// Finds `instance.variable` among the members.
fn port<'a>(
    members: &'a [Member],
    port: &str,
) -> Result<(usize, usize, &'a ScalarVariable), String> {
    let (inst, var) = split_port(port)?;
    let m = members
        .iter()
        .position(|m| m.name == inst)
        .ok_or_else(|| format!("'{port}': no FMU instance named '{inst}'"))?;
    let d = members[m].fmu.description();
    let index = d
        .index_of(var)
        .ok_or_else(|| format!("'{port}': model {} has no variable '{var}'", d.model_name))?;
    Ok((m, index, &d.variables[index]))
}

/// Whether output `out` of `fmu` depends directly on input `input` (both variable indices). An
/// output without declared dependencies depends on every input, as FMI 2.0 specifies.
fn feeds_through(fmu: &Fmu, out: usize, input: usize) -> bool {
    let d = fmu.description();
    d.outputs
        .iter()
        .find(|u| u.variable == out)
        .is_none_or(|u| {
            u.dependencies
                .as_ref()
                .is_none_or(|deps| deps.contains(&input))
        })
}

/// Runs the system and returns the recorded values at every communication point.
pub fn cosimulate(system: &SystemFile) -> Result<ResultTable, String> {
    let start = check_experiment(system)?;
    let members = instantiate(system)?;
    let mut driven = Vec::new();
    let (connections, order) = connect(system, &members, &mut driven)?;
    let inputs = csv_inputs(system, &members, &mut driven)?;
    let (recorders, table) = recorders(system, &members)?;
    let mut run = Run {
        input_instants: input_instants(&inputs),
        members,
        connections,
        order,
        inputs,
        recorders,
        table,
    };
    run.initialize(system, start)?;
    run.step_to_stop(&system.experiment, start)?;
    for m in run.members.iter_mut() {
        m.instance.terminate().map_err(err)?;
    }
    Ok(run.table)
}

/// Checks the experiment and the FMU list; returns the start time.
fn check_experiment(system: &SystemFile) -> Result<f64, String> {
    let e = &system.experiment;
    let start = e.start.unwrap_or(0.0);
    if !(e.step > 0.0 && e.step.is_finite()) {
        return Err(format!("experiment.step must be positive, got {}", e.step));
    }
    if e.stop.is_nan() || e.stop < start {
        return Err(format!(
            "experiment.stop {} is before start {start}",
            e.stop
        ));
    }
    if system.fmus.is_empty() {
        return Err("the system has no [[fmu]]".into());
    }
    Ok(start)
}

/// Opens and instantiates every FMU of the system, with its event outputs looked up.
fn instantiate(system: &SystemFile) -> Result<Vec<Member>, String> {
    let mut members: Vec<Member> = Vec::new();
    for spec in &system.fmus {
        if spec.name.is_empty() || spec.name.contains('.') {
            return Err(format!(
                "FMU instance name '{}' must be non-empty without '.'",
                spec.name
            ));
        }
        if members.iter().any(|m| m.name == spec.name) {
            return Err(format!("FMU instance name '{}' is used twice", spec.name));
        }
        let path = system.resolve(&spec.path);
        let fmu = Fmu::open(&path).map_err(err)?;
        let mut events = Vec::new();
        for ev in &spec.events {
            let v = fmu
                .description()
                .variable(ev)
                .ok_or_else(|| format!("{}: event output '{ev}' is not a variable", spec.name))?;
            if v.causality != Causality::Output || v.ty != VariableType::Real {
                return Err(format!(
                    "{}: event output '{ev}' must be a Real output",
                    spec.name
                ));
            }
            events.push(v.value_reference);
        }
        let instance = fmu
            .instantiate(&spec.name, InstanceOptions::default())
            .map_err(err)?;
        members.push(Member {
            name: spec.name.clone(),
            fmu,
            instance,
            events,
        });
    }
    Ok(members)
}

/// Checks the connections (output to input, same numeric base type, each input driven once,
/// adding the driven inputs to `driven`) and returns them with their evaluation order.
fn connect(
    system: &SystemFile,
    members: &[Member],
    driven: &mut Vec<(usize, usize)>,
) -> Result<(Vec<Connection>, Vec<usize>), String> {
    let mut connections = Vec::new();
    let mut links = Vec::new();
    for c in &system.connections {
        let (fm, fi, fv) = port(members, &c.from)?;
        let (tm, ti, tv) = port(members, &c.to)?;
        if fv.causality != Causality::Output {
            return Err(format!(
                "connection {} -> {}: '{}' is not an output",
                c.from, c.to, c.from
            ));
        }
        if tv.causality != Causality::Input {
            return Err(format!(
                "connection {} -> {}: '{}' is not an input",
                c.from, c.to, c.to
            ));
        }
        if fv.ty.base() != tv.ty.base() || fv.ty.base() == BaseType::String {
            return Err(format!(
                "connection {} -> {}: {} cannot drive {} (numeric base types must match)",
                c.from, c.to, fv.ty, tv.ty
            ));
        }
        if driven.contains(&(tm, ti)) {
            return Err(format!("input '{}' is driven twice", c.to));
        }
        driven.push((tm, ti));
        connections.push(Connection {
            from: (fm, fv.value_reference),
            to: (tm, tv.value_reference),
            base: fv.ty.base(),
            label: format!("{} -> {}", c.from, c.to),
        });
        links.push(Link {
            from: (fm, fi),
            to: (tm, ti),
        });
    }
    let order = evaluation_order(&links, |m, out, input| feeds_through(&members[m].fmu, out, input))
        .map_err(|cycle| {
            let names: Vec<&str> = cycle.iter().map(|&i| connections[i].label.as_str()).collect();
            format!(
                "algebraic loop: the outputs of these connections depend directly on each other's inputs: {}",
                names.join(", ")
            )
        })?;
    Ok((connections, order))
}

/// Reads the `[[input]]` CSV files of numeric inputs not already in `driven` (adding them).
fn csv_inputs(
    system: &SystemFile,
    members: &[Member],
    driven: &mut Vec<(usize, usize)>,
) -> Result<Vec<CsvInput>, String> {
    let mut csv_inputs = Vec::new();
    for i in &system.inputs {
        let (m, index, v) = port(members, &i.to)?;
        if v.causality != Causality::Input || v.ty == VariableType::String {
            return Err(format!("[[input]] to = '{}' is not a numeric input", i.to));
        }
        if driven.contains(&(m, index)) {
            return Err(format!(
                "input '{}' is both connected and fed from a CSV file",
                i.to
            ));
        }
        driven.push((m, index));
        let table = InputTable::read(&system.resolve(&i.csv))?;
        let col_name = i.column.clone().unwrap_or_else(|| v.name.clone());
        let column = table.column(&col_name).ok_or_else(|| {
            format!(
                "{}: no column '{col_name}' for input '{}'",
                i.csv.display(),
                i.to
            )
        })?;
        csv_inputs.push(CsvInput {
            member: m,
            value_reference: v.value_reference,
            base: v.ty.base(),
            table,
            column,
            interpolation: i.interpolation,
        });
    }
    Ok(csv_inputs)
}

/// Instants where a CSV input steps (or, held, changes), sorted: each gets a communication
/// point.
fn input_instants(inputs: &[CsvInput]) -> Vec<f64> {
    let mut input_instants: Vec<f64> = inputs
        .iter()
        .flat_map(|i| {
            if i.interpolation == Interpolation::Linear && i.base == BaseType::Real {
                i.table.step_instants()
            } else {
                i.table.row_instants()
            }
        })
        .collect();
    input_instants.sort_by(f64::total_cmp);
    input_instants
}

/// One recorder per member (the system's `record` list, else every non-String output) and the
/// empty result table with their `instance.variable` columns.
fn recorders(system: &SystemFile, members: &[Member]) -> Result<(Recorders, ResultTable), String> {
    let mut recorders: Recorders = Vec::new();
    let mut names = Vec::new();
    let mut kinds = Vec::new();
    for (mi, m) in members.iter().enumerate() {
        let d = m.fmu.description();
        let vars: Vec<&ScalarVariable> = match &system.record {
            None => d
                .output_variables()
                .filter(|v| v.ty != VariableType::String)
                .collect(),
            Some(list) => {
                let mut vars = Vec::new();
                for p in list {
                    let (pm, _, v) = port(members, p)?;
                    if pm == mi {
                        vars.push(v);
                    }
                }
                vars
            }
        };
        let rec = Recorder::new(&vars)?;
        let labels: Vec<String> = rec
            .names
            .iter()
            .map(|n| format!("{}.{n}", m.name))
            .collect();
        names.extend(labels.iter().cloned());
        kinds.extend(rec.kinds.iter().copied());
        recorders.push((rec, labels));
    }
    Ok((recorders, ResultTable::new(names, kinds)))
}

/// The checked system, its instances and what is recorded so far.
struct Run {
    members: Vec<Member>,
    connections: Vec<Connection>,
    /// Connection indices in evaluation order.
    order: Vec<usize>,
    inputs: Vec<CsvInput>,
    input_instants: Vec<f64>,
    recorders: Recorders,
    table: ResultTable,
}

impl Run {
    /// Sets up the experiment and parameters, initializes with the inputs and connections
    /// exchanged, and records the first row at `start`.
    fn initialize(&mut self, system: &SystemFile, start: f64) -> Result<(), String> {
        let e = &system.experiment;
        for (spec, m) in system.fmus.iter().zip(self.members.iter_mut()) {
            m.instance
                .setup_experiment(e.tolerance, start, Some(e.stop))
                .map_err(err)?;
            for (name, value) in &spec.parameters {
                let text = value_text(name, value)?;
                m.instance
                    .set_text(name, &text)
                    .map_err(|x| format!("{}.{name} = {text}: {x}", m.name))?;
            }
            m.instance.enter_initialization_mode().map_err(err)?;
        }
        set_csv_inputs(&mut self.members, &self.inputs, start)?;
        propagate(&mut self.members, &self.connections, &self.order)?;
        for m in self.members.iter_mut() {
            m.instance.exit_initialization_mode().map_err(err)?;
        }
        self.exchange_and_record(start)
    }

    /// Steps from `start` to the experiment's stop on the step grid, with extra communication
    /// points at input steps and announced events.
    fn step_to_stop(&mut self, e: &Experiment, start: f64) -> Result<(), String> {
        let h = e.step;
        let mut t = start;
        let mut grid = 0u64;
        let end = e.stop - SAME_INSTANT * e.stop.abs().max(1.0);
        while t < end {
            let next_grid = (start + (grid + 1) as f64 * h).min(e.stop);
            let t_next = self.next_point(t, next_grid)?;
            self.step(e.algorithm, t, t_next - t)?;
            if t_next == next_grid {
                grid += 1;
            }
            t = t_next;
            set_csv_inputs(&mut self.members, &self.inputs, t)?;
            self.exchange_and_record(t)?;
        }
        Ok(())
    }

    /// The next communication point after `t`: the grid point `next_grid`, or an earlier CSV
    /// input step or event instant announced by a member.
    fn next_point(&mut self, t: f64, next_grid: f64) -> Result<f64, String> {
        let mut t_next = next_grid;
        let eps = SAME_INSTANT * t.abs().max(1.0);
        let first = self.input_instants.partition_point(|&ti| ti <= t + eps);
        if let Some(&ti) = self.input_instants.get(first) {
            if ti < t_next - SAME_INSTANT * ti.abs().max(1.0) {
                t_next = ti;
            }
        }
        for m in self.members.iter_mut() {
            if m.events.is_empty() {
                continue;
            }
            let announced = m.instance.get_real(&m.events.clone()).map_err(err)?;
            for te in announced {
                let eps = SAME_INSTANT * te.abs().max(1.0);
                if te > t + eps && te < t_next - eps {
                    t_next = te;
                }
            }
        }
        Ok(t_next)
    }

    /// One communication step of every member: all on the same inputs (Jacobi), or one after
    /// the other, each passing its outputs on before the next steps (Gauss-Seidel).
    fn step(&mut self, algorithm: Algorithm, t: f64, dt: f64) -> Result<(), String> {
        match algorithm {
            Algorithm::Jacobi => {
                for m in self.members.iter_mut() {
                    m.instance
                        .do_step(t, dt, true)
                        .map_err(|x| format!("step from t = {t:?}: {x}"))?;
                }
            }
            Algorithm::GaussSeidel => {
                for i in 0..self.members.len() {
                    self.members[i]
                        .instance
                        .do_step(t, dt, true)
                        .map_err(|x| format!("step from t = {t:?}: {x}"))?;
                    let from_i: Vec<usize> = self
                        .order
                        .iter()
                        .copied()
                        .filter(|&c| self.connections[c].from.0 == i)
                        .collect();
                    propagate(&mut self.members, &self.connections, &from_i)?;
                }
            }
        }
        Ok(())
    }

    /// Passes every connection's value on and records a row at `t`.
    fn exchange_and_record(&mut self, t: f64) -> Result<(), String> {
        propagate(&mut self.members, &self.connections, &self.order)?;
        record(&mut self.members, &mut self.recorders, &mut self.table, t)
    }
}

/// Copies each connection's output to its input, in `order`.
fn propagate(
    members: &mut [Member],
    connections: &[Connection],
    order: &[usize],
) -> Result<(), String> {
    for &ci in order {
        let c = &connections[ci];
        let (fm, fvr) = c.from;
        let (tm, tvr) = c.to;
        let wrap = |x: ImportError| format!("connection {}: {x}", c.label);
        match c.base {
            BaseType::Real => {
                let v = members[fm].instance.get_real(&[fvr]).map_err(wrap)?;
                members[tm].instance.set_real(&[tvr], &v).map_err(wrap)?;
            }
            BaseType::Integer => {
                let v = members[fm].instance.get_integer(&[fvr]).map_err(wrap)?;
                members[tm].instance.set_integer(&[tvr], &v).map_err(wrap)?;
            }
            BaseType::Boolean => {
                let v = members[fm].instance.get_boolean(&[fvr]).map_err(wrap)?;
                members[tm].instance.set_boolean(&[tvr], &v).map_err(wrap)?;
            }
            BaseType::String => {}
        }
    }
    Ok(())
}

fn set_csv_inputs(members: &mut [Member], inputs: &[CsvInput], t: f64) -> Result<(), String> {
    for i in inputs {
        let value = match (i.interpolation, i.base) {
            (Interpolation::Linear, BaseType::Real) => i.table.interpolate(i.column, t),
            _ => i.table.hold(i.column, t),
        };
        let inst = &mut members[i.member].instance;
        let vr = [i.value_reference];
        match i.base {
            BaseType::Real => inst.set_real(&vr, &[value]),
            BaseType::Integer => inst.set_integer(&vr, &[value.round() as i32]),
            BaseType::Boolean => inst.set_boolean(&vr, &[value != 0.0]),
            BaseType::String => Ok(()),
        }
        .map_err(|x| format!("CSV input at t = {t:?}: {x}"))?;
    }
    Ok(())
}

fn record(
    members: &mut [Member],
    recorders: &mut [(Recorder, Vec<String>)],
    table: &mut ResultTable,
    t: f64,
) -> Result<(), String> {
    let mut row = Vec::with_capacity(table.names.len());
    for (m, (rec, _)) in members.iter_mut().zip(recorders.iter_mut()) {
        row.extend(rec.read(&mut m.instance)?);
    }
    table.push(t, row);
    Ok(())
}

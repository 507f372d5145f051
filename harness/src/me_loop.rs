//! A fixed-step Model Exchange host: classic Runge-Kutta (RK4) on the FMU's derivatives, with
//! the event iteration after initialization, at time events and after any step in which an
//! event indicator changed sign.
//!
//! It is deliberately simple and deterministic (no step-size control, no tolerances), so that
//! running one FMU's binaries for different platforms through it must give the same numbers up
//! to the platforms' floating-point differences: that is what it is for. An event is handled at
//! the end of the step in which its indicator changed sign, unless
//! [`MeOptions::locate_events`] asks to bisect the step down to the crossing.

use crate::import::model_exchange::MeInstance;
use crate::import::{
    BaseType, Fmi3Type, Fmu, ImportError, InstanceOptions, ScalarVariable, VariableType,
};
use crate::results::{ColumnKind, ResultTable};
use crate::simulate::step_count;

/// Upper bound on the number of steps (fixed steps plus those ended early at events), so that a
/// mistyped step size fails at once instead of running for hours.
pub const MAX_STEPS: usize = 10_000_000;
/// Bound on fmi2NewDiscreteStates / fmi3UpdateDiscreteStates calls in one event iteration.
const MAX_EVENT_ITERATIONS: usize = 1000;
/// Bisection steps when locating an event: halves a step of 1 down to about 1e-18.
const MAX_BISECTIONS: usize = 60;

#[derive(Debug, Clone, Default)]
pub struct MeOptions {
    /// Start time (default 0).
    pub start: f64,
    pub stop: f64,
    /// Fixed integration step; every step is also a row of the result.
    pub step: f64,
    /// `(name, value)` texts set before initialization, parsed by the variable's type.
    pub set: Vec<(String, String)>,
    /// Variables to record; default: every output and every continuous state.
    pub record: Option<Vec<String>>,
    /// Bisect a step in which an indicator changed sign down to the crossing (default: handle
    /// the event at the end of that step).
    pub locate_events: bool,
    /// Print the FMU's log messages as they arrive (and instantiate with `loggingOn`).
    pub echo_log: bool,
}

/// Number of steps of `options`, or why they cannot be run.
fn check_options(o: &MeOptions) -> Result<usize, String> {
    if !(o.step > 0.0 && o.step.is_finite()) {
        return Err(format!(
            "the step size must be positive and finite, got {}",
            o.step
        ));
    }
    if !o.start.is_finite() || !o.stop.is_finite() {
        return Err(format!(
            "start ({}) and stop ({}) must be finite",
            o.start, o.stop
        ));
    }
    if o.stop < o.start {
        return Err(format!(
            "the stop time {} is before the start time {}",
            o.stop, o.start
        ));
    }
    let steps = (o.stop - o.start) / o.step;
    if steps > MAX_STEPS as f64 {
        return Err(format!(
            "{steps:.3e} steps of {} from {} to {} are more than the {MAX_STEPS} allowed",
            o.step, o.start, o.stop
        ));
    }
    Ok(step_count(o.start, o.stop, o.step))
}

/// Grid point `k` of `n`: `start + k h`, the last one exactly `stop`.
fn grid_time(o: &MeOptions, k: usize, n: usize) -> f64 {
    if k >= n {
        o.stop
    } else {
        o.start + k as f64 * o.step
    }
}

/// Tolerance within which two times are the same instant.
fn time_eps(t: f64) -> f64 {
    1e-12 * t.abs().max(1.0)
}

/// One classic Runge-Kutta step of size `h` from `(t, x)` into `out`; `f(t, x, dx)` writes the
/// derivatives. `k` is scratch space of four vectors of `x.len()`.
fn rk4_step<E>(
    t: f64,
    x: &[f64],
    h: f64,
    k: &mut [Vec<f64>; 4],
    stage: &mut Vec<f64>,
    out: &mut [f64],
    mut f: impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
) -> Result<(), E> {
    let n = x.len();
    stage.clear();
    stage.extend_from_slice(x);
    let [k1, k2, k3, k4] = k;
    f(t, x, k1)?;
    for i in 0..n {
        stage[i] = x[i] + 0.5 * h * k1[i];
    }
    f(t + 0.5 * h, stage, k2)?;
    for i in 0..n {
        stage[i] = x[i] + 0.5 * h * k2[i];
    }
    f(t + 0.5 * h, stage, k3)?;
    for i in 0..n {
        stage[i] = x[i] + h * k3[i];
    }
    f(t + h, stage, k4)?;
    for i in 0..n {
        out[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    Ok(())
}

/// Scratch space of the RK4 steps.
struct Work {
    k: [Vec<f64>; 4],
    stage: Vec<f64>,
}

impl Work {
    fn new(n: usize) -> Work {
        Work {
            k: std::array::from_fn(|_| vec![0.0; n]),
            stage: Vec::with_capacity(n),
        }
    }
}

/// One RK4 step of the FMU from `(t, x)` over `h`; leaves the FMU at `t_end` (`t + h`, or the
/// grid point it rounds to) with the new states `x_out`, and its event indicators in `z_out`.
fn fmu_step(
    inst: &mut MeInstance,
    (t, x): (f64, &[f64]),
    h: f64,
    t_end: f64,
    work: &mut Work,
    x_out: &mut [f64],
    z_out: &mut [f64],
) -> Result<(), ImportError> {
    rk4_step(
        t,
        x,
        h,
        &mut work.k,
        &mut work.stage,
        x_out,
        |ts, xs, dx| {
            inst.set_time(ts)?;
            inst.set_continuous_states(xs)?;
            inst.get_derivatives(dx)
        },
    )?;
    inst.set_time(t_end)?;
    inst.set_continuous_states(x_out)?;
    inst.get_event_indicators(z_out)
}

/// Whether an indicator went from `before` to `after` across zero. Leaving zero is not a
/// crossing (the FMU keeps the side an indicator handled at zero was moving to); reaching it is.
fn crossed(before: &[f64], after: &[f64]) -> bool {
    before.iter().zip(after).any(|(&a, &b)| {
        (a > 0.0 && b <= 0.0) || (a < 0.0 && b >= 0.0) || (a.is_nan() != b.is_nan())
    })
}

/// The shortest step in `(0, full]` after which `crossing(step)` holds, to within
/// `resolution`, knowing it holds at `full`: bisection, so at most [`MAX_BISECTIONS`] tries.
fn locate<E>(
    full: f64,
    resolution: f64,
    mut crossing: impl FnMut(f64) -> Result<bool, E>,
) -> Result<f64, E> {
    let (mut lo, mut hi) = (0.0, full);
    for _ in 0..MAX_BISECTIONS {
        if hi - lo <= resolution {
            break;
        }
        let mid = 0.5 * (lo + hi);
        if crossing(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(hi)
}

/// The recorded variables read with one call: one base type and (FMI 3.0) one exact type.
struct Group {
    base: BaseType,
    fmi3_type: Option<Fmi3Type>,
    vrs: Vec<u32>,
    /// Column of each value reference.
    columns: Vec<usize>,
}

/// Reads the recorded variables with one call per type.
struct Recorder {
    names: Vec<String>,
    kinds: Vec<ColumnKind>,
    groups: Vec<Group>,
    buffer: Vec<f64>,
}

impl Recorder {
    fn new(variables: &[&ScalarVariable]) -> Result<Recorder, String> {
        let mut groups: Vec<Group> = Vec::new();
        let mut names = Vec::new();
        let mut kinds = Vec::new();
        for (j, v) in variables.iter().enumerate() {
            let base = v.ty.base();
            let kind = match base {
                BaseType::Real => ColumnKind::Real,
                BaseType::Integer => ColumnKind::Integer,
                BaseType::Boolean => ColumnKind::Boolean,
                BaseType::String => {
                    return Err(format!(
                        "variable '{}' is a String and cannot be recorded",
                        v.name
                    ));
                }
            };
            match groups
                .iter_mut()
                .find(|g| g.base == base && g.fmi3_type == v.fmi3_type)
            {
                Some(g) => {
                    g.vrs.push(v.value_reference);
                    g.columns.push(j);
                }
                None => groups.push(Group {
                    base,
                    fmi3_type: v.fmi3_type,
                    vrs: vec![v.value_reference],
                    columns: vec![j],
                }),
            }
            names.push(v.name.clone());
            kinds.push(kind);
        }
        Ok(Recorder {
            names,
            kinds,
            groups,
            buffer: Vec::new(),
        })
    }

    fn read(&mut self, inst: &mut MeInstance) -> Result<Vec<f64>, String> {
        let mut row = vec![0.0; self.names.len()];
        for Group {
            base,
            vrs,
            columns: cols,
            ..
        } in &self.groups
        {
            match base {
                BaseType::Real => {
                    self.buffer.resize(vrs.len(), 0.0);
                    inst.get_real_into(vrs, &mut self.buffer)
                        .map_err(|e| e.to_string())?;
                    for (&j, &v) in cols.iter().zip(&self.buffer) {
                        row[j] = v;
                    }
                }
                BaseType::Integer => {
                    let values = inst.get_integer(vrs).map_err(|e| e.to_string())?;
                    for (&j, v) in cols.iter().zip(values) {
                        row[j] = f64::from(v);
                    }
                }
                BaseType::Boolean => {
                    let values = inst.get_boolean(vrs).map_err(|e| e.to_string())?;
                    for (&j, v) in cols.iter().zip(values) {
                        row[j] = if v { 1.0 } else { 0.0 };
                    }
                }
                BaseType::String => {}
            }
        }
        Ok(row)
    }
}

/// The named variables, or every non-String output followed by the states that are not outputs.
fn recorded<'a>(
    fmu: &'a Fmu,
    states: &[usize],
    record: Option<&[String]>,
) -> Result<Vec<&'a ScalarVariable>, String> {
    let d = fmu.description();
    if let Some(names) = record {
        return names
            .iter()
            .map(|n| {
                d.variable(n).ok_or_else(|| {
                    format!("cannot record '{n}': {} has no such variable", d.model_name)
                })
            })
            .collect();
    }
    let mut out: Vec<&ScalarVariable> = d
        .output_variables()
        .filter(|v| v.ty != VariableType::String)
        .collect();
    for &i in states {
        let v = d
            .variables
            .get(i)
            .ok_or_else(|| format!("state {i} is not a variable of {}", d.model_name))?;
        if !out.iter().any(|o| o.name == v.name) {
            out.push(v);
        }
    }
    Ok(out)
}

/// What an event iteration left the host to do.
struct AfterEvent {
    terminate: bool,
    next_event_time: Option<f64>,
}

/// fmi2NewDiscreteStates / fmi3UpdateDiscreteStates until no update is needed (or the FMU asks
/// to terminate); re-reads the states when they changed.
fn event_iteration(inst: &mut MeInstance, x: &mut [f64], t: f64) -> Result<AfterEvent, String> {
    let mut values_changed = false;
    for _ in 0..MAX_EVENT_ITERATIONS {
        let s = inst
            .update_discrete_states()
            .map_err(|e| format!("event iteration at t = {t:?}: {e}"))?;
        values_changed |= s.values_of_continuous_states_changed;
        if s.terminate_simulation || !s.discrete_states_need_update {
            if values_changed {
                inst.get_continuous_states(x).map_err(|e| e.to_string())?;
            }
            return Ok(AfterEvent {
                terminate: s.terminate_simulation,
                next_event_time: s.next_event_time,
            });
        }
    }
    Err(format!(
        "the event iteration at t = {t:?} still needs updates after {MAX_EVENT_ITERATIONS} calls"
    ))
}

/// Sets start values, initializes, then integrates from `options.start` to `options.stop` with
/// fixed RK4 steps, handling events; returns the recorded variables after initialization and at
/// the end of every step (steps ended early at a time event or a located state event included).
pub fn run_model_exchange(fmu: &Fmu, options: &MeOptions) -> Result<ResultTable, String> {
    let n = check_options(options)?;
    let d = fmu.description();
    let mut inst = MeInstance::with_options(
        fmu,
        &d.model_name,
        InstanceOptions {
            visible: false,
            logging_on: options.echo_log,
            echo_log: options.echo_log,
        },
    )
    .map_err(|e| e.to_string())?;
    let mut recorder = Recorder::new(&recorded(
        fmu,
        inst.state_variables(),
        options.record.as_deref(),
    )?)?;
    let mut table = ResultTable::new(recorder.names.clone(), recorder.kinds.clone());

    for (name, text) in &options.set {
        let var = d
            .variable(name)
            .ok_or_else(|| format!("--set {name}={text}: {} has no such variable", d.model_name))?;
        let value = d
            .parse_value(var, text)
            .map_err(|m| format!("--set {name}={text}: {m}"))?;
        inst.set_value(var, &value)
            .map_err(|e| format!("--set {name}={text}: {e}"))?;
    }
    let start = options.start;
    inst.enter_initialization_mode(None, start, Some(options.stop))
        .map_err(|e| e.to_string())?;
    inst.exit_initialization_mode().map_err(|e| e.to_string())?;

    let nx = inst.number_of_states();
    let nz = inst.number_of_event_indicators();
    let mut x = vec![0.0; nx];
    inst.get_continuous_states(&mut x)
        .map_err(|e| e.to_string())?;
    let after = event_iteration(&mut inst, &mut x, start)?;
    let mut next_event = after.next_event_time;
    if after.terminate {
        table.push(start, recorder.read(&mut inst)?);
        inst.terminate().map_err(|e| e.to_string())?;
        return Ok(table);
    }
    inst.enter_continuous_time_mode()
        .map_err(|e| e.to_string())?;
    let mut z = vec![0.0; nz];
    inst.get_event_indicators(&mut z)
        .map_err(|e| e.to_string())?;
    table.push(start, recorder.read(&mut inst)?);

    let mut work = Work::new(nx);
    let mut x_new = vec![0.0; nx];
    let mut z_new = vec![0.0; nz];
    let mut t = start;
    // Index of the next grid point to reach.
    let mut grid = 1;
    let mut steps = 0usize;
    while grid <= n {
        steps += 1;
        if steps > MAX_STEPS {
            return Err(format!(
                "more than {MAX_STEPS} steps (events at t = {t:?} keep shortening them)"
            ));
        }
        let t_grid = grid_time(options, grid, n);
        // A time event before the grid point ends the step there; one within rounding of it
        // is taken as at it.
        let time_event_due = next_event.filter(|&te| te > t + time_eps(t));
        let (mut t_end, mut at_time_event) = match time_event_due {
            Some(te) if te < t_grid - time_eps(t_grid) => (te, true),
            Some(te) if te <= t_grid + time_eps(t_grid) => (t_grid, true),
            _ => (t_grid, false),
        };
        let full = t_end - t;
        if full <= 0.0 {
            return Err(format!("no progress at t = {t:?} (step to {t_end:?})"));
        }
        fmu_step(
            &mut inst,
            (t, &x),
            full,
            t_end,
            &mut work,
            &mut x_new,
            &mut z_new,
        )
        .map_err(|e| format!("step from t = {t:?}: {e}"))?;
        let mut state_event = crossed(&z, &z_new);

        if state_event && options.locate_events {
            let located = locate(full, time_eps(t_end), |s| {
                fmu_step(
                    &mut inst,
                    (t, &x),
                    s,
                    t + s,
                    &mut work,
                    &mut x_new,
                    &mut z_new,
                )?;
                Ok::<bool, ImportError>(crossed(&z, &z_new))
            })
            .map_err(|e| format!("locating the event after t = {t:?}: {e}"))?;
            if located < full {
                // The step ends at the crossing; a time event at its old end is still ahead.
                t_end = t + located;
                at_time_event = false;
            }
            // The search left the FMU at its last trial: redo the step that is taken.
            fmu_step(
                &mut inst,
                (t, &x),
                t_end - t,
                t_end,
                &mut work,
                &mut x_new,
                &mut z_new,
            )
            .map_err(|e| format!("step from t = {t:?}: {e}"))?;
            state_event = crossed(&z, &z_new);
        }

        let step = inst
            .completed_integrator_step(true)
            .map_err(|e| format!("at t = {t_end:?}: {e}"))?;
        t = t_end;
        x.copy_from_slice(&x_new);
        if t_end == t_grid {
            grid += 1;
        }
        if step.terminate_simulation {
            table.push(t, recorder.read(&mut inst)?);
            break;
        }
        if state_event || at_time_event || step.enter_event_mode {
            inst.enter_event_mode().map_err(|e| e.to_string())?;
            let after = event_iteration(&mut inst, &mut x, t)?;
            next_event = after.next_event_time;
            if after.terminate {
                table.push(t, recorder.read(&mut inst)?);
                break;
            }
            inst.enter_continuous_time_mode()
                .map_err(|e| e.to_string())?;
            inst.get_event_indicators(&mut z)
                .map_err(|e| e.to_string())?;
        } else {
            z.copy_from_slice(&z_new);
        }
        table.push(t, recorder.read(&mut inst)?);
    }
    inst.terminate().map_err(|e| e.to_string())?;
    Ok(table)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(start: f64, stop: f64, step: f64) -> MeOptions {
        MeOptions {
            start,
            stop,
            step,
            ..MeOptions::default()
        }
    }

    #[test]
    fn bad_steps_and_intervals_are_refused() {
        assert!(check_options(&opts(0.0, 1.0, 0.0)).is_err());
        assert!(check_options(&opts(0.0, 1.0, -1e-3)).is_err());
        assert!(check_options(&opts(0.0, 1.0, f64::NAN)).is_err());
        assert!(check_options(&opts(0.0, 1.0, f64::INFINITY)).is_err());
        assert!(check_options(&opts(0.0, f64::INFINITY, 1e-3)).is_err());
        assert!(check_options(&opts(1.0, 0.0, 1e-3)).is_err());
        let e = check_options(&opts(0.0, 100.0, 1e-6)).unwrap_err();
        assert!(e.contains("more than"), "{e}");
        assert_eq!(check_options(&opts(0.0, 0.5, 1e-4)).unwrap(), 5000);
        assert_eq!(check_options(&opts(0.0, 0.0, 1e-4)).unwrap(), 0);
    }

    #[test]
    fn the_grid_ends_exactly_at_stop() {
        let o = opts(0.0, 1.05, 0.1);
        let n = check_options(&o).unwrap();
        assert_eq!(n, 11);
        assert_eq!(grid_time(&o, 0, n), 0.0);
        assert_eq!(grid_time(&o, 10, n), 1.0);
        assert_eq!(grid_time(&o, 11, n), 1.05);
    }

    #[test]
    fn rk4_is_fourth_order_on_an_oscillator() {
        // x'' = -x from (1, 0): after 2 pi the exact solution is back at (1, 0).
        let f = |_t: f64, x: &[f64], dx: &mut [f64]| {
            dx[0] = x[1];
            dx[1] = -x[0];
            Ok::<(), ()>(())
        };
        let error = |steps: usize| {
            let h = 2.0 * std::f64::consts::PI / steps as f64;
            let mut x = vec![1.0, 0.0];
            let mut out = vec![0.0; 2];
            let mut k: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; 2]);
            let mut stage = Vec::new();
            for i in 0..steps {
                rk4_step(i as f64 * h, &x, h, &mut k, &mut stage, &mut out, f).unwrap();
                x.copy_from_slice(&out);
            }
            ((x[0] - 1.0).powi(2) + x[1].powi(2)).sqrt()
        };
        let (e1, e2) = (error(100), error(200));
        assert!(e1 < 1e-6, "{e1}");
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.1, "order {order}");
    }

    #[test]
    fn rk4_integrates_time_dependent_derivatives() {
        // x' = 3 t^2: RK4 (Simpson's rule) is exact for a quadratic integrand.
        let f = |t: f64, _x: &[f64], dx: &mut [f64]| {
            dx[0] = 3.0 * t * t;
            Ok::<(), ()>(())
        };
        let mut k: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; 1]);
        let mut out = vec![0.0];
        rk4_step(1.0, &[1.0], 1.0, &mut k, &mut Vec::new(), &mut out, f).unwrap();
        assert!((out[0] - 8.0).abs() < 1e-14);
    }

    #[test]
    fn crossings_are_sign_changes_into_or_through_zero() {
        assert!(crossed(&[1.0], &[-1.0]));
        assert!(crossed(&[-1.0], &[1.0]));
        assert!(crossed(&[1.0], &[0.0]));
        assert!(!crossed(&[0.0], &[1.0]));
        assert!(!crossed(&[0.0], &[-1.0]));
        assert!(!crossed(&[1.0, -2.0], &[0.5, -1.0]));
        assert!(crossed(&[1.0, -2.0], &[0.5, 1.0]));
        assert!(!crossed(&[], &[]));
    }

    #[test]
    fn bisection_finds_the_crossing_from_the_far_side() {
        let root = 0.3;
        let mut calls = 0;
        let s = locate(1.0, 1e-12, |s| {
            calls += 1;
            Ok::<bool, ()>(s >= root)
        })
        .unwrap();
        assert!(s >= root && s - root <= 1e-12, "{s}");
        assert!(calls <= MAX_BISECTIONS);
        // An error of the model ends the search.
        assert_eq!(locate(1.0, 1e-12, |_| Err::<bool, _>("boom")), Err("boom"));
    }

    /// Runs the built FMUs (`harness package`) through this host and compares with the exact
    /// Co-Simulation result. Skips when they are not built.
    #[test]
    #[ignore = "needs target/fmus from `harness package`"]
    fn model_exchange_agrees_with_co_simulation() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmus");
        // The joint starts deflected and is driven, so that every state moves.
        let joint = &[("q0", "0.1"), ("D_J", "2"), ("u", "1")][..];
        for (rel, set) in [
            ("Thrower.fmu", &[][..]),
            ("fmi3/Thrower.fmu", &[]),
            ("ViscoElasticJoint.fmu", joint),
            ("fmi3/ViscoElasticJoint.fmu", joint),
            ("OptimalExcitation.fmu", &[]),
            ("fmi3/OptimalExcitation.fmu", &[]),
        ] {
            let path = root.join(rel);
            if !path.is_file() {
                eprintln!("skipping {}: not built", path.display());
                continue;
            }
            let set: Vec<(String, String)> = set
                .iter()
                .map(|(n, v)| (n.to_string(), v.to_string()))
                .collect();
            let fmu = Fmu::open(&path).unwrap();
            let me = run_model_exchange(
                &fmu,
                &MeOptions {
                    stop: 0.5,
                    step: 1e-4,
                    set: set.clone(),
                    locate_events: true,
                    ..MeOptions::default()
                },
            )
            .unwrap();
            let cs = crate::simulate::simulate(
                &fmu,
                &crate::simulate::SimulationOptions {
                    start: Some(0.0),
                    stop: 0.5,
                    step: 1e-4,
                    record: Some(me.names.clone()),
                    set,
                    ..Default::default()
                },
            )
            .unwrap();
            let mut worst = (0.0f64, String::new(), 0.0);
            for (i, &t) in me.time.iter().enumerate() {
                // Rows at located events are off the grid.
                let Some(j) = cs.time.iter().position(|&c| (c - t).abs() < 1e-12) else {
                    continue;
                };
                for (c, name) in me.names.iter().enumerate() {
                    let (a, b) = (me.rows[i][c], cs.rows[j][c]);
                    let diff = (a - b).abs() / b.abs().max(1.0);
                    if diff > worst.0 {
                        worst = (diff, name.clone(), t);
                    }
                }
            }
            eprintln!(
                "{rel}: {} rows, largest relative difference to CS {:.3e} ({} at t = {})",
                me.time.len(),
                worst.0,
                worst.1,
                worst.2
            );
            assert!(worst.0 < 1e-5, "{rel}: {worst:?}");
        }
    }
}

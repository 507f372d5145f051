//! The runs of the visco-elastic joint's FMUs that verification and reproduction share: Table
//! V's setting, the example system configured and co-simulated, LP profiles replayed through
//! the joint FMU, and the printed references.

use std::path::{Path, PathBuf};

use crate::cosim::{SystemFile, cosimulate};
use crate::import::Fmu;
use crate::input::InputTable;
use crate::results::ResultTable;
use crate::simulate::{SimulationOptions, simulate};
use viscoelastic::Physical;
use viscoelastic::Source;
use viscoelastic::lp::{Problem, Solution, solve};
use viscoelastic::speed_gain::{Switches, table4};

/// The damping ratios of Table V.
pub const DAMPINGS: [f64; 4] = [0.0, 0.4, 1.0, 2.0];

/// Table V as printed: velocity, acceleration and torque source, D = 0, 0.4, 1, 2.
pub const PRINTED: [[f64; 4]; 3] = [
    [6.16, 1.94, 1.27, 1.10],
    [5.85, 1.90, 1.26, 1.09],
    [1.68, 1.31, 1.16, 1.06],
];

/// Table V's setting: omega = 10 rad/s, t_f = 1 s.
pub const OMEGA: f64 = 10.0;
pub const T_F: f64 = 1.0;

/// The example system file `docs/examples/joint_with_excitation.toml`.
pub fn system_path(root: &Path) -> PathBuf {
    root.join("docs")
        .join("examples")
        .join("joint_with_excitation.toml")
}

/// The physical joint of Table V with damping ratio `d` (M = 1, B = 1/3, K_J = 100).
pub fn joint(d: f64) -> Physical {
    let p = Physical::default();
    Physical {
        d_j: 2.0 * d * (p.k_j * p.m).sqrt(),
        ..p
    }
}

/// Short lower-case name of a source, for labels and file names.
pub fn source_name(source: Source) -> &'static str {
    match source {
        Source::Velocity => "velocity",
        Source::Acceleration => "acceleration",
        Source::Torque => "torque",
    }
}

fn float(x: f64) -> toml::Value {
    toml::Value::Float(x)
}

/// Points the system's FMUs at `fmus` and sets the damping ratio `d` on both (`D_J` on the
/// joint from its `K_J` and `M`), the communication `step`, and whether the excitation's
/// `nextSwitchTime` announces event instants to the master.
pub fn configure(
    system: &mut SystemFile,
    fmus: &Path,
    d: f64,
    step: f64,
    announce: bool,
) -> Result<(), String> {
    system.experiment.step = step;
    let mut found = (false, false);
    for spec in &mut system.fmus {
        let stem = spec
            .path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("")
            .to_string();
        let number = |name: &str, default: f64| match spec.parameters.get(name) {
            Some(toml::Value::Float(x)) => *x,
            Some(toml::Value::Integer(i)) => *i as f64,
            _ => default,
        };
        match stem.as_str() {
            "ViscoElasticJoint" => {
                let (k_j, m) = (number("K_J", 100.0), number("M", 1.0));
                spec.parameters
                    .insert("D_J".into(), float(2.0 * d * (k_j * m).sqrt()));
                found.0 = true;
            }
            "OptimalExcitation" => {
                spec.parameters.insert("D".into(), float(d));
                if !announce {
                    spec.events.clear();
                }
                found.1 = true;
            }
            _ => continue,
        }
        spec.path = fmus.join(format!("{stem}.fmu"));
    }
    match found {
        (true, true) => Ok(()),
        _ => Err("the system needs a ViscoElasticJoint and an OptimalExcitation FMU".into()),
    }
}

/// Co-simulates the example system with damping ratio `d`; returns the recorded table.
pub fn connected(
    root: &Path,
    fmus: &Path,
    d: f64,
    step: f64,
    announce: bool,
) -> Result<ResultTable, String> {
    let mut system = SystemFile::read(&system_path(root))?;
    configure(&mut system, fmus, d, step, announce)?;
    cosimulate(&system)
}

/// A piecewise-constant signal as an input CSV in the FMI cross-check format: `u[k]` holds on
/// `[t[k], t[k+1])`; a repeated time marks each step, so linear interpolation reproduces it.
pub fn step_input_csv(t: &[f64], u: &[f64]) -> String {
    let mut out = String::from("time,u\n");
    for (k, uk) in u.iter().enumerate() {
        if let (Some(a), Some(b)) = (t.get(k), t.get(k + 1)) {
            out.push_str(&format!("{a:?},{uk:?}\n{b:?},{uk:?}\n"));
        }
    }
    out
}

/// The LP profile in the joint FMU's input units: `theta'`, `theta''` or `tau_m = B u1`.
pub fn joint_input(source: Source, p: &Physical, solution: &Solution) -> Vec<f64> {
    let scale = if source == Source::Torque { p.b } else { 1.0 };
    solution.u.iter().map(|u| u * scale).collect()
}

/// Runs the joint FMU (`source`, damping ratio `d`) from rest on `input` with communication
/// step `t_f/N` and records `dq`, `dtheta`, `phi`.
pub fn replay(
    fmu: &Fmu,
    source: Source,
    d: f64,
    intervals: usize,
    input: InputTable,
) -> Result<ResultTable, String> {
    let p = joint(d);
    simulate(
        fmu,
        &SimulationOptions {
            start: Some(0.0),
            stop: T_F,
            step: T_F / intervals as f64,
            set: vec![
                ("M".into(), format!("{:?}", p.m)),
                ("B".into(), format!("{:?}", p.b)),
                ("K_J".into(), format!("{:?}", p.k_j)),
                ("D_J".into(), format!("{:?}", p.d_j)),
                ("source".into(), source.value().to_string()),
            ],
            input: Some(input),
            record: Some(vec!["dq".into(), "dtheta".into(), "phi".into()]),
            ..SimulationOptions::default()
        },
    )
}

/// Solves the Table V LP for each `(source, d)` with `intervals` intervals, over two threads.
pub fn solve_all(cases: &[(Source, f64)], intervals: usize) -> Result<Vec<Solution>, String> {
    let half = cases.len().div_ceil(2);
    let run = |part: &[(Source, f64)]| -> Result<Vec<Solution>, String> {
        part.iter()
            .map(|&(s, d)| {
                solve(&Problem::table5(s, d, intervals))
                    .map_err(|e| format!("LP {} D = {d}: {e}", source_name(s)))
            })
            .collect()
    };
    let (a, b) = cases.split_at(half.min(cases.len()));
    let (ra, rb) = std::thread::scope(|scope| {
        let hb = scope.spawn(|| run(b));
        let ra = run(a);
        (ra, hb.join())
    });
    let mut out = ra?;
    out.extend(rb.map_err(|_| "an LP thread panicked".to_string())??);
    Ok(out)
}

/// The reference Table V compares with the printed value: eq. 40 at t_f = 1 s, except for the
/// velocity source at D = 2 whose printed 1.10 is the t_f -> infinity limit (Table IV, n = 1).
pub fn printed_reference(source: Source, d: f64, value: f64) -> (f64, &'static str) {
    if source == Source::Velocity && d > 1.0 {
        match table4(d, Switches::Finite(1)) {
            Some(limit) => (
                limit,
                "t_f -> inf limit (eq. 40 at 1 s differs, see models.md)",
            ),
            None => (value, "co-simulation"),
        }
    } else {
        (value, "co-simulation")
    }
}

/// Rounds to the printed two decimals.
pub fn round2(x: f64) -> f64 {
    (x * 100.0).round() / 100.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_step_input_holds_each_value_over_its_interval() {
        let t = [0.0, 0.5, 1.0];
        let text = step_input_csv(&t, &[2.0, -3.0]);
        let table = InputTable::parse(&text).unwrap();
        assert_eq!(table.interpolate(0, 0.0), 2.0);
        assert_eq!(table.interpolate(0, 0.49), 2.0);
        assert_eq!(table.interpolate(0, 0.5), -3.0);
        assert_eq!(table.interpolate(0, 0.99), -3.0);
    }

    #[test]
    fn the_joint_of_table5_has_the_damping_ratio() {
        for d in DAMPINGS {
            assert!((joint(d).normalized().damping - d).abs() < 1e-15);
        }
    }

    #[test]
    fn the_printed_velocity_entry_at_d2_is_the_limit() {
        let (v, what) = printed_reference(Source::Velocity, 2.0, 1.0902);
        assert_eq!(round2(v), 1.10);
        assert!(what.contains("limit"));
        assert_eq!(printed_reference(Source::Torque, 2.0, 1.06).0, 1.06);
    }

    #[test]
    fn configure_sets_both_fmus() {
        let root = crate::package::workspace_root();
        let mut s = SystemFile::read(&system_path(&root)).unwrap();
        configure(&mut s, Path::new("/fmus"), 2.0, 0.05, false).unwrap();
        assert_eq!(s.experiment.step, 0.05);
        let joint = s.fmus.iter().find(|f| f.name == "joint").unwrap();
        assert_eq!(joint.path, Path::new("/fmus/ViscoElasticJoint.fmu"));
        assert_eq!(joint.parameters["D_J"], toml::Value::Float(40.0));
        let ex = s.fmus.iter().find(|f| f.name == "excitation").unwrap();
        assert_eq!(ex.parameters["D"], toml::Value::Float(2.0));
        assert!(ex.events.is_empty());
    }
}

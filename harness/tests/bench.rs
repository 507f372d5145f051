//! `harness bench`'s anchor and report: the hand-written C ViscoElasticJoint follows the Rust
//! FMU's trajectory to about 1e-12 (so the ratio compares the same work), and the report of a tiny
//! run has every row and ratio. Timings themselves are the benchmark's, not asserted here.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;
use std::sync::OnceLock;

use harness::bench::{self, ANCHOR, Options};
use harness::import::{Fmu, InstanceOptions, Value};
use harness::package::{package, workspace_root};
use harness::registry::models;

mod common;

/// ViscoElasticJoint packaged once per test binary into a private directory, and the anchor.
fn fmus() -> &'static (PathBuf, PathBuf) {
    static DIRS: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    DIRS.get_or_init(|| {
        let dir = common::scratch("bench", "fmus");
        let entries: Vec<_> = models()
            .iter()
            .filter(|e| e.model == "ViscoElasticJoint")
            .copied()
            .collect();
        package(&workspace_root(), &entries, &dir, false).unwrap();
        let anchor =
            harness::c_fmu::build_viscoelastic_joint_c(&dir, "ViscoElasticJointC.fmu").unwrap();
        (dir.join("ViscoElasticJoint.fmu"), anchor)
    })
}

const OUTPUTS: [&str; 7] = ["q", "dq", "theta", "dtheta", "phi", "tau_J", "epsilon"];

/// The outputs after each of `steps` steps of size `h`, with `reals` and `source` set in
/// initialization mode.
fn trajectory(
    path: &PathBuf,
    reals: &[(&str, f64)],
    source: i32,
    h: f64,
    steps: usize,
) -> Vec<[f64; 7]> {
    let fmu = Fmu::open(path).unwrap();
    let d = fmu.description();
    let vr = |n: &str| d.variable(n).unwrap().value_reference;
    let mut i = fmu.instantiate("t", InstanceOptions::default()).unwrap();
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    for (n, v) in reals {
        i.set_real(&[vr(n)], &[*v]).unwrap();
    }
    i.set("source", &Value::Integer(source)).unwrap();
    i.exit_initialization_mode().unwrap();
    let outs: Vec<u32> = OUTPUTS.iter().map(|n| vr(n)).collect();
    (0..steps)
        .map(|k| {
            i.do_step(k as f64 * h, h, true).unwrap();
            let v = i.get_real(&outs).unwrap();
            std::array::from_fn(|j| v[j])
        })
        .collect()
}

/// A setting: its name, the Real values set in initialization and the source.
type Case = (&'static str, &'static [(&'static str, f64)], i32);

#[test]
fn the_c_anchor_follows_the_rust_fmu_to_about_1e_12() {
    let (rust, c) = fmus();
    let cases: [Case; 3] = [
        ("velocity, undamped", &[("u", 1.0)], 1),
        (
            "velocity, damped",
            &[("u", 1.0), ("D_J", 2.0), ("q0", 0.1)],
            1,
        ),
        (
            "torque",
            &[("u", 0.5), ("D_J", 0.5), ("K_J", 400.0), ("dtheta0", -1.0)],
            3,
        ),
    ];
    for (what, reals, source) in cases {
        for (h, steps) in [(1e-3, 1000), (1e-2, 300)] {
            let a = trajectory(rust, reals, source, h, steps);
            let b = trajectory(c, reals, source, h, steps);
            for j in 0..OUTPUTS.len() {
                let scale = a.iter().map(|r| r[j].abs()).fold(0.0, f64::max);
                assert!(scale > 1e-3, "{what}: {} does not move", OUTPUTS[j]);
                let worst = a
                    .iter()
                    .zip(&b)
                    .map(|(x, y)| (x[j] - y[j]).abs())
                    .fold(0.0, f64::max);
                eprintln!(
                    "{what}, h = {h}: {} within {worst:e} of {scale}",
                    OUTPUTS[j]
                );
                // Both are exact to rounding: what differs is the rounding of two matrix
                // exponentials (Pade in nalgebra, Taylor here) and of sub-intervals, carried
                // through 300 to 1000 steps (measured: at most 1.2e-12 relative).
                assert!(
                    worst <= 3e-12 * scale.max(1.0),
                    "{what}, h = {h}: {} differs by {worst:e} (scale {scale})",
                    OUTPUTS[j]
                );
            }
        }
    }
}

/// A run with a handful of steps prints the table with the anchor's and the model's rows at
/// both step sizes, timings as numbers, the overhead ratio, and no failures.
#[test]
fn a_tiny_bench_run_reports_every_row_and_ratio() {
    let (rust, _) = fmus();
    let scratch = common::scratch("bench", "report");
    let options = Options {
        steps: 50,
        fmpy: None,
        throws: 1,
        sweep: false,
    };
    let report = bench::report(std::slice::from_ref(rust), &scratch, &options).unwrap();
    eprint!("{report}");
    let lines: Vec<&str> = report.lines().collect();
    assert!(lines[0].starts_with("ns per fmi2DoStep, median of 5 rounds of 10 calls"));
    assert!(lines[1].split_whitespace().eq([
        "model",
        "h",
        "[s]",
        "C",
        "host",
        "importer",
        "(+import)",
        "fmpy",
        "fmpy/C",
        "/anchor"
    ]));
    for (model, h) in [
        (ANCHOR, "0.001"),
        (ANCHOR, "0.01"),
        ("ViscoElasticJoint", "0.001"),
        ("ViscoElasticJoint", "0.01"),
    ] {
        let line = lines
            .iter()
            .find(|l| l.starts_with(model) && l[model.len()..].split_whitespace().next() == Some(h))
            .unwrap_or_else(|| panic!("no row for {model} at {h}:\n{report}"));
        let cells: Vec<&str> = line[model.len()..].split_whitespace().collect();
        assert_eq!(cells.len(), 7, "{line}");
        for c in [cells[1], cells[2], cells[6]] {
            let v: f64 = c.parse().unwrap_or_else(|_| panic!("{c} in {line}"));
            assert!(v.is_finite() && v > 0.0, "{line}");
        }
        assert_eq!(cells[4], "-", "no fmpy: {line}");
        if model == ANCHOR {
            assert_eq!(cells[6], "1.00", "{line}");
        }
    }
    for h in ["0.001", "0.01"] {
        let line = format!("ViscoElasticJoint / hand-written C at h = {h}: ");
        let l = lines.iter().find(|l| l.starts_with(&line)).unwrap();
        let ratio: f64 = l[line.len()..]
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(ratio > 0.0, "{l}");
    }
    assert!(
        !report.contains("refused") && !report.contains("failed"),
        "{report}"
    );
}

/// The excitation reaches the FMU: a finite start value or moving input runs, a NaN one is
/// refused by the FMU (so the host fails), and an unknown variable is named.
#[test]
fn excitations_reach_the_fmu() {
    use harness::bench::host_steps_excited;
    use harness::registry::Excite;
    let (rust, _) = fmus();
    let tools = bench::build_tools(&common::scratch("bench", "excite")).unwrap();
    let run = |x: &[Excite]| host_steps_excited(&tools, rust, 1e-3, 50, x);
    assert!(run(&[Excite::Set("u", 1.0)]).is_ok_and(|ns| ns > 0.0));
    assert!(run(&[Excite::Moving("u", 1.0)]).is_ok_and(|ns| ns > 0.0));
    let refused = run(&[Excite::Set("u", f64::NAN)]).unwrap_err();
    assert!(refused.contains("fmi2SetReal"), "{refused}");
    let moving = run(&[Excite::Moving("u", f64::NAN)]).unwrap_err();
    assert!(moving.contains("fmi2SetReal"), "{moving}");
    let unknown = run(&[Excite::Set("no_such_input", 1.0)]).unwrap_err();
    assert!(unknown.contains("no_such_input"), "{unknown}");
}

//! Serialized FMU states continued the way hosts continue them: `harness state resume` repeats
//! an uninterrupted `harness simulate` bit for bit, and a state restored into a fresh instance
//! continues bit for bit under the communication points of the host that saved it, whatever
//! arithmetic that host uses for its time (issue 13).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::path::PathBuf;
use std::sync::OnceLock;

use harness::import::{Fmu, Instance, InstanceOptions};
use harness::simulate::{Recorder, SimulationOptions, recorded_variables, simulate};
use harness::state_file::{Steps, resume, save};

/// Settings under which each model moves on its own (a model at rest continues identically by
/// chance); the models not listed move, or rest, at their defaults.
const MOVING: &[(&str, &[(&str, &str)])] = &[
    ("VsaArm", &[("q1_start", "0.3"), ("dq2_start", "-0.4")]),
    ("ModalArm", &[("q1_des", "0.3")]),
];

/// The models whose resumed runs must also move (so that their equality says something).
const MUST_MOVE: &[&str] = &["Thrower", "VsaArm"];

/// Every model FMU (FMI 2.0, then FMI 3.0), packaged if one is missing.
fn fmus() -> &'static Vec<(String, PathBuf)> {
    static PATHS: OnceLock<Vec<(String, PathBuf)>> = OnceLock::new();
    PATHS.get_or_init(|| {
        let root = harness::package::workspace_root();
        let out = harness::package::output_dir(&root, false);
        let entries = harness::registry::models();
        let paths: Vec<(String, PathBuf)> = entries
            .iter()
            .flat_map(|e| {
                [
                    out.join(format!("{}.fmu", e.model)),
                    harness::package::fmi3_dir(&out).join(format!("{}.fmu", e.model)),
                ]
                .map(|p| (e.model.to_string(), p))
            })
            .collect();
        if paths.iter().any(|(_, p)| !p.is_file()) {
            harness::package::package(&root, &entries, &out, false).unwrap();
        }
        paths
    })
}

fn settings(model: &str) -> Vec<(String, String)> {
    MOVING
        .iter()
        .find(|(m, _)| *m == model)
        .map(|(_, s)| {
            s.iter()
                .map(|(n, v)| (n.to_string(), v.to_string()))
                .collect()
        })
        .unwrap_or_default()
}

fn step_of(fmu: &Fmu) -> f64 {
    fmu.description()
        .default_experiment
        .step_size
        .filter(|h| *h > 0.0)
        .unwrap_or(1e-3)
}

#[test]
fn a_resumed_state_file_repeats_the_uninterrupted_simulation_bit_for_bit() {
    let dir = common::scratch("continuation", "resume");
    for (model, path) in fmus() {
        let fmu = Fmu::open(path).unwrap();
        let h = step_of(&fmu);
        let set = settings(model);
        let full = simulate(
            &fmu,
            &SimulationOptions {
                start: Some(0.0),
                stop: 100.0 * h,
                step: h,
                set: set.clone(),
                ..SimulationOptions::default()
            },
        )
        .unwrap_or_else(|e| panic!("{}: simulate: {e}", path.display()));
        let state = dir.join(format!("{model}.bin"));
        let steps = |first, n| Steps {
            start: 0.0,
            step: h,
            first,
            n,
        };
        save(&fmu, &set, &steps(0, 50), &state).unwrap();
        let resumed = resume(&fmu, &state, &steps(50, 50), None).unwrap();
        assert_eq!(resumed.names, full.names, "{}", path.display());
        assert_eq!(resumed.time.len(), 51, "{}", path.display());
        for (i, (t, row)) in resumed.time.iter().zip(&resumed.rows).enumerate() {
            let (tf, rf) = (full.time[50 + i], &full.rows[50 + i]);
            assert_eq!(
                t.to_bits(),
                tf.to_bits(),
                "{}: time of row {i}",
                path.display()
            );
            for (j, (a, b)) in row.iter().zip(rf).enumerate() {
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "{}: {} at t = {t}: resumed {a:?}, uninterrupted {b:?}",
                    path.display(),
                    resumed.names[j]
                );
            }
        }
        if MUST_MOVE.contains(&model.as_str()) {
            assert_ne!(
                resumed.rows.first(),
                resumed.rows.last(),
                "{}: the resumed run does not move",
                path.display()
            );
        }
    }
}

/// `n` steps of `h` from the host time `*t`, which the host advances by adding `h` (as the host
/// of issue 13's example did), with every output after each.
fn run_on(inst: &mut Instance, rec: &mut Recorder, t: &mut f64, h: f64, n: usize) -> Vec<Vec<u64>> {
    (0..n)
        .map(|_| {
            inst.do_step(*t, h, true).unwrap();
            *t += h;
            rec.read(inst)
                .unwrap()
                .iter()
                .map(|v| v.to_bits())
                .collect()
        })
        .collect()
}

/// Issue 13's example: Thrower and VsaArm, 50 steps of 1 ms by a host that accumulates its
/// time, the state serialized, 50 more steps in the original and in a fresh instance. The
/// fresh instance gets the same communication points as the original (a host that stepped it
/// from `k * h` instead would pass other times, a few 1e-17 s apart, and get other last bits:
/// the FMU integrates from the host's time).
#[test]
fn issue_13_a_fresh_instance_continues_under_the_original_host_times() {
    for (model, path) in fmus()
        .iter()
        .filter(|(m, _)| m == "Thrower" || m == "VsaArm")
    {
        let fmu = Fmu::open(path).unwrap();
        let mut rec = Recorder::new(&recorded_variables(&fmu, None).unwrap()).unwrap();
        let h = 1e-3;
        let mut original = fmu
            .instantiate("original", InstanceOptions::default())
            .unwrap();
        original.setup_experiment(None, 0.0, None).unwrap();
        for (name, value) in settings(model) {
            original.set_text(&name, &value).unwrap();
        }
        original.enter_initialization_mode().unwrap();
        original.exit_initialization_mode().unwrap();
        let mut t = 0.0;
        run_on(&mut original, &mut rec, &mut t, h, 50);
        let saved_at = t;
        let state = original.get_fmu_state().unwrap();
        let bytes = original.serialize_fmu_state(&state).unwrap();
        original.free_fmu_state(state).unwrap();
        let expected = run_on(&mut original, &mut rec, &mut t, h, 50);
        assert_ne!(expected.first(), expected.last(), "{}", path.display());

        let mut fresh = fmu
            .instantiate("fresh", InstanceOptions::default())
            .unwrap();
        let restored = fresh.deserialize_fmu_state(&bytes).unwrap();
        fresh.set_fmu_state(&restored).unwrap();
        fresh.free_fmu_state(restored).unwrap();
        let mut t = saved_at;
        let got = run_on(&mut fresh, &mut rec, &mut t, h, 50);
        assert!(
            got == expected,
            "{}: the continuation differs",
            path.display()
        );
    }
}

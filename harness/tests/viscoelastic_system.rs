//! The example system docs/examples/joint_with_excitation.toml (OptimalExcitation driving
//! ViscoElasticJoint): co-simulated, the link velocity at t_f equals eq. 40 to rounding when the
//! master stops on the announced switching instants, and misses it by far without them.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use harness::cosim::{SystemFile, cosimulate};
use harness::registry::viscoelastic::runs::{DAMPINGS, OMEGA, T_F, configure, system_path};
use viscoelastic::speed_gain::speed_gain;
use viscoelastic::switching::switching_instants;

/// A scratch tree `<dir>/docs/examples/joint_with_excitation.toml` + `<dir>/target/fmus/*.fmu`,
/// so the system file's relative FMU paths resolve exactly as in the repository.
fn tree() -> &'static PathBuf {
    static TREE: OnceLock<PathBuf> = OnceLock::new();
    TREE.get_or_init(|| {
        let root = harness::package::workspace_root();
        let dir = std::env::temp_dir().join(format!("harness-visco-system-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let fmus = dir.join("target").join("fmus");
        let entries: Vec<_> = harness::registry::models()
            .iter()
            .copied()
            .filter(|e| e.model == "ViscoElasticJoint" || e.model == "OptimalExcitation")
            .collect();
        assert_eq!(entries.len(), 2);
        harness::package::package(&root, &entries, &fmus, false).unwrap();
        let examples = dir.join("docs").join("examples");
        std::fs::create_dir_all(&examples).unwrap();
        std::fs::copy(
            system_path(&root),
            examples.join("joint_with_excitation.toml"),
        )
        .unwrap();
        dir
    })
}

fn fmus() -> PathBuf {
    tree().join("target").join("fmus")
}

/// Relative error of joint.dq(t_f) against eq. 40, and the communication points.
fn run(d: f64, step: f64, announce: bool) -> (f64, Vec<f64>) {
    let mut system = SystemFile::read(&system_path(tree())).unwrap();
    configure(&mut system, &fmus(), d, step, announce).unwrap();
    let table = cosimulate(&system).unwrap();
    assert_eq!(*table.time.last().unwrap(), T_F);
    let dq = table.last("joint.dq").unwrap();
    let exact = speed_gain(OMEGA, d, T_F);
    ((dq - exact).abs() / exact, table.time)
}

#[test]
fn announced_switching_instants_give_eq40_to_rounding() {
    for d in DAMPINGS {
        for step in [0.01, 0.0137, 0.1] {
            let (err, time) = run(d, step, true);
            assert!(err < 1e-12, "D = {d}, step {step}: relative error {err:e}");
            for ts in switching_instants(OMEGA, d, T_F) {
                assert!(
                    time.iter().any(|&t| (t - ts).abs() < 1e-12),
                    "D = {d}, step {step}: no communication point at the switch {ts}"
                );
            }
        }
    }
}

#[test]
fn without_the_announced_instants_the_error_is_much_larger() {
    for d in DAMPINGS {
        // 0.0137 s puts no grid point on a switch (D = 1 switches at 0.8 s, on the 0.01 grid).
        // The missed switch costs 7e-3 (D = 0) down to 1e-5 (D = 2, an early switch of little
        // influence); with the instants the error is rounding.
        let (with, _) = run(d, 0.0137, true);
        let (without, time) = run(d, 0.0137, false);
        assert_eq!(time.len(), 74, "D = {d}: only the grid without events");
        assert!(
            without > 1e-6 && without > 1e6 * with.max(1e-16),
            "D = {d}: {without:e} without vs {with:e} with the instants"
        );
        eprintln!("D = {d}: relative error {without:.2e} without, {with:.2e} with the instants");
    }
}

#[test]
fn the_system_file_as_shipped_runs_with_harness_cosim() {
    let out = tree().join("x.csv");
    let status = Command::new(env!("CARGO_BIN_EXE_harness"))
        .arg("cosim")
        .arg(system_path(tree()))
        .arg("--out")
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let csv = std::fs::read_to_string(&out).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "joint.dq").unwrap();
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    // The shipped file: D = 0.4 on both FMUs, u_max = 1 rad/s.
    let exact = speed_gain(OMEGA, 0.4, T_F);
    assert_eq!(last[0], T_F);
    assert!(
        (last[col] - exact).abs() < 1e-12 * exact,
        "{} vs {exact}",
        last[col]
    );
}

#[test]
fn configure_rejects_a_system_without_the_joint() {
    let text = std::fs::read_to_string(system_path(tree()))
        .unwrap()
        .replace("ViscoElasticJoint.fmu", "Other.fmu");
    let mut system = SystemFile::parse(&text, Path::new(".")).unwrap();
    assert!(configure(&mut system, &fmus(), 0.4, 0.01, true).is_err());
}

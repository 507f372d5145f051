//! The `harness` binary on the C test FMU.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;
use std::process::Command;

use harness::c_fmu::{Variant, build_dahlquist};

fn fmu(test: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("harness-cli-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = build_dahlquist(&dir, "Dahlquist.fmu", &Variant::default()).unwrap();
    (dir, path)
}

fn harness() -> Command {
    Command::new(env!("CARGO_BIN_EXE_harness"))
}

#[test]
fn simulate_writes_the_results_csv() {
    let (dir, path) = fmu("simulate");
    let out = dir.join("out.csv");
    let input = dir.join("in.csv");
    std::fs::write(&input, "time,u\n0,0\n10,0\n").unwrap();
    let status = harness()
        .arg("simulate")
        .arg(&path)
        .args([
            "--stop", "0.5", "--step", "0.1", "--set", "k=2", "--set", "x0 = 4",
        ])
        .arg("--input")
        .arg(&input)
        .arg("--out")
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let csv = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "time,x,steps,positive,y,nextEvent");
    assert_eq!(lines.len(), 7);
    let last: Vec<&str> = lines[6].split(',').collect();
    assert_eq!(last[0].parse::<f64>().unwrap(), 0.5);
    let x: f64 = last[1].parse().unwrap();
    assert!((x - 4.0 * 0.8f64.powi(5)).abs() < 1e-14, "{x}");
    assert_eq!(last[2], "5");
    assert_eq!(last[3], "1");

    let status = harness()
        .arg("simulate")
        .arg(&path)
        .args(["--record", "steps", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success(), "defaults come from DefaultExperiment");
    let csv = std::fs::read_to_string(&out).unwrap();
    assert!(csv.starts_with("time,steps\n"));
    assert_eq!(csv.lines().count(), 12);
}

#[test]
fn errors_exit_non_zero_with_a_message() {
    let (dir, path) = fmu("errors");
    let out = harness()
        .arg("simulate")
        .arg(&path)
        .args(["--set", "k=-3", "--out"])
        .arg(dir.join("o.csv"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("error: step from t = 0.0: fmi2DoStep"),
        "{err}"
    );
    let out = harness()
        .args(["cosim", "s.toml", "--out", "o.csv"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let out = harness()
        .args(["reproduce", "NoSuchModel"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no reproduction for NoSuchModel; known:"),
        "{err}"
    );
}

#[test]
fn an_input_step_between_grid_points_gets_its_own_communication_point() {
    let (dir, path) = fmu("input-step");
    let out = dir.join("out.csv");
    let input = dir.join("in.csv");
    std::fs::write(&input, "time,u\n0,0\n0.25,0\n0.25,1\n10,1\n").unwrap();
    let status = harness()
        .arg("simulate")
        .arg(&path)
        .args([
            "--stop", "0.5", "--step", "0.1", "--record", "steps", "--input",
        ])
        .arg(&input)
        .arg("--out")
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let csv = std::fs::read_to_string(&out).unwrap();
    let times: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(times.len(), 7, "{csv}");
    assert!(times.iter().any(|&t| (t - 0.25).abs() < 1e-15), "{csv}");
    let last_steps = csv.lines().last().unwrap().split(',').nth(1).unwrap();
    assert_eq!(last_steps, "6", "one extra doStep at the input step: {csv}");
}

#[test]
fn info_lists_variables_units_and_capabilities() {
    let (_dir, path) = fmu("info");
    let out = harness().arg("info").arg(&path).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Model        Dahlquist"), "{text}");
    assert!(text.contains("canGetAndSetFMUstate"), "{text}");
    assert!(text.contains("1/s"), "{text}");
    assert!(
        text.lines()
            .any(|l| l.contains("k ") && l.contains("parameter") && l.contains("decay rate")),
        "{text}"
    );
    assert!(text.contains("stop 1.0"), "{text}");
}

#[test]
fn bench_reports_ns_per_step() {
    let (_dir, path) = fmu("bench");
    let out = harness()
        .arg("bench")
        .arg(&path)
        .args(["--steps", "1000", "--no-fmpy", "--no-sweep"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("ns per fmi2DoStep, median of 5 rounds of 200 calls"));
    for h in ["0.001", "0.01"] {
        let line = text
            .lines()
            .find(|l| l.starts_with("Dahlquist") && l.split_whitespace().nth(1) == Some(h))
            .unwrap_or_else(|| panic!("no Dahlquist row at h = {h}:\n{text}"));
        let cells: Vec<&str> = line.split_whitespace().collect();
        // model, h, C host, importer, (+import), fmpy, fmpy/C, /anchor
        assert_eq!(cells.len(), 8, "{line}");
        for ns in [cells[2], cells[3], cells[7]] {
            let ns: f64 = ns.parse().unwrap();
            assert!(ns > 0.0, "{line}");
        }
        assert_eq!(cells[5], "-");
    }
}

#[test]
fn a_crashing_fmu_is_reported_when_isolated() {
    let (dir, path) = fmu("crash");
    let out = harness()
        .arg("simulate")
        .arg(&path)
        .args(["--set", "k=666", "--isolate", "--out"])
        .arg(dir.join("o.csv"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert_eq!(out.status.code(), Some(1), "the parent exits normally");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("the FMU crashed the process running the simulation of"),
        "{err}"
    );
    assert!(err.contains("SIGABRT 6"), "{err}");

    // Errors and successes pass through unchanged.
    let out = harness()
        .arg("simulate")
        .arg(&path)
        .args(["--set", "k=-1", "--isolate", "--out"])
        .arg(dir.join("o.csv"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("error: step from t = 0.0: fmi2DoStep"),
        "{err}"
    );
    let out = harness()
        .arg("simulate")
        .arg(&path)
        .args(["--isolate", "--out"])
        .arg(dir.join("o.csv"))
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("(11 rows)"));
}

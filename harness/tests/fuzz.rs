//! `harness fuzz` on the exporter's test FMU (FMI 2.0 and 3.0): it runs a few hundred
//! sequences in children, reports, and reports the same again for the same seed; a replay
//! repeats one sequence call for call (findings on the test FMU are not asserted either way);
//! a C FMU with a planted defect is caught.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The Oscillator fixture, FMI 2.0 and 3.0, packaged if missing.
fn oscillator() -> &'static (PathBuf, PathBuf) {
    static PATHS: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    PATHS.get_or_init(|| {
        let root = harness::package::workspace_root();
        let out = harness::package::output_dir(&root, true);
        let fmi2 = out.join("Oscillator.fmu");
        let fmi3 = harness::package::fmi3_dir(&out).join("Oscillator.fmu");
        if !fmi2.is_file() || !fmi3.is_file() {
            harness::package::package(&root, &harness::registry::fixtures(), &out, false).unwrap();
        }
        (fmi2, fmi3)
    })
}

fn fuzz(args: &[&str], fmus: &[&PathBuf]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_harness"));
    c.arg("fuzz").args(args);
    for f in fmus {
        c.arg(f);
    }
    c.output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn a_run_reports_and_reports_the_same_for_the_same_seed() {
    let (fmi2, fmi3) = oscillator();
    let args = [
        "--sequences",
        "300",
        "--seed",
        "11",
        "--jobs",
        "2",
        "--timeout",
        "30",
    ];
    let a = fuzz(&args, &[fmi2, fmi3]);
    let b = fuzz(&args, &[fmi2, fmi3]);
    let (out_a, out_b) = (text(&a.stdout), text(&b.stdout));
    let err_a = text(&a.stderr);
    // 0: no findings, 1: findings; anything else is the tool failing.
    assert!(
        matches!(a.status.code(), Some(0 | 1)),
        "{:?}\n{out_a}\n{err_a}",
        a.status
    );
    assert!(!err_a.contains("error:"), "{err_a}");
    assert!(
        out_a.starts_with("fuzz: seed 11, 300 sequences on 2 FMUs: "),
        "{out_a}"
    );
    assert!(
        err_a.contains("300 sequences and 2 continuation checks on 2 FMUs"),
        "{err_a}"
    );
    let findings = !out_a.contains("no findings");
    assert_eq!(a.status.code(), Some(i32::from(findings)), "{out_a}");
    assert_eq!(out_a, out_b, "the same seed must give the same report");
    assert_eq!(a.status.code(), b.status.code());
    // Every finding names its replay.
    for line in out_a.lines().filter(|l| l.starts_with("== ")) {
        assert!(line.contains(" in Oscillator FMI "), "{line}");
    }
    assert_eq!(
        out_a.matches("== ").count(),
        out_a.matches("   replay: harness fuzz --seed 11 ").count()
    );
}

#[test]
fn a_replay_repeats_one_sequence_call_for_call() {
    let (fmi2, fmi3) = oscillator();
    for fmu in [fmi2, fmi3] {
        for index in ["3", "8"] {
            let a = fuzz(&["--seed", "5", "--index", index], &[fmu]);
            let b = fuzz(&["--seed", "5", "--index", index], &[fmu]);
            let out = text(&a.stdout);
            assert!(
                matches!(a.status.code(), Some(0 | 1)),
                "{out}{}",
                text(&a.stderr)
            );
            assert_eq!(out, text(&b.stdout));
            // The header says how many calls the sequence has; all are made unless a
            // finding ends it.
            let header = out.lines().next().unwrap();
            assert!(header.starts_with("# Oscillator "), "{header}");
            let planned: usize = header
                .split(", ")
                .find_map(|p| p.strip_suffix(" calls"))
                .and_then(|n| n.parse().ok())
                .unwrap_or_else(|| panic!("{header}"));
            let made = out
                .lines()
                .filter(|l| {
                    l.trim_start()
                        .split(' ')
                        .next()
                        .is_some_and(|n| n.parse::<usize>().is_ok())
                })
                .count();
            let found = out.contains("\nFINDING ");
            assert_eq!(found, a.status.code() == Some(1), "{out}");
            assert!(made <= planned, "{made} > {planned}\n{out}");
            if !found {
                assert!(out.trim_end().ends_with("no finding"), "{out}");
            }
        }
    }
}

/// The continuation check catches what a restored state leaves out: a C FMU whose steps depend
/// on a count kept outside its FMU state (a planted defect; the models have none to find).
#[test]
fn a_result_outside_the_state_is_found_by_the_continuation_check() {
    let dir = common::scratch("fuzz", "hidden_state");
    let variant = harness::c_fmu::Variant {
        hidden_state: true,
        ..Default::default()
    };
    let fmu = harness::c_fmu::build_dahlquist(&dir, "HiddenState.fmu", &variant).unwrap();
    let out = fuzz(&["--sequences", "4", "--seed", "1", "--jobs", "1"], &[&fmu]);
    let report = text(&out.stdout);
    assert!(!out.status.success(), "{report}");
    assert!(report.contains("continuation differs"), "{report}");
    // The same FMU without the defect continues bit-identically.
    let clean = harness::c_fmu::build_dahlquist(&dir, "Clean.fmu", &Default::default()).unwrap();
    let out = fuzz(
        &["--sequences", "4", "--seed", "1", "--jobs", "1"],
        &[&clean],
    );
    assert!(
        !text(&out.stdout).contains("continuation differs"),
        "{}",
        text(&out.stdout)
    );
}

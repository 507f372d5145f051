//! No FMI call of a packaged FMU reaches thread-local storage unless it catches a panic.
//!
//! A host loads an FMU with `dlopen`, so the FMU's thread-locals are dynamic TLS. On aarch64
//! Linux with glibc 2.34 to 2.38 lacking the fix for glibc bug 29039, the first dynamic TLS
//! access of a library loaded after the host has unloaded others can compute a wrong address
//! and crash the host (seen with the emulated aarch64 harness: a fault inside the first
//! `HashMap::new` of a freshly loaded FMU). An FMU that never touches TLS cannot trigger it.
//!
//! Each run below goes through the `harness` binary under callgrind, which records every call
//! made from the unpacked FMU's code; a call to `__tls_get_addr` (x86_64's dynamic TLS entry)
//! from it fails the test. Needs valgrind (installed by tests/install.sh).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::Command;

use harness::import::Fmu;

/// Every model FMU, FMI 2.0 and 3.0 (packaged if missing), and the Oscillator fixture.
fn fmus() -> Vec<PathBuf> {
    let root = harness::package::workspace_root();
    let out = harness::package::output_dir(&root, false);
    let models = harness::registry::models();
    let fmi3 = harness::package::fmi3_dir(&out);
    let missing = models.iter().any(|e| {
        !out.join(format!("{}.fmu", e.model)).is_file()
            || !fmi3.join(format!("{}.fmu", e.model)).is_file()
    });
    if missing {
        harness::package::package(&root, &models, &out, false).unwrap();
    }
    let mut paths = Vec::new();
    for e in &models {
        paths.push(out.join(format!("{}.fmu", e.model)));
        paths.push(fmi3.join(format!("{}.fmu", e.model)));
    }
    let fixtures = harness::package::output_dir(&root, true);
    let oscillator = fixtures.join("Oscillator.fmu");
    if !oscillator.is_file() {
        harness::package::package(&root, &harness::registry::fixtures(), &fixtures, false).unwrap();
    }
    paths.push(oscillator);
    paths
}

/// The calls to `__tls_get_addr` made from objects whose path contains `needle`, read from a
/// callgrind profile written with `--compress-strings=no` (each `ob=`, `fn=` and `cfn=` line
/// names its object or function in full).
fn tls_calls(profile: &str, needle: &str) -> Vec<String> {
    let (mut object, mut function, mut callee) = ("", "", "");
    let mut found = Vec::new();
    for line in profile.lines() {
        if let Some(o) = line.strip_prefix("ob=") {
            object = o;
        } else if let Some(f) = line.strip_prefix("fn=") {
            function = f;
        } else if let Some(c) = line.strip_prefix("cfn=") {
            callee = c;
        } else if let Some(calls) = line.strip_prefix("calls=") {
            if callee == "__tls_get_addr" && object.contains(needle) {
                let n = calls.split_whitespace().next().unwrap_or("?");
                found.push(format!("{n} call(s) from {function} in {object}"));
            }
        }
    }
    found
}

/// Runs `harness args` under callgrind and returns the calls to `__tls_get_addr` made from
/// unpacked FMU binaries (the importer unpacks into folders named `harness-fmu-*`).
fn traced(dir: &Path, name: &str, args: &[&str]) -> Vec<String> {
    let profile = dir.join(format!("{name}.callgrind"));
    let out = Command::new("valgrind")
        .args([
            "--tool=callgrind",
            "--compress-strings=no",
            "--compress-pos=no",
        ])
        .arg(format!("--callgrind-out-file={}", profile.display()))
        .arg(env!("CARGO_BIN_EXE_harness"))
        .args(args)
        .output()
        .expect("valgrind runs (tests/install.sh installs it)");
    assert!(
        out.status.success(),
        "harness {args:?} under valgrind: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&profile).unwrap();
    tls_calls(&text, "harness-fmu-")
}

#[test]
fn the_profile_reader_finds_calls_from_the_named_object_only() {
    let profile = "\
ob=/tmp/harness-fmu-1/binaries/linux64/M.so
fn=0x0000000000058660
cob=/usr/lib/x86_64-linux-gnu/ld-linux-x86-64.so.2
cfn=__tls_get_addr
calls=2 0x1
0 10
cfn=memcpy
calls=1 0x2
0 3
ob=/usr/lib/x86_64-linux-gnu/libc.so.6
fn=malloc
cfn=__tls_get_addr
calls=5 0x3
";
    let found = tls_calls(profile, "harness-fmu-");
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(found[0].starts_with("2 call(s) from 0x0000000000058660"));
    assert!(tls_calls(profile, "no-such-object").is_empty());
}

#[test]
fn no_fmi_call_touches_thread_local_storage() {
    let dir = std::env::temp_dir().join(format!("harness-no-tls-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut findings = Vec::new();
    for (i, fmu) in fmus().iter().enumerate() {
        let opened = Fmu::open(fmu).unwrap();
        let description = opened.description();
        // The default experiment, so that the runs reach the models' events (the throw's
        // release, the excitation's switching instants).
        let experiment = &description.default_experiment;
        let step = experiment.step_size.unwrap_or(1e-3);
        let stop = experiment.stop_time.unwrap_or(1.0);
        let has_me = description.model_exchange_identifier.is_some();
        drop(opened);
        let path = fmu.to_str().unwrap();
        let file = |what: &str| dir.join(format!("{i}-{what}")).display().to_string();
        let (csv, state, resumed) = (file("cs.csv"), file("state.bin"), file("resumed.csv"));
        let step_text = step.to_string();
        let stop = stop.to_string();
        let mut runs: Vec<(&str, Vec<&str>)> = vec![
            (
                "simulate",
                vec![
                    "simulate", path, "--stop", &stop, "--step", &step_text, "--out", &csv,
                ],
            ),
            (
                "state-save",
                vec![
                    "state", "save", path, "--step", &step_text, "--steps", "10", "--out", &state,
                ],
            ),
            (
                "state-resume",
                vec![
                    "state",
                    "resume",
                    path,
                    &state,
                    "--from-step",
                    "10",
                    "--step",
                    &step_text,
                    "--steps",
                    "10",
                    "--out",
                    &resumed,
                ],
            ),
        ];
        let me_csv = file("me.csv");
        if has_me {
            runs.push((
                "me-run",
                vec![
                    "me-run",
                    path,
                    "--stop",
                    &stop,
                    "--step",
                    &step_text,
                    "--locate-events",
                    "--out",
                    &me_csv,
                ],
            ));
        }
        for (name, args) in &runs {
            for call in traced(&dir, &format!("{i}-{name}"), args) {
                findings.push(format!("{path} ({name}): {call}"));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        findings.is_empty(),
        "FMI calls reached thread-local storage:\n{}",
        findings.join("\n")
    );
}

//! `harness check-platforms`: every binary of the packaged FMUs proved on its own platform.
//!
//! After `harness package --all-platforms` (models and fixtures), this
//! 1. reads every binary of every FMU: the Linux ones must need at most `GLIBC_2.17`, the
//!    Windows ones must import system DLLs only;
//! 2. cross-builds the harness itself for Windows and aarch64 Linux (same toolchains as the
//!    FMUs, [`crate::cross`]) and the C test FMU it verifies the importer with;
//! 3. runs `harness verify` natively, under wine (Windows) and under qemu-user (aarch64), each
//!    loading the FMUs' binaries for its platform, and compares every row with the native run;
//! 4. runs the Model Exchange host loop ([`crate::me_loop`]) on every FMU on every platform and
//!    compares the trajectories;
//! 5. saves an FMU state on each platform (the bytes must equal the native binary's) and
//!    resumes it on every platform, compared with the native resume of the same state.
//!
//! Every comparison's values go to `target/platforms/*.csv`, the summary to stdout and
//! `target/platforms/report.md`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use fmu::platform::{AARCH64_LINUX, ALL, Platform, X86_64_LINUX, X86_64_WINDOWS};

use crate::binary_deps;
use crate::compare::{self, Comparison};
use crate::cross::{self, MINGW_GCC, Route};
use crate::package;
use crate::registry;

/// Where the checks write their files.
pub fn out_dir(root: &Path) -> PathBuf {
    root.join("target").join("platforms")
}

/// How a harness for one platform is started on this machine.
#[derive(Debug, Clone)]
pub struct Runner {
    pub platform: Platform,
    /// The harness executable for the platform.
    pub exe: PathBuf,
    /// The prebuilt C test FMU binaries for the platform (`HARNESS_PREBUILT_C_FMUS`).
    pub c_fmus: Option<PathBuf>,
    /// The wine prefix, for Windows.
    pub wine_prefix: Option<PathBuf>,
}

impl Runner {
    /// A command running the harness with `args` on its platform.
    pub fn command<S: AsRef<std::ffi::OsStr>>(&self, args: &[S]) -> Command {
        let mut cmd = if self.platform == X86_64_WINDOWS {
            let mut c = Command::new(std::env::var("WINE").unwrap_or_else(|_| "wine".into()));
            c.arg(&self.exe)
                .env("WINEDEBUG", "-all")
                // The ProcessPrng stand-in beside harness.exe, not wine's own copy.
                .env("WINEDLLOVERRIDES", "bcryptprimitives=n,b;mscoree=;mshtml=");
            if let Some(p) = &self.wine_prefix {
                c.env("WINEPREFIX", p);
            }
            c
        } else if self.emulated() {
            let mut c = Command::new(
                std::env::var("QEMU_AARCH64").unwrap_or_else(|_| "qemu-aarch64-static".into()),
            );
            c.args(["-L", "/usr/aarch64-linux-gnu"]).arg(&self.exe);
            c
        } else {
            Command::new(&self.exe)
        };
        cmd.args(args);
        if let Some(dir) = &self.c_fmus {
            cmd.env(crate::c_fmu::PREBUILT_ENV, dir);
        }
        cmd
    }

    /// Runs the harness with `args`; its output on failure.
    ///
    /// Under qemu-user a run that dies of SIGSEGV is made once more, and the result says so
    /// (two crashes in a row still fail the check). The sysroot's glibc has glibc bug 29039,
    /// which crashed the emulated `verify` in about one run of fifteen while the FMUs still
    /// read thread-local storage; the Oscillator's deliberate panics still do (std's panic
    /// count is thread-local).
    pub fn run<S: AsRef<std::ffi::OsStr>>(&self, args: &[S]) -> Result<String, String> {
        let start = || {
            self.command(args)
                .output()
                .map_err(|e| format!("cannot start the {} harness: {e}", self.platform.triple))
        };
        let out = start()?;
        if self.emulated() && died_of_segv(&out.status) {
            return self.judged(start()?).map(|text| {
                format!(
                    "{} (the first run died of SIGSEGV under qemu-user; this is the second)",
                    text.trim_end()
                )
            });
        }
        self.judged(out)
    }

    /// Whether the harness runs under qemu-user.
    fn emulated(&self) -> bool {
        self.platform == AARCH64_LINUX && !cfg!(target_arch = "aarch64")
    }

    /// The run's output, or why it failed.
    fn judged(&self, out: std::process::Output) -> Result<String, String> {
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        if out.status.success() {
            Ok(text)
        } else {
            let err = String::from_utf8_lossy(&out.stderr);
            let tail: Vec<&str> = text.lines().rev().take(15).collect();
            Err(format!(
                "the {} harness failed ({}): {}\n{}",
                self.platform.triple,
                out.status,
                err.trim(),
                tail.into_iter().rev().collect::<Vec<_>>().join("\n")
            ))
        }
    }
}

/// Whether a process was killed by SIGSEGV.
#[cfg(unix)]
fn died_of_segv(status: &std::process::ExitStatus) -> bool {
    use std::os::unix::process::ExitStatusExt;
    status.signal() == Some(11)
}

#[cfg(not(unix))]
fn died_of_segv(_: &std::process::ExitStatus) -> bool {
    false
}

/// One line of the report.
#[derive(Debug, Clone)]
pub struct Finding {
    pub check: String,
    pub platform: String,
    pub pass: bool,
    pub detail: String,
}

fn finding(check: &str, platform: &str, pass: bool, detail: String) -> Finding {
    Finding {
        check: check.into(),
        platform: platform.into(),
        pass,
        detail,
    }
}

/// The FMUs `harness package --all-platforms` writes (models and fixtures, both versions).
pub fn packaged_fmus(root: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for fixtures in [false, true] {
        let dir = package::output_dir(root, fixtures);
        out.extend(fmus_in(&dir));
        out.extend(fmus_in(&package::fmi3_dir(&dir)));
    }
    out
}

/// The `.fmu` files in `dir`, sorted (none if it does not exist).
pub fn fmus_in(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "fmu"))
        .collect();
    v.sort();
    v
}

/// Each platform's binary of the FMU at `path`, read from the archive: `(platform, bytes)`,
/// or what is missing.
pub fn binaries_of(path: &Path) -> Result<Vec<(Platform, Vec<u8>)>, String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", path.display()))?;
    let xml = {
        let mut f = zip
            .by_name("modelDescription.xml")
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let mut s = String::new();
        f.read_to_string(&mut s)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        s
    };
    let fmi3 = xml.contains("fmiVersion=\"3.0\"");
    let id = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut out = Vec::new();
    for p in ALL {
        let entry = p.binary_entry(fmi3, &id);
        let mut f = zip
            .by_name(&entry)
            .map_err(|_| format!("{} has no {entry}", path.display()))?;
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes)
            .map_err(|e| format!("{}: {entry}: {e}", path.display()))?;
        out.push((p, bytes));
    }
    Ok(out)
}

/// Step 1: the glibc floor of the Linux binaries and the imports of the Windows ones.
pub fn check_binaries(fmus: &[PathBuf]) -> Vec<Finding> {
    let mut out = Vec::new();
    let floor = binary_deps::glibc_version(&format!("GLIBC_{}", cross::GLIBC_FLOOR));
    for path in fmus {
        let name = path
            .strip_prefix(path.ancestors().nth(2).unwrap_or(Path::new("")))
            .unwrap_or(path)
            .display()
            .to_string();
        let binaries = match binaries_of(path) {
            Ok(b) => b,
            Err(e) => {
                out.push(finding("binaries present", "all", false, e));
                continue;
            }
        };
        for (p, bytes) in binaries {
            let check = format!("{name}: dependencies");
            if p.is_linux() {
                match binary_deps::highest_glibc(&bytes) {
                    Ok(v) => {
                        let pass = v.is_some() && v <= floor;
                        let text = v
                            .map(|v| {
                                format!(
                                    "needs GLIBC_{}",
                                    v.iter().map(u32::to_string).collect::<Vec<_>>().join(".")
                                )
                            })
                            .unwrap_or_else(|| "no glibc version found".into());
                        out.push(finding(&check, p.triple, pass, text));
                    }
                    Err(e) => out.push(finding(&check, p.triple, false, e)),
                }
            } else {
                match binary_deps::pe_imports(&bytes) {
                    Ok(dlls) => {
                        let foreign: Vec<&String> = dlls
                            .iter()
                            .filter(|d| !binary_deps::is_system_dll(d))
                            .collect();
                        let detail = if foreign.is_empty() {
                            format!("imports {}", dlls.join(", "))
                        } else {
                            format!("imports non-system DLLs: {foreign:?}")
                        };
                        out.push(finding(&check, p.triple, foreign.is_empty(), detail));
                    }
                    Err(e) => out.push(finding(&check, p.triple, false, e)),
                }
            }
        }
    }
    out
}

/// Step 2: the harness and the C test FMU for `platform`, and the wine stand-in DLL.
pub fn prepare(root: &Path, platform: Platform) -> Result<Runner, String> {
    // The same cargo call as `harness package --all-platforms`: after it, nothing is rebuilt.
    let route = Route::Portable(platform);
    let exe = package::build(root, route)?.join(cross::executable_name("harness", platform));
    let c_dir = out_dir(root).join(platform.triple).join("c-fmus");
    let compiler: Vec<String> = if platform == X86_64_WINDOWS {
        vec![MINGW_GCC.into()]
    } else {
        vec!["aarch64-linux-gnu-gcc".into()]
    };
    crate::c_fmu::cross_compile(&c_dir, &compiler, &platform)?;
    let mut wine_prefix = None;
    if platform == X86_64_WINDOWS {
        let dir = exe.parent().unwrap_or(Path::new("."));
        let src = root.join("harness").join("tests").join("wine");
        let out = Command::new(MINGW_GCC)
            .args(["-shared", "-O2", "-o"])
            .arg(dir.join("bcryptprimitives.dll"))
            .arg(src.join("bcryptprimitives.c"))
            .arg(src.join("bcryptprimitives.def"))
            .output()
            .map_err(|e| format!("cannot run {MINGW_GCC}: {e}"))?;
        if !out.status.success() {
            return Err(format!(
                "building the wine stand-in bcryptprimitives.dll failed: {}",
                String::from_utf8_lossy(&out.stderr)
            ));
        }
        wine_prefix = Some(root.join("target").join("cross").join("wine"));
    }
    Ok(Runner {
        platform,
        exe,
        c_fmus: Some(c_dir),
        wine_prefix,
    })
}

/// The native harness (this executable).
pub fn native() -> Result<Runner, String> {
    Ok(Runner {
        platform: X86_64_LINUX,
        exe: std::env::current_exe().map_err(|e| format!("cannot find the harness: {e}"))?,
        c_fmus: None,
        wine_prefix: None,
    })
}

/// The Model Exchange runs: model, stop time and step of the fixed-step host loop, from the
/// registry's entries ([`crate::registry::FmuEntry::with_me_run`]).
pub fn me_runs() -> Vec<(&'static str, f64, f64)> {
    registry::models()
        .into_iter()
        .filter_map(|e| e.me_run.map(|r| (e.model, r.stop, r.step)))
        .collect()
}

/// The state exchange runs: model, step, steps before saving, steps after, from the
/// registry's entries ([`crate::registry::FmuEntry::with_state_run`]).
pub fn state_runs() -> Vec<(&'static str, f64, usize, usize)> {
    registry::models()
        .into_iter()
        .filter_map(|e| e.state_run.map(|r| (e.model, r.step, r.before, r.after)))
        .collect()
}

/// A comparison as a finding, its values written to `csv`.
fn compared(
    check: &str,
    platform: &str,
    result: Result<Comparison, String>,
    csv: &Path,
) -> Finding {
    match result {
        Ok(c) => {
            let _ = std::fs::write(csv, c.to_csv("native", platform));
            finding(check, platform, c.passed(), c.summary())
        }
        Err(e) => finding(check, platform, false, e),
    }
}

fn fmu_paths(root: &Path, model: &str) -> [(String, PathBuf); 2] {
    let dir = package::output_dir(root, false);
    [
        ("FMI 2.0".into(), dir.join(format!("{model}.fmu"))),
        (
            "FMI 3.0".into(),
            package::fmi3_dir(&dir).join(format!("{model}.fmu")),
        ),
    ]
}

/// Command-line arguments from displayable parts (numbers, paths, words).
fn args(parts: &[&dyn std::fmt::Display]) -> Vec<String> {
    parts.iter().map(|p| p.to_string()).collect()
}

/// Runs every `(runner, args)`, as many at a time as the machine has cores (the emulated
/// harnesses are one process each, mostly on one core); the results in the same order.
fn run_all(runs: &[(&Runner, Vec<String>)]) -> Vec<Result<String, String>> {
    use std::sync::Mutex;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get());
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<String, String>>>> =
        Mutex::new(runs.iter().map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..workers.min(runs.len()) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some((runner, args)) = runs.get(i) else {
                        break;
                    };
                    let result = runner.run(args);
                    if let Ok(mut all) = results.lock() {
                        all[i] = Some(result);
                    }
                }
            });
        }
    });
    results
        .into_inner()
        .unwrap_or_default()
        .into_iter()
        .map(|r| r.unwrap_or_else(|| Err("the run did not finish".into())))
        .collect()
}

/// File-name tag of a model's FMU of `version` (`<model>-<2|3>`).
fn tag(model: &str, version: &str) -> String {
    format!("{model}-{}", if version == "FMI 3.0" { 3 } else { 2 })
}

/// Steps 3 to 5 for `others` against `native`.
pub fn check_runs(root: &Path, native: &Runner, others: &[Runner]) -> Vec<Finding> {
    let dir = out_dir(root);
    let mut out = Vec::new();
    let mut all = vec![native.clone()];
    all.extend(others.iter().cloned());
    let file = |name: String| dir.join(name);
    let path = |p: &Path| p.display().to_string();

    // 3. and 4. harness verify and the Model Exchange host loop, in one batch, the emulated
    // verify runs (the longest) first.
    let verify_csv = |r: &Runner| file(format!("verify-{}.csv", r.platform.triple));
    let me_csv = |t: &str, r: &Runner| file(format!("me-{t}-{}.csv", r.platform.triple));
    let mut runs: Vec<(&Runner, Vec<String>)> = Vec::new();
    for r in all.iter().rev() {
        let csv = path(&verify_csv(r));
        runs.push((
            r,
            args(&[&"verify", &"--no-package", &"--no-report", &"--csv", &csv]),
        ));
    }
    let mut me = Vec::new();
    for (model, stop, step) in me_runs() {
        for (version, fmu) in fmu_paths(root, model) {
            let t = tag(model, &version);
            for r in &all {
                let out = path(&me_csv(&t, r));
                let fmu = path(&fmu);
                me.push((model, version.clone(), t.clone(), r));
                runs.push((
                    r,
                    args(&[
                        &"me-run", &fmu, &"--stop", &stop, &"--step", &step, &"--out", &out,
                    ]),
                ));
            }
        }
    }
    let mut results = run_all(&runs).into_iter();
    let mut verified: Vec<(&Runner, Result<String, String>)> =
        all.iter().rev().zip(results.by_ref()).collect();
    verified.reverse();
    for (r, result) in verified {
        match result {
            Ok(text) => {
                let last = text.lines().last().unwrap_or("").trim().to_string();
                out.push(finding("harness verify", r.platform.triple, true, last));
            }
            Err(e) => out.push(finding("harness verify", r.platform.triple, false, e)),
        }
    }
    for r in others {
        out.push(compared(
            "verify rows equal to native",
            r.platform.triple,
            compare::verify_files(&verify_csv(native), &verify_csv(r)),
            &file(format!("compare-verify-{}.csv", r.platform.triple)),
        ));
    }
    let me_results: Vec<_> = me.into_iter().zip(results).collect();
    for group in me_results.chunks(all.len()) {
        let mut ok = Vec::new();
        for ((model, version, _, r), result) in group {
            match result {
                Ok(_) => ok.push(r.platform),
                Err(e) => out.push(finding(
                    &format!("Model Exchange {model} ({version})"),
                    r.platform.triple,
                    false,
                    e.clone(),
                )),
            }
        }
        let Some(((model, version, t, _), _)) = group.first() else {
            continue;
        };
        if !ok.contains(&native.platform) {
            continue;
        }
        for r in others.iter().filter(|r| ok.contains(&r.platform)) {
            out.push(compared(
                &format!("Model Exchange {model} ({version}) equal to native"),
                r.platform.triple,
                compare::result_files(&me_csv(t, native), &me_csv(t, r)),
                &file(format!("compare-me-{t}-{}.csv", r.platform.triple)),
            ));
        }
    }

    // 5. A state saved on one platform, resumed on another.
    for (model, step, before, after) in state_runs() {
        for (version, fmu) in fmu_paths(root, model) {
            out.extend(check_state(
                native,
                &all,
                &StateRun {
                    model,
                    version: &version,
                    fmu: &fmu,
                    step,
                    before,
                    after,
                    tag: tag(model, &version),
                    dir: &dir,
                },
            ));
        }
    }
    out
}

/// One state exchange of step 5: an FMU stepped `before` steps of `step`, saved, resumed for
/// `after` steps.
struct StateRun<'a> {
    model: &'a str,
    version: &'a str,
    fmu: &'a Path,
    step: f64,
    before: usize,
    after: usize,
    /// File-name tag (`<model>-<2|3>`).
    tag: String,
    dir: &'a Path,
}

/// Step 5 for one FMU: every platform saves the state (the bytes must equal the native ones);
/// each state is resumed natively and on every other platform, compared with the native resume.
fn check_state(native: &Runner, all: &[Runner], run: &StateRun) -> Vec<Finding> {
    let mut out = Vec::new();
    let (model, version, tag) = (run.model, run.version, &run.tag);
    let file = |name: String| run.dir.join(name);
    let path = |p: &Path| p.display().to_string();
    let fmu = path(run.fmu);
    let reference = file(format!("state-{tag}-uninterrupted.csv"));
    let stop = run.step * (run.before + run.after) as f64;
    let full = native.run(&args(&[
        &"simulate",
        &fmu,
        &"--stop",
        &stop,
        &"--step",
        &run.step,
        &"--out",
        &path(&reference),
    ]));
    if let Err(e) = full {
        out.push(finding(
            &format!("state {model} ({version})"),
            "native",
            false,
            e,
        ));
        return out;
    }
    let resume_args = |state: &Path, csv: &Path| {
        args(&[
            &"state",
            &"resume",
            &fmu,
            &path(state),
            &"--from-step",
            &run.before,
            &"--step",
            &run.step,
            &"--steps",
            &run.after,
            &"--out",
            &path(csv),
        ])
    };
    let state_of = |r: &Runner| file(format!("state-{tag}-{}.bin", r.platform.triple));
    let saves: Vec<_> = all
        .iter()
        .map(|r| {
            let out = path(&state_of(r));
            let a = args(&[
                &"state",
                &"save",
                &fmu,
                &"--step",
                &run.step,
                &"--steps",
                &run.before,
                &"--out",
                &out,
            ]);
            (r, a)
        })
        .collect();
    let saved = run_all(&saves);
    let native_state = std::fs::read(state_of(native)).ok();
    for (saver, result) in all.iter().zip(saved) {
        let state = state_of(saver);
        if let Err(e) = result {
            let check = format!("state {model} ({version}) saved");
            out.push(finding(&check, saver.platform.triple, false, e));
            continue;
        }
        if saver.platform != native.platform {
            let same = std::fs::read(&state).ok() == native_state;
            out.push(finding(
                &format!("state {model} ({version}) serialized: same bytes as native"),
                saver.platform.triple,
                same,
                if same {
                    "identical"
                } else {
                    "the bytes differ"
                }
                .to_string(),
            ));
        }
        // The native continuation of this state is what every platform must repeat.
        let native_csv = file(format!(
            "state-{tag}-{}-to-{}.csv",
            saver.platform.triple, native.platform.triple
        ));
        if let Err(e) = native.run(&resume_args(&state, &native_csv)) {
            let pair = format!("{}-to-native", saver.platform.triple);
            out.push(finding(
                &format!("state {model} ({version}) resumed"),
                &pair,
                false,
                e,
            ));
            continue;
        }
        if saver.platform == native.platform {
            // Continuation in a fresh instance against the uninterrupted run: the resume
            // repeats the simulation's calls, so everything must be equal to the bit.
            let c = compare::result_files(&reference, &native_csv);
            let check = format!(
                "state {model} ({version}) restored in a fresh instance vs uninterrupted (bit for bit)"
            );
            out.push(match c {
                Ok(c) => finding(&check, "native", c.passed_within(0.0, 0.0), c.summary()),
                Err(e) => finding(&check, "native", false, e),
            });
        }
        let resumers: Vec<&Runner> = all
            .iter()
            .filter(|r| r.platform != native.platform)
            .collect();
        let pair = |r: &Runner| format!("{}-to-{}", saver.platform.triple, r.platform.triple);
        let csv = |r: &Runner| file(format!("state-{tag}-{}.csv", pair(r)));
        let runs: Vec<_> = resumers
            .iter()
            .map(|r| (*r, resume_args(&state, &csv(r))))
            .collect();
        let check = format!("state {model} ({version}) saved, resumed: equal to the native resume");
        for (resumer, result) in resumers.iter().zip(run_all(&runs)) {
            let pair = pair(resumer);
            match result {
                Ok(_) => out.push(compared(
                    &check,
                    &pair,
                    compare::result_files(&native_csv, &csv(resumer)),
                    &file(format!("compare-state-{tag}-{pair}.csv")),
                )),
                Err(e) => out.push(finding(&check, &pair, false, e)),
            }
        }
    }
    out
}

/// The findings as a Markdown table.
pub fn report(findings: &[Finding]) -> String {
    let failed = findings.iter().filter(|f| !f.pass).count();
    let mut s = format!(
        "# Platform checks\n\nGenerated by `harness check-platforms`. {} checks, {failed} failed.\n\n\
         | check | platform | pass | detail |\n|---|---|---|---|\n",
        findings.len()
    );
    for f in findings {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            f.check.replace('|', "\\|"),
            f.platform,
            if f.pass { "yes" } else { "NO" },
            f.detail.replace('|', "\\|").replace('\n', " ")
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn a_segfault_is_told_from_other_ends() {
        use std::os::unix::process::ExitStatusExt;
        use std::process::ExitStatus;
        // Raw wait statuses: killed by signal 11 (with and without a core), by 6, exit 1.
        assert!(died_of_segv(&ExitStatus::from_raw(11)));
        assert!(died_of_segv(&ExitStatus::from_raw(11 | 0x80)));
        assert!(!died_of_segv(&ExitStatus::from_raw(6)));
        assert!(!died_of_segv(&ExitStatus::from_raw(1 << 8)));
    }

    #[test]
    fn the_runners_start_the_platforms_harness() {
        let wine = Runner {
            platform: X86_64_WINDOWS,
            exe: "h.exe".into(),
            c_fmus: Some("c".into()),
            wine_prefix: Some("p".into()),
        };
        let cmd = wine.command(&["verify"]);
        let args: Vec<_> = cmd.get_args().collect();
        assert_eq!(args, ["h.exe", "verify"]);
        assert!(
            cmd.get_envs()
                .any(|(k, v)| k == "WINEPREFIX" && v == Some("p".as_ref()))
        );
        assert!(cmd.get_envs().any(|(k, _)| k == crate::c_fmu::PREBUILT_ENV));
        let arm = Runner {
            platform: AARCH64_LINUX,
            exe: "h".into(),
            c_fmus: None,
            wine_prefix: None,
        };
        let args: Vec<_> = arm
            .command(&["verify"])
            .get_args()
            .map(|a| a.to_string_lossy().into_owned())
            .collect();
        assert_eq!(args, ["-L", "/usr/aarch64-linux-gnu", "h", "verify"]);
    }

    #[test]
    fn the_report_counts_failures() {
        let r = report(&[
            finding("a", "x", true, "fine".into()),
            finding("b|c", "y", false, "bad\nline".into()),
        ]);
        assert!(r.contains("2 checks, 1 failed."));
        assert!(r.contains("| b\\|c | y | NO | bad line |"));
    }
}

//! Each sequence in a child process: the parent starts this executable with the hidden
//! `fuzz-child` command (an unpacked FMU, seed and index), with a wall-clock limit; the child
//! limits its own address space, runs the sequence and streams its trace on stdout, so that
//! after a signal or a kill the parent still has every call up to the last.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use super::generator::{ModelInfo, sequence_seed};
use super::report::Class;
use super::sequence::{self, Line};
use super::session::{self, Setup};
use crate::import::{FmiVersion, ModelDescription};
use crate::isolate::{signal_name, signal_of};

/// The prefix of the info line of a check that could not run.
const SKIPPED: &str = "skipped: ";

/// What one child does.
#[derive(Debug, Clone, PartialEq)]
pub struct ChildArgs {
    /// The unpacked FMU.
    pub dir: PathBuf,
    pub seed: u64,
    pub index: u64,
    /// A serialized state of another FMU.
    pub foreign: Option<PathBuf>,
    /// Run the continuation check instead of a sequence.
    pub continuation: bool,
    /// Write a serialized state of this FMU to the file (the others' foreign state).
    pub emit_state: Option<PathBuf>,
    /// With `continuation`: write the states and the uninterrupted values to this file.
    pub exchange: Option<PathBuf>,
    /// Restore the states of an exchange file in this fresh process and compare.
    pub resume: Option<PathBuf>,
    /// Address-space limit of the child in MiB (0: none).
    pub memory_mb: u64,
}

impl ChildArgs {
    /// The command-line arguments that make a child do this.
    pub fn to_args(&self) -> Vec<std::ffi::OsString> {
        let mut a: Vec<std::ffi::OsString> = vec![
            "fuzz-child".into(),
            "--dir".into(),
            self.dir.clone().into(),
            "--seed".into(),
            self.seed.to_string().into(),
            "--index".into(),
            self.index.to_string().into(),
            "--memory-mb".into(),
            self.memory_mb.to_string().into(),
        ];
        if let Some(f) = &self.foreign {
            a.push("--foreign".into());
            a.push(f.clone().into());
        }
        if self.continuation {
            a.push("--continuation".into());
        }
        for (flag, p) in [
            ("--emit-state", &self.emit_state),
            ("--exchange", &self.exchange),
            ("--resume", &self.resume),
        ] {
            if let Some(p) = p {
                a.push(flag.into());
                a.push(p.clone().into());
            }
        }
        a
    }
}

/// The model and the session setup of an unpacked FMU.
pub fn load(dir: &Path, foreign: Vec<u8>, echo: bool) -> Result<(ModelInfo, Setup), String> {
    let xml_path = dir.join("modelDescription.xml");
    let xml = std::fs::read_to_string(&xml_path)
        .map_err(|e| format!("cannot read {}: {e}", xml_path.display()))?;
    let d = ModelDescription::parse(&xml).map_err(|e| format!("{}: {e:?}", xml_path.display()))?;
    let model = ModelInfo::from_description(&d);
    let identifier = d
        .co_simulation
        .as_ref()
        .map(|c| c.model_identifier.clone())
        .or_else(|| d.model_exchange_identifier.clone())
        .ok_or("the FMU has neither Co-Simulation nor Model Exchange")?;
    let host = crate::import::HOST;
    let binary = dir
        .join("binaries")
        .join(host.dir(d.fmi == FmiVersion::Fmi3))
        .join(format!("{identifier}.{}", host.extension));
    let resources = dir.join("resources");
    let mut resource_path = resources.to_string_lossy().into_owned();
    resource_path.push(std::path::MAIN_SEPARATOR);
    let inputs = model
        .of(super::call::Ty::Float64)
        .filter(|v| v.causality == crate::import::Causality::Input)
        .map(|v| v.vr)
        .collect();
    let setup = Setup {
        binary,
        resource_uri: crate::import::file_uri(&resources),
        resource_path,
        token: model.token.clone(),
        foreign,
        echo,
        outputs: model.real_outputs(),
        inputs,
        step: model.step,
    };
    Ok((model, setup))
}

/// A line of the trace as the child writes it: a tag, a space, one line of text.
fn encode(line: &Line) -> String {
    let one = |s: &str| s.replace(['\n', '\r'], " / ");
    match line {
        Line::Info(s) => format!("I {}", one(s)),
        Line::Call(s) => format!("C {}", one(s)),
        Line::Ret(s) => format!("R {}", one(s)),
        Line::Check(s) => format!("K {}", one(s)),
        Line::Log(s) => format!("L {}", one(s)),
        Line::Finding(c, s) => format!("F {}\t{}", c.label(), one(s)),
    }
}

/// Limits the address space of this process, so that an allocation of a size a caller
/// controls fails (and aborts) instead of filling the machine.
#[cfg(unix)]
pub(super) fn limit_memory(mb: u64) -> Result<(), String> {
    if mb == 0 {
        return Ok(());
    }
    let bytes = mb.saturating_mul(1 << 20) as libc::rlim_t;
    let limit = libc::rlimit {
        rlim_cur: bytes,
        rlim_max: bytes,
    };
    // SAFETY: setrlimit reads the struct passed by reference during the call only.
    let r = unsafe { libc::setrlimit(libc::RLIMIT_AS, &limit) };
    if r == 0 {
        Ok(())
    } else {
        Err(format!("setrlimit(RLIMIT_AS, {mb} MiB) failed"))
    }
}

#[cfg(not(unix))]
pub(super) fn limit_memory(_mb: u64) -> Result<(), String> {
    Ok(())
}

/// The child's side: run what `args` says, streaming the trace on stdout.
pub fn child_main(args: &ChildArgs) -> Result<(), String> {
    limit_memory(args.memory_mb)?;
    let foreign = match &args.foreign {
        Some(p) => std::fs::read(p).map_err(|e| format!("cannot read {}: {e}", p.display()))?,
        None => Vec::new(),
    };
    let (model, setup) = load(&args.dir, foreign, false)?;
    let stdout = std::io::stdout();
    let mut lock = stdout.lock();
    let mut out = |line: Line| {
        // Line-buffered: each line reaches the parent before the next call.
        let _ = writeln!(lock, "{}", encode(&line));
    };
    if let Some(path) = &args.emit_state {
        let mut s = session::open(model.version, setup)?;
        let bytes = sequence::emit_state(&model, s.as_mut())?;
        std::fs::write(path, bytes).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    } else if args.continuation {
        let version = model.version;
        let open = || session::open(version, setup.clone());
        match sequence::continuation(&model, &open, &mut out) {
            Ok((Some((class, detail)), _)) => out(Line::Finding(class, detail)),
            Ok((None, exchange)) => {
                if let Some(p) = &args.exchange {
                    std::fs::write(p, exchange.to_bytes())
                        .map_err(|e| format!("cannot write {}: {e}", p.display()))?;
                }
            }
            // Not a finding: the check needs calls the FMU refused (reported as skipped).
            Err(e) => out(Line::Info(format!("{SKIPPED}{e}"))),
        }
    } else if let Some(p) = &args.resume {
        let bytes = std::fs::read(p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
        let exchange = sequence::Exchange::from_bytes(&bytes)
            .ok_or_else(|| format!("{} is not an exchange file", p.display()))?;
        let mut s = session::open(model.version, setup)?;
        match sequence::resume(&model, s.as_mut(), &exchange, &mut out) {
            Ok(Some((class, detail))) => out(Line::Finding(class, detail)),
            Ok(None) => {}
            Err(e) => out(Line::Info(format!("{SKIPPED}{e}"))),
        }
    } else {
        let mut s = session::open(model.version, setup)?;
        let seed = sequence_seed(args.seed, args.index);
        // The findings are in the trace.
        let _ = sequence::run_sequence(&model, s.as_mut(), seed, &mut out);
    }
    out(Line::Info("end".into()));
    let _ = lock.flush();
    Ok(())
}

/// What the parent saw of a child.
#[derive(Debug, Clone, PartialEq)]
pub struct ChildReport {
    /// What the sequence was.
    pub what: String,
    /// The calls, each with its result and the judge's checks.
    pub calls: Vec<String>,
    /// Each finding with the calls up to it.
    pub findings: Vec<(Class, String, Vec<String>)>,
    /// The child could not run (load error, bad arguments): not a finding.
    pub error: Option<String>,
    /// The check could not run, and why.
    pub skipped: Option<String>,
}

/// Parses the trace of a child; `end` is whether it finished.
fn parse(stdout: &str) -> (ChildReport, bool) {
    let mut r = ChildReport {
        what: String::new(),
        calls: Vec::new(),
        findings: Vec::new(),
        error: None,
        skipped: None,
    };
    let mut ended = false;
    let mut made = 0;
    for line in stdout.lines() {
        let (tag, text) = line.split_at(line.len().min(2));
        match tag.trim() {
            "I" if text == "end" => ended = true,
            "I" if text.starts_with(SKIPPED) => r.skipped = Some(text[SKIPPED.len()..].to_string()),
            "I" => r.what = text.to_string(),
            "C" => {
                made += 1;
                r.calls.push(format!("{made:>3} {text}"));
            }
            "R" => {
                if let Some(last) = r.calls.last_mut() {
                    last.push_str(" -> ");
                    last.push_str(text);
                }
            }
            "K" => r.calls.push(format!("    check: {text}")),
            "F" => {
                let (class, detail) = text.split_once('\t').unwrap_or((text, ""));
                if let Some(c) = Class::from_label(class) {
                    r.findings.push((c, detail.to_string(), r.calls.clone()));
                }
            }
            _ => {}
        }
    }
    (r, ended)
}

/// Runs a child with a wall-clock limit. A child killed by a signal or ending without its
/// end line is a crash; one still running at the limit is killed and is a hang.
pub fn run_child(exe: &Path, args: &ChildArgs, timeout: Duration) -> ChildReport {
    let started = Command::new(exe)
        .args(args.to_args())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn();
    let mut child = match started {
        Ok(c) => c,
        Err(e) => {
            return ChildReport {
                what: String::new(),
                calls: Vec::new(),
                findings: Vec::new(),
                error: Some(format!("cannot start {}: {e}", exe.display())),
                skipped: None,
            };
        }
    };
    let reader = |pipe: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut text = String::new();
            if let Some(mut p) = pipe {
                let mut bytes = Vec::new();
                let _ = p.read_to_end(&mut bytes);
                text = String::from_utf8_lossy(&bytes).into_owned();
            }
            text
        })
    };
    let out = reader(
        child
            .stdout
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    let err = reader(
        child
            .stderr
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    let begin = Instant::now();
    let mut pause = Duration::from_micros(200);
    let mut timed_out = false;
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break Some(s),
            Ok(None) if begin.elapsed() >= timeout => {
                let _ = child.kill();
                timed_out = true;
                break child.wait().ok();
            }
            Ok(None) => {
                std::thread::sleep(pause);
                pause = (pause * 2).min(Duration::from_millis(5));
            }
            Err(_) => break None,
        }
    };
    let stdout = out.join().unwrap_or_default();
    let stderr = err.join().unwrap_or_default();
    let (mut report, ended) = parse(&stdout);
    let last_call = report
        .calls
        .iter()
        .rev()
        .find(|c| !c.starts_with("    "))
        .map(|c| c.trim().to_string())
        .unwrap_or_default();
    let tail: String = {
        let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
        lines[lines.len().saturating_sub(3)..].join(" / ")
    };
    if timed_out {
        let detail = format!(
            "no answer within {:.0} s (killed) in: {last_call}",
            timeout.as_secs_f64()
        );
        report
            .findings
            .push((Class::Hang, detail, report.calls.clone()));
    } else if !ended {
        let how = match status {
            Some(s) => match signal_of(&s) {
                Some(sig) => format!("killed by {} ({sig})", signal_name(sig)),
                None if s.success() => "ended without finishing its trace".to_string(),
                None => format!("exited with {s}"),
            },
            None => "vanished".to_string(),
        };
        if report.calls.is_empty() && report.findings.is_empty() && stderr.contains("error:") {
            report.error = Some(tail);
        } else {
            let detail = format!(
                "the process was {how} in: {last_call}{}",
                if tail.is_empty() {
                    String::new()
                } else {
                    format!("; stderr: {tail}")
                }
            );
            report
                .findings
                .push((Class::Crash, detail, report.calls.clone()));
        }
    } else if status.is_some_and(|s| !s.success()) {
        report.error = Some(tail);
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_trace_parses_back() {
        let lines = [
            Line::Info("M Co-Simulation, 3 calls".into()),
            Line::Call("fmi2Instantiate(x)".into()),
            Line::Log("a\nb".into()),
            Line::Ret("instance".into()),
            Line::Check("fmi2GetReal -> OK".into()),
            Line::Finding(Class::WrongState, "d\te".into()),
            Line::Info("end".into()),
        ];
        let text: String = lines.iter().map(|l| encode(l) + "\n").collect();
        let (r, ended) = parse(&text);
        assert!(ended);
        assert_eq!(r.what, "M Co-Simulation, 3 calls");
        assert_eq!(r.calls[0], "  1 fmi2Instantiate(x) -> instance");
        assert_eq!(r.calls[1], "    check: fmi2GetReal -> OK");
        assert_eq!(r.findings.len(), 1);
        assert_eq!(r.findings[0].0, Class::WrongState);
        assert_eq!(r.findings[0].1, "d\te");
        assert_eq!(r.findings[0].2.len(), 2);
        let (r, ended) = parse("I x\nC call\n");
        assert!(!ended);
        assert_eq!(r.calls, vec!["  1 call".to_string()]);
    }

    #[test]
    fn arguments_name_everything() {
        let a = ChildArgs {
            dir: "/d".into(),
            seed: 5,
            index: 9,
            foreign: Some("/f".into()),
            continuation: true,
            emit_state: None,
            exchange: None,
            resume: None,
            memory_mb: 100,
        };
        let args: Vec<String> = a
            .to_args()
            .into_iter()
            .map(|s| s.to_string_lossy().into_owned())
            .collect();
        assert_eq!(
            args,
            [
                "fuzz-child",
                "--dir",
                "/d",
                "--seed",
                "5",
                "--index",
                "9",
                "--memory-mb",
                "100",
                "--foreign",
                "/f",
                "--continuation"
            ]
        );
    }
}

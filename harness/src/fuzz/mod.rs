//! `harness fuzz`: random FMI 2.0 and 3.0 call sequences (Model Exchange and Co-Simulation,
//! extreme values, wrong states, foreign and corrupt FMU states) through the C ABI of FMUs,
//! each in a child process with a time and memory limit, judged against the standard's state
//! machines ([`judge`]) and the project's rules (no crash, no hang, finite or not OK,
//! bit-identical continuation of a restored state).
//!
//! The parent unpacks each FMU once, has each one serialize a state (the others' foreign
//! state), then runs the continuation check and the sequences in a pool of children. A seed
//! and an index name a sequence: `harness fuzz --seed S --index I FMU` re-runs it in-process
//! with its call trace.

mod call;
mod child;
mod fmi2;
mod fmi3;
mod generator;
mod judge;
mod plumbing;
mod report;
mod sequence;
mod session;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

pub use child::{ChildArgs, child_main};
pub use report::{Class, Finding};

use crate::import::{FmiVersion, Fmu};
use generator::sequence_seed;
use sequence::Line;

/// The options of `harness fuzz`.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// FMUs or directories (their `*.fmu` and `fmi3/*.fmu`); empty: target/fmus and
    /// target/fmus/fmi3.
    pub fmus: Vec<PathBuf>,
    /// Sequences in all, dealt to the FMUs in turn (sequence `i` to FMU `i mod n`).
    pub sequences: u64,
    pub seed: u64,
    pub timeout: Duration,
    pub jobs: usize,
    /// Address-space limit of each child in MiB.
    pub memory_mb: u64,
    /// Re-run one sequence (`index`, default 0) or the continuation check in-process with its
    /// trace.
    pub replay: bool,
    pub index: Option<u64>,
    /// The FMU whose serialized state is the foreign one (replay; a run takes the next FMU).
    pub foreign: Option<PathBuf>,
    /// Run (or with `replay`, re-run) the continuation check.
    pub continuation: bool,
    /// List every finding, not only the first of each class and FMU.
    pub all: bool,
}

/// One FMU of a run, unpacked once.
struct Target {
    path: PathBuf,
    // Keeps the unpacked directory alive.
    fmu: Fmu,
    label: String,
}

impl Target {
    fn open(path: &Path) -> Result<Target, String> {
        let fmu = Fmu::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let version = match fmu.fmi_version() {
            FmiVersion::Fmi2 => "FMI 2.0",
            FmiVersion::Fmi3 => "FMI 3.0",
        };
        let label = format!("{} {version}", fmu.description().model_name);
        Ok(Target {
            path: path.to_path_buf(),
            fmu,
            label,
        })
    }

    fn dir(&self) -> &Path {
        self.fmu.unpacked_dir()
    }
}

/// The FMUs named (directories expanded), or the packaged ones.
fn fmu_paths(given: &[PathBuf]) -> Vec<PathBuf> {
    let root = crate::package::workspace_root();
    let out = crate::package::output_dir(&root, false);
    let dirs: Vec<PathBuf> = if given.is_empty() {
        vec![out]
    } else {
        Vec::new()
    };
    let mut paths = Vec::new();
    for p in given.iter().chain(&dirs) {
        if p.is_dir() {
            paths.extend(crate::platforms::fmus_in(p));
            paths.extend(crate::platforms::fmus_in(&crate::package::fmi3_dir(p)));
        } else {
            paths.push(p.clone());
        }
    }
    paths
}

fn replay_command(
    opts: &Options,
    target: &Target,
    index: Option<u64>,
    foreign: Option<&Path>,
) -> String {
    let mut s = format!("harness fuzz --seed {}", opts.seed);
    match index {
        Some(i) => s.push_str(&format!(" --index {i}")),
        None => s.push_str(" --continuation"),
    }
    if let Some(f) = foreign {
        s.push_str(&format!(" --foreign {}", f.display()));
    }
    s.push_str(&format!(" {}", target.path.display()));
    s
}

/// What a job of the pool gives.
enum JobResult {
    Found(Vec<Finding>),
    Skipped(String),
    Error(String),
}

/// What the pool runs.
#[derive(Debug, Clone, Copy)]
enum Job {
    EmitState(usize),
    Continuation(usize),
    Sequence(u64),
}

/// Runs `harness fuzz`: prints the progress on stderr, the summary on stdout, and returns the
/// findings.
pub fn run(opts: &Options) -> Result<Vec<Finding>, String> {
    let paths = fmu_paths(&opts.fmus);
    if paths.is_empty() {
        return Err("no FMUs to fuzz (run `harness package` first, or name FMUs)".into());
    }
    if opts.replay || opts.index.is_some() {
        if paths.len() != 1 {
            return Err("a replay takes exactly one FMU".into());
        }
        return replay(opts, &paths[0]);
    }
    let targets = paths
        .iter()
        .map(|p| Target::open(p))
        .collect::<Result<Vec<_>, String>>()?;
    let exe =
        std::env::current_exe().map_err(|e| format!("cannot find the harness executable: {e}"))?;
    let scratch = std::env::temp_dir().join(format!("harness-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&scratch)
        .map_err(|e| format!("cannot create {}: {e}", scratch.display()))?;
    let state_file = |i: usize| scratch.join(format!("state-{i}.bin"));
    let args = |target: usize, index: u64| ChildArgs {
        dir: targets[target].dir().to_path_buf(),
        seed: opts.seed,
        index,
        foreign: None,
        continuation: false,
        emit_state: None,
        exchange: None,
        resume: None,
        memory_mb: opts.memory_mb,
    };
    let begin = Instant::now();
    // Phase 1: every FMU serializes a state; FMU i gets FMU i+1's as its foreign one.
    let emit: Vec<Job> = (0..targets.len()).map(Job::EmitState).collect();
    pool::<()>(&emit, opts.jobs, "states", |job| {
        if let Job::EmitState(t) = job {
            let mut a = args(t, 0);
            a.emit_state = Some(state_file(t));
            let _ = child::run_child(&exe, &a, opts.timeout);
        }
        None
    });
    let foreign_of = |t: usize| -> Option<usize> {
        let n = targets.len();
        let other = (t + 1) % n;
        (n > 1 && state_file(other).is_file()).then_some(other)
    };
    // Phase 2: the continuation checks and the sequences.
    let mut jobs: Vec<Job> = Vec::new();
    if opts.continuation {
        jobs.extend((0..targets.len()).map(Job::Continuation));
    }
    jobs.extend((0..opts.sequences).map(Job::Sequence));
    let n = targets.len() as u64;
    let findings = pool(&jobs, opts.jobs, "sequences", |job| {
        let (t, index, continuation) = match job {
            Job::Continuation(t) => (t, None, true),
            Job::Sequence(i) => ((i % n) as usize, Some(i), false),
            Job::EmitState(_) => return None,
        };
        let mut a = args(t, index.unwrap_or(0));
        a.continuation = continuation;
        let foreign = foreign_of(t);
        a.foreign = foreign.map(state_file);
        let exchange = scratch.join(format!("exchange-{t}.bin"));
        if continuation {
            a.exchange = Some(exchange.clone());
        }
        let mut report = child::run_child(&exe, &a, opts.timeout);
        if continuation
            && report.findings.is_empty()
            && report.skipped.is_none()
            && exchange.is_file()
        {
            // The restore again, in a process of its own.
            let mut b = args(t, 0);
            b.resume = Some(exchange);
            report = child::run_child(&exe, &b, opts.timeout);
        }
        if let Some(e) = report.error {
            return Some(JobResult::Error(format!(
                "{}: {e}",
                targets[t].path.display()
            )));
        }
        if let Some(why) = report.skipped {
            return Some(JobResult::Skipped(format!(
                "{}: continuation check not run: {why}",
                targets[t].label
            )));
        }
        if report.findings.is_empty() {
            return None;
        }
        let replay = replay_command(
            opts,
            &targets[t],
            index,
            foreign.map(|o| targets[o].path.as_path()),
        );
        let found = report
            .findings
            .into_iter()
            .map(|(class, detail, calls)| Finding {
                class,
                fmu: targets[t].label.clone(),
                what: report.what.clone(),
                seed: opts.seed,
                index,
                detail,
                calls,
                replay: replay.clone(),
            })
            .collect();
        Some(JobResult::Found(found))
    });
    let _ = std::fs::remove_dir_all(&scratch);
    let elapsed = begin.elapsed().as_secs_f64();
    let mut errors = Vec::new();
    let mut found = Vec::new();
    let mut skipped = Vec::new();
    for r in findings {
        match r {
            JobResult::Found(f) => found.extend(f),
            JobResult::Skipped(s) => skipped.push(s),
            JobResult::Error(e) => errors.push(e),
        }
    }
    eprintln!(
        "fuzz: {} sequences and {} continuation checks on {} FMUs in {elapsed:.1} s ({:.1} sequences/s, {} jobs)",
        opts.sequences,
        if opts.continuation { targets.len() } else { 0 },
        targets.len(),
        opts.sequences as f64 / elapsed.max(1e-9),
        opts.jobs
    );
    if let Some(e) = errors.first() {
        return Err(format!(
            "{} children could not run; first: {e}",
            errors.len()
        ));
    }
    println!(
        "fuzz: seed {}, {} sequences on {} FMUs: {}",
        opts.seed,
        opts.sequences,
        targets.len(),
        report::totals(&found)
    );
    print!("{}", report::summary(&found));
    for s in &skipped {
        println!("note: {s}");
    }
    if opts.all && !found.is_empty() {
        println!("\nall findings:");
        print!("{}", report::list(&found));
    }
    Ok(found)
}

/// Runs `jobs` on `workers` threads; the results come back in the order of `jobs` (so that
/// the report does not depend on which child finished first).
fn pool<T: Send>(
    jobs: &[Job],
    workers: usize,
    what: &str,
    work: impl Fn(Job) -> Option<T> + Sync,
) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<(usize, T)>> = Mutex::new(Vec::new());
    let begin = Instant::now();
    let last_print = Mutex::new(Instant::now());
    let terminal = std::io::stderr().is_terminal();
    std::thread::scope(|scope| {
        for _ in 0..workers.max(1) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&job) = jobs.get(i) else { break };
                    if let Some(r) = work(job) {
                        results
                            .lock()
                            .unwrap_or_else(|p| p.into_inner())
                            .push((i, r));
                    }
                    let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                    let mut last = last_print.lock().unwrap_or_else(|p| p.into_inner());
                    // A log (CI) gets a line every 10 s, a terminal a running count.
                    let every = if terminal {
                        Duration::from_millis(500)
                    } else {
                        Duration::from_secs(10)
                    };
                    if last.elapsed() > every || d == jobs.len() {
                        *last = Instant::now();
                        let found = results.lock().map(|r| r.len()).unwrap_or(0);
                        let line = format!(
                            "fuzz: {what} {d}/{} ({found} results), {:.0} s",
                            jobs.len(),
                            begin.elapsed().as_secs_f64()
                        );
                        if terminal {
                            eprint!("\r{line}   ");
                        } else {
                            eprintln!("{line}");
                        }
                    }
                }
            });
        }
    });
    if terminal && !jobs.is_empty() {
        eprintln!();
    }
    let mut r = results.into_inner().unwrap_or_else(|p| p.into_inner());
    r.sort_by_key(|(i, _)| *i);
    r.into_iter().map(|(_, t)| t).collect()
}

/// Re-runs one sequence (or the continuation check) in this process, printing every call,
/// what it returned, the FMU's messages and the judge's reads.
fn replay(opts: &Options, path: &Path) -> Result<Vec<Finding>, String> {
    // The children's limit, so that an allocation fails here as it did there.
    child::limit_memory(opts.memory_mb)?;
    let target = Target::open(path)?;
    let foreign = match &opts.foreign {
        Some(other) => {
            let t = Target::open(other)?;
            let (model, setup) = child::load(t.dir(), Vec::new(), false)?;
            let mut s = session::open(model.version, setup)?;
            sequence::emit_state(&model, s.as_mut())?
        }
        None => Vec::new(),
    };
    let (model, setup) = child::load(target.dir(), foreign, false)?;
    let mut calls = Vec::new();
    let mut print = |line: Line| {
        let text = match &line {
            Line::Info(s) => format!("# {s}"),
            Line::Call(s) => {
                calls.push(s.clone());
                format!("{:>4} {s}", calls.len())
            }
            Line::Ret(s) => format!("       -> {s}"),
            Line::Check(s) => format!("       check: {s}"),
            Line::Log(s) => format!("       log: {s}"),
            Line::Finding(c, s) => format!("FINDING {}: {s}", c.label()),
        };
        println!("{text}");
    };
    let index = opts.index.unwrap_or(0);
    let found = if opts.continuation {
        let version = model.version;
        let open = || session::open(version, setup.clone());
        let (mut verdict, exchange) = sequence::continuation(&model, &open, &mut print)?;
        if verdict.is_none() {
            // The restore in a fresh process: a child, whose trace is printed here.
            let file = std::env::temp_dir()
                .join(format!("harness-fuzz-replay-{}.bin", std::process::id()));
            std::fs::write(&file, exchange.to_bytes())
                .map_err(|e| format!("cannot write {}: {e}", file.display()))?;
            let exe = std::env::current_exe()
                .map_err(|e| format!("cannot find the harness executable: {e}"))?;
            let args = ChildArgs {
                dir: target.dir().to_path_buf(),
                seed: opts.seed,
                index: 0,
                foreign: None,
                continuation: false,
                emit_state: None,
                exchange: None,
                resume: Some(file.clone()),
                memory_mb: opts.memory_mb,
            };
            let report = child::run_child(&exe, &args, opts.timeout);
            let _ = std::fs::remove_file(&file);
            for c in &report.calls {
                println!("   (fresh process) {}", c.trim_start());
            }
            if let Some(why) = &report.skipped {
                println!("# the restore in a fresh process did not run: {why}");
            }
            verdict = report.findings.into_iter().next().map(|(c, d, _)| (c, d));
        }
        if let Some((class, detail)) = &verdict {
            print(Line::Finding(*class, detail.clone()));
        }
        verdict.into_iter().collect()
    } else {
        let mut s = session::open(model.version, setup)?;
        sequence::run_sequence(
            &model,
            s.as_mut(),
            sequence_seed(opts.seed, index),
            &mut print,
        )
    };
    if found.is_empty() {
        println!("no finding");
    }
    Ok(found
        .into_iter()
        .map(|(class, detail)| Finding {
            class,
            fmu: target.label.clone(),
            what: String::new(),
            seed: opts.seed,
            index: (!opts.continuation).then_some(index),
            detail,
            calls: calls.clone(),
            replay: String::new(),
        })
        .collect())
}

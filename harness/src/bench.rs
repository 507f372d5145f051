//! `harness bench`: the cost of one fmi2DoStep of each FMU, timed from a small C host (built
//! here with the system C compiler), through the harness's importer and through fmpy, next to
//! a hand-written C ViscoElasticJoint (the anchor); the whole-throw step of the Thrower; the
//! thrower's stiffness sweep.

use crate::registry::Excite;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::import::{Fmu, InstanceOptions};
use crate::simulate::step_count;

/// The steps of a measurement are taken in this many rounds and the median round counts, in
/// the C host, the importer and the fmpy loop alike.
pub const ROUNDS: usize = 5;

/// The communication steps every FMU is timed at.
pub const STEPS: [f64; 2] = [1e-3, 1e-2];

/// The whole-throw step: one `doStep(0, THROW)` of the Thrower covers a throw at the defaults.
pub const THROW: f64 = 0.5;

/// The median of `v` (the mean of the middle two for an even count); NaN for none.
pub fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// Source of the C host.
pub const HOST_C: &str = include_str!("bench_host.c");

/// The compiled C host and the C anchor FMU, in `dir`.
#[derive(Debug, Clone)]
pub struct Tools {
    pub host: PathBuf,
    /// ViscoElasticJoint written by hand in C, compiled at `-O2` ([`crate::c_fmu`]).
    pub anchor: PathBuf,
}

/// Compiles the C host and the anchor FMU into `dir` with the system C compiler.
pub fn build_tools(dir: &Path) -> Result<Tools, String> {
    let host =
        crate::c_fmu::compile_program(dir, "bench_host.c", HOST_C, "bench_host", &["-ldl", "-lm"])?;
    let anchor = crate::c_fmu::build_viscoelastic_joint_c(dir, "ViscoElasticJointC.fmu")?;
    Ok(Tools { host, anchor })
}

/// Runs the C host with `args` after the binary, GUID and resource URI of `fmu` (or `-` for
/// the loop without an FMU); returns the per-round figures it prints.
fn run_host(host: &Path, fmu: Option<&Fmu>, args: &[String]) -> Result<Vec<f64>, String> {
    let mut cmd = std::process::Command::new(host);
    match fmu {
        Some(f) => {
            cmd.arg(f.binary_path())
                .arg(&f.description().guid)
                .arg(f.resource_uri());
        }
        None => {
            cmd.args(["-", "-", "-"]);
        }
    }
    let out = cmd
        .args(args)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", host.display()))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(err
            .lines()
            .last()
            .unwrap_or("the C host failed")
            .to_string());
    }
    let rounds: Vec<f64> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| l.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| "the C host printed something else than timings".to_string())?;
    if rounds.is_empty() {
        return Err("the C host printed no timing".into());
    }
    Ok(rounds)
}

/// Steps of one run of `fmu` at step `h`: up to its default stop time (from its start time),
/// where every loop restarts it, so that models whose state runs away over long horizons stay
/// within their intended experiment; `fallback` without a stop time.
fn steps_per_run(fmu: &Fmu, h: f64, fallback: usize) -> usize {
    let e = &fmu.description().default_experiment;
    let start = e.start_time.unwrap_or(0.0);
    e.stop_time
        .map_or(fallback, |stop| step_count(start, stop, h).max(1))
}

/// ns per fmi2DoStep of the FMU at `path` at step `h` from the C host: the median of
/// [`ROUNDS`] rounds of `steps / ROUNDS` calls (the thread's CPU time).
pub fn host_steps(tools: &Tools, path: &Path, h: f64, steps: usize) -> Result<f64, String> {
    host_steps_excited(tools, path, h, steps, &[])
}

/// [`host_steps`] with the model excited as `excite` says.
pub fn host_steps_excited(
    tools: &Tools,
    path: &Path,
    h: f64,
    steps: usize,
    excite: &[Excite],
) -> Result<f64, String> {
    let fmu = Fmu::open(path).map_err(|e| e.to_string())?;
    let round = (steps / ROUNDS).max(1);
    let per_run = steps_per_run(&fmu, h, round);
    let mut args = vec![
        "steps".to_string(),
        format!("{h:?}"),
        round.to_string(),
        ROUNDS.to_string(),
        per_run.to_string(),
    ];
    for x in excite {
        let (name, value, prefix) = match *x {
            Excite::Set(name, value) => (name, value, ""),
            Excite::Moving(name, amplitude) => (name, amplitude, "~"),
        };
        let vr = fmu
            .description()
            .variable(name)
            .ok_or_else(|| format!("{} has no variable {name}", path.display()))?
            .value_reference;
        args.push(format!("{prefix}{vr}={value:?}"));
    }
    Ok(median(&run_host(&tools.host, Some(&fmu), &args)?))
}

/// ns per call of one `fmi2DoStep(0, h)` from a freshly initialized instance, from the C host:
/// the median of [`ROUNDS`] rounds of `reps` calls.
pub fn host_once(tools: &Tools, path: &Path, h: f64, reps: usize) -> Result<f64, String> {
    let fmu = Fmu::open(path).map_err(|e| e.to_string())?;
    let args = [
        "once".to_string(),
        "0.0".to_string(),
        reps.max(1).to_string(),
        ROUNDS.to_string(),
        format!("{h:?}"),
    ];
    Ok(median(&run_host(&tools.host, Some(&fmu), &args)?))
}

/// ns per call of the C host's loop calling an empty function through the same pointer type:
/// its own share of every figure it reports.
pub fn host_loop(tools: &Tools, steps: usize) -> Result<f64, String> {
    let args = [
        "loop".to_string(),
        "0".to_string(),
        (steps / ROUNDS).max(1).to_string(),
        ROUNDS.to_string(),
        "0".to_string(),
    ];
    Ok(median(&run_host(&tools.host, None, &args)?))
}

/// ns per fmi2DoStep through the harness's importer (`harness::import`) at step `h`: the
/// median of [`ROUNDS`] rounds of `steps / ROUNDS` calls (wall-clock time), restarting a run
/// (fmi2Reset, not timed) at the default stop time.
pub fn importer_steps(path: &Path, h: f64, steps: usize) -> Result<f64, String> {
    let fmu = Fmu::open(path).map_err(|e| e.to_string())?;
    let d = fmu.description();
    let start = d.default_experiment.start_time.unwrap_or(0.0);
    let round = (steps / ROUNDS).max(1);
    let per_run = steps_per_run(&fmu, h, round);
    let mut inst = fmu
        .instantiate("bench", InstanceOptions::default())
        .map_err(|e| e.to_string())?;
    let e = |e: crate::import::ImportError| e.to_string();
    let mut rounds = Vec::with_capacity(ROUNDS);
    let mut in_run = per_run;
    let mut first = true;
    for _ in 0..ROUNDS {
        let mut ns = 0.0;
        let mut done = 0;
        while done < round {
            if in_run == per_run {
                if !first {
                    inst.terminate().map_err(e)?;
                    inst.reset().map_err(e)?;
                }
                first = false;
                inst.setup_experiment(d.default_experiment.tolerance, start, None)
                    .map_err(e)?;
                inst.enter_initialization_mode().map_err(e)?;
                inst.exit_initialization_mode().map_err(e)?;
                in_run = 0;
            }
            let n = (round - done).min(per_run - in_run);
            let begin = Instant::now();
            for k in in_run..in_run + n {
                inst.do_step(start + k as f64 * h, h, true).map_err(e)?;
            }
            ns += begin.elapsed().as_nanos() as f64;
            done += n;
            in_run += n;
        }
        rounds.push(ns / round as f64);
    }
    Ok(median(&rounds))
}

/// The same loop through fmpy's `FMU2Slave`, timed in Python: prints ns per doStep.
const FMPY_LOOP: &str = r#"
import sys, time
from fmpy import read_model_description, extract
from fmpy.fmi2 import FMU2Slave
path, steps, h, rounds = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
md = read_model_description(path)
fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                modelIdentifier=md.coSimulation.modelIdentifier, instanceName='bench')
fmu.instantiate()
de = md.defaultExperiment
start = float(de.startTime) if de is not None and de.startTime is not None else 0.0
tol = float(de.tolerance) if de is not None and de.tolerance is not None else None
stop = float(de.stopTime) if de is not None and de.stopTime is not None else None
per_round = max(1, steps // rounds)
per_run = max(1, int(round((stop - start) / h))) if stop is not None else per_round
def start_run(first):
    if not first:
        fmu.terminate()
        fmu.reset()
    fmu.setupExperiment(tolerance=tol, startTime=start)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
start_run(True)
times = []
k = 0
for r in range(rounds):
    spent = 0.0
    done = 0
    while done < per_round:
        if k == per_run:
            start_run(False)
            k = 0
        n = min(per_round - done, per_run - k)
        begin = time.perf_counter()
        for i in range(k, k + n):
            fmu.doStep(currentCommunicationPoint=start + i * h, communicationStepSize=h)
        spent += time.perf_counter() - begin
        k += n
        done += n
    times.append(spent / per_round)
fmu.terminate()
fmu.freeInstance()
times.sort()
print(times[len(times) // 2] * 1e9)
"#;

/// ns per doStep of the same FMU at step `h` stepped from fmpy with `python` (the median of
/// [`ROUNDS`] rounds of `steps / ROUNDS` calls, restarting at the default stop time), or why it
/// could not run.
pub fn bench_fmpy(python: &str, path: &Path, h: f64, steps: usize) -> Result<f64, String> {
    let out = std::process::Command::new(python)
        .args(["-c", FMPY_LOOP])
        .arg(path)
        .arg(steps.max(ROUNDS).to_string())
        .arg(format!("{h:?}"))
        .arg(ROUNDS.to_string())
        .output()
        .map_err(|e| format!("cannot run {python}: {e}"))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let last = err.lines().last().unwrap_or("").to_string();
        return Err(format!("fmpy loop failed: {last}"));
    }
    String::from_utf8_lossy(&out.stdout)
        .trim()
        .parse()
        .map_err(|_| "fmpy loop printed no timing".to_string())
}

/// What `harness bench` is asked to do.
#[derive(Debug, Clone)]
pub struct Options {
    /// doStep calls per FMU and step size from the C host and through the importer.
    pub steps: usize,
    /// doStep calls per FMU and step size through fmpy (`None`: no fmpy loop).
    pub fmpy: Option<(String, usize)>,
    /// Whole throws per round for the Thrower's `doStep(0, THROW)`.
    pub throws: usize,
    /// Run the thrower's stiffness sweep too.
    pub sweep: bool,
}

/// One FMU at one step size.
#[derive(Debug, Clone)]
pub struct Row {
    pub model: String,
    pub h: f64,
    pub host: Result<f64, String>,
    /// `None` for the excited rows (timed from the C host only).
    pub importer: Option<Result<f64, String>>,
    pub fmpy: Option<Result<f64, String>>,
}

/// Name the anchor's row carries.
pub const ANCHOR: &str = "ViscoElasticJoint (C anchor)";

fn cell(v: &Result<f64, String>) -> String {
    match v {
        Ok(ns) => format!("{ns:.1}"),
        Err(_) => "failed".to_string(),
    }
}

fn ratio(a: &Result<f64, String>, b: &Result<f64, String>) -> String {
    match (a, b) {
        (Ok(a), Ok(b)) if *b > 0.0 => format!("{:.2}", a / b),
        _ => "-".to_string(),
    }
}

/// Times every FMU of `fmus` and the anchor at both [`STEPS`], the Thrower's whole throw, and
/// (with `options.sweep`) the thrower sweep; returns the report `harness bench` prints.
pub fn report(fmus: &[PathBuf], scratch: &Path, options: &Options) -> Result<String, String> {
    let tools = build_tools(scratch)?;
    let mut out = String::new();
    let empty = host_loop(&tools, options.steps.max(1_000_000))?;
    out.push_str(&format!(
        "ns per fmi2DoStep, median of {ROUNDS} rounds of {} calls ({} through fmpy); C host: \
         thread CPU time, its own loop and indirect call {empty:.1} ns included; importer and \
         fmpy: wall-clock\n",
        options.steps / ROUNDS,
        options.fmpy.as_ref().map_or(0, |f| f.1) / ROUNDS,
    ));
    out.push_str(&format!(
        "{:<30} {:>6} {:>10} {:>10} {:>10} {:>10} {:>9} {:>9}\n",
        "model", "h [s]", "C host", "importer", "(+import)", "fmpy", "fmpy/C", "/anchor"
    ));
    let mut paths: Vec<(String, PathBuf)> = vec![(ANCHOR.to_string(), tools.anchor.clone())];
    for p in fmus {
        let fmu = Fmu::open(p).map_err(|e| format!("{}: {e}", p.display()))?;
        paths.push((fmu.description().model_name.clone(), p.clone()));
    }
    let mut rows: Vec<Row> = Vec::new();
    for (model, path) in &paths {
        for h in STEPS {
            let host = host_steps(&tools, path, h, options.steps);
            let importer = importer_steps(path, h, options.steps);
            let fmpy = options
                .fmpy
                .as_ref()
                .map(|(python, n)| bench_fmpy(python, path, h, *n));
            rows.push(Row {
                model: model.clone(),
                h,
                host,
                importer: Some(importer),
                fmpy,
            });
        }
        // At their defaults the arm rests and the controller's inputs never change, so their
        // one-entry caches answer nearly every evaluation: the registry says how to move them.
        let motion = crate::registry::ENTRIES
            .iter()
            .flat_map(|e| e.fmus)
            .find(|f| f.model == model)
            .and_then(|f| f.motion);
        if let Some((label, excite)) = motion {
            for h in STEPS {
                rows.push(Row {
                    model: label.to_string(),
                    h,
                    host: host_steps_excited(&tools, path, h, options.steps, excite),
                    importer: None,
                    fmpy: None,
                });
            }
        }
    }
    let anchor = |h: f64| {
        rows.iter()
            .find(|r| r.model == ANCHOR && r.h == h)
            .map_or(Err("no anchor".to_string()), |r| r.host.clone())
    };
    let mut notes = Vec::new();
    for r in &rows {
        let plus = match (&r.importer, &r.host) {
            (Some(Ok(i)), Ok(c)) => format!("{:+.1}", i - c),
            _ => "-".to_string(),
        };
        let (py, py_ratio) = match &r.fmpy {
            Some(f) => (cell(f), ratio(f, &r.host)),
            None => ("-".to_string(), "-".to_string()),
        };
        out.push_str(&format!(
            "{:<30} {:>6} {:>10} {:>10} {:>10} {:>10} {:>9} {:>9}\n",
            r.model,
            format!("{:?}", r.h),
            cell(&r.host),
            r.importer.as_ref().map_or("-".to_string(), cell),
            plus,
            py,
            py_ratio,
            ratio(&r.host, &anchor(r.h)),
        ));
        for (what, v) in [
            ("C host", Some(&r.host)),
            ("importer", r.importer.as_ref()),
            ("fmpy", r.fmpy.as_ref()),
        ] {
            if let Some(Err(e)) = v {
                notes.push(format!("  {} at h = {:?}, {what}: {e}", r.model, r.h));
            }
        }
    }
    for n in notes {
        out.push_str(&n);
        out.push('\n');
    }
    for h in STEPS {
        if let Some(r) = rows
            .iter()
            .find(|r| r.model == "ViscoElasticJoint" && r.h == h)
        {
            out.push_str(&format!(
                "ViscoElasticJoint / hand-written C at h = {h:?}: {} (target <= 1.5)\n",
                ratio(&r.host, &anchor(h))
            ));
        }
    }
    if let Some((_, thrower)) = paths.iter().find(|(m, _)| m == "Thrower") {
        let throw = match host_once(&tools, thrower, THROW, options.throws) {
            Ok(ns) => format!("{:.1} us", ns / 1e3),
            Err(e) => format!("failed: {e}"),
        };
        out.push_str(&format!(
            "Thrower whole throw, one doStep(0, {THROW}) from a fresh initialization, C host, \
             median of {ROUNDS} rounds of {}: {throw}\n",
            options.throws,
        ));
    }
    if options.sweep {
        out.push_str(&thrower_sweep_report(&crate::package::workspace_root())?);
    }
    Ok(out)
}

/// Throughput of the thrower's stiffness sweep: whole throws through the importer, each a fresh
/// instance stepped at [`SWEEP_STEP`](crate::registry::thrower::runs::SWEEP_STEP) until `released`.
#[derive(Debug, Clone)]
pub struct SweepBench {
    pub runs: usize,
    pub threads: usize,
    pub seconds: f64,
    /// fmi2DoStep calls over all runs.
    pub steps: usize,
    /// Instantiate + set parameters + initialize + free, per run (timed separately, one thread).
    pub instantiate_seconds: f64,
    /// The declaration check and GUID token (computed once per process by the FMU, so not part
    /// of each instantiation; reported to show what that cache saves).
    pub description_seconds: f64,
}

impl SweepBench {
    pub fn runs_per_second(&self) -> f64 {
        self.runs as f64 / self.seconds
    }
}

/// Times `points` throws (B = 0, no velocity limit, k log-spaced over 10..1e5 N/m) of the
/// Thrower FMU at `path` on `threads` threads.
pub fn bench_thrower_sweep(
    path: &Path,
    points: usize,
    threads: usize,
) -> Result<SweepBench, String> {
    use crate::registry::thrower::runs::{K_HI, K_LO, SWEEP_STEP, Setup, ThrowerRun, sweep_fmu};
    let fmu = Fmu::open(path).map_err(|e| e.to_string())?;
    let setups: Vec<Setup> = thrower::sweep::log_grid(K_LO, K_HI, points)
        .into_iter()
        .map(|k| Setup::paper(k, 0.0))
        .collect();
    let bar = indicatif::ProgressBar::hidden();
    let begin = Instant::now();
    let samples = sweep_fmu(&fmu, &setups, SWEEP_STEP, threads, &bar)?;
    let seconds = begin.elapsed().as_secs_f64();
    let steps = samples
        .iter()
        .map(|s| (s.t / SWEEP_STEP).round() as usize)
        .sum();
    let n = setups.len().min(200);
    let begin = Instant::now();
    for s in &setups[..n] {
        drop(ThrowerRun::start(&fmu, "bench", s)?);
    }
    let instantiate_seconds = begin.elapsed().as_secs_f64() / n.max(1) as f64;
    // What fmi2Instantiate of an exported model recomputes every time: the declaration check
    // and the GUID token (a hash of the rendered modelDescription.xml), timed in-process.
    let begin = Instant::now();
    for _ in 0..n {
        fmu::description::check::<thrower::Thrower>()?;
        std::hint::black_box(fmu::description::token::<thrower::Thrower>());
    }
    let description_seconds = begin.elapsed().as_secs_f64() / n.max(1) as f64;
    Ok(SweepBench {
        runs: setups.len(),
        threads,
        seconds,
        steps,
        instantiate_seconds,
        description_seconds,
    })
}

/// Points of the benchmarked thrower sweep.
pub const THROWER_SWEEP_POINTS: usize = 800;

/// The thrower sweep benchmark on one and on two threads, as printed by `harness bench`; empty
/// when target/fmus/Thrower.fmu is not packaged.
pub fn thrower_sweep_report(root: &Path) -> Result<String, String> {
    let path = crate::package::output_dir(root, false).join("Thrower.fmu");
    if !path.is_file() {
        return Ok(String::new());
    }
    let mut out = format!(
        "\nThrower k-sweep: {THROWER_SWEEP_POINTS} throws (fresh instance each, h = {} s until \
         released)\n",
        crate::registry::thrower::runs::SWEEP_STEP
    );
    for threads in [1, 2] {
        let r = bench_thrower_sweep(&path, THROWER_SWEEP_POINTS, threads)?;
        let setup = r.instantiate_seconds * r.runs as f64 / threads as f64;
        out.push_str(&format!(
            "  {threads} thread(s): {:.3} s, {:.0} throws/s, {} doSteps; per throw: \
             instantiate+initialize+free {:.0} us (description check + GUID token, cached per process: \
             {:.0} us), stepping {:.0} us ({:.0} ns per doStep)\n",
            r.seconds,
            r.runs_per_second(),
            r.steps,
            r.instantiate_seconds * 1e6,
            r.description_seconds * 1e6,
            (r.seconds - setup) * threads as f64 / r.runs as f64 * 1e6,
            (r.seconds - setup) * threads as f64 * 1e9 / r.steps.max(1) as f64,
        ));
    }
    Ok(out)
}

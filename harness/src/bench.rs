//! `harness bench`: the cost of one fmi2DoStep through the importer, for each FMU.

use std::path::Path;
use std::time::{Duration, Instant};

use crate::import::{Fmu, InstanceOptions};
use crate::simulate::step_count;

#[derive(Debug, Clone)]
pub struct BenchResult {
    pub model: String,
    pub step: f64,
    pub steps: usize,
    pub ns_per_step: f64,
}

/// The steps of a measurement are taken in this many rounds and the fastest round counts, both
/// here and in the fmpy loop: on a shared machine a round that was descheduled or shared its
/// core says nothing about the code.
pub const ROUNDS: usize = 5;

/// Steps `fmu` `steps` times at its default step size (else `1e-3`) and times the doStep calls,
/// in [`ROUNDS`] rounds; `ns_per_step` is the fastest round's. A run restarts (fmi2Reset,
/// outside the timing) when it reaches the default stop time, so that models whose state runs
/// away over long horizons stay within their intended experiment.
pub fn bench_fmu(path: &Path, steps: usize) -> Result<BenchResult, String> {
    let fmu = Fmu::open(path).map_err(|e| e.to_string())?;
    let d = fmu.description();
    let h = d.default_experiment.step_size.unwrap_or(1e-3);
    let start = d.default_experiment.start_time.unwrap_or(0.0);
    let per_run = d
        .default_experiment
        .stop_time
        .map_or(steps, |stop| step_count(start, stop, h).max(1));
    let mut inst = fmu
        .instantiate("bench", InstanceOptions::default())
        .map_err(|e| e.to_string())?;
    let e = |e: crate::import::ImportError| e.to_string();
    let round = (steps / ROUNDS).max(1);
    let mut best = f64::INFINITY;
    let mut elapsed = Duration::ZERO;
    let mut done = 0;
    let mut in_round = 0;
    while done < steps {
        if done > 0 {
            inst.reset().map_err(e)?;
        }
        inst.setup_experiment(d.default_experiment.tolerance, start, None)
            .map_err(e)?;
        inst.enter_initialization_mode().map_err(e)?;
        inst.exit_initialization_mode().map_err(e)?;
        // A run ends at the default stop time, at the end of the round or of all steps.
        let n = per_run.min(steps - done).min(round - in_round);
        let begin = Instant::now();
        for k in 0..n {
            inst.do_step(start + k as f64 * h, h, true).map_err(e)?;
        }
        elapsed += begin.elapsed();
        done += n;
        in_round += n;
        if in_round == round || done == steps {
            best = best.min(elapsed.as_nanos() as f64 / in_round.max(1) as f64);
            elapsed = Duration::ZERO;
            in_round = 0;
        }
        inst.terminate().map_err(e)?;
    }
    Ok(BenchResult {
        model: d.model_name.clone(),
        step: h,
        steps,
        ns_per_step: best,
    })
}

/// The same loop through fmpy's `FMU2Slave`, timed in Python: prints ns per doStep.
const FMPY_LOOP: &str = r#"
import sys, time
from fmpy import read_model_description, extract
from fmpy.fmi2 import FMU2Slave
path, steps, h = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
md = read_model_description(path)
fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                modelIdentifier=md.coSimulation.modelIdentifier, instanceName='bench')
fmu.instantiate()
de = md.defaultExperiment
start = float(de.startTime) if de is not None and de.startTime is not None else 0.0
tol = float(de.tolerance) if de is not None and de.tolerance is not None else None
fmu.setupExperiment(tolerance=tol, startTime=start)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
rounds = int(sys.argv[4])
per_round = max(1, steps // rounds)
best = float("inf")
k = 0
for r in range(rounds):
    begin = time.perf_counter()
    for _ in range(per_round):
        fmu.doStep(currentCommunicationPoint=start + k * h, communicationStepSize=h)
        k += 1
    best = min(best, (time.perf_counter() - begin) / per_round)
fmu.terminate()
fmu.freeInstance()
print(best * 1e9)
"#;

/// ns per doStep of the same FMU stepped from fmpy with `python`, or why it could not run.
/// Runs at most one default experiment's worth of steps.
pub fn bench_fmpy(python: &str, path: &Path, steps: usize) -> Result<f64, String> {
    let fmu = Fmu::open(path).map_err(|e| e.to_string())?;
    let d = fmu.description();
    let h = d.default_experiment.step_size.unwrap_or(1e-3);
    let start = d.default_experiment.start_time.unwrap_or(0.0);
    let steps = d.default_experiment.stop_time.map_or(steps, |stop| {
        step_count(start, stop, h).clamp(1, steps.max(1))
    });
    let out = std::process::Command::new(python)
        .args(["-c", FMPY_LOOP])
        .arg(path)
        .arg(steps.to_string())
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

/// Throughput of the thrower's stiffness sweep: whole throws through the importer, each a fresh
/// instance stepped at [`SWEEP_STEP`](crate::reproduce::thrower::SWEEP_STEP) until `released`.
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
    use crate::reproduce::thrower::{K_HI, K_LO, SWEEP_STEP, Setup, ThrowerRun, sweep_fmu};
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
        crate::reproduce::thrower::SWEEP_STEP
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

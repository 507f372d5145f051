//! The `harness` command line: package, inspect, simulate, verify and benchmark FMUs.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use harness::cosim::cosimulate;
use harness::import::Fmu;
use harness::input::InputTable;
use harness::simulate::{SimulationOptions, simulate};
use harness::{bench, info, package, registry, ssp, verify};

#[derive(Parser)]
#[command(
    name = "harness",
    version,
    about = "Package, inspect, simulate and verify FMI 2.0 and 3.0 FMUs"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Build every model and write its FMI 2.0 and 3.0 FMUs, target/fmus/<Model>.fmu and
    /// target/fmus/fmi3/<Model>.fmu (with --fixtures: the test FMUs into target/test-fmus/).
    Package {
        #[arg(long)]
        fixtures: bool,
        /// Binaries for every platform (x86_64 Linux with glibc >= 2.17, Windows x86_64,
        /// aarch64 Linux) instead of this machine's only.
        #[arg(long)]
        all_platforms: bool,
        /// Also write the FMUs' compatibility information (FMI Cross-Check layout) into DIR
        /// (default: target/compat).
        #[arg(long, value_name = "DIR", num_args = 0..=1)]
        compat: Option<Option<PathBuf>>,
    },
    /// Show an FMU's variables, units, defaults and capabilities.
    Info { fmu: PathBuf },
    /// Simulate one FMU with a fixed communication step and write the results as CSV.
    Simulate {
        fmu: PathBuf,
        /// Stop time [s]; default: the FMU's DefaultExperiment.
        #[arg(long)]
        stop: Option<f64>,
        /// Communication step [s]; default: the FMU's DefaultExperiment.
        #[arg(long)]
        step: Option<f64>,
        /// Start time [s].
        #[arg(long)]
        start: Option<f64>,
        /// Tolerance given to the FMU (fmi2SetupExperiment, fmi3EnterInitializationMode).
        #[arg(long)]
        tolerance: Option<f64>,
        /// Set a variable before initialization (repeatable), e.g. --set k=100.
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Inputs from a CSV file (FMI cross-check format).
        #[arg(long)]
        input: Option<PathBuf>,
        /// Comma-separated variables to record (default: all outputs).
        #[arg(long, value_delimiter = ',')]
        record: Option<Vec<String>>,
        /// Print the FMU's log messages.
        #[arg(long)]
        log: bool,
        /// Run the FMU in a child process, so that a crashing FMU is reported as an error.
        #[arg(long)]
        isolate: bool,
        /// Result CSV file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Co-simulate a system of connected FMUs: a TOML system file, an SSP package (.ssp) or a
    /// bare SSD (.ssd) next to its FMUs.
    Cosim {
        system: PathBuf,
        /// Result CSV file.
        #[arg(long, required_unless_present = "write_ssp")]
        out: Option<PathBuf>,
        /// Write the system as an SSP 1.0 package (FMUs copied into it) instead of running it.
        #[arg(long, value_name = "OUT.ssp")]
        write_ssp: Option<PathBuf>,
        /// Stop time [s], replacing the system's.
        #[arg(long)]
        stop: Option<f64>,
        /// Communication step [s], replacing the system's (needed for an SSD without this
        /// harness's annotation).
        #[arg(long)]
        step: Option<f64>,
    },
    /// Run every verification scenario, print the table, write docs/verification.md.
    Verify {
        /// Use the FMUs already in target/ instead of packaging first.
        #[arg(long)]
        no_package: bool,
        /// Do not rewrite docs/verification.md.
        #[arg(long)]
        no_report: bool,
        /// Also write every row with round-trip precision to this CSV file.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// Compare two runs: `harness verify --csv` files, or result CSVs at their common times;
    /// values must agree to 1e-12 relative (1e-14 absolute below 1e-2).
    Compare {
        a: PathBuf,
        b: PathBuf,
        /// The inputs are result tables (`time` first), not verify rows.
        #[arg(long)]
        results: bool,
        /// Write every compared value to this CSV file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Prove every platform's binaries on their platform: glibc floor and DLL imports, then
    /// `verify`, Model Exchange runs and state exchange natively, under wine and under qemu,
    /// compared with the native run (needs `package --all-platforms`, models and fixtures).
    CheckPlatforms {
        /// Check only the binaries' dependencies (no cross-built harness, no wine, no qemu).
        #[arg(long)]
        binaries_only: bool,
    },
    /// Run an FMU's Model Exchange interface with a fixed-step RK4 host loop (events handled at
    /// the end of the step that crosses them, or located by bisection with --locate-events).
    MeRun {
        fmu: PathBuf,
        #[arg(long)]
        stop: f64,
        #[arg(long)]
        step: f64,
        #[arg(long, default_value_t = 0.0)]
        start: f64,
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        #[arg(long, value_delimiter = ',')]
        record: Option<Vec<String>>,
        #[arg(long)]
        locate_events: bool,
        #[arg(long)]
        out: PathBuf,
    },
    /// Save an FMU state to a file after some steps, or resume one from a file.
    State {
        #[command(subcommand)]
        action: StateAction,
    },
    /// Regenerate a model's paper figures and tables.
    Reproduce { model: String },
    /// Time fmi2DoStep of FMI 2.0 FMUs from a C host, through the importer and through fmpy
    /// (default: every FMU in target/fmus and target/test-fmus).
    Bench {
        fmus: Vec<PathBuf>,
        /// doStep calls per FMU and step size, from the C host and through the importer.
        #[arg(long, default_value_t = 100_000)]
        steps: usize,
        /// doStep calls per FMU and step size through fmpy.
        #[arg(long, default_value_t = 10_000)]
        fmpy_steps: usize,
        /// Python interpreter with fmpy, for the comparison (skipped if fmpy is missing).
        #[arg(long, default_value = "python3")]
        python: String,
        /// Skip the fmpy comparison.
        #[arg(long)]
        no_fmpy: bool,
        /// Whole throws (one doStep(0, 0.5) of the Thrower each) per round.
        #[arg(long, default_value_t = 20)]
        throws: usize,
        /// Skip the thrower's stiffness sweep.
        #[arg(long)]
        no_sweep: bool,
    },
    /// Random FMI 2.0/3.0 call sequences through the C ABI (ME and CS, extreme values, wrong
    /// states), each in a child process, judged against the standard's state machines;
    /// default: every FMU in target/fmus and target/fmus/fmi3.
    #[cfg(feature = "fuzz")]
    Fuzz {
        fmus: Vec<PathBuf>,
        /// Sequences in all, dealt to the FMUs in turn.
        #[arg(long, default_value_t = 1000)]
        sequences: u64,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Wall-clock limit of each sequence [s]; a child still running is a hang.
        #[arg(long, default_value_t = 10.0)]
        timeout: f64,
        /// Children at a time (default: the number of cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Address-space limit of each child [MiB].
        #[arg(long, default_value_t = 2048)]
        memory_mb: u64,
        /// Re-run one sequence (--index, default 0) in this process with its call trace.
        #[arg(long)]
        replay: bool,
        /// The sequence to re-run (implies --replay).
        #[arg(long)]
        index: Option<u64>,
        /// The FMU whose state is the foreign one in a replay (the run's report names it).
        #[arg(long)]
        foreign: Option<PathBuf>,
        /// Re-run the continuation check of the FMU in this process (with its trace).
        #[arg(long)]
        continuation: bool,
        /// Skip the continuation checks of a run.
        #[arg(long)]
        no_continuation: bool,
        /// List every finding, one line each.
        #[arg(long)]
        all: bool,
    },
    /// One fuzz sequence in this process (started by `harness fuzz`).
    #[cfg(feature = "fuzz")]
    #[command(hide = true)]
    FuzzChild {
        #[arg(long)]
        dir: PathBuf,
        #[arg(long)]
        seed: u64,
        #[arg(long)]
        index: u64,
        #[arg(long)]
        foreign: Option<PathBuf>,
        #[arg(long)]
        continuation: bool,
        #[arg(long)]
        emit_state: Option<PathBuf>,
        #[arg(long)]
        exchange: Option<PathBuf>,
        #[arg(long)]
        resume: Option<PathBuf>,
        #[arg(long, default_value_t = 0)]
        memory_mb: u64,
    },
}

#[derive(Subcommand)]
enum StateAction {
    /// Initialize, take --steps steps of --step and write the serialized FMU state to --out.
    Save {
        fmu: PathBuf,
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        #[arg(long, default_value_t = 0.0)]
        start: f64,
        #[arg(long)]
        step: f64,
        #[arg(long)]
        steps: usize,
        #[arg(long)]
        out: PathBuf,
    },
    /// Restore the state in STATE, saved after --from-step steps of --step from --start, and
    /// take --steps more, writing the outputs at each communication point to --out.
    Resume {
        fmu: PathBuf,
        state: PathBuf,
        #[arg(long, default_value_t = 0.0)]
        start: f64,
        #[arg(long)]
        from_step: usize,
        #[arg(long)]
        step: f64,
        #[arg(long)]
        steps: usize,
        #[arg(long, value_delimiter = ',')]
        record: Option<Vec<String>>,
        #[arg(long)]
        out: PathBuf,
    },
}

/// `NAME=VALUE` texts of `--set`.
fn parse_set(set: &[String]) -> Result<Vec<(String, String)>, String> {
    set.iter()
        .map(|s| {
            s.split_once('=')
                .map(|(n, v)| (n.trim().to_string(), v.trim().to_string()))
                .ok_or_else(|| format!("--set {s}: expected NAME=VALUE"))
        })
        .collect()
}

fn main() -> ExitCode {
    match run(Cli::parse().command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(command: Command) -> Result<ExitCode, String> {
    match command {
        Command::Package {
            fixtures,
            all_platforms,
            compat,
        } => {
            if fixtures && compat.is_some() {
                return Err("--compat is for the models, not the --fixtures".into());
            }
            let root = package::workspace_root();
            let (entries, exclusive) = if fixtures {
                (registry::fixtures(), false)
            } else {
                (registry::models(), true)
            };
            let out = package::output_dir(&root, fixtures);
            let platforms = if all_platforms {
                package::Platforms::All
            } else {
                package::Platforms::Native
            };
            let written = package::package_for(&root, &entries, &out, exclusive, platforms)?;
            if written.is_empty() {
                println!("no FMUs registered; {} holds no FMUs", out.display());
            }
            for p in &written {
                println!("wrote {}", p.display());
            }
            if !fixtures {
                for p in ssp::write_paper_systems(&root)? {
                    println!("wrote {}", p.display());
                }
            }
            if let Some(dir) = compat {
                let dir = dir.unwrap_or_else(|| harness::compat::default_dir(&root));
                let folders = harness::compat::write(&root, &written, &dir)?;
                println!(
                    "wrote the compatibility information of {} FMUs: {} folders in {}",
                    written.len(),
                    folders.len(),
                    dir.join("fmus").display()
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Info { fmu } => {
            let fmu = Fmu::open(&fmu).map_err(|e| e.to_string())?;
            print!("{}", info::describe(&fmu));
            Ok(ExitCode::SUCCESS)
        }
        Command::Simulate {
            fmu,
            stop,
            step,
            start,
            tolerance,
            set,
            input,
            record,
            log,
            isolate,
            out,
        } => {
            if isolate {
                let exe = std::env::current_exe()
                    .map_err(|e| format!("cannot find the harness executable: {e}"))?;
                let args: Vec<std::ffi::OsString> = std::env::args_os()
                    .skip(1)
                    .filter(|a| a != "--isolate")
                    .collect();
                let what = format!("the simulation of {}", fmu.display());
                print!("{}", harness::isolate::run(&exe, &args, &what)?);
                return Ok(ExitCode::SUCCESS);
            }
            let fmu = Fmu::open(&fmu).map_err(|e| e.to_string())?;
            let e = &fmu.description().default_experiment;
            let stop = stop
                .or(e.stop_time)
                .ok_or("--stop is required: the FMU has no default stop time")?;
            let step = step
                .or(e.step_size)
                .ok_or("--step is required: the FMU has no default step size")?;
            let set = parse_set(&set)?;
            let input = input.as_deref().map(InputTable::read).transpose()?;
            let table = simulate(
                &fmu,
                &SimulationOptions {
                    start,
                    stop,
                    step,
                    tolerance: tolerance.or(e.tolerance),
                    set,
                    input,
                    record,
                    echo_log: log,
                },
            )?;
            table.write_csv(&out)?;
            println!("wrote {} ({} rows)", out.display(), table.time.len());
            Ok(ExitCode::SUCCESS)
        }
        Command::Verify {
            no_package,
            no_report,
            csv,
        } => verify_all(no_package, !no_report, csv.as_deref()),
        Command::Compare { a, b, results, out } => {
            let c = if results {
                harness::compare::result_files(&a, &b)?
            } else {
                harness::compare::verify_files(&a, &b)?
            };
            if let Some(out) = out {
                std::fs::write(&out, c.to_csv("a", "b"))
                    .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
            }
            println!("{}", c.summary());
            Ok(if c.passed() {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            })
        }
        Command::CheckPlatforms { binaries_only } => check_platforms(binaries_only),
        Command::MeRun {
            fmu,
            stop,
            step,
            start,
            set,
            record,
            locate_events,
            out,
        } => {
            let fmu = Fmu::open(&fmu).map_err(|e| e.to_string())?;
            let options = harness::me_loop::MeOptions {
                start,
                stop,
                step,
                set: parse_set(&set)?,
                record,
                locate_events,
                echo_log: false,
            };
            let table = harness::me_loop::run_model_exchange(&fmu, &options)?;
            table.write_csv(&out)?;
            println!("wrote {} ({} rows)", out.display(), table.time.len());
            Ok(ExitCode::SUCCESS)
        }
        Command::State { action } => {
            use harness::state_file::{Steps, resume, save};
            match action {
                StateAction::Save {
                    fmu,
                    set,
                    start,
                    step,
                    steps,
                    out,
                } => {
                    let fmu = Fmu::open(&fmu).map_err(|e| e.to_string())?;
                    let steps = Steps {
                        start,
                        step,
                        first: 0,
                        n: steps,
                    };
                    let t = save(&fmu, &parse_set(&set)?, &steps, &out)?;
                    println!("wrote {} (state at t = {t:?})", out.display());
                }
                StateAction::Resume {
                    fmu,
                    state,
                    start,
                    from_step,
                    step,
                    steps,
                    record,
                    out,
                } => {
                    let fmu = Fmu::open(&fmu).map_err(|e| e.to_string())?;
                    let steps = Steps {
                        start,
                        step,
                        first: from_step,
                        n: steps,
                    };
                    let table = resume(&fmu, &state, &steps, record.as_deref())?;
                    table.write_csv(&out)?;
                    println!("wrote {} ({} rows)", out.display(), table.time.len());
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Cosim {
            system,
            out,
            write_ssp,
            stop,
            step,
        } => {
            let loaded = ssp::load(&system, ssp::Overrides { stop, step })?;
            for w in &loaded.warnings {
                eprintln!("warning: {w}");
            }
            if let Some(ssp_out) = write_ssp {
                ssp::write_ssp(&loaded.system, &ssp_out)?;
                println!("wrote {}", ssp_out.display());
            }
            if let Some(out) = out {
                let table = cosimulate(&loaded.system)?;
                table.write_csv(&out)?;
                println!("wrote {} ({} rows)", out.display(), table.time.len());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Reproduce { model } => {
            let r = registry::find_reproduction(&model)?;
            let root = package::workspace_root();
            package::package(
                &root,
                &registry::models(),
                &package::output_dir(&root, false),
                true,
            )?;
            let ctx = harness::reproduce::Context {
                fmus: package::output_dir(&root, false),
                figures: root.join("docs").join("figures"),
                root,
            };
            std::fs::create_dir_all(&ctx.figures)
                .map_err(|e| format!("cannot create {}: {e}", ctx.figures.display()))?;
            println!("reproducing {}: {}", r.model, r.what);
            let summary = (r.run)(&ctx)?;
            println!("{summary}");
            Ok(ExitCode::SUCCESS)
        }
        #[cfg(feature = "fuzz")]
        Command::Fuzz {
            fmus,
            sequences,
            seed,
            timeout,
            jobs,
            memory_mb,
            replay,
            index,
            foreign,
            continuation,
            no_continuation,
            all,
        } => {
            let jobs = jobs.unwrap_or_else(|| {
                std::thread::available_parallelism().map_or(2, std::num::NonZeroUsize::get)
            });
            let replay = replay || index.is_some() || continuation;
            let options = harness::fuzz::Options {
                fmus,
                sequences,
                seed,
                timeout: std::time::Duration::from_secs_f64(timeout.max(0.001)),
                jobs,
                memory_mb,
                replay,
                index,
                foreign,
                continuation: if replay {
                    continuation
                } else {
                    !no_continuation
                },
                all,
            };
            let findings = harness::fuzz::run(&options)?;
            Ok(if findings.is_empty() {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            })
        }
        #[cfg(feature = "fuzz")]
        Command::FuzzChild {
            dir,
            seed,
            index,
            foreign,
            continuation,
            emit_state,
            exchange,
            resume,
            memory_mb,
        } => {
            harness::fuzz::child_main(&harness::fuzz::ChildArgs {
                dir,
                seed,
                index,
                foreign,
                continuation,
                emit_state,
                exchange,
                resume,
                memory_mb,
            })?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench {
            fmus,
            steps,
            fmpy_steps,
            python,
            no_fmpy,
            throws,
            no_sweep,
        } => {
            let root = package::workspace_root();
            let fmus = if fmus.is_empty() {
                packaged_fmus(&root)
            } else {
                fmus
            };
            if fmus.is_empty() {
                return Err("no FMUs to benchmark (run `harness package` first)".into());
            }
            let options = bench::Options {
                steps,
                fmpy: (!no_fmpy).then_some((python, fmpy_steps)),
                throws,
                sweep: !no_sweep,
            };
            print!(
                "{}",
                bench::report(&fmus, &root.join("target").join("bench"), &options)?
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn check_platforms(binaries_only: bool) -> Result<ExitCode, String> {
    use harness::platforms;
    let root = package::workspace_root();
    let dir = platforms::out_dir(&root);
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let fmus = platforms::packaged_fmus(&root);
    if fmus.is_empty() {
        return Err(
            "no FMUs: run `harness package --all-platforms` and `harness package \
                    --fixtures --all-platforms` first"
                .into(),
        );
    }
    println!("== dependencies of {} FMUs' binaries", fmus.len());
    let mut findings = platforms::check_binaries(&fmus);
    if !binaries_only {
        let mut others = Vec::new();
        for p in [fmu::platform::X86_64_WINDOWS, fmu::platform::AARCH64_LINUX] {
            println!("== building the harness for {}", p.triple);
            match platforms::prepare(&root, p) {
                Ok(r) => others.push(r),
                Err(e) => findings.push(platforms::Finding {
                    check: "cross-built harness".into(),
                    platform: p.triple.into(),
                    pass: false,
                    detail: e,
                }),
            }
        }
        println!("== verify, Model Exchange and state exchange on every platform");
        findings.extend(platforms::check_runs(&root, &platforms::native()?, &others));
    }
    let report = platforms::report(&findings);
    let path = dir.join("report.md");
    std::fs::write(&path, &report).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    for f in &findings {
        println!(
            "{:<4} {:<28} {}: {}",
            if f.pass { "ok" } else { "FAIL" },
            f.platform,
            f.check,
            f.detail.lines().next().unwrap_or("")
        );
        if !f.pass {
            for line in f.detail.lines().skip(1) {
                println!("       {line}");
            }
        }
    }
    let failed = findings.iter().filter(|f| !f.pass).count();
    println!(
        "\n{} checks, {failed} failed; report: {}",
        findings.len(),
        path.display()
    );
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// Every `.fmu` in target/fmus and target/test-fmus, sorted.
fn packaged_fmus(root: &Path) -> Vec<PathBuf> {
    [false, true]
        .into_iter()
        .flat_map(|fixtures| harness::platforms::fmus_in(&package::output_dir(root, fixtures)))
        .collect()
}

fn verify_all(no_package: bool, report: bool, csv: Option<&Path>) -> Result<ExitCode, String> {
    let root = package::workspace_root();
    if !no_package {
        package::package(
            &root,
            &registry::models(),
            &package::output_dir(&root, false),
            true,
        )?;
        package::package(
            &root,
            &registry::fixtures(),
            &package::output_dir(&root, true),
            false,
        )?;
    }
    let scratch = std::env::temp_dir().join(format!("harness-verify-{}", std::process::id()));
    let ctx = verify::Context {
        fmus: package::output_dir(&root, false),
        test_fmus: package::output_dir(&root, true),
        root: root.clone(),
        scratch: scratch.clone(),
    };
    // The FMI 2.0 and FMI 3.0 halves side by side (separate FMUs, scratch folders and
    // instances); the rows in the same order as run one after the other.
    let (mut rows, rows3) = std::thread::scope(|scope| {
        let fmi3 = scope.spawn(|| {
            let (models, only3) = (registry::model_scenarios(), registry::fmi3_scenarios());
            verify::fmi3::run(&ctx, &models, &only3)
        });
        let rows = verify::run(&ctx, &registry::scenarios());
        let rows3 = fmi3.join().unwrap_or_else(|_| {
            vec![verify::Row::failure(
                verify::fmi3::PREFIX.trim(),
                "the FMI 3.0 scenarios panicked",
            )]
        });
        (rows, rows3)
    });
    rows.extend(rows3);
    let _ = std::fs::remove_dir_all(&scratch);
    print!("{}", verify::table(&rows));
    if let Some(csv) = csv {
        std::fs::write(csv, verify::csv(&rows))
            .map_err(|e| format!("cannot write {}: {e}", csv.display()))?;
    }
    let report = if report {
        format!(
            "; report: {}",
            verify::write_report(&root, &rows)?.display()
        )
    } else {
        String::new()
    };
    let failed = rows.iter().filter(|r| !r.pass).count();
    println!(
        "\n{} rows, {} passed, {failed} failed{report}",
        rows.len(),
        rows.len() - failed,
    );
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

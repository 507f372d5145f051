//! The `harness` command line: package, inspect, simulate, verify and benchmark FMUs.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use harness::cosim::{SystemFile, cosimulate};
use harness::import::Fmu;
use harness::input::InputTable;
use harness::simulate::{SimulationOptions, simulate};
use harness::{bench, info, package, registry, verify};

#[derive(Parser)]
#[command(
    name = "harness",
    version,
    about = "Package, inspect, simulate and verify FMI 2.0 FMUs"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Build every model and write target/fmus/<Model>.fmu (with --fixtures: the test FMUs
    /// into target/test-fmus/).
    Package {
        #[arg(long)]
        fixtures: bool,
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
        /// Tolerance passed to fmi2SetupExperiment.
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
    /// Co-simulate a system of connected FMUs described in a TOML file.
    Cosim {
        system: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Run every verification scenario, print the table, write docs/verification.md.
    Verify {
        /// Use the FMUs already in target/ instead of packaging first.
        #[arg(long)]
        no_package: bool,
    },
    /// Regenerate a model's paper figures and tables.
    Reproduce { model: String },
    /// Time fmi2DoStep through the importer for each FMU (default: all packaged FMUs).
    Bench {
        fmus: Vec<PathBuf>,
        /// Steps per FMU.
        #[arg(long, default_value_t = 100_000)]
        steps: usize,
        /// Python interpreter with fmpy, for the comparison (skipped if fmpy is missing).
        #[arg(long, default_value = "python3")]
        python: String,
        /// Skip the fmpy comparison.
        #[arg(long)]
        no_fmpy: bool,
    },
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
        Command::Package { fixtures } => {
            let root = package::workspace_root();
            let (entries, exclusive) = if fixtures {
                (registry::FIXTURES, false)
            } else {
                (registry::MODELS, true)
            };
            let out = package::output_dir(&root, fixtures);
            let written = package::package(&root, entries, &out, exclusive)?;
            if written.is_empty() {
                println!("no FMUs registered; {} holds no FMUs", out.display());
            }
            for p in written {
                println!("wrote {}", p.display());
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
            let set = set
                .iter()
                .map(|s| {
                    s.split_once('=')
                        .map(|(n, v)| (n.trim().to_string(), v.trim().to_string()))
                        .ok_or_else(|| format!("--set {s}: expected NAME=VALUE"))
                })
                .collect::<Result<Vec<_>, _>>()?;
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
        Command::Verify { no_package } => verify_all(no_package),
        Command::Cosim { system, out } => {
            let system = SystemFile::read(&system)?;
            let table = cosimulate(&system)?;
            table.write_csv(&out)?;
            println!("wrote {} ({} rows)", out.display(), table.time.len());
            Ok(ExitCode::SUCCESS)
        }
        Command::Reproduce { model } => {
            let r = harness::reproduce::find(&model)?;
            let root = package::workspace_root();
            package::package(
                &root,
                registry::MODELS,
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
        Command::Bench {
            fmus,
            steps,
            python,
            no_fmpy,
        } => {
            let fmus = if fmus.is_empty() {
                packaged_fmus(&package::workspace_root())
            } else {
                fmus
            };
            if fmus.is_empty() {
                return Err("no FMUs to benchmark (run `harness package` first)".into());
            }
            println!(
                "{:<28} {:>9} {:>9} {:>16} {:>16} {:>8}",
                "model", "step [s]", "steps", "harness ns/step", "fmpy ns/step", "ratio"
            );
            for path in fmus {
                let r = bench::bench_fmu(&path, steps)
                    .map_err(|e| format!("{}: {e}", path.display()))?;
                let fmpy = if no_fmpy {
                    Err("skipped".to_string())
                } else {
                    bench::bench_fmpy(&python, &path, steps)
                };
                let (py, ratio) = match &fmpy {
                    Ok(ns) => (format!("{ns:.1}"), format!("{:.1}", ns / r.ns_per_step)),
                    Err(_) => ("-".to_string(), "-".to_string()),
                };
                println!(
                    "{:<28} {:>9} {:>9} {:>16.1} {:>16} {:>8}",
                    r.model, r.step, r.steps, r.ns_per_step, py, ratio
                );
                if let Err(e) = fmpy {
                    if e != "skipped" {
                        eprintln!("  fmpy: {e}");
                    }
                }
            }
            print!(
                "{}",
                bench::thrower_sweep_report(&package::workspace_root())?
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// Every `.fmu` in target/fmus and target/test-fmus, sorted.
fn packaged_fmus(root: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for fixtures in [false, true] {
        if let Ok(entries) = std::fs::read_dir(package::output_dir(root, fixtures)) {
            let mut v: Vec<PathBuf> = entries
                .flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "fmu"))
                .collect();
            v.sort();
            out.extend(v);
        }
    }
    out
}

fn verify_all(no_package: bool) -> Result<ExitCode, String> {
    let root = package::workspace_root();
    if !no_package {
        package::package(
            &root,
            registry::MODELS,
            &package::output_dir(&root, false),
            true,
        )?;
        package::package(
            &root,
            registry::FIXTURES,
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
    let mut rows = verify::run(&ctx, verify::SCENARIOS);
    rows.extend(verify::fmi3::run(&ctx));
    let _ = std::fs::remove_dir_all(&scratch);
    print!("{}", verify::table(&rows));
    let path = verify::write_report(&root, &rows)?;
    let failed = rows.iter().filter(|r| !r.pass).count();
    println!(
        "\n{} rows, {} passed, {failed} failed; report: {}",
        rows.len(),
        rows.len() - failed,
        path.display()
    );
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

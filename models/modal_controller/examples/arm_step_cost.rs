//! The cost of the arm FMUs' steps without the FMI layer, for profiling (`perf record` or
//! `valgrind --tool=callgrind` on the example; the FMU-level figures are `harness bench`'s):
//! `ModalArm` and `VsaArm` advanced by the engine over `STEPS` communication steps of `H` from
//! their defaults (as the benchmark does) or excited, and `ModalLimitCycleController` sampled
//! at a moving measurement.
//!
//! `cargo run --release -p modal_controller --example arm_step_cost [modal|vsa|controller|all] [STEPS] [H] [excited]`

use fmu::solve::Engine;
use fmu::{Context, Model};
use modal_arm::ModalArm;
use modal_controller::ModalLimitCycleController;
use std::time::Instant;
use vsa_arm::VsaArm;

/// Advances `m` by `steps` communication steps of `h` as a Co-Simulation step does (step begin,
/// engine, outputs); returns ns per step.
fn run<M: Model>(mut m: M, steps: usize, h: f64) -> Result<f64, String> {
    let mut ctx = Context::discard();
    m.initialize(&mut ctx)?;
    let mut engine = Engine::new::<M>();
    let tol = M::INFO.default_experiment.tolerance;
    let start = Instant::now();
    for i in 0..steps {
        let t = i as f64 * h;
        m.step_begin(t, h, &mut ctx)?;
        engine.advance(&mut m, t, t + h, tol, false, &mut ctx)?;
        m.outputs(t + h);
    }
    Ok(start.elapsed().as_secs_f64() * 1e9 / steps as f64)
}

fn main() -> Result<(), String> {
    let arg = |i: usize| std::env::args().nth(i);
    let which = arg(1).unwrap_or_else(|| "all".into());
    let steps: usize = arg(2).map_or(Ok(20000), |s| s.parse().map_err(|e| format!("{e}")))?;
    let h: f64 = arg(3).map_or(Ok(1e-3), |s| s.parse().map_err(|e| format!("{e}")))?;
    let excited = arg(4).is_some_and(|s| s == "excited");
    if which == "modal" || which == "all" {
        let mut m = ModalArm::default();
        if excited {
            m.uz1 = 100.0;
        }
        println!("ModalArm     h = {h:e}: {:9.1} ns/step", run(m, steps, h)?);
    }
    if which == "vsa" || which == "all" {
        let mut m = VsaArm::default();
        if excited {
            [m.tau_m1, m.tau_m2] = [3.0, -1.0];
        }
        println!("VsaArm       h = {h:e}: {:9.1} ns/step", run(m, steps, h)?);
    }
    if which == "controller" || which == "all" {
        let mut m = ModalLimitCycleController {
            limit_cycle: true,
            ..Default::default()
        };
        let mut ctx = Context::discard();
        m.initialize(&mut ctx)?;
        let start = Instant::now();
        for i in 0..steps {
            let t = i as f64 * h;
            // A measurement that moves from sample to sample.
            m.inp[0] = 0.3 * (7.0 * t).sin();
            m.inp[3] = 0.5 * (5.0 * t).cos();
            m.step_begin(t, h, &mut ctx)?;
            m.outputs(t + h);
        }
        let ns = start.elapsed().as_secs_f64() * 1e9 / steps as f64;
        println!("Controller   h = {h:e}: {ns:9.1} ns/sample");
    }
    Ok(())
}

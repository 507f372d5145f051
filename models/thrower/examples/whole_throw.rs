//! The cost of a whole throw in one step (`doStep(0, 0.5)` without the FMI layer): the engine
//! locating every phase change inside the step, over the stiffness and damping range of the
//! design studies, next to the closed-form release. For profiling (`perf record` on the
//! example); the FMU-level figure is `harness bench`'s.
//!
//! `cargo run --release -p thrower --example whole_throw [REPS]`

use fmu::solve::Engine;
use fmu::{Context, LogLevel, Model};
use std::time::Instant;
use thrower::Thrower;
use thrower::throw::{Throw, VelocityLimit};

fn main() -> Result<(), String> {
    let reps: usize = match std::env::args().nth(1) {
        Some(s) => s.parse().map_err(|e| format!("REPS {s:?}: {e}"))?,
        None => 200,
    };
    println!(
        "{:>8} {:>6} {:>12} {:>18} {:>11} {:>11}",
        "k [N/m]", "B", "median [us]", "v_release [m/s]", "|dv| [m/s]", "|dt| [s]"
    );
    let mut worst: f64 = 0.0;
    for k in [10.0, 100.0, 2693.0, 1e4, 1e5] {
        for b in [0.0, 50.0, 200.0] {
            let mut times = Vec::with_capacity(reps);
            let mut m = Thrower::default();
            for _ in 0..reps.max(1) {
                let mut sink = |_: LogLevel, _: &str| {};
                let mut ctx = Context::new(&mut sink);
                m = Thrower::default();
                m.k = k;
                m.b = b;
                m.initialize(&mut ctx)?;
                let mut engine = Engine::new::<Thrower>();
                let start = Instant::now();
                m.step_begin(0.0, 0.5, &mut ctx)?;
                engine.advance(&mut m, 0.0, 0.5, 1e-10, false, &mut ctx)?;
                m.outputs(0.5);
                times.push(start.elapsed().as_secs_f64() * 1e6);
            }
            times.sort_by(f64::total_cmp);
            let median = times[times.len() / 2];
            worst = worst.max(median);
            let limit = VelocityLimit::from_value(m.velocity_limit).unwrap_or_default();
            let closed = Throw::new(m.params(), limit);
            let (dv, dt) = match (closed.v_release, closed.t_release) {
                (Some(v), Some(t)) if t <= 0.5 => (
                    format!("{:.1e}", (m.v_release - v).abs()),
                    format!("{:.1e}", (m.t_release - t).abs()),
                ),
                _ => ("after 0.5 s".into(), String::new()),
            };
            println!(
                "{k:>8} {b:>6} {median:>12.1} {:>18.12} {dv:>11} {dt:>11}",
                m.v_release
            );
        }
    }
    println!("slowest median: {worst:.1} us");
    Ok(())
}

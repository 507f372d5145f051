//! The exporter's test model (tests/fixtures/oscillator) against the closed-form free response
//! of an underdamped oscillator.

use crate::import::{Fmu, ImportError, InstanceOptions, Status, Value};
use crate::simulate::{SimulationOptions, simulate};
use crate::verify::{Context, Row, Scenario};
use fmu::math::PortableMath as _;

pub const NAME: &str = "fixture: Oscillator free response";

/// The scenario run on the FMI 2.0 and on the FMI 3.0 FMU.
pub const SCENARIO: Scenario = Scenario { name: NAME, run };

/// x(t) of m x'' + c x' + k x = 0, underdamped, from x(0) = x0, x'(0) = v0.
pub fn free_response(m: f64, c: f64, k: f64, x0: f64, v0: f64, t: f64) -> f64 {
    let w0 = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let wd = w0 * (1.0 - zeta * zeta).sqrt();
    let decay = (-zeta * w0 * t).exp_p();
    decay * (x0 * (wd * t).cos_p() + (v0 + zeta * w0 * x0) / wd * (wd * t).sin_p())
}

pub fn run(ctx: &Context) -> Result<Vec<Row>, String> {
    let path = ctx.test_fmus.join("Oscillator.fmu");
    if !path.is_file() {
        return Err(format!(
            "{} is missing (run `harness package --fixtures`)",
            path.display()
        ));
    }
    let fmu = Fmu::open(&path).map_err(|e| e.to_string())?;
    let (m, c, k, x0, v0) = (2.0, 0.8, 50.0, 0.1, -0.3);
    let stop = 3.0;
    let result = simulate(
        &fmu,
        &SimulationOptions {
            stop,
            step: 1e-2,
            set: vec![
                ("m".into(), m.to_string()),
                ("c".into(), c.to_string()),
                ("k".into(), k.to_string()),
                ("x0".into(), x0.to_string()),
                ("v0".into(), v0.to_string()),
            ],
            record: Some(vec!["x".into()]),
            ..SimulationOptions::default()
        },
    )?;
    let x = result.column("x").ok_or("no column x")?;
    let max_error = result
        .time
        .iter()
        .zip(&x)
        .map(|(&t, &xf)| (xf - free_response(m, c, k, x0, v0, t)).abs())
        .fold(0.0, f64::max);
    let x_end = result.last("x").ok_or("no column x")?;
    let caught = panic_is_caught(&fmu)?;
    Ok(vec![
        Row::absolute(
            NAME,
            "a panic in the model is caught: doStep fails with Error, logs it, no crash (1 = yes)",
            f64::from(u8::from(caught)),
            1.0,
            0.0,
        ),
        Row::absolute(
            NAME,
            "x(3 s)",
            x_end,
            free_response(m, c, k, x0, v0, stop),
            1e-9,
        ),
        Row::absolute(
            NAME,
            "max |x - x_closed| over 300 steps",
            max_error,
            0.0,
            1e-9,
        ),
    ])
}

/// Whether a panic raised inside the model's step (the fixture's `panicAt` hook) comes back as
/// an Error status with a logged message, and the instance can still be freed. The fixture is
/// built with the same toolchain and linker as the models, so this shows that the binary's
/// unwinder works on its platform (a panic crossing the C ABI would abort the process).
fn panic_is_caught(fmu: &Fmu) -> Result<bool, String> {
    let mut inst = fmu
        .instantiate("panic", InstanceOptions::default())
        .map_err(|e| e.to_string())?;
    inst.set("panicAt", &Value::Real(0.5))
        .map_err(|e| e.to_string())?;
    inst.enter_initialization_mode()
        .map_err(|e| e.to_string())?;
    inst.exit_initialization_mode().map_err(|e| e.to_string())?;
    inst.do_step(0.0, 0.5, true).map_err(|e| e.to_string())?;
    let outcome = inst.do_step(0.5, 0.5, true);
    inst.free();
    // The error carries the messages the FMU logged during the failed call.
    Ok(match outcome {
        Err(e @ ImportError::Call { .. }) => {
            matches!(e.status(), Some(Status::Error | Status::Fatal))
                && e.to_string().contains("panic")
        }
        _ => false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_free_response_solves_the_ode() {
        let (m, c, k, x0, v0) = (2.0, 0.8, 50.0, 0.1, -0.3);
        let x = |t| free_response(m, c, k, x0, v0, t);
        assert!((x(0.0) - x0).abs() < 1e-15);
        let d = 1e-4;
        assert!(((x(d) - x(-d)) / (2.0 * d) - v0).abs() < 1e-6);
        // m x'' + c x' + k x = 0 at an arbitrary time, by central differences.
        let t = 0.7;
        let xd = (x(t + d) - x(t - d)) / (2.0 * d);
        let xdd = (x(t + d) - 2.0 * x(t) + x(t - d)) / (d * d);
        assert!((m * xdd + c * xd + k * x(t)).abs() < 1e-4);
    }
}

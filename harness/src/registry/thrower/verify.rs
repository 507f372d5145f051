//! The packaged `Thrower.fmu`, stepped through the importer, against the `thrower` crate's
//! closed forms: the whole throw chained phase by phase in closed form, its phase changes
//! refined by plain bisection (independent of the FMU's event location).

use super::runs::{Sample, Setup, ThrowerRun};
use crate::import::{CoSimulationOptions, Fmu, InstanceOptions};
use crate::verify::{Context, Row, Scenario};
use thrower::analytic::State;
use thrower::roots::Refine;
use thrower::throw::{Throw, default_horizon};

pub const NAME: &str = "Thrower: throws vs closed form";

/// The scenario run on the FMI 2.0 and on the FMI 3.0 FMU.
pub const SCENARIO: Scenario = Scenario { name: NAME, run };

/// The scenario only FMI 3.0 has.
pub const EARLY_RETURN_SCENARIO: Scenario = Scenario {
    name: EARLY_RETURN,
    run: early_return,
};

/// Communication steps; the smallest one runs over a short horizon only.
const STEPS: [f64; 3] = [1e-4, 1e-3, 1e-2];
const SHORT_HORIZON: f64 = 0.1;
/// Comparison grid common to every step size.
const COMMON: f64 = 1e-2;
const TRAJECTORY_TOLERANCE: f64 = 1e-9;
const TIME_TOLERANCE: f64 = 1e-11;
const VELOCITY_TOLERANCE: f64 = 1e-9;
const SAME_ANSWER_TOLERANCE: f64 = 1e-10;

/// (k, B, name): B = 0, underdamped, critically damped and overdamped with the paper's masses
/// (zeta = B/(2 sqrt(k m_r)), m_r = 10/3 kg).
pub fn cases() -> Vec<(f64, f64, &'static str)> {
    let m_r: f64 = 10.0 / 3.0;
    vec![
        (2000.0, 0.0, "B = 0"),
        (500.0, 50.0, "underdamped"),
        (2000.0, 2.0 * (2000.0 * m_r).sqrt(), "critically damped"),
        (100.0, 50.0, "overdamped"),
    ]
}

pub const LIMIT_NAMES: [&str; 3] = ["none", "sliding", "coast"];

/// Relative error with a floor (positions against `l_motor`, velocities against the rigid
/// velocity), so that values passing through zero are compared sensibly.
pub fn floored(a: f64, r: f64, floor: f64) -> f64 {
    (a - r).abs() / r.abs().max(floor)
}

/// The worst floored error of the four states, with the FMU and reference values there.
fn state_error(s: &Sample, r: &State, x_floor: f64, v_floor: f64) -> (f64, f64, f64) {
    [
        (s.x_l, r.x_l, x_floor),
        (s.v_l, r.v_l, v_floor),
        (s.x_m, r.x_m, x_floor),
        (s.v_m, r.v_m, v_floor),
    ]
    .into_iter()
    .map(|(a, b, f)| (floored(a, b, f), a, b))
    .fold((0.0, f64::NAN, f64::NAN), |w, e| {
        if e.0 > w.0 || e.0.is_nan() { e } else { w }
    })
}

/// One run at step `h` to `t_end`: every sample, in order.
pub fn run_samples(fmu: &Fmu, setup: &Setup, h: f64, t_end: f64) -> Result<Vec<Sample>, String> {
    let mut run = ThrowerRun::start(fmu, "verify", setup)?;
    let n = (t_end / h).round() as usize;
    let mut out = Vec::with_capacity(n);
    for i in 1..=n {
        run.advance_to(i as f64 * h)?;
        out.push(run.sample()?);
    }
    Ok(out)
}

/// The closed-form throw with bisection-refined phase changes.
pub fn reference(setup: &Setup) -> Throw {
    let p = setup.params();
    Throw::compute(p, setup.limit(), default_horizon(&p), Refine::Bisection)
}

fn check(fmu: &Fmu, k: f64, b: f64, name: &str, limit: i32) -> Result<Vec<Row>, String> {
    let setup = Setup::paper(k, b).with_limit(limit);
    let p = setup.params();
    let th = reference(&setup);
    let tag = format!(
        "{NAME} ({name}: k = {k} N/m, B = {b:.4} N s/m, velocityLimit {})",
        LIMIT_NAMES[limit as usize]
    );
    let t_release = th
        .t_release
        .ok_or("the closed-form throw is not released")?;
    let t_last = t_release.max(th.t_stroke.unwrap_or(0.0)) + 0.02;
    let t_end = (t_last / COMMON).ceil() * COMMON;
    let (x_floor, v_floor) = (p.l_motor, p.rigid_velocity());
    let mut rows = Vec::new();
    let mut runs = Vec::new();
    for h in STEPS {
        let end = if h < 1e-3 { SHORT_HORIZON } else { t_end };
        let samples = run_samples(fmu, &setup, h, end)?;
        let mut worst = (0.0, f64::NAN, f64::NAN);
        for s in &samples {
            let e = state_error(s, &th.state_at(s.t), x_floor, v_floor);
            if e.0 > worst.0 || e.0.is_nan() {
                worst = e;
            }
        }
        rows.push(Row {
            error: worst.0,
            pass: worst.0 <= TRAJECTORY_TOLERANCE,
            ..Row::absolute(
                &tag,
                &format!(
                    "x_l v_l x_m v_m at {} points to {end:.2} s, h = {h:e}: max rel. error",
                    samples.len()
                ),
                worst.1,
                worst.2,
                TRAJECTORY_TOLERANCE,
            )
        });
        runs.push((h, samples));
    }

    // Phase changes against the bisection reference, worst over the full-length runs.
    let refs = [
        ("t_stroke [s]", th.t_stroke, false),
        ("v_at_stroke (rel.)", th.v_at_stroke, true),
        ("t_release [s]", th.t_release, false),
        ("v_release (rel.)", th.v_release, true),
    ];
    for (i, (quantity, r, relative)) in refs.into_iter().enumerate() {
        let Some(r) = r else { continue };
        let mut worst: Option<Row> = None;
        for (h, samples) in runs.iter().filter(|(h, _)| *h >= 1e-3) {
            let last = samples.last().ok_or("no samples")?;
            let v = [
                last.t_stroke,
                last.v_at_stroke,
                last.t_release,
                last.v_release,
            ][i];
            let q = format!("{quantity} at h = 1e-3 and 1e-2 (worst: h = {h:e})");
            let row = if relative {
                Row::relative(&tag, &q, v, r, VELOCITY_TOLERANCE)
            } else {
                Row::absolute(&tag, &q, v, r, TIME_TOLERANCE)
            };
            if worst
                .as_ref()
                .is_none_or(|w| row.error > w.error || row.error.is_nan())
            {
                worst = Some(row);
            }
        }
        rows.extend(worst);
    }

    // The same answer at every step size: each run against the h = 1e-2 run at the common grid.
    let coarse = &runs[runs.len() - 1].1;
    let mut worst: f64 = 0.0;
    let mut points = 0;
    for (h, samples) in &runs[..runs.len() - 1] {
        let stride = (COMMON / h).round() as usize;
        for (j, s) in samples.iter().skip(stride - 1).step_by(stride).enumerate() {
            let c = &coarse[j];
            let as_state = State {
                x_l: c.x_l,
                v_l: c.v_l,
                x_m: c.x_m,
                v_m: c.v_m,
            };
            worst = worst.max(state_error(s, &as_state, x_floor, v_floor).0);
            points += 1;
        }
    }
    let fine = runs[1].1.last().ok_or("no samples")?;
    let last = coarse.last().ok_or("no samples")?;
    worst = worst
        .max((fine.t_release - last.t_release).abs())
        .max(floored(fine.v_release, last.v_release, v_floor));
    rows.push(Row {
        error: worst,
        pass: worst <= SAME_ANSWER_TOLERANCE,
        ..Row::absolute(
            &tag,
            &format!(
                "same answer at h = 1e-4, 1e-3, 1e-2: max difference at {points} common points \
                 and of t_release, v_release"
            ),
            worst,
            0.0,
            SAME_ANSWER_TOLERANCE,
        )
    });
    Ok(rows)
}

pub fn run(ctx: &Context) -> Result<Vec<Row>, String> {
    let path = ctx.fmus.join("Thrower.fmu");
    if !path.is_file() {
        return Err(format!(
            "{} is missing (run `harness package`)",
            path.display()
        ));
    }
    let fmu = Fmu::open(&path).map_err(|e| e.to_string())?;
    let mut rows = Vec::new();
    for limit in 0..3 {
        for (k, b, name) in cases() {
            match check(&fmu, k, b, name, limit) {
                Ok(r) => rows.extend(r),
                Err(e) => rows.push(Row::failure(
                    &format!("{NAME} ({name}, velocityLimit {limit})"),
                    &e,
                )),
            }
        }
    }
    Ok(rows)
}

/// Name of the scenario that only FMI 3.0 has.
pub const EARLY_RETURN: &str = "fmi3 Thrower: early return at the events";

/// The thrower through FMI 3.0 Co-Simulation with early return allowed, one `fmi3DoStep` of
/// 1 s after another: the FMU comes back at each located event, so the stroke end and the
/// release are `lastSuccessfulTime`s, against the closed-form throw. `ctx` holds the FMI 3.0
/// FMUs.
fn early_return(ctx: &Context) -> Result<Vec<Row>, String> {
    let fmu = Fmu::open(ctx.fmus.join("Thrower.fmu")).map_err(|e| e.to_string())?;
    let mut rows = Vec::new();
    for (event_mode, how) in [(false, "early return"), (true, "early return + event mode")] {
        for (k, b, name) in cases() {
            let setup = Setup::paper(k, b);
            let th = reference(&setup);
            let (Some(t_stroke), Some(t_release)) = (th.t_stroke, th.t_release) else {
                return Err(format!(
                    "{name}: the closed-form throw has no stroke end or release"
                ));
            };
            let options = CoSimulationOptions {
                event_mode_used: event_mode,
                early_return_allowed: true,
            };
            let mut inst = fmu
                .instantiate_with("early", InstanceOptions::default(), options)
                .map_err(|e| e.to_string())?;
            ThrowerRun::initialize(&mut inst, &setup)?;
            let mut returns = Vec::new();
            let mut t = 0.0;
            while t < 1.0 && returns.len() < 50 {
                let out = inst
                    .do_step_reporting(t, 1.0 - t, true)
                    .map_err(|e| format!("{name}: step from t = {t}: {e}"))?;
                t = out.last_successful_time;
                if out.early_return {
                    returns.push(t);
                }
            }
            let nearest = |target: f64| {
                returns
                    .iter()
                    .copied()
                    .min_by(|a, b| (a - target).abs().total_cmp(&(b - target).abs()))
                    .unwrap_or(f64::NAN)
            };
            let tag = format!("{EARLY_RETURN} ({how}, {name}: k = {k}, B = {b:.4})");
            rows.push(Row::absolute(
                &tag,
                "lastSuccessfulTime at the stroke end [s]",
                nearest(t_stroke),
                t_stroke,
                1e-11,
            ));
            rows.push(Row::absolute(
                &tag,
                "lastSuccessfulTime at the release [s]",
                nearest(t_release),
                t_release,
                1e-11,
            ));
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cases_span_every_damping_regime() {
        let zetas: Vec<f64> = cases()
            .iter()
            .map(|&(k, b, _)| Setup::paper(k, b).params().modal().zeta)
            .collect();
        assert_eq!(zetas[0], 0.0);
        assert!(zetas[1] > 0.0 && zetas[1] < 1.0);
        assert!((zetas[2] - 1.0).abs() < 1e-12);
        assert!(zetas[3] > 1.0);
    }

    #[test]
    fn floored_error_uses_the_floor_near_zero() {
        assert_eq!(floored(1e-12, 0.0, 1.0), 1e-12);
        assert!((floored(2.0, 1.0, 1e-3) - 1.0).abs() < 1e-15);
    }
}

//! The model scenarios again on the FMI 3.0 FMUs (`target/fmus/fmi3`, `target/test-fmus/fmi3`),
//! through the same importer: the two sets of FMUs come from one declaration per model and must
//! give the same verified results.

use super::{Context, Row, SCENARIOS, Scenario, oscillator, thrower, viscoelastic, vsa_arm};

/// The scenarios that exercise the models (the importer and master scenarios use C test FMUs).
pub const MODEL_SCENARIOS: [&str; 4] = [
    oscillator::NAME,
    viscoelastic::NAME,
    thrower::NAME,
    vsa_arm::NAME,
];

/// Prefix of the scenario names of the FMI 3.0 rows.
pub const PREFIX: &str = "fmi3 ";

/// `ctx` with the FMU folders of the FMI 3.0 versions.
pub fn context(ctx: &Context) -> Context {
    Context {
        root: ctx.root.clone(),
        fmus: ctx.fmus.join("fmi3"),
        test_fmus: ctx.test_fmus.join("fmi3"),
        scratch: ctx.scratch.join("fmi3"),
    }
}

/// Name of the scenario that only FMI 3.0 has.
pub const EARLY_RETURN: &str = "fmi3 Thrower: early return at the events";

/// The thrower through FMI 3.0 Co-Simulation with early return allowed, one `fmi3DoStep` of
/// 1 s after another: the FMU comes back at each located event, so the stroke end and the
/// release are `lastSuccessfulTime`s, against the closed-form throw.
fn early_return(ctx: &Context) -> Result<Vec<Row>, String> {
    use crate::import::{CoSimulationOptions, Fmu, InstanceOptions};
    use crate::reproduce::thrower::{Setup, ThrowerRun};
    let fmu = Fmu::open(ctx.fmus.join("fmi3").join("Thrower.fmu")).map_err(|e| e.to_string())?;
    let mut rows = Vec::new();
    for (event_mode, how) in [(false, "early return"), (true, "early return + event mode")] {
        for (k, b, name) in thrower::cases() {
            let setup = Setup::paper(k, b);
            let th = thrower::reference(&setup);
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

/// The model scenarios on the FMI 3.0 FMUs, their rows' scenario names prefixed with `fmi3 `,
/// and the FMI 3.0 early-return scenario.
pub fn run(ctx: &Context) -> Vec<Row> {
    let ctx3 = context(ctx);
    let scenarios: Vec<&Scenario> = SCENARIOS
        .iter()
        .filter(|s| MODEL_SCENARIOS.contains(&s.name))
        .collect();
    let mut rows = Vec::new();
    for s in scenarios {
        let name = format!("{PREFIX}{}", s.name);
        match (s.run)(&ctx3) {
            Ok(r) if r.is_empty() => rows.push(Row::failure(&name, "no rows")),
            Ok(r) => rows.extend(r.into_iter().map(|mut row| {
                row.scenario = format!("{PREFIX}{}", row.scenario);
                row
            })),
            Err(e) => rows.push(Row::failure(&name, &e)),
        }
    }
    match early_return(ctx) {
        Ok(r) => rows.extend(r),
        Err(e) => rows.push(Row::failure(EARLY_RETURN, &e)),
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_model_scenario_is_listed_once() {
        for name in MODEL_SCENARIOS {
            assert_eq!(
                SCENARIOS.iter().filter(|s| s.name == name).count(),
                1,
                "{name}"
            );
        }
    }
}

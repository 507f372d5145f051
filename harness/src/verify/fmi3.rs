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

/// The model scenarios on the FMI 3.0 FMUs, their rows' scenario names prefixed with `fmi3 `.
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

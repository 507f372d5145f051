//! The model scenarios again on the FMI 3.0 FMUs (`target/fmus/fmi3`, `target/test-fmus/fmi3`),
//! through the same importer: the two sets of FMUs come from one declaration per model and must
//! give the same verified results.

use super::{Context, Row, Scenario};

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

/// `scenarios` (the models' FMI 2.0 scenarios) on the FMI 3.0 FMUs, their rows' scenario names
/// prefixed with `fmi3 `, then `only3`, the scenarios only FMI 3.0 has, which name their rows
/// themselves.
pub fn run(ctx: &Context, scenarios: &[&Scenario], only3: &[&Scenario]) -> Vec<Row> {
    let ctx3 = context(ctx);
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
    rows.extend(super::run(&ctx3, only3));
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmu_folder(ctx: &Context) -> Result<Vec<Row>, String> {
        let folder = ctx.fmus.to_string_lossy().into_owned();
        Ok(vec![Row::absolute("s", &folder, 1.0, 1.0, 0.0)])
    }

    fn broken(_: &Context) -> Result<Vec<Row>, String> {
        Err("no FMU".into())
    }

    #[test]
    fn the_fmi3_rows_are_prefixed_and_see_the_fmi3_folders() {
        let ctx = Context {
            root: "r".into(),
            fmus: "f".into(),
            test_fmus: "t".into(),
            scratch: "s".into(),
        };
        let model = Scenario {
            name: "model",
            run: fmu_folder,
        };
        let failing = Scenario {
            name: "failing",
            run: broken,
        };
        let only = Scenario {
            name: "fmi3 only",
            run: fmu_folder,
        };
        let rows = run(&ctx, &[&model, &failing], &[&only]);
        let names: Vec<&str> = rows.iter().map(|r| r.scenario.as_str()).collect();
        assert_eq!(names, ["fmi3 s", "fmi3 failing", "s"]);
        let fmi3 = std::path::Path::new("f").join("fmi3");
        assert_eq!(rows[0].quantity, fmi3.to_string_lossy());
        assert_eq!(rows[2].quantity, fmi3.to_string_lossy());
        assert!(!rows[1].pass && rows[1].quantity.contains("no FMU"));
    }
}

//! `harness verify`: every scenario compares FMU results with an independent reference (a
//! closed form or an exact recurrence) and reports one row per compared quantity. The models'
//! scenarios come from their entries in [`crate::registry`]; this module has the row type, the
//! runner, the report formats and the harness's own scenarios (importer and master, on C test
//! FMUs).

pub mod fmi3;
mod importer;
mod master;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One compared quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub scenario: String,
    pub quantity: String,
    pub fmu: f64,
    pub reference: f64,
    pub error: f64,
    pub tolerance: f64,
    pub pass: bool,
}

impl Row {
    /// Absolute error `|fmu - reference|` against `tolerance`.
    pub fn absolute(
        scenario: &str,
        quantity: &str,
        fmu: f64,
        reference: f64,
        tolerance: f64,
    ) -> Row {
        let error = (fmu - reference).abs();
        Row {
            scenario: scenario.into(),
            quantity: quantity.into(),
            fmu,
            reference,
            error,
            tolerance,
            pass: error <= tolerance,
        }
    }

    /// Relative error `|fmu - reference| / |reference|` against `tolerance`.
    pub fn relative(
        scenario: &str,
        quantity: &str,
        fmu: f64,
        reference: f64,
        tolerance: f64,
    ) -> Row {
        let error = (fmu - reference).abs() / reference.abs();
        Row {
            error,
            pass: error <= tolerance,
            ..Row::absolute(scenario, quantity, fmu, reference, tolerance)
        }
    }

    /// A scenario that could not run: a failed row carrying the reason.
    pub fn failure(scenario: &str, reason: &str) -> Row {
        Row {
            scenario: scenario.into(),
            quantity: format!("could not run: {reason}"),
            fmu: f64::NAN,
            reference: f64::NAN,
            error: f64::NAN,
            tolerance: f64::NAN,
            pass: false,
        }
    }
}

/// What a scenario may use.
#[derive(Debug, Clone)]
pub struct Context {
    /// Workspace root.
    pub root: PathBuf,
    /// `target/fmus`: the packaged models.
    pub fmus: PathBuf,
    /// `target/test-fmus`: the packaged test fixtures.
    pub test_fmus: PathBuf,
    /// A scratch directory for this run.
    pub scratch: PathBuf,
}

/// A named group of checks.
pub struct Scenario {
    pub name: &'static str,
    pub run: fn(&Context) -> Result<Vec<Row>, String>,
}

/// The harness's own scenarios, run before the models' (the FMI 2.0 importer and the master
/// on C test FMUs).
pub const HARNESS_SCENARIOS: &[Scenario] = &[
    Scenario {
        name: importer::NAME,
        run: importer::run,
    },
    Scenario {
        name: master::NAME,
        run: master::run,
    },
];

/// Runs `scenarios`; a scenario that fails to run contributes one failed row.
pub fn run(ctx: &Context, scenarios: &[&Scenario]) -> Vec<Row> {
    let mut rows = Vec::new();
    for s in scenarios {
        match (s.run)(ctx) {
            Ok(r) if r.is_empty() => rows.push(Row::failure(s.name, "no rows")),
            Ok(r) => rows.extend(r),
            Err(e) => rows.push(Row::failure(s.name, &e)),
        }
    }
    rows
}

fn number(v: f64) -> String {
    if v.is_nan() {
        "-".into()
    } else if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e-3 && v.abs() < 1e6 {
        format!("{v:.9}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{v:.6e}")
    }
}

const HEADER: [&str; 7] = [
    "scenario",
    "quantity",
    "FMU",
    "reference",
    "error",
    "tolerance",
    "pass",
];

fn cells(r: &Row) -> [String; 7] {
    [
        r.scenario.clone(),
        r.quantity.clone(),
        number(r.fmu),
        number(r.reference),
        number(r.error),
        number(r.tolerance),
        if r.pass { "yes".into() } else { "NO".into() },
    ]
}

/// The rows as an aligned plain-text table.
pub fn table(rows: &[Row]) -> String {
    let body: Vec<[String; 7]> = rows.iter().map(cells).collect();
    let mut width = HEADER.map(str::len);
    for c in &body {
        for (w, cell) in width.iter_mut().zip(c) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let mut out = String::new();
    let mut line = |cells: &[String]| {
        let parts: Vec<String> = cells
            .iter()
            .zip(width)
            .enumerate()
            .map(|(i, (c, w))| {
                if (2..6).contains(&i) {
                    format!("{c:>w$}")
                } else {
                    format!("{c:<w$}")
                }
            })
            .collect();
        let _ = writeln!(out, "{}", parts.join("  ").trim_end());
    };
    line(&HEADER.map(String::from));
    line(&width.map(|w| "-".repeat(w)));
    for c in &body {
        line(c);
    }
    out
}

/// The rows as the Markdown page docs/verification.md.
pub fn markdown(rows: &[Row]) -> String {
    let failed = rows.iter().filter(|r| !r.pass).count();
    let mut out = String::from(
        "# Verification report\n\n\
         Generated by `cargo run --release -p harness -- verify`. Each row compares a result \
         computed through an FMU with an independent reference (closed form or exact \
         recurrence); `error` is absolute unless the quantity says relative.\n\n",
    );
    let _ = writeln!(
        out,
        "{} rows, {} passed, {} failed.\n",
        rows.len(),
        rows.len() - failed,
        failed
    );
    let _ = writeln!(out, "| {} |", HEADER.join(" | "));
    let _ = writeln!(out, "|{}", "---|".repeat(HEADER.len()));
    for r in rows {
        let c = cells(r).map(|s| s.replace('|', "\\|"));
        let _ = writeln!(out, "| {} |", c.join(" | "));
    }
    out
}

/// The rows as CSV with every number in round-trip precision, for comparing runs (e.g. one
/// platform's binaries against another's with `harness compare`).
pub fn csv(rows: &[Row]) -> String {
    let mut out = String::from("scenario,quantity,fmu,reference,error,tolerance,pass\n");
    for r in rows {
        let _ = writeln!(
            out,
            "{},{},{:?},{:?},{:?},{:?},{}",
            crate::compare::quote(&r.scenario),
            crate::compare::quote(&r.quantity),
            r.fmu,
            r.reference,
            r.error,
            r.tolerance,
            u8::from(r.pass)
        );
    }
    out
}

/// Writes `markdown(rows)` to `root/docs/verification.md`.
pub fn write_report(root: &Path, rows: &[Row]) -> Result<PathBuf, String> {
    let path = root.join("docs").join("verification.md");
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    std::fs::write(&path, markdown(rows))
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_pass_only_within_tolerance() {
        assert!(Row::absolute("s", "q", 1.0, 1.0 + 1e-9, 1e-8).pass);
        assert!(!Row::absolute("s", "q", 1.0, 1.1, 1e-8).pass);
        assert!(Row::relative("s", "q", 100.0, 100.1, 1e-2).pass);
        assert!(!Row::relative("s", "q", 100.0, 110.0, 1e-2).pass);
        // NaN never passes.
        assert!(!Row::absolute("s", "q", f64::NAN, 1.0, 1.0).pass);
        assert!(!Row::failure("s", "boom").pass);
    }

    #[test]
    fn the_table_is_aligned_and_the_report_counts_failures() {
        let rows = vec![
            Row::absolute("a", "x(1)", 0.5, 0.5, 1e-12),
            Row::failure("longer scenario", "missing FMU"),
        ];
        let t = table(&rows);
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 4);
        let col = lines[0].find("quantity").unwrap();
        assert_eq!(lines[2].find("x(1)"), Some(col));
        assert!(lines[3].ends_with("NO"));
        let csv = csv(&rows);
        assert!(csv.starts_with("scenario,quantity,fmu,reference,"));
        assert!(csv.contains("a,x(1),0.5,0.5,0.0,1e-12,1\n"), "{csv}");
        let md = markdown(&rows);
        assert!(md.contains("2 rows, 1 passed, 1 failed."));
        assert!(md.contains("| a | x(1) | 0.5 | 0.5 | 0 |"));
    }

    #[test]
    fn failing_scenarios_become_failed_rows() {
        fn broken(_: &Context) -> Result<Vec<Row>, String> {
            Err("no FMU".into())
        }
        let ctx = Context {
            root: ".".into(),
            fmus: ".".into(),
            test_fmus: ".".into(),
            scratch: ".".into(),
        };
        let rows = run(
            &ctx,
            &[&Scenario {
                name: "broken",
                run: broken,
            }],
        );
        assert_eq!(rows.len(), 1);
        assert!(!rows[0].pass);
        assert!(rows[0].quantity.contains("no FMU"));
    }
}

//! Comparing two runs of the same FMUs, e.g. the native binaries against the Windows ones under
//! wine: `harness verify --csv` files (row by row) or result tables (column by column, at the
//! same times). Values agree when they are within 1e-12 relative, or 1e-14 absolute where both
//! are below 1e-2 in magnitude; two NaNs agree.

use std::fmt::Write as _;
use std::path::Path;

/// Relative tolerance between platforms.
pub const RELATIVE: f64 = 1e-12;
/// Absolute tolerance for values below [`SMALL`].
pub const ABSOLUTE: f64 = 1e-14;
/// Below this magnitude the absolute tolerance applies.
pub const SMALL: f64 = 1e-2;

/// One compared value.
#[derive(Debug, Clone, PartialEq)]
pub struct Compared {
    /// What was compared (`scenario / quantity`, or `column @ t = ...`).
    pub what: String,
    pub a: f64,
    pub b: f64,
}

impl Compared {
    /// `|a - b|`, relative to the larger magnitude where that is at least [`SMALL`].
    pub fn difference(&self) -> f64 {
        if self.a.is_nan() && self.b.is_nan() {
            return 0.0;
        }
        if self.a == self.b {
            return 0.0;
        }
        let d = (self.a - self.b).abs();
        let scale = self.a.abs().max(self.b.abs());
        if scale >= SMALL { d / scale } else { d }
    }

    /// Whether the difference is within the tolerance that applies.
    pub fn agrees(&self) -> bool {
        let scale = self.a.abs().max(self.b.abs());
        let tol = if scale >= SMALL { RELATIVE } else { ABSOLUTE };
        self.difference() <= tol
    }
}

/// The outcome of a comparison.
#[derive(Debug, Clone, Default)]
pub struct Comparison {
    pub values: Vec<Compared>,
    /// Keys present in one file only, and other structural differences.
    pub mismatches: Vec<String>,
}

impl Comparison {
    pub fn passed(&self) -> bool {
        self.passed_within(RELATIVE, ABSOLUTE)
    }

    /// Whether every value agrees within `relative` (or `absolute` below [`SMALL`]).
    pub fn passed_within(&self, relative: f64, absolute: f64) -> bool {
        let agrees = |c: &Compared| {
            let scale = c.a.abs().max(c.b.abs());
            c.difference() <= if scale >= SMALL { relative } else { absolute }
        };
        self.mismatches.is_empty() && !self.values.is_empty() && self.values.iter().all(agrees)
    }

    /// The compared value with the largest difference.
    pub fn largest(&self) -> Option<&Compared> {
        self.values
            .iter()
            .max_by(|x, y| x.difference().total_cmp(&y.difference()))
    }

    /// One line: how many values, the largest difference and where.
    pub fn summary(&self) -> String {
        let failed = self.values.iter().filter(|c| !c.agrees()).count();
        let mut s = format!(
            "{} values compared, {failed} outside 1e-12 relative / 1e-14 absolute",
            self.values.len()
        );
        if let Some(c) = self.largest() {
            let _ = write!(
                s,
                "; largest difference {:.3e} ({}: {:?} vs {:?})",
                c.difference(),
                c.what,
                c.a,
                c.b
            );
        }
        if !self.mismatches.is_empty() {
            let _ = write!(
                s,
                "; {} mismatches: {}",
                self.mismatches.len(),
                self.mismatches.join("; ")
            );
        }
        s
    }

    /// Every compared value as CSV (`what,a,b,difference,agrees`).
    pub fn to_csv(&self, a_name: &str, b_name: &str) -> String {
        let mut out = format!("what,{a_name},{b_name},difference,agrees\n");
        for c in &self.values {
            let _ = writeln!(
                out,
                "{},{:?},{:?},{:e},{}",
                quote(&c.what),
                c.a,
                c.b,
                c.difference(),
                u8::from(c.agrees())
            );
        }
        out
    }
}

/// A CSV field, quoted if it needs to be.
pub fn quote(field: &str) -> String {
    if field.contains([',', '"', '\n']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

/// Splits one CSV line into fields (RFC 4180 quoting).
pub fn split_line(line: &str) -> Vec<String> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    fields.push(field);
    fields
}

fn number(text: &str, what: &str) -> Result<f64, String> {
    match text.trim() {
        "" | "NaN" | "nan" => Ok(f64::NAN),
        t => t
            .parse::<f64>()
            .map_err(|e| format!("{what}: '{t}' is not a number: {e}")),
    }
}

fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// `(key, values)` rows of a `harness verify --csv` file: the key is `scenario / quantity`, the
/// values the FMU's and the reference.
fn verify_rows(text: &str, path: &Path) -> Result<Vec<(String, f64, f64)>, String> {
    let mut lines = text.lines();
    let header = lines.next().map(split_line).unwrap_or_default();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("{}: no column '{name}'", path.display()))
    };
    let (s, q, f, r) = (
        col("scenario")?,
        col("quantity")?,
        col("fmu")?,
        col("reference")?,
    );
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate().filter(|(_, l)| !l.is_empty()) {
        let cells = split_line(line);
        let cell = |j: usize| cells.get(j).map(String::as_str).unwrap_or("");
        let what = format!("{}:{}", path.display(), i + 2);
        rows.push((
            format!("{} / {}", cell(s), cell(q)),
            number(cell(f), &what)?,
            number(cell(r), &what)?,
        ));
    }
    Ok(rows)
}

/// Compares two `harness verify --csv` files row by row: the FMU values, and the references
/// (computed by each platform's harness).
pub fn verify_files(a: &Path, b: &Path) -> Result<Comparison, String> {
    let ra = verify_rows(&read(a)?, a)?;
    let rb = verify_rows(&read(b)?, b)?;
    let mut c = Comparison::default();
    if ra.len() != rb.len() {
        c.mismatches
            .push(format!("{} rows against {}", ra.len(), rb.len()));
    }
    for ((ka, fa, refa), (kb, fb, refb)) in ra.iter().zip(&rb) {
        if ka != kb {
            c.mismatches.push(format!("row '{ka}' against '{kb}'"));
            continue;
        }
        c.values.push(Compared {
            what: format!("{ka} [FMU]"),
            a: *fa,
            b: *fb,
        });
        c.values.push(Compared {
            what: format!("{ka} [reference]"),
            a: *refa,
            b: *refb,
        });
    }
    Ok(c)
}

/// A result CSV (`time` first): names and rows.
fn table(text: &str, path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let mut lines = text.lines();
    let header = lines.next().map(split_line).unwrap_or_default();
    if header.first().map(String::as_str) != Some("time") {
        return Err(format!(
            "{}: the first column is not 'time'",
            path.display()
        ));
    }
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate().filter(|(_, l)| !l.is_empty()) {
        let what = format!("{}:{}", path.display(), i + 2);
        let row = split_line(line)
            .iter()
            .map(|c| number(c, &what))
            .collect::<Result<Vec<f64>, String>>()?;
        if row.len() != header.len() {
            return Err(format!(
                "{what}: {} fields, the header has {}",
                row.len(),
                header.len()
            ));
        }
        rows.push(row);
    }
    Ok((header, rows))
}

/// Compares two result CSVs at the times they share (equal to 1e-9 relative) over the columns
/// they share; `b` may cover only part of `a`'s times (a run resumed from a saved state).
pub fn result_files(a: &Path, b: &Path) -> Result<Comparison, String> {
    let (ha, ra) = table(&read(a)?, a)?;
    let (hb, rb) = table(&read(b)?, b)?;
    let mut c = Comparison::default();
    let columns: Vec<(usize, usize)> = ha
        .iter()
        .enumerate()
        .skip(1)
        .filter_map(|(i, n)| hb.iter().position(|m| m == n).map(|j| (i, j)))
        .collect();
    if columns.is_empty() {
        c.mismatches.push("no common columns".into());
    }
    for name in hb.iter().skip(1).filter(|n| !ha.contains(n)) {
        c.mismatches
            .push(format!("column '{name}' only in {}", b.display()));
    }
    let mut k = 0;
    for row_b in &rb {
        let t = row_b[0];
        let tol = 1e-9 * t.abs().max(1.0);
        while k < ra.len() && ra[k][0] < t - tol {
            k += 1;
        }
        match ra.get(k) {
            Some(row_a) if (row_a[0] - t).abs() <= tol => {
                for &(i, j) in &columns {
                    c.values.push(Compared {
                        what: format!("{} @ t = {t}", ha[i]),
                        a: row_a[i],
                        b: row_b[j],
                    });
                }
            }
            _ => c
                .mismatches
                .push(format!("t = {t} of {} not in {}", b.display(), a.display())),
        }
    }
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cmp(a: f64, b: f64) -> Compared {
        Compared {
            what: "x".into(),
            a,
            b,
        }
    }

    #[test]
    fn tolerances_are_relative_above_small_values_and_absolute_below() {
        assert!(cmp(1.0, 1.0 + 5e-13).agrees());
        assert!(!cmp(1.0, 1.0 + 5e-12).agrees());
        assert!(cmp(1e6, 1e6 * (1.0 + 5e-13)).agrees());
        assert!(cmp(1e-5, 1e-5 + 5e-15).agrees());
        assert!(!cmp(1e-5, 1e-5 + 5e-14).agrees());
        assert!(cmp(f64::NAN, f64::NAN).agrees());
        assert!(!cmp(f64::NAN, 1.0).agrees());
        assert!(!cmp(1.0, f64::INFINITY).agrees());
    }

    #[test]
    fn csv_lines_split_with_quotes() {
        assert_eq!(split_line("a,\"b, c\",\"d\"\"e\""), ["a", "b, c", "d\"e"]);
        assert_eq!(split_line(&quote("x, \"y\"")), ["x, \"y\""]);
    }

    fn scratch(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("harness-compare-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn verify_files_compare_row_by_row() {
        let a = scratch(
            "a.csv",
            "scenario,quantity,fmu,reference\ns,\"q, 1\",1.5,1.5\ns,q2,2,NaN\n",
        );
        let b = scratch(
            "b.csv",
            "scenario,quantity,fmu,reference\ns,\"q, 1\",1.5,1.5\ns,q2,2.1,NaN\n",
        );
        let c = verify_files(&a, &b).unwrap();
        assert_eq!(c.values.len(), 4);
        assert!(!c.passed());
        let worst = c.largest().unwrap();
        assert_eq!(worst.what, "s / q2 [FMU]");
        assert!(
            c.to_csv("native", "wine")
                .contains("\"s / q, 1 [FMU]\",1.5,1.5,0e0,1")
        );
        let same = verify_files(&a, &a).unwrap();
        assert!(same.passed(), "{}", same.summary());
        assert!(!c.passed_within(1e-2, 1e-14));
        assert!(c.passed_within(0.1, 1e-14));
    }

    #[test]
    fn result_files_align_on_time() {
        let a = scratch("r1.csv", "time,x,y\n0,1,2\n0.5,1.5,2.5\n1,2,3\n");
        let b = scratch("r2.csv", "time,x\n0.5,1.5\n1,2\n");
        let c = result_files(&a, &b).unwrap();
        assert!(c.passed(), "{}", c.summary());
        assert_eq!(c.values.len(), 2);
        let off = scratch("r3.csv", "time,x\n0.75,1.5\n");
        assert!(!result_files(&a, &off).unwrap().passed());
        let bad = scratch("r4.csv", "t,x\n0,1\n");
        assert!(result_files(&a, &bad).is_err());
    }
}

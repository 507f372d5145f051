//! The CSV dialect of the compatibility information (the FMI Cross-Check rules, appendix B):
//! comma-separated, the header's names in double quotes with `"time"` first, unquoted C
//! floating-point literals, Booleans as 0 and 1, no comments, and no file above 1 MB.

use std::fmt::Write as _;

use crate::results::ResultTable;

/// Largest CSV file the rules allow (1 MB, as fmpy's validation counts it).
pub const MAX_CSV_BYTES: usize = 1_000_000;
/// Most variables a reference result should hold (the rules recommend at most 10).
pub const MAX_REFERENCE_VARIABLES: usize = 10;

/// The header line: `"time"` and the names, each in double quotes.
fn header(names: &[String]) -> String {
    let mut out = String::from("\"time\"");
    for n in names {
        // The rules' names are the FMU's; a quote inside one is doubled as in RFC 4180.
        let _ = write!(out, ",\"{}\"", n.replace('"', "\"\""));
    }
    out.push('\n');
    out
}

/// `table` in the cross-check dialect, or why it cannot be one (too large, a time going
/// backwards, a value that is not finite).
pub fn to_csv(table: &ResultTable) -> Result<String, String> {
    let mut last = f64::NEG_INFINITY;
    for (t, row) in table.time.iter().zip(&table.rows) {
        if !t.is_finite() || *t < last {
            return Err(format!(
                "time {t:?} after {last:?}: times must be finite and increasing"
            ));
        }
        last = *t;
        if let Some((v, name)) = row.iter().zip(&table.names).find(|(v, _)| !v.is_finite()) {
            return Err(format!("'{name}' is {v} at t = {t:?}"));
        }
    }
    // The data lines are the harness's own (shortest round-trip numbers, which are C literals
    // such as `0.5` and `1e-7`); only the header is quoted differently.
    let mut out = header(&table.names);
    table.write_rows(&mut out);
    if out.len() > MAX_CSV_BYTES {
        return Err(format!(
            "{} bytes, more than the {MAX_CSV_BYTES} a compatibility CSV may have \
             (a longer output interval or fewer variables)",
            out.len()
        ));
    }
    Ok(out)
}

/// The rows of `table` at `start + n * interval` (the first row at each such time), so that a
/// reference result can be sampled more coarsely than the communication step it was made
/// with. `interval` must be positive.
pub fn sample(table: &ResultTable, start: f64, interval: f64) -> ResultTable {
    let mut out = ResultTable::new(table.names.clone(), table.kinds.clone());
    let mut next = 0_i64;
    for (t, row) in table.time.iter().zip(&table.rows) {
        let n = ((t - start) / interval).round();
        let on_grid = (t - (start + n * interval)).abs() <= 1e-9 * interval;
        if on_grid && n as i64 >= next {
            out.push(*t, row.clone());
            next = n as i64 + 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::ColumnKind;

    fn table(names: &[&str], kinds: &[ColumnKind]) -> ResultTable {
        ResultTable::new(
            names.iter().map(|s| s.to_string()).collect(),
            kinds.to_vec(),
        )
    }

    #[test]
    fn header_is_quoted_and_numbers_are_not() {
        let mut t = table(
            &["x", "on", "n"],
            &[ColumnKind::Real, ColumnKind::Boolean, ColumnKind::Integer],
        );
        t.push(0.0, vec![0.1 + 0.2, 1.0, 3.0]);
        t.push(0.5, vec![1e-7, 0.0, -2.0]);
        let csv = to_csv(&t).unwrap();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "\"time\",\"x\",\"on\",\"n\"");
        assert_eq!(lines[1], "0.0,0.30000000000000004,1,3");
        assert_eq!(lines[2], "0.5,1e-7,0,-2");
        assert!(!csv.contains('#'));
        assert!(csv.ends_with('\n'));
    }

    #[test]
    fn quotes_in_names_are_doubled() {
        let t = table(&["a\"b"], &[ColumnKind::Real]);
        assert!(to_csv(&t).unwrap().starts_with("\"time\",\"a\"\"b\"\n"));
    }

    #[test]
    fn rejects_non_finite_values_and_backward_times() {
        let mut t = table(&["x"], &[ColumnKind::Real]);
        t.push(0.0, vec![f64::NAN]);
        assert!(to_csv(&t).unwrap_err().contains("'x' is NaN"));
        let mut t = table(&["x"], &[ColumnKind::Real]);
        t.push(1.0, vec![0.0]);
        t.push(0.5, vec![0.0]);
        assert!(to_csv(&t).unwrap_err().contains("increasing"));
    }

    #[test]
    fn a_file_above_one_megabyte_is_an_error() {
        let mut t = table(&["x"], &[ColumnKind::Real]);
        // Each row is "<time>,0.30000000000000004\n", at least 24 bytes.
        for k in 0..50_000 {
            t.push(k as f64, vec![0.1 + 0.2]);
        }
        let e = to_csv(&t).unwrap_err();
        assert!(e.contains("more than the 1000000"), "{e}");
        t.rows.truncate(1000);
        t.time.truncate(1000);
        assert!(to_csv(&t).unwrap().len() < MAX_CSV_BYTES);
    }

    #[test]
    fn sampling_keeps_the_first_row_at_each_output_time() {
        let mut t = table(&["x"], &[ColumnKind::Real]);
        for k in 0..=10 {
            t.push(k as f64 * 1e-3, vec![k as f64]);
        }
        // A repeated time (an input step) on an output point: the first row is kept.
        t.time.insert(5, 4e-3);
        t.rows.insert(5, vec![-1.0]);
        let s = sample(&t, 0.0, 2e-3);
        assert_eq!(s.time, vec![0.0, 2e-3, 4e-3, 6e-3, 8e-3, 1e-2]);
        assert_eq!(s.column("x"), Some(vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]));
    }
}

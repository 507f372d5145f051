//! Input signals from a CSV file in the FMI cross-check format: a header with `time` and the
//! input names, then rows of numbers. Reals are interpolated linearly; a time that appears twice
//! marks a step (the later row holds from that instant on); Integer and Boolean inputs are held
//! piecewise constant. Outside the table the first/last row holds.

use std::path::Path;

/// Times closer than this (relative to max(1, |t|)) are the same instant, so that a master's
/// `t0 + n h` hits the table's step instants despite rounding.
const SAME_INSTANT: f64 = 1e-12;

#[derive(Debug, Clone, PartialEq)]
pub struct InputTable {
    /// Column names after `time`.
    pub names: Vec<String>,
    times: Vec<f64>,
    /// `columns[j][i]`: value of input `j` in row `i`.
    columns: Vec<Vec<f64>>,
}

fn unquote(s: &str) -> &str {
    let s = s.trim();
    s.strip_prefix('"')
        .and_then(|s| s.strip_suffix('"'))
        .unwrap_or(s)
}

fn parse_number(text: &str) -> Option<f64> {
    match unquote(text) {
        "true" => Some(1.0),
        "false" => Some(0.0),
        t => t.parse().ok(),
    }
}

impl InputTable {
    pub fn read(path: &Path) -> Result<InputTable, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read input file {}: {e}", path.display()))?;
        InputTable::parse(&text).map_err(|e| format!("input file {}: {e}", path.display()))
    }

    pub fn parse(text: &str) -> Result<InputTable, String> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let (_, header) = lines.next().ok_or("the file is empty")?;
        let mut names: Vec<String> = header.split(',').map(|s| unquote(s).to_string()).collect();
        if names.is_empty() || !names[0].eq_ignore_ascii_case("time") {
            return Err(format!(
                "the first column must be 'time', found '{}'",
                names.first().map_or("", String::as_str)
            ));
        }
        names.remove(0);
        let mut times = Vec::new();
        let mut columns = vec![Vec::new(); names.len()];
        for (i, line) in lines {
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != names.len() + 1 {
                return Err(format!(
                    "line {}: {} fields, expected {}",
                    i + 1,
                    fields.len(),
                    names.len() + 1
                ));
            }
            let mut row = Vec::with_capacity(fields.len());
            for f in &fields {
                row.push(
                    parse_number(f)
                        .ok_or_else(|| format!("line {}: '{}' is not a number", i + 1, f.trim()))?,
                );
            }
            let t = row[0];
            if !t.is_finite() {
                return Err(format!("line {}: time {t} is not finite", i + 1));
            }
            if times.last().is_some_and(|&last| t < last) {
                return Err(format!("line {}: time {t:?} goes backwards", i + 1));
            }
            times.push(t);
            for (col, v) in columns.iter_mut().zip(&row[1..]) {
                col.push(*v);
            }
        }
        if times.is_empty() {
            return Err("the file has a header but no rows".into());
        }
        Ok(InputTable {
            names,
            times,
            columns,
        })
    }

    pub fn column(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Index of the last row at or before `t` (treating near-equal times as equal).
    fn row_at(&self, t: f64) -> Option<usize> {
        let eps = SAME_INSTANT * t.abs().max(1.0);
        let after = self.times.partition_point(|&x| x <= t + eps);
        after.checked_sub(1)
    }

    /// Linear interpolation of column `col` at `t`; at a repeated time, the later row.
    pub fn interpolate(&self, col: usize, t: f64) -> f64 {
        let values = &self.columns[col];
        let Some(i) = self.row_at(t) else {
            return values[0];
        };
        let eps = SAME_INSTANT * t.abs().max(1.0);
        if i + 1 == self.times.len() || (self.times[i] - t).abs() <= eps {
            return values[i];
        }
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        let w = (t - t0) / (t1 - t0);
        values[i] + w * (values[i + 1] - values[i])
    }

    /// Instants where the table steps (a time given twice), in increasing order: a simulation
    /// puts a communication point on each so the step takes effect exactly there.
    pub fn step_instants(&self) -> Vec<f64> {
        let mut out: Vec<f64> = Vec::new();
        for w in self.times.windows(2) {
            let eps = SAME_INSTANT * w[1].abs().max(1.0);
            if (w[1] - w[0]).abs() <= eps && out.last().is_none_or(|&l| (w[1] - l).abs() > eps) {
                out.push(w[1]);
            }
        }
        out
    }

    /// Instants where a held (piecewise-constant) input changes: every distinct row time after
    /// the first, in increasing order.
    pub fn row_instants(&self) -> Vec<f64> {
        let mut out: Vec<f64> = Vec::new();
        for &t in self.times.iter().skip(1) {
            let eps = SAME_INSTANT * t.abs().max(1.0);
            if out.last().is_none_or(|&l| (t - l).abs() > eps) && (t - self.times[0]).abs() > eps {
                out.push(t);
            }
        }
        out
    }

    /// Piecewise-constant value of column `col` at `t`: the last row at or before `t`.
    pub fn hold(&self, col: usize, t: f64) -> f64 {
        let values = &self.columns[col];
        self.row_at(t).map_or(values[0], |i| values[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TABLE: &str = "\"time\",\"u\",\"n\"\n0,0,1\n1,2,2\n1,10,3\n3,14,4\n";

    #[test]
    fn held_inputs_change_at_every_row_time() {
        let t = InputTable::parse(TABLE).unwrap();
        assert_eq!(t.row_instants(), vec![1.0, 3.0]);
    }

    #[test]
    fn repeated_times_are_step_instants() {
        let t = InputTable::parse(TABLE).unwrap();
        assert_eq!(t.step_instants(), vec![1.0]);
        let t = InputTable::parse("time,u\n0,0\n2,1\n").unwrap();
        assert!(t.step_instants().is_empty());
    }

    #[test]
    fn interpolates_linearly_between_rows() {
        let t = InputTable::parse(TABLE).unwrap();
        assert_eq!(t.names, ["u", "n"]);
        assert_eq!(t.interpolate(0, 0.0), 0.0);
        assert_eq!(t.interpolate(0, 0.25), 0.5);
        assert_eq!(t.interpolate(0, 2.0), 12.0);
        assert_eq!(t.interpolate(0, 2.5), 13.0);
    }

    #[test]
    fn a_repeated_time_is_a_step() {
        let t = InputTable::parse(TABLE).unwrap();
        // Just before the step the left segment applies, at and after it the right one.
        assert!((t.interpolate(0, 1.0 - 1e-6) - 2.0).abs() < 1e-5);
        assert_eq!(t.interpolate(0, 1.0), 10.0);
        // A master's rounded communication point still hits the instant.
        assert_eq!(t.interpolate(0, 0.1 * 10.0 - 1e-15), 10.0);
    }

    #[test]
    fn holds_outside_the_table_and_for_discrete_inputs() {
        let t = InputTable::parse(TABLE).unwrap();
        assert_eq!(t.interpolate(0, -1.0), 0.0);
        assert_eq!(t.interpolate(0, 5.0), 14.0);
        assert_eq!(t.hold(1, 0.5), 1.0);
        assert_eq!(t.hold(1, 1.0), 3.0);
        assert_eq!(t.hold(1, 2.9), 3.0);
        assert_eq!(t.hold(1, 3.0), 4.0);
        assert_eq!(t.hold(1, -2.0), 1.0);
    }

    #[test]
    fn rejects_malformed_tables() {
        assert!(InputTable::parse("").is_err());
        assert!(
            InputTable::parse("t,u\n0,1\n")
                .unwrap_err()
                .contains("'time'")
        );
        assert!(
            InputTable::parse("time,u\n0,1,2\n")
                .unwrap_err()
                .contains("line 2")
        );
        assert!(
            InputTable::parse("time,u\n0,x\n")
                .unwrap_err()
                .contains("'x'")
        );
        assert!(
            InputTable::parse("time,u\n1,0\n0,1\n")
                .unwrap_err()
                .contains("backwards")
        );
        assert!(
            InputTable::parse("time,u\n")
                .unwrap_err()
                .contains("no rows")
        );
    }

    #[test]
    fn accepts_booleans_and_comments() {
        let t = InputTable::parse("# comment\ntime,b\n0,false\n\n1,true\n").unwrap();
        assert_eq!(t.hold(0, 0.5), 0.0);
        assert_eq!(t.hold(0, 1.5), 1.0);
    }
}

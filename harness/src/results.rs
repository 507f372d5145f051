//! Simulation results and their CSV form: first column `time`, then one column per recorded
//! variable named as in the FMU, Booleans as 0/1, Reals with round-trip precision. Readable by
//! pandas and by fmpy's `read_csv`.

use std::fmt::Write as _;
use std::path::Path;

/// How a column's numbers are printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    Real,
    /// Integer and Enumeration values.
    Integer,
    /// 0 or 1.
    Boolean,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ResultTable {
    /// Names of the recorded variables (without `time`).
    pub names: Vec<String>,
    pub kinds: Vec<ColumnKind>,
    /// Communication points.
    pub time: Vec<f64>,
    /// `rows[i][j]`: variable `j` at `time[i]`.
    pub rows: Vec<Vec<f64>>,
}

impl ResultTable {
    pub fn new(names: Vec<String>, kinds: Vec<ColumnKind>) -> ResultTable {
        ResultTable {
            names,
            kinds,
            time: Vec::new(),
            rows: Vec::new(),
        }
    }

    pub fn push(&mut self, t: f64, row: Vec<f64>) {
        self.time.push(t);
        self.rows.push(row);
    }

    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.names.iter().position(|n| n == name)?;
        Some(self.rows.iter().map(|r| r[j]).collect())
    }

    /// The last value of column `name`.
    pub fn last(&self, name: &str) -> Option<f64> {
        let j = self.names.iter().position(|n| n == name)?;
        self.rows.last().map(|r| r[j])
    }

    pub fn to_csv(&self) -> String {
        let mut out = String::from("time");
        for n in &self.names {
            out.push(',');
            out.push_str(&crate::compare::quote(n));
        }
        out.push('\n');
        self.write_rows(&mut out);
        out
    }

    /// The data lines of [`ResultTable::to_csv`], appended to `out`: time first, Reals in the
    /// shortest text that reads back to the same number (also a C literal), Integers and
    /// Booleans as integers.
    pub fn write_rows(&self, out: &mut String) {
        for (t, row) in self.time.iter().zip(&self.rows) {
            let _ = write!(out, "{t:?}");
            for (v, kind) in row.iter().zip(&self.kinds) {
                let _ = match kind {
                    ColumnKind::Real => write!(out, ",{v:?}"),
                    ColumnKind::Integer | ColumnKind::Boolean => write!(out, ",{}", *v as i64),
                };
            }
            out.push('\n');
        }
    }

    pub fn write_csv(&self, path: &Path) -> Result<(), String> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        }
        std::fs::write(path, self.to_csv())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_has_time_first_and_round_trip_numbers() {
        let mut t = ResultTable::new(
            vec!["x".into(), "n".into(), "on".into(), "a,b".into()],
            vec![
                ColumnKind::Real,
                ColumnKind::Integer,
                ColumnKind::Boolean,
                ColumnKind::Real,
            ],
        );
        let x = 0.1 + 0.2;
        t.push(0.0, vec![x, 3.0, 1.0, 1e-7]);
        let csv = t.to_csv();
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some("time,x,n,on,\"a,b\""));
        let row: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(row[0], "0.0");
        assert_eq!(row[1].parse::<f64>().unwrap(), x);
        assert_eq!(row[2], "3");
        assert_eq!(row[3], "1");
        assert_eq!(row[4].parse::<f64>().unwrap(), 1e-7);
        assert_eq!(t.last("n"), Some(3.0));
        assert_eq!(t.column("x"), Some(vec![x]));
    }
}

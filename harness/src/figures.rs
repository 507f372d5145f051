//! Figures and tables for `harness reproduce`: CSV files and PNG line plots (plotters, with the
//! default `figures` feature).
//!
//! Text in the PNGs needs a TrueType font; the DejaVu fonts of the Debian image are used (the
//! path can be overridden with `ELASTIC_FMU_FONT`), so no system font library is linked.

use std::fmt::Write as _;
use std::path::Path;

#[cfg(feature = "figures")]
mod png;
#[cfg(feature = "figures")]
pub use png::write_png;

/// Without the `figures` feature (the harness cross-built for wine and qemu, which only
/// verifies) there is no plotting library: `reproduce` then fails here, naming the feature.
#[cfg(not(feature = "figures"))]
pub fn write_png(fig: &Figure, path: &Path) -> Result<(), String> {
    Err(format!(
        "cannot draw {} ({}): this harness was built without its `figures` feature",
        path.display(),
        fig.title
    ))
}

/// One curve of a figure.
#[derive(Debug, Clone, Default)]
pub struct Series {
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Drawn dashed (reference lines such as the rigid-connection velocity).
    pub dashed: bool,
}

impl Series {
    pub fn new(label: &str, x: Vec<f64>, y: Vec<f64>) -> Series {
        Series {
            label: label.into(),
            x,
            y,
            dashed: false,
        }
    }
    pub fn dashed(mut self) -> Series {
        self.dashed = true;
        self
    }
}

/// A line plot with one or more series.
#[derive(Debug, Clone, Default)]
pub struct Figure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub series: Vec<Series>,
}

/// Writes columns of equal length as CSV with a header line (round-trip precision).
pub fn write_csv(path: &Path, header: &[&str], columns: &[Vec<f64>]) -> Result<(), String> {
    if header.len() != columns.len() {
        return Err(format!(
            "{}: {} names for {} columns",
            path.display(),
            header.len(),
            columns.len()
        ));
    }
    let rows = columns.first().map_or(0, Vec::len);
    if columns.iter().any(|c| c.len() != rows) {
        return Err(format!("{}: columns of different lengths", path.display()));
    }
    let mut out = header.join(",");
    out.push('\n');
    for r in 0..rows {
        let line: Vec<String> = columns.iter().map(|c| format!("{:?}", c[r])).collect();
        let _ = writeln!(out, "{}", line.join(","));
    }
    std::fs::write(path, out).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_a_png_and_a_csv() {
        let dir = std::env::temp_dir().join(format!("figures-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let x: Vec<f64> = (1..100).map(|i| i as f64 * 10.0).collect();
        let y: Vec<f64> = x.iter().map(|v| v.ln()).collect();
        let fig = Figure {
            title: "ln x".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            log_x: true,
            series: vec![
                Series::new("ln", x.clone(), y.clone()),
                Series::new("flat", x.clone(), vec![3.0; x.len()]).dashed(),
            ],
        };
        let png = dir.join("f.png");
        match write_png(&fig, &png) {
            Ok(()) => assert!(std::fs::metadata(&png).unwrap().len() > 1000),
            Err(e) => assert!(e.contains("no TrueType font"), "{e}"),
        }
        let csv = dir.join("f.csv");
        write_csv(&csv, &["x", "y"], &[x, y]).unwrap();
        let text = std::fs::read_to_string(&csv).unwrap();
        assert!(text.starts_with("x,y\n10.0,"));
        assert!(write_csv(&csv, &["x"], &[vec![1.0], vec![2.0]]).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}

//! `harness reproduce thrower`: Fig. 5-9 of Vejdani & Hurst, "Optimal Passive Dynamics for
//! Physical Interaction: Throwing a Mass", by co-simulating `Thrower.fmu` over a log grid of
//! stiffnesses (one instance per throw, through the importer), checked point by point against
//! the closed-form sweep of the `thrower` crate.

use fmu::math::PortableMath as _;
use std::fmt::Write as _;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use thrower::sweep::{SweepPoint, log_grid, optimum, sweep};

use super::runs::{K_HI, K_LO, SWEEP_STEP, Sample, Setup, sweep_fmu, throw_until_released};
use crate::figures::{Figure, Series, write_csv, write_png};
use crate::import::Fmu;
use crate::reproduce::{Context, Reproduction};

/// The reproduction's entry in the registry.
pub const REPRODUCTION: Reproduction = Reproduction {
    model: "thrower",
    what: "Fig. 5-9 of Vejdani & Hurst: stiffness sweeps of Thrower.fmu",
    run,
};

/// Stiffness grid of the figures: 401 log-spaced points (the crate's reference grid).
pub const N_K: usize = 401;
/// Worker threads of the sweeps (the machine has two cores).
pub const THREADS: usize = 2;

/// Which load velocity a curve shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Metric {
    /// Load velocity when the motor reaches `l_motor` (eq. 20 at `t_f`: the paper's Fig. 5).
    AtStroke,
    /// Load velocity when the contact force vanishes (the physical throw velocity).
    Release,
}

impl Metric {
    fn of_sample(self, s: &Sample) -> f64 {
        match self {
            Metric::AtStroke => s.v_at_stroke,
            Metric::Release => s.v_release,
        }
    }
    fn of_point(self, p: &SweepPoint) -> f64 {
        match self {
            Metric::AtStroke => p.v_at_stroke,
            Metric::Release => p.v_release,
        }
        .unwrap_or(f64::NAN)
    }
    fn name(self) -> &'static str {
        match self {
            Metric::AtStroke => "at stroke",
            Metric::Release => "release",
        }
    }
}

/// One stiffness sweep: a base setup whose `k` runs over the grid.
struct SweepCase {
    label: &'static str,
    base: Setup,
}

/// The sweeps behind Fig. 5-9 (indices used below).
fn sweep_cases() -> Vec<SweepCase> {
    let a = |b| Setup::paper(K_LO, b);
    vec![
        SweepCase {
            label: "B = 0",
            base: a(0.0),
        },
        SweepCase {
            label: "B = 50",
            base: a(50.0),
        },
        SweepCase {
            label: "B = 0, v_max = 5 sliding",
            base: a(0.0).with_limit(1),
        },
        SweepCase {
            label: "B = 50, v_max = 5 sliding",
            base: a(50.0).with_limit(1),
        },
        SweepCase {
            label: "B = 0, v_max = 5 coast",
            base: a(0.0).with_limit(2),
        },
        SweepCase {
            label: "B = 0, F_max = 500",
            base: a(0.0).with_force(500.0),
        },
        SweepCase {
            label: "B = 0, F_max = 2000",
            base: a(0.0).with_force(2000.0),
        },
        SweepCase {
            label: "B = 0, F_max = 500, v_max = 5 sliding",
            base: a(0.0).with_force(500.0).with_limit(1),
        },
        SweepCase {
            label: "B = 0, F_max = 2000, v_max = 5 sliding",
            base: a(0.0).with_force(2000.0).with_limit(1),
        },
    ]
}

/// The optimum cases printed and compared with the closed form: (sweep index, metric, text).
const OPTIMA: [(usize, Metric, &str); 11] = [
    (0, Metric::AtStroke, "Fig. 5"),
    (0, Metric::Release, "Fig. 5"),
    (1, Metric::AtStroke, "Fig. 5"),
    (1, Metric::Release, "Fig. 5"),
    (2, Metric::Release, "Fig. 7, Fig. 9"),
    (3, Metric::Release, "Fig. 7"),
    (4, Metric::Release, "Fig. 7"),
    (5, Metric::AtStroke, "Fig. 8"),
    (6, Metric::AtStroke, "Fig. 8"),
    (7, Metric::Release, "Fig. 9"),
    (8, Metric::Release, "Fig. 9"),
];

/// Largest relative difference of FMU values from closed-form values over a sweep.
fn worst_relative(fmu: &[f64], reference: &[f64]) -> f64 {
    fmu.iter()
        .zip(reference)
        .map(|(a, r)| (a - r).abs() / r.abs().max(1e-300))
        .fold(
            0.0,
            |w, e| if e.is_nan() { f64::INFINITY } else { w.max(e) },
        )
}

/// Index of the largest finite value.
fn argmax(v: &[f64]) -> usize {
    let mut best = 0;
    for (i, x) in v.iter().enumerate() {
        if *x > v[best] || v[best].is_nan() {
            best = i;
        }
    }
    best
}

/// Relative agreement required between FMU and closed form at every grid point.
const POINTWISE_TOLERANCE: f64 = 1e-9;

fn progress_bar(n: usize) -> ProgressBar {
    let bar = ProgressBar::new(n as u64);
    if let Ok(style) = ProgressStyle::with_template(
        "{msg} [{elapsed_precise}] {wide_bar} {pos}/{len} throws ({per_sec}, eta {eta})",
    ) {
        bar.set_style(style);
    }
    bar.set_message("co-simulating Thrower.fmu");
    bar
}

/// Writes one figure as CSV (first column k) and PNG.
fn figure(
    ctx: &Context,
    stem: &str,
    title: &str,
    y_label: &str,
    ks: &[f64],
    series: Vec<Series>,
) -> Result<(), String> {
    let mut header = vec!["k"];
    let mut columns = vec![ks.to_vec()];
    let names: Vec<String> = series
        .iter()
        .map(|s| {
            s.label
                .chars()
                .map(|c| if c.is_alphanumeric() { c } else { '_' })
                .collect()
        })
        .collect();
    for (s, n) in series.iter().zip(&names) {
        header.push(n);
        columns.push(s.y.clone());
    }
    write_csv(&ctx.figures.join(format!("{stem}.csv")), &header, &columns)?;
    let fig = Figure {
        title: title.into(),
        x_label: "spring stiffness k [N/m]".into(),
        y_label: y_label.into(),
        log_x: true,
        series,
    };
    write_png(&fig, &ctx.figures.join(format!("{stem}.png")))
}

/// Co-simulates every sweep, checks it against the closed form, writes Fig. 5-9 and returns the
/// summary; an FMU value off the closed form, or a co-simulated optimum that disagrees with the
/// closed-form optimum, is an error.
pub fn run(ctx: &Context) -> Result<String, String> {
    let path = ctx.fmus.join("Thrower.fmu");
    let fmu = Fmu::open(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let ks = log_grid(K_LO, K_HI, N_K);
    let cases = sweep_cases();
    let setups: Vec<Setup> = cases
        .iter()
        .flat_map(|c| ks.iter().map(|&k| Setup { k, ..c.base }))
        .collect();
    let bar = progress_bar(setups.len());
    let begin = Instant::now();
    let samples = sweep_fmu(&fmu, &setups, SWEEP_STEP, THREADS, &bar)?;
    let elapsed = begin.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let by_case: Vec<&[Sample]> = samples.chunks(ks.len()).collect();

    let mut out = String::new();
    let _ = writeln!(
        out,
        "co-simulated {} throws ({} sweeps x {} stiffnesses, h = {SWEEP_STEP} s, until released) \
         in {elapsed:.2} s on {THREADS} threads ({:.0} throws/s)",
        samples.len(),
        cases.len(),
        ks.len(),
        samples.len() as f64 / elapsed
    );

    // Closed-form sweeps, point by point.
    let reference: Vec<Vec<SweepPoint>> = cases
        .iter()
        .map(|c| sweep(c.base.params(), &ks, c.base.limit()))
        .collect();
    let mut problems = Vec::new();
    let _ = writeln!(
        out,
        "\nFMU against the closed-form sweep (largest relative difference over the grid):"
    );
    for ((c, fmu_s), cf) in cases.iter().zip(&by_case).zip(&reference) {
        let mut quantities: Vec<(&str, Vec<f64>, Vec<f64>)> = vec![(
            "v_release",
            fmu_s.iter().map(|s| s.v_release).collect(),
            cf.iter().map(|p| p.v_release.unwrap_or(f64::NAN)).collect(),
        )];
        if c.base.velocity_limit == 0 {
            // Without a velocity limit the stroke always ends before the release.
            quantities.push((
                "v_at_stroke",
                fmu_s.iter().map(|s| s.v_at_stroke).collect(),
                cf.iter()
                    .map(|p| p.v_at_stroke.unwrap_or(f64::NAN))
                    .collect(),
            ));
            quantities.push((
                "v_m_max",
                fmu_s.iter().map(|s| s.v_m_max).collect(),
                cf.iter().map(|p| p.v_motor_peak).collect(),
            ));
        }
        let mut line = format!("  {:<40}", c.label);
        for (name, a, r) in &quantities {
            let w = worst_relative(a, r);
            let _ = write!(line, " {name} {w:.1e}");
            if w > POINTWISE_TOLERANCE {
                problems.push(format!("{}: {name} differs by {w:e}", c.label));
            }
        }
        let _ = writeln!(out, "{line}");
    }

    // Optima: the grid maximum of the co-simulation must be the closed form's grid maximum, and
    // the FMU co-simulated at the refined closed-form optimum must reproduce its velocity.
    let _ = writeln!(
        out,
        "\noptimum over the grid (co-simulated) and refined by golden section (closed form, then \
         the FMU co-simulated at that k):"
    );
    let _ = writeln!(
        out,
        "  {:<40} {:<10} {:>9} {:>9} {:>10} {:>10} {:>9} {:>9}",
        "case", "velocity", "k grid", "v grid", "v_m there", "k refined", "v closed", "v FMU"
    );
    let step = (K_HI / K_LO).ln_p() / (ks.len() - 1) as f64;
    for (i, metric, fig) in OPTIMA {
        let c = &cases[i];
        let values: Vec<f64> = by_case[i].iter().map(|s| metric.of_sample(s)).collect();
        let closed: Vec<f64> = reference[i].iter().map(|p| metric.of_point(p)).collect();
        let (j, j_c) = (argmax(&values), argmax(&closed));
        let (k_f, v_f, vm_f) = (ks[j], values[j], by_case[i][j].v_m_max);
        let (k_c, v_c) = optimum(
            c.base.params(),
            c.base.limit(),
            |p| metric.of_point(p),
            K_LO,
            K_HI,
            N_K,
        );
        let at_optimum = throw_until_released(&fmu, &Setup { k: k_c, ..c.base }, SWEEP_STEP)?;
        let v_fc = metric.of_sample(&at_optimum);
        let _ = writeln!(
            out,
            "  {:<40} {:<10} {:>9.0} {:>9.4} {:>10.4} {:>10.0} {:>9.4} {:>9.4}   ({fig})",
            c.label,
            metric.name(),
            k_f,
            v_f,
            vm_f,
            k_c,
            v_c,
            v_fc
        );
        let same_grid_point = j == j_c && (v_f - closed[j]).abs() <= POINTWISE_TOLERANCE * v_f;
        let refined_nearby = (k_f / k_c).ln_p().abs() <= step * (1.0 + 1e-9) && v_c >= v_f;
        let fmu_at_refined = (v_fc - v_c).abs() <= POINTWISE_TOLERANCE * v_c;
        if !(same_grid_point && refined_nearby && fmu_at_refined) {
            problems.push(format!(
                "{} ({}): co-simulated grid optimum k {k_f}, v {v_f}; closed form grid k {}, \
                 refined k {k_c}, v {v_c}; FMU at the refined k {v_fc}",
                c.label,
                metric.name(),
                ks[j_c]
            ));
        }
    }
    let a0 = by_case[0];
    let vm: Vec<f64> = a0.iter().map(|s| -s.v_m_max).collect();
    let j = argmax(&vm);
    let _ = writeln!(
        out,
        "\nB = 0: smallest peak motor velocity {:.3} m/s at k = {:.0} N/m (Fig. 6); rigid \
         connection {:.3} m/s",
        a0[j].v_m_max,
        ks[j],
        Setup::paper(1.0, 0.0).params().rigid_velocity()
    );

    write_figures(ctx, &ks, &by_case)?;
    let _ = writeln!(
        out,
        "\nwrote thrower_fig5_velocity, thrower_fig6_motor_velocity, \
         thrower_fig7_velocity_limit, thrower_fig8_force, thrower_fig9_force_velocity_limit \
         (.csv, .png) into {}",
        ctx.figures.display()
    );
    if problems.is_empty() {
        let _ = writeln!(
            out,
            "every co-simulated value within {POINTWISE_TOLERANCE:e} of the closed form; each \
             co-simulated grid optimum is the closed form's, within one grid step of the refined \
             optimum, where the co-simulated FMU gives the closed-form velocity to \
             {POINTWISE_TOLERANCE:e}"
        );
        Ok(out)
    } else {
        Err(format!(
            "{out}\nthe co-simulation disagrees with the closed form:\n  {}",
            problems.join("\n  ")
        ))
    }
}

fn write_figures(ctx: &Context, ks: &[f64], by_case: &[&[Sample]]) -> Result<(), String> {
    let col = |i: usize, f: fn(&Sample) -> f64| -> Vec<f64> { by_case[i].iter().map(f).collect() };
    let flat = |v: f64| vec![v; ks.len()];
    let s = |label: &str, y: Vec<f64>| Series::new(label, ks.to_vec(), y);
    let v_rigid = Setup::paper(1.0, 0.0).params().rigid_velocity();
    let v_max = Setup::paper(1.0, 0.0).v_max;
    figure(
        ctx,
        "thrower_fig5_velocity",
        "Fig. 5: load velocity vs stiffness (no velocity limit)",
        "load velocity [m/s]",
        ks,
        vec![
            s("B = 0, at stroke", col(0, |x| x.v_at_stroke)),
            s("B = 0, release", col(0, |x| x.v_release)),
            s("B = 50, at stroke", col(1, |x| x.v_at_stroke)),
            s("B = 50, release", col(1, |x| x.v_release)),
            s("rigid connection", flat(v_rigid)).dashed(),
        ],
    )?;
    figure(
        ctx,
        "thrower_fig6_motor_velocity",
        "Fig. 6: peak motor velocity vs stiffness",
        "peak motor velocity v_m_max [m/s]",
        ks,
        vec![
            s("B = 0", col(0, |x| x.v_m_max)),
            s("B = 50", col(1, |x| x.v_m_max)),
            s("rigid connection", flat(v_rigid)).dashed(),
        ],
    )?;
    figure(
        ctx,
        "thrower_fig7_velocity_limit",
        "Fig. 7: release velocity with v_max = 5 m/s",
        "release velocity [m/s]",
        ks,
        vec![
            s("B = 0, sliding", col(2, |x| x.v_release)),
            s("B = 50, sliding", col(3, |x| x.v_release)),
            s("B = 0, coast", col(4, |x| x.v_release)),
            s("stroke limit (rigid)", flat(v_rigid)).dashed(),
            s("2 v_max", flat(2.0 * v_max)).dashed(),
            s("v_max (rigid)", flat(v_max)).dashed(),
        ],
    )?;
    figure(
        ctx,
        "thrower_fig8_force",
        "Fig. 8: effect of F_max (B = 0, no velocity limit)",
        "load velocity at stroke [m/s]",
        ks,
        vec![
            s("F_max = 500 N", col(5, |x| x.v_at_stroke)),
            s("F_max = 1000 N", col(0, |x| x.v_at_stroke)),
            s("F_max = 2000 N", col(6, |x| x.v_at_stroke)),
        ],
    )?;
    figure(
        ctx,
        "thrower_fig9_force_velocity_limit",
        "Fig. 9: effect of F_max with v_max = 5 m/s (B = 0, sliding)",
        "release velocity [m/s]",
        ks,
        vec![
            s("F_max = 500 N", col(7, |x| x.v_release)),
            s("F_max = 1000 N", col(2, |x| x.v_release)),
            s("F_max = 2000 N", col(8, |x| x.v_release)),
        ],
    )?;
    Ok(())
}

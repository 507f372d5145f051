//! `harness reproduce viscoelastic`: Table IV (corrected and printed), Table V by co-simulation
//! of the FMUs (row 1: OptimalExcitation driving ViscoElasticJoint; rows 2 and 3: LP profiles
//! replayed through ViscoElasticJoint from input CSV files), Fig. 2 and 3 (switching functions
//! from the OptimalExcitation FMU), Fig. 4 (Table IV against D) and Fig. 5 (optimal motor
//! velocity, deflection and link velocity from co-simulation).

use std::fmt::Write as _;
use std::path::Path;

use super::runs::{
    DAMPINGS, OMEGA, PRINTED, T_F, connected, joint, joint_input, printed_reference, replay,
    round2, solve_all, source_name, step_input_csv,
};
use crate::figures::{Figure, Series, write_csv, write_png};
use crate::import::Fmu;
use crate::input::InputTable;
use crate::reproduce::{Context, Reproduction};
use crate::simulate::{SimulationOptions, simulate};
use viscoelastic::Source;
use viscoelastic::speed_gain::{Switches, speed_gain, table4, table4_printed_underdamped};
use viscoelastic::switching::{sigma, zero_tau};

/// The reproduction's entry in the registry.
pub const REPRODUCTION: Reproduction = Reproduction {
    model: "viscoelastic",
    what: "Özparpucu & Haddadin: Tables IV and V, Fig. 2-5",
    run,
};

/// LP intervals for Table V: every printed digit from N = 250 on; 4000 changes the fourth
/// decimal by less than 1e-5 against 2000.
pub const INTERVALS: usize = 4000;
/// Communication step of the connected velocity-source system and of the sigma plots.
const STEP: f64 = 1e-3;

fn err_io(path: &Path) -> impl Fn(std::io::Error) -> String + '_ {
    move |e| format!("cannot write {}: {e}", path.display())
}

fn d_label(d: f64) -> String {
    format!("D = {d}")
}

/// Table IV: corrected, as printed (0 < D < 1) and eq. 40 at the matching final time.
fn table4_part(ctx: &Context, out: &mut String) -> Result<(), String> {
    let ds = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 2.0];
    let ns = [
        Switches::Finite(0),
        Switches::Finite(1),
        Switches::Finite(2),
        Switches::Finite(5),
        Switches::Infinite,
    ];
    let (mut cd, mut cn, mut corr, mut printed, mut eq40) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let _ = writeln!(
        out,
        "\nTable IV: epsilon for switching number n (corrected; [printed] where it differs; eq. 40 at t_f = tau_(n+1) or a long t_f)"
    );
    let _ = writeln!(
        out,
        "{:>5} | {:^35} | {:^35} | {:^35} | {:^35} | {:^35}",
        "D", "n = 0", "n = 1", "n = 2", "n = 5", "n -> inf"
    );
    for d in ds {
        let mut line = format!("{d:>5}");
        for n in ns {
            let Some(c) = table4(d, n) else {
                line.push_str(&format!(" | {:^35}", "-"));
                continue;
            };
            let p = match n {
                Switches::Finite(k) if d > 0.0 && d < 1.0 => table4_printed_underdamped(d, k),
                _ => f64::NAN,
            };
            // The final time of the entry: the (n+1)-th zero of sigma* before t_f (t = 0 at a
            // zero), or a horizon long enough for the limit.
            let t_f = match n {
                Switches::Finite(k) => zero_tau(OMEGA, d, k as usize),
                Switches::Infinite => None,
            }
            .unwrap_or(200.0);
            let e = if d == 0.0 && n == Switches::Infinite {
                f64::INFINITY
            } else {
                speed_gain(OMEGA, d, t_f)
            };
            let cell = if p.is_nan() || (p - c).abs() < 5e-7 {
                format!("{c:.6}")
            } else {
                format!("{c:.6} [{p:.6}]")
            };
            line.push_str(&format!(" | {cell:<22} eq40 {e:>7.4}"));
            cd.push(d);
            cn.push(match n {
                Switches::Finite(k) => f64::from(k),
                Switches::Infinite => f64::INFINITY,
            });
            corr.push(c);
            printed.push(p);
            eq40.push(e);
        }
        let _ = writeln!(out, "{line}");
    }
    let path = ctx.figures.join("viscoelastic_table4.csv");
    write_csv(
        &path,
        &["D", "n", "corrected", "printed", "eq40"],
        &[cd, cn, corr, printed, eq40],
    )
}

/// A column of `table` thinned to at most one point per `dt`, with the last point kept.
fn thin(time: &[f64], values: &[f64], dt: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut t, mut v) = (Vec::new(), Vec::new());
    let mut next = f64::NEG_INFINITY;
    for (i, (&ti, &vi)) in time.iter().zip(values).enumerate() {
        if ti >= next - 1e-12 || i + 1 == time.len() {
            t.push(ti);
            v.push(vi);
            next = ti + dt;
        }
    }
    (t, v)
}

/// One run of Fig. 5: time, motor velocity, deflection, link velocity.
struct Trajectory {
    source: Source,
    d: f64,
    t: Vec<f64>,
    dtheta: Vec<f64>,
    phi: Vec<f64>,
    dq: Vec<f64>,
}

fn columns(table: &crate::results::ResultTable, prefix: &str) -> Result<[Vec<f64>; 3], String> {
    let col = |n: &str| {
        table
            .column(&format!("{prefix}{n}"))
            .ok_or_else(|| format!("no column {prefix}{n}"))
    };
    Ok([col("dtheta")?, col("phi")?, col("dq")?])
}

/// Table V: row 1 by the connected system, rows 2 and 3 by LP profiles written as input CSV
/// files and replayed through the joint FMU.
fn table5_part(ctx: &Context, out: &mut String) -> Result<Vec<Trajectory>, String> {
    let mut trajectories = Vec::new();
    let mut value = [[f64::NAN; 4]; 3];
    let mut reference = [[f64::NAN; 4]; 3];
    for (j, &d) in DAMPINGS.iter().enumerate() {
        let table = connected(&ctx.root, &ctx.fmus, d, STEP, true)?;
        value[0][j] = table.last("joint.dq").ok_or("no column joint.dq")?;
        reference[0][j] = speed_gain(OMEGA, d, T_F);
        let [dtheta, phi, dq] = columns(&table, "joint.")?;
        trajectories.push(Trajectory {
            source: Source::Velocity,
            d,
            t: table.time.clone(),
            dtheta,
            phi,
            dq,
        });
    }
    let cases: Vec<(Source, f64)> = [Source::Acceleration, Source::Torque]
        .into_iter()
        .flat_map(|s| DAMPINGS.map(|d| (s, d)))
        .collect();
    let t0 = std::time::Instant::now();
    let solutions = solve_all(&cases, INTERVALS)?;
    let lp_seconds = t0.elapsed().as_secs_f64();
    let fmu = Fmu::open(ctx.fmus.join("ViscoElasticJoint.fmu")).map_err(|e| e.to_string())?;
    let mut inputs = Vec::new();
    for (&(source, d), sol) in cases.iter().zip(&solutions) {
        let path = ctx.figures.join(format!(
            "viscoelastic_input_{}_D{d}.csv",
            source_name(source)
        ));
        std::fs::write(
            &path,
            step_input_csv(&sol.t, &joint_input(source, &joint(d), sol)),
        )
        .map_err(err_io(&path))?;
        // Replayed from the file, as `harness simulate --input` would.
        let table = replay(&fmu, source, d, INTERVALS, InputTable::read(&path)?)?;
        let i = if source == Source::Acceleration { 1 } else { 2 };
        let j = DAMPINGS.iter().position(|&x| x == d).unwrap_or(0);
        value[i][j] = table.last("dq").ok_or("no column dq")?;
        reference[i][j] = sol.objective;
        let [dtheta, phi, dq] = columns(&table, "")?;
        trajectories.push(Trajectory {
            source,
            d,
            t: table.time.clone(),
            dtheta,
            phi,
            dq,
        });
        inputs.push(path);
    }

    let _ = writeln!(
        out,
        "\nTable V: epsilon = dq(t_f)/theta'_max by co-simulation of the FMUs (omega = 10 rad/s, t_f = 1 s, alpha = 3, |theta'| <= 1)"
    );
    let _ = writeln!(
        out,
        "row 1: OptimalExcitation -> ViscoElasticJoint, step {STEP} s + announced switches, vs eq. 40; rows 2-3: LP (N = {INTERVALS}, {lp_seconds:.1} s) replayed through ViscoElasticJoint at step t_f/N"
    );
    let _ = writeln!(
        out,
        "{:<13} | {:^44} | {:^44} | {:^44} | {:^44}",
        "source", "D = 0", "D = 0.4", "D = 1", "D = 2"
    );
    let (mut cs, mut cd, mut cv, mut cr, mut cp, mut ca) = (
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
    );
    let mut agree = 0;
    for (i, source) in Source::ALL.into_iter().enumerate() {
        let mut line = format!("{:<13}", source_name(source));
        for (j, &d) in DAMPINGS.iter().enumerate() {
            let v = value[i][j];
            let rel = (v - reference[i][j]).abs() / reference[i][j];
            let (compared, _) = printed_reference(source, d, v);
            let ok = round2(compared) == PRINTED[i][j];
            agree += usize::from(ok);
            let note = if compared == v {
                String::new()
            } else {
                format!(" (limit {compared:.4})")
            };
            line.push_str(&format!(
                " | {v:.6} rel {rel:.1e} printed {:.2}{}{note}",
                PRINTED[i][j],
                if ok { " ok" } else { " NO" }
            ));
            cs.push(f64::from(source.value()));
            cd.push(d);
            cv.push(v);
            cr.push(reference[i][j]);
            cp.push(PRINTED[i][j]);
            ca.push(if ok { 1.0 } else { 0.0 });
        }
        let _ = writeln!(out, "{line}");
    }
    let _ = writeln!(
        out,
        "{agree} of 12 entries agree with every printed digit (velocity D = 2: the printed 1.10 is the t_f -> inf limit; eq. 40 at t_f = 1 s gives {:.6})",
        value[0][3]
    );
    let _ = writeln!(
        out,
        "optimal input profiles (time,u in the joint's input units; u = tau_m for the torque source): {}",
        inputs
            .iter()
            .filter_map(|p| p.file_name().and_then(|n| n.to_str()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let path = ctx.figures.join("viscoelastic_table5.csv");
    write_csv(
        &path,
        &[
            "source",
            "D",
            "epsilon_fmu",
            "reference",
            "printed",
            "agrees",
        ],
        &[cs, cd, cv, cr, cp, ca],
    )?;
    Ok(trajectories)
}

/// Fig. 2 and 3 (and the torque source's sigma): the OptimalExcitation FMU's `sigma` output for
/// the four damping ratios, checked against the closed form.
fn sigma_part(ctx: &Context, out: &mut String) -> Result<(), String> {
    let fmu = Fmu::open(ctx.fmus.join("OptimalExcitation.fmu")).map_err(|e| e.to_string())?;
    let figures = [
        (
            Source::Velocity,
            "viscoelastic_fig2_sigma_velocity",
            "Fig. 2: switching function, velocity source (omega = 10 rad/s, t_f = 1 s)",
        ),
        (
            Source::Acceleration,
            "viscoelastic_fig3_sigma_acceleration",
            "Fig. 3: switching function, acceleration source",
        ),
        (
            Source::Torque,
            "viscoelastic_fig3_sigma_torque",
            "switching function, torque source (alpha = 3)",
        ),
    ];
    for (source, stem, title) in figures {
        let mut series = Vec::new();
        let mut cols = Vec::new();
        let mut time = Vec::new();
        let mut max_err: f64 = 0.0;
        for d in DAMPINGS {
            let table = simulate(
                &fmu,
                &SimulationOptions {
                    start: Some(0.0),
                    stop: T_F,
                    step: STEP,
                    set: vec![
                        ("D".into(), format!("{d:?}")),
                        ("source".into(), source.value().to_string()),
                    ],
                    record: Some(vec!["sigma".into()]),
                    ..SimulationOptions::default()
                },
            )?;
            let s = table.column("sigma").ok_or("no column sigma")?;
            let p = joint(d).normalized();
            for (&t, &v) in table.time.iter().zip(&s) {
                max_err = max_err.max((v - sigma(source, &p, T_F - t)).abs());
            }
            time.clone_from(&table.time);
            series.push(Series::new(&d_label(d), table.time.clone(), s.clone()));
            cols.push(s);
        }
        let _ = writeln!(
            out,
            "{title}: max |sigma_FMU - sigma closed form| = {max_err:.1e}"
        );
        let mut all = vec![time];
        all.extend(cols);
        write_csv(
            &ctx.figures.join(format!("{stem}.csv")),
            &["time", "D=0", "D=0.4", "D=1", "D=2"],
            &all,
        )?;
        write_png(
            &Figure {
                title: title.into(),
                x_label: "t [s]".into(),
                y_label: "sigma*".into(),
                log_x: false,
                series,
            },
            &ctx.figures.join(format!("{stem}.png")),
        )?;
    }
    Ok(())
}

/// Fig. 4: Table IV (corrected) against D for several switching numbers.
fn fig4_part(ctx: &Context) -> Result<(), String> {
    let ds: Vec<f64> = (0..=190).map(|i| 0.1 + 0.01 * f64::from(i)).collect();
    let ns = [
        ("n = 0", Switches::Finite(0)),
        ("n = 1", Switches::Finite(1)),
        ("n = 2", Switches::Finite(2)),
        ("n = 5", Switches::Finite(5)),
        ("n -> inf", Switches::Infinite),
    ];
    let mut cols = vec![ds.clone()];
    let mut series = Vec::new();
    for (label, n) in ns {
        let y: Vec<f64> = ds
            .iter()
            .map(|&d| table4(d, n).unwrap_or(f64::NAN))
            .collect();
        series.push(Series::new(label, ds.clone(), y.clone()));
        cols.push(y);
    }
    write_csv(
        &ctx.figures.join("viscoelastic_fig4_epsilon.csv"),
        &["D", "n0", "n1", "n2", "n5", "inf"],
        &cols,
    )?;
    write_png(
        &Figure {
            title: "Fig. 4: epsilon(n, D), velocity source (Table IV corrected; D >= 1: n <= 1)"
                .into(),
            x_label: "damping ratio D".into(),
            y_label: "epsilon = max q'(t_f) / theta'_max".into(),
            log_x: false,
            series,
        },
        &ctx.figures.join("viscoelastic_fig4_epsilon.png"),
    )
}

/// Fig. 5: per damping ratio, motor velocity, deflection and link velocity of the three sources.
fn fig5_part(ctx: &Context, runs: &[Trajectory]) -> Result<(), String> {
    for d in DAMPINGS {
        let of_d: Vec<&Trajectory> = runs.iter().filter(|r| r.d == d).collect();
        for (quantity, label, pick) in [
            (
                "dtheta",
                "motor velocity theta' [rad/s]",
                (|r: &Trajectory| r.dtheta.clone()) as fn(&Trajectory) -> Vec<f64>,
            ),
            ("phi", "deflection phi [rad]", |r: &Trajectory| {
                r.phi.clone()
            }),
            ("dq", "link velocity q' [rad/s]", |r: &Trajectory| {
                r.dq.clone()
            }),
        ] {
            let mut series = Vec::new();
            for r in &of_d {
                let (t, v) = thin(&r.t, &pick(r), STEP);
                series.push(Series::new(source_name(r.source), t, v));
            }
            let stem = format!("viscoelastic_fig5_D{d}_{quantity}");
            let mut header = vec!["time".to_string()];
            let mut cols = Vec::new();
            // One CSV per figure, on the 1 ms grid shared by all runs (event points dropped).
            let grid: Vec<f64> = (0..=1000).map(|k| f64::from(k) * STEP).collect();
            cols.push(grid.clone());
            for s in &series {
                header.push(s.label.clone());
                cols.push(
                    grid.iter()
                        .map(|&g| nearest(&s.x, &s.y, g))
                        .collect::<Vec<f64>>(),
                );
            }
            let header: Vec<&str> = header.iter().map(String::as_str).collect();
            write_csv(&ctx.figures.join(format!("{stem}.csv")), &header, &cols)?;
            write_png(
                &Figure {
                    title: format!("Fig. 5, D = {d}: {label}"),
                    x_label: "t [s]".into(),
                    y_label: label.into(),
                    log_x: false,
                    series,
                },
                &ctx.figures.join(format!("{stem}.png")),
            )?;
        }
    }
    Ok(())
}

/// The value at the sample time closest to `t` (the grids are the same up to rounding).
fn nearest(x: &[f64], y: &[f64], t: f64) -> f64 {
    let i = x.partition_point(|&v| v < t);
    let candidates = [i.checked_sub(1), Some(i)];
    candidates
        .into_iter()
        .flatten()
        .filter(|&k| k < x.len())
        .min_by(|&a, &b| (x[a] - t).abs().total_cmp(&(x[b] - t).abs()))
        .map_or(f64::NAN, |k| y[k])
}

pub fn run(ctx: &Context) -> Result<String, String> {
    let mut out = String::new();
    table4_part(ctx, &mut out)?;
    let runs = table5_part(ctx, &mut out)?;
    sigma_part(ctx, &mut out)?;
    fig4_part(ctx)?;
    fig5_part(ctx, &runs)?;
    let _ = writeln!(
        out,
        "\nwrote docs/figures/viscoelastic_*.csv and .png (Table IV, Table V, inputs, Fig. 2-5)"
    );
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_the_grid_and_the_last_point() {
        let t = [0.0, 0.0005, 0.001, 0.0013, 0.002, 0.0025];
        let v = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let (tt, vv) = thin(&t, &v, 0.001);
        assert_eq!(tt, [0.0, 0.001, 0.002, 0.0025]);
        assert_eq!(vv, [0.0, 2.0, 4.0, 5.0]);
    }

    #[test]
    fn nearest_picks_the_closest_sample() {
        let x = [0.0, 1.0, 2.0];
        let y = [10.0, 11.0, 12.0];
        assert_eq!(nearest(&x, &y, 0.9), 11.0);
        assert_eq!(nearest(&x, &y, 1.6), 12.0);
        assert_eq!(nearest(&x, &y, 5.0), 12.0);
    }
}

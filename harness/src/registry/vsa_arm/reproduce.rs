//! Figures of the modal limit-cycle arm (Lakatos et al.): Fig. 3 (decoupling), the energy
//! control from below and above, the VSA system under the sampled controller, and the power
//! ratio (43) for two stiffness presets with and without gravity.

use std::fmt::Write as _;

use super::runs::{
    H_D, PUSH_ABOVE, PUSH_BELOW, Preset, Q_D, Q_DEFAULT, alpha, column, decoupling, energy,
    energy_deviation, peak, torque_error, vsa_system, window,
};
use crate::figures::{Figure, Series, write_csv, write_png};
use crate::reproduce::{Context, Reproduction};
use crate::results::ResultTable;

/// The reproduction's entry in the registry.
pub const REPRODUCTION: Reproduction = Reproduction {
    model: "vsa_arm",
    what: "Fig. 3, energy control, VSA system and power ratio (43) of Lakatos et al.",
    run,
};

/// Length of the VSA runs (s) and the steady window of `alpha` (s).
const VSA_STOP: f64 = 20.0;
const STEADY_FROM: f64 = 10.0;

fn fig(title: &str, y_label: &str, series: Vec<Series>) -> Figure {
    Figure {
        title: title.into(),
        x_label: "time [s]".into(),
        y_label: y_label.into(),
        log_x: false,
        series,
    }
}

/// Every `k`-th sample of `v` up to time `t_end` (the PNGs need no 1 ms resolution).
fn thin(t: &ResultTable, v: &[f64], t_end: f64, k: usize) -> (Vec<f64>, Vec<f64>) {
    window(&t.time, 0.0, t_end)
        .into_iter()
        .step_by(k)
        .map(|i| (t.time[i], v[i]))
        .unzip()
}

fn series(t: &ResultTable, name: &str, label: &str, t_end: f64) -> Result<Series, String> {
    let (x, y) = thin(t, &column(t, name)?, t_end, 5);
    Ok(Series::new(label, x, y))
}

fn fig3(ctx: &Context, out: &mut String) -> Result<(), String> {
    let with = decoupling(&ctx.fmus, true)?;
    let without = decoupling(&ctx.fmus, false)?;
    let cols = [
        column(&with, "z1")?,
        column(&with, "z2")?,
        column(&without, "z1")?,
        column(&without, "z2")?,
    ];
    let mut all = vec![with.time.clone()];
    all.extend(cols.iter().cloned());
    write_csv(
        &ctx.figures.join("vsa_arm_fig3.csv"),
        &["time", "z1_gamma", "z2_gamma", "z1_no_gamma", "z2_no_gamma"],
        &all,
    )?;
    write_png(
        &fig(
            "Fig. 3: modal coordinates under uz1 = 100 (ModalArm, tol. 1e-10)",
            "z",
            vec![
                series(&with, "z1", "z1, gamma compensated", 5.0)?,
                series(&with, "z2", "z2, gamma compensated", 5.0)?,
                series(&without, "z1", "z1, gamma = 0", 5.0)?.dashed(),
                series(&without, "z2", "z2, gamma = 0", 5.0)?.dashed(),
            ],
        ),
        &ctx.figures.join("vsa_arm_fig3.png"),
    )?;
    let _ = writeln!(
        out,
        "Fig. 3: peak |z1| {:.4}; peak |z2| {:.3e} with gamma compensated, {:.4} with gamma = 0",
        peak(cols[0].iter().copied()),
        peak(cols[1].iter().copied()),
        peak(cols[3].iter().copied())
    );
    Ok(())
}

fn energy_fig(ctx: &Context, out: &mut String) -> Result<(), String> {
    let stop = 12.0;
    let below = energy(&ctx.fmus, PUSH_BELOW, stop)?;
    let above = energy(&ctx.fmus, PUSH_ABOVE, stop)?;
    let hb = column(&below, "H")?;
    let ha = column(&above, "H")?;
    write_csv(
        &ctx.figures.join("vsa_arm_energy.csv"),
        &["time", "H_from_below", "H_from_above"],
        &[below.time.clone(), hb.clone(), ha.clone()],
    )?;
    write_png(
        &fig(
            "Energy control of mode 1 (ModalArm, q_d = (pi/6, pi/3), k_V = 1.5)",
            "H",
            vec![
                series(&below, "H", "H from below", stop)?,
                series(&above, "H", "H from above", stop)?,
                Series::new("H_d", vec![0.0, stop], vec![H_D, H_D]).dashed(),
            ],
        ),
        &ctx.figures.join("vsa_arm_energy.png"),
    )?;
    let _ = writeln!(
        out,
        "energy: H {:.5} -> {:.7} (from below), {:.5} -> {:.7} (from above), H_d = {H_D}",
        hb[0],
        hb[hb.len() - 1],
        ha[0],
        ha[ha.len() - 1]
    );
    Ok(())
}

fn vsa_figs(ctx: &Context, run: &ResultTable, out: &mut String) -> Result<(), String> {
    let names = [
        "plant.tau1",
        "plant.tau2",
        "ctrl.tau_d1",
        "ctrl.tau_d2",
        "ctrl.tau_m1",
        "ctrl.tau_m2",
        "ctrl.e_tau1",
        "ctrl.e_tau2",
        "ctrl.H",
        "plant.P_link",
        "plant.P_motor",
    ];
    let mut cols = vec![run.time.clone()];
    for n in names {
        cols.push(column(run, n)?);
    }
    let mut header = vec!["time"];
    header.extend(names);
    // Every 10th sample (10 ms): the 1 ms run would make a multi-megabyte file.
    let cols: Vec<Vec<f64>> = cols
        .iter()
        .map(|c| c.iter().copied().step_by(10).collect())
        .collect();
    write_csv(&ctx.figures.join("vsa_arm_vsa.csv"), &header, &cols)?;
    let show = 5.0;
    write_png(
        &fig(
            "VSA arm, controller sampled at 1 ms: joint torques",
            "torque [N m]",
            vec![
                series(run, "plant.tau1", "tau1", show)?,
                series(run, "plant.tau2", "tau2", show)?,
                series(run, "ctrl.tau_d1", "tau_d1", show)?.dashed(),
                series(run, "ctrl.tau_d2", "tau_d2", show)?.dashed(),
                series(run, "ctrl.tau_m1", "tau_m1 (motor)", show)?,
                series(run, "ctrl.tau_m2", "tau_m2 (motor)", show)?,
            ],
        ),
        &ctx.figures.join("vsa_arm_vsa_torques.png"),
    )?;
    // the error from 0.5 s on: the initial transient (4 N m) would hide the steady band
    let (x1, y1) = thin(run, &column(run, "ctrl.e_tau1")?, VSA_STOP, 5);
    let (x2, y2) = thin(run, &column(run, "ctrl.e_tau2")?, VSA_STOP, 5);
    let keep = |x: Vec<f64>, y: Vec<f64>| -> (Vec<f64>, Vec<f64>) {
        x.into_iter().zip(y).filter(|(t, _)| *t >= 0.5).unzip()
    };
    let (x1, y1) = keep(x1, y1);
    let (x2, y2) = keep(x2, y2);
    write_png(
        &fig(
            "VSA arm: torque error tau - tau_d (eq. 40), sampled at 1 ms, t >= 0.5 s",
            "e_tau [N m]",
            vec![Series::new("e_tau1", x1, y1), Series::new("e_tau2", x2, y2)],
        ),
        &ctx.figures.join("vsa_arm_vsa_error.png"),
    )?;
    write_png(
        &fig(
            "VSA arm: modal energy of mode 1",
            "H",
            vec![
                series(run, "ctrl.H", "H", VSA_STOP)?,
                Series::new("H_d", vec![0.0, VSA_STOP], vec![H_D, H_D]).dashed(),
            ],
        ),
        &ctx.figures.join("vsa_arm_vsa_energy.png"),
    )?;
    let (e, tau) = torque_error(run, STEADY_FROM)?;
    // cols[7], cols[8]: e_tau1, e_tau2 (after the time column)
    let e0 = peak([cols[7][0], cols[8][0]]);
    let _ = writeln!(
        out,
        "VSA (1 ms): |e_tau| {e0:.3} N m at t = 0, steady peak {e:.3e} N m = {:.4} % of peak |tau| {tau:.2} N m; \
         |H - H_d|/H_d <= {:.4} for t >= {STEADY_FROM} s",
        100.0 * e / tau,
        energy_deviation(run, "ctrl.H", STEADY_FROM)?
    );
    Ok(())
}

/// Running `alpha(t)` of (43) from t = 0 (as the paper's Fig. 7).
fn running_alpha(t: &ResultTable) -> Result<(Vec<f64>, Vec<f64>), String> {
    let pl = column(t, "plant.P_link")?;
    let pm = column(t, "plant.P_motor")?;
    let (mut l, mut m) = (0.0, 0.0);
    let mut x = Vec::new();
    let mut y = Vec::new();
    for i in 0..t.time.len() {
        l += pl[i] * pl[i];
        m += pm[i] * pm[i];
        if i % 10 == 0 && t.time[i] >= 0.5 {
            x.push(t.time[i]);
            y.push((l / m).sqrt());
        }
    }
    Ok((x, y))
}

fn alpha_table(ctx: &Context, matched: &ResultTable, out: &mut String) -> Result<(), String> {
    // The limit-cycle configuration of the figures, and the FMUs' default (arm horizontal).
    let mut cases = Vec::new();
    for (q_des, where_) in [(Q_D, "q_d = (pi/6, pi/3)"), (Q_DEFAULT, "q_d = (0, 0)")] {
        for (g, factor, preset) in [
            (9.81, 1.0, "matched"),
            (9.81, 3.0, "stiff x3"),
            (0.0, 1.0, "matched"),
            (0.0, 3.0, "stiff x3"),
        ] {
            cases.push((
                format!("{preset}, g = {g}, {where_}"),
                Preset {
                    g,
                    stiffness_factor: factor,
                    q_des,
                },
            ));
        }
    }
    let _ = writeln!(
        out,
        "power ratio alpha (43), K_psi = factor x (20, 10) N m/rad, VSA system sampled at 1 ms, {VSA_STOP} s:"
    );
    let _ = writeln!(
        out,
        "  {:<40} {:>16} {:>16} {:>14}",
        "preset", "alpha [10, 20] s", "alpha [0, 20] s", "steady |e|/tau"
    );
    let mut lines = Vec::new();
    let mut csv = vec![Vec::new(); 7];
    for (i, (label, preset)) in cases.iter().enumerate() {
        let run = if i == 0 {
            matched.clone()
        } else {
            vsa_system(&ctx.root, &ctx.fmus, VSA_STOP, *preset)?
        };
        let steady = alpha(&run, STEADY_FROM, VSA_STOP)?;
        let whole = alpha(&run, 0.0, VSA_STOP)?;
        let (e, tau) = torque_error(&run, STEADY_FROM)?;
        let _ = writeln!(
            out,
            "  {label:<40} {steady:>16.3} {whole:>16.3} {:>13.4}%",
            100.0 * e / tau
        );
        csv[0].push(preset.stiffness_factor);
        csv[1].push(preset.g);
        csv[2].push(steady);
        csv[3].push(whole);
        csv[4].push(e / tau);
        csv[5].push(preset.q_des[0]);
        csv[6].push(preset.q_des[1]);
        let (x, y) = running_alpha(&run)?;
        let series = Series::new(label.as_str(), x, y);
        // Dashed: the default configuration (the palette repeats after six curves).
        lines.push(if preset.q_des == Q_DEFAULT {
            series.dashed()
        } else {
            series
        });
    }
    write_csv(
        &ctx.figures.join("vsa_arm_alpha.csv"),
        &[
            "stiffness_factor",
            "g",
            "alpha_steady_10_20",
            "alpha_0_20",
            "steady_error_ratio",
            "q1_des",
            "q2_des",
        ],
        &csv,
    )?;
    write_png(
        &fig(
            "Power ratio alpha(t) of eq. 43 (integrals from t = 0)",
            "alpha",
            lines,
        ),
        &ctx.figures.join("vsa_arm_alpha.png"),
    )?;
    Ok(())
}

pub fn run(ctx: &Context) -> Result<String, String> {
    let mut out = String::new();
    fig3(ctx, &mut out)?;
    energy_fig(ctx, &mut out)?;
    let matched = vsa_system(&ctx.root, &ctx.fmus, VSA_STOP, Preset::MATCHED)?;
    vsa_figs(ctx, &matched, &mut out)?;
    alpha_table(ctx, &matched, &mut out)?;
    let _ = writeln!(
        out,
        "wrote {}/vsa_arm_{{fig3,energy,vsa,vsa_torques,vsa_error,vsa_energy,alpha}}.{{csv,png}}",
        ctx.figures.display()
    );
    Ok(out)
}

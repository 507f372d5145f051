//! The modal limit-cycle arm (Lakatos et al.) through its FMUs: decoupling (Fig. 3), energy
//! control and eq. 27 on `ModalArm`; the eigenbasis at the FMU's configurations; and the VSA
//! plant `VsaArm` under the sampled `ModalLimitCycleController`, co-simulated from
//! `docs/examples/vsa_arm.toml`.

use super::runs::*;
use crate::verify::{Context, Row, Scenario};

pub const NAME: &str = "vsa_arm: modal limit-cycle arm";

/// The scenario run on the FMI 2.0 and on the FMI 3.0 FMUs.
pub const SCENARIO: Scenario = Scenario { name: NAME, run };

fn check(quantity: &str, value: f64, pass: bool, tolerance: f64) -> Row {
    Row {
        pass,
        ..Row::absolute(NAME, quantity, value, value, tolerance)
    }
}

fn decoupling_rows(ctx: &Context) -> Result<Vec<Row>, String> {
    let with = decoupling(&ctx.fmus, true)?;
    let without = decoupling(&ctx.fmus, false)?;
    let z2_with = peak(column(&with, "z2")?);
    let z2_without = peak(column(&without, "z2")?);
    let mut rows = vec![
        Row::absolute(
            NAME,
            "Fig. 3, compensateGamma: max |z2| over 5 s of uz1 = 100 (tol. 1e-10)",
            z2_with,
            0.0,
            1e-8,
        ),
        check(
            "Fig. 3, gamma = 0: peak |z2| in [0.1, 2]",
            z2_without,
            (0.1..=2.0).contains(&z2_without),
            2.0,
        ),
    ];
    for (label, run) in [("compensated", &with), ("gamma = 0", &without)] {
        let [ortho, diag, eig, z] = eigen_checks(run, [0.0, 0.0])?;
        rows.push(Row::absolute(
            NAME,
            &format!("Fig. 3 ({label}): max |W^T M W - I| at the FMU's q (arm crate)"),
            ortho,
            0.0,
            1e-12,
        ));
        rows.push(Row::absolute(
            NAME,
            &format!("Fig. 3 ({label}): max |W^T K_d W - diag(lambda_FMU)| / lambda2"),
            diag,
            0.0,
            1e-12,
        ));
        rows.push(Row::absolute(
            NAME,
            &format!("Fig. 3 ({label}): lambda_FMU vs roots of det(K_d - lambda M), relative"),
            eig,
            0.0,
            1e-12,
        ));
        rows.push(Row::absolute(
            NAME,
            &format!("Fig. 3 ({label}): max |z_FMU - W^T M q|"),
            z,
            0.0,
            1e-12,
        ));
    }
    Ok(rows)
}

fn energy_rows(ctx: &Context) -> Result<Vec<Row>, String> {
    let mut rows = Vec::new();
    for (push, below) in [(PUSH_BELOW, true), (PUSH_ABOVE, false)] {
        let side = if below { "below" } else { "above" };
        let run = energy(&ctx.fmus, push, 12.0)?;
        let h = column(&run, "H")?;
        let (first, last) = (h[0], h[h.len() - 1]);
        rows.push(check(
            &format!("energy from {side}: H(0) {side} H_d"),
            first,
            if below { first < H_D } else { first > H_D },
            H_D,
        ));
        rows.push(Row::relative(
            NAME,
            &format!("energy from {side}: H(12 s) vs H_d, relative"),
            last,
            H_D,
            1e-4,
        ));
        let (worst, scale) = eq27_residual(&run)?;
        rows.push(Row::absolute(
            NAME,
            &format!(
                "energy from {side}: eq. 27, change of H over 2 ms vs Simpson of -k_V (H - H_d) z1'^2, \
                 relative to the largest change"
            ),
            worst / scale,
            0.0,
            1e-6,
        ));
        let [ortho, diag, eig, z] = eigen_checks(&run, Q_D)?;
        rows.push(Row::absolute(
            NAME,
            &format!("energy from {side}: max |W^T M W - I|, |W^T K_d W - diag(lambda)|/lambda2, eigenvalue and z errors"),
            ortho.max(diag).max(eig).max(z),
            0.0,
            1e-12,
        ));
    }
    Ok(rows)
}

fn vsa_rows(ctx: &Context) -> Result<Vec<Row>, String> {
    let stop = 15.0;
    let run = vsa_system(&ctx.root, &ctx.fmus, stop, Preset::MATCHED)?;
    let (e, tau) = torque_error(&run, 10.0)?;
    let n = (stop / 1e-3).round() as usize;
    let check_samples = n.min(5000);
    let ref_now = reference_zoh(1e-3, check_samples, false)?;
    let ref_late = reference_zoh(1e-3, check_samples, true)?;
    let dev_now = deviation(&run, &ref_now)?;
    let dev_late = deviation(&run, &ref_late)?;
    Ok(vec![
        Row::absolute(
            NAME,
            "VSA system (1 ms): steady peak |e_tau| (t >= 10 s) / peak |tau|",
            e / tau,
            0.0,
            1e-3,
        ),
        Row::absolute(
            NAME,
            "VSA system: max |H - H_d| / H_d for t >= 10 s",
            energy_deviation(&run, "ctrl.H", 10.0)?,
            0.0,
            0.02,
        ),
        Row::absolute(
            NAME,
            "VSA system: max |P_motor - theta' . tau_m(same t_k)| (no sample of delay)",
            same_instant_residual(&run)?,
            0.0,
            1e-9,
        ),
        Row::absolute(
            NAME,
            "VSA system: max |q - q_ref| over 5 s, reference = ZOH without delay (RK4, arm crate)",
            dev_now,
            0.0,
            1e-8,
        ),
        check(
            "VSA system: max |q - q_ref| against the one-sample-delay reference (must be >> the above)",
            dev_late,
            dev_late > 100.0 * dev_now,
            100.0 * dev_now,
        ),
    ])
}

/// Start of the window of the steady power ratio (s) and the length of its runs (s).
pub const ALPHA_WINDOW: (f64, f64) = (10.0, 20.0);

/// The power ratio (43) of the four presets at the FMUs' default desired configuration, against
/// the independent figures quoted for it (about 2.1 and 1.4 with `g = 0`, both about 1.1 with
/// gravity), and the ordering that matters: without gravity the matched preset's ratio clearly
/// exceeds the stiff one's.
fn alpha_rows(ctx: &Context) -> Result<Vec<Row>, String> {
    let (t0, t1) = ALPHA_WINDOW;
    let mut rows = Vec::new();
    let mut at_zero_g = [0.0; 2];
    for (g, factor, label, independent) in [
        (0.0, 1.0, "matched, g = 0", 2.1),
        (0.0, 3.0, "stiff x3, g = 0", 1.4),
        (9.81, 1.0, "matched, g = 9.81", 1.1),
        (9.81, 3.0, "stiff x3, g = 9.81", 1.1),
    ] {
        let preset = Preset {
            g,
            stiffness_factor: factor,
            q_des: Q_DEFAULT,
        };
        let run = vsa_system(&ctx.root, &ctx.fmus, t1, preset)?;
        let a = alpha(&run, t0, t1)?;
        if g == 0.0 {
            at_zero_g[usize::from(factor != 1.0)] = a;
        }
        rows.push(Row::relative(
            NAME,
            &format!(
                "power ratio alpha (43) over [{t0}, {t1}] s, {label}, q_d = (0, 0), vs the independent figure (relative)"
            ),
            a,
            independent,
            0.05,
        ));
    }
    rows.push(check(
        "power ratio, g = 0: alpha(matched) - alpha(stiff) (must clearly exceed 0)",
        at_zero_g[0] - at_zero_g[1],
        at_zero_g[0] - at_zero_g[1] > 0.3,
        0.3,
    ));
    Ok(rows)
}

pub fn run(ctx: &Context) -> Result<Vec<Row>, String> {
    let mut rows = Vec::new();
    for part in [decoupling_rows, energy_rows, vsa_rows, alpha_rows] {
        match part(ctx) {
            Ok(r) => rows.extend(r),
            Err(e) => rows.push(Row::failure(NAME, &e)),
        }
    }
    Ok(rows)
}

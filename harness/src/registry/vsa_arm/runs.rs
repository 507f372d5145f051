//! The runs of the arm's FMUs that verification and reproduction share (decoupling, energy
//! control, the VSA system under the sampled controller) and the measures taken on them, with
//! the `arm` crate's references.

use std::f64::consts::{FRAC_PI_3, FRAC_PI_6};
use std::path::Path;

use arm::modal::modal_basis;
use arm::rigid::ArmParams;
use arm::vsa::{VsaController, VsaParams, VsaState};
use arm::{Matrix2, Vector2};

use crate::cosim::{SystemFile, cosimulate};
use crate::import::Fmu;
use crate::input::InputTable;
use crate::results::ResultTable;
use crate::simulate::{SimulationOptions, simulate};

/// Desired configuration of the limit-cycle experiments (the paper's Sec. V).
pub const Q_D: [f64; 2] = [FRAC_PI_6, FRAC_PI_3];
/// Desired modal energy and gain of (26).
pub const H_D: f64 = 0.08;
pub const K_V: f64 = 1.5;
/// `K_d` of Sec. V.A (the FMUs' defaults).
pub const K_D: [f64; 2] = [20.0, 10.0];
/// Push of link 1 off `q_d` that starts the limit cycle below and above `H_d`.
pub const PUSH_BELOW: f64 = 0.05;
pub const PUSH_ABOVE: f64 = 0.6;
/// Push of the VSA system in docs/examples/vsa_arm.toml.
pub const VSA_PUSH: f64 = 0.3;
/// Communication step of the `ModalArm` runs (the integrator inside is adaptive; this only
/// sets where results are read).
pub const ARM_STEP: f64 = 1e-3;
/// The system file co-simulated for the VSA rows and figures.
pub const SYSTEM_FILE: &str = "docs/examples/vsa_arm.toml";

/// One column of a result table, or an error naming it.
pub fn column(t: &ResultTable, name: &str) -> Result<Vec<f64>, String> {
    t.column(name)
        .ok_or_else(|| format!("the results have no column {name}"))
}

fn open(fmus: &Path, model: &str) -> Result<Fmu, String> {
    let path = fmus.join(format!("{model}.fmu"));
    if !path.is_file() {
        return Err(format!(
            "{} is missing (run `harness package`)",
            path.display()
        ));
    }
    Fmu::open(&path).map_err(|e| e.to_string())
}

fn set(pairs: &[(&str, f64)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(n, v)| (n.to_string(), format!("{v:?}")))
        .collect()
}

/// Fig. 3: `ModalArm` with its defaults under the step `uz1 = 100` for 5 s, tolerance 1e-10.
pub fn decoupling(fmus: &Path, compensate_gamma: bool) -> Result<ResultTable, String> {
    let fmu = open(fmus, "ModalArm")?;
    let mut opts = SimulationOptions {
        stop: 5.0,
        step: ARM_STEP,
        tolerance: Some(1e-10),
        input: Some(InputTable::parse("time,uz1\n0,100\n5,100\n")?),
        ..SimulationOptions::default()
    };
    opts.set
        .push(("compensateGamma".into(), compensate_gamma.to_string()));
    simulate(&fmu, &opts)
}

/// Energy control of mode 1 at `q_d = (pi/6, pi/3)`, `xi = (0, 1)`, from link 1 pushed by
/// `push` rad, at rest, tolerance 1e-10.
pub fn energy(fmus: &Path, push: f64, stop: f64) -> Result<ResultTable, String> {
    let fmu = open(fmus, "ModalArm")?;
    let mut opts = SimulationOptions {
        stop,
        step: ARM_STEP,
        tolerance: Some(1e-10),
        set: set(&[
            ("xi1", 0.0),
            ("xi2", 1.0),
            ("q1_des", Q_D[0]),
            ("q2_des", Q_D[1]),
            ("q1_start", Q_D[0] + push),
            ("q2_start", Q_D[1]),
            ("H_d", H_D),
            ("k_V", K_V),
        ]),
        ..SimulationOptions::default()
    };
    opts.set.push(("limitCycle".into(), "true".into()));
    simulate(&fmu, &opts)
}

/// Variation of the VSA system: gravity and the stiffness preset (factor on `K_psi`, applied
/// to the plant and to the controller's model of it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Preset {
    pub g: f64,
    pub stiffness_factor: f64,
    /// Desired configuration of the controller; the plant starts [`VSA_PUSH`] off it in `q1`.
    pub q_des: [f64; 2],
}

impl Preset {
    pub const MATCHED: Preset = Preset {
        g: 9.81,
        stiffness_factor: 1.0,
        q_des: Q_D,
    };
}

/// The desired configuration of the FMUs' defaults (the arm stretched out horizontally).
pub const Q_DEFAULT: [f64; 2] = [0.0, 0.0];

/// The system file with the FMUs taken from `fmus`, stopped at `stop`, under `preset`.
pub fn vsa_system_file(
    root: &Path,
    fmus: &Path,
    stop: f64,
    preset: Preset,
) -> Result<SystemFile, String> {
    let mut s = SystemFile::read(&root.join(SYSTEM_FILE))?;
    s.experiment.stop = stop;
    for spec in &mut s.fmus {
        let file = spec
            .path
            .file_name()
            .ok_or_else(|| format!("{SYSTEM_FILE}: FMU path without a file name"))?;
        spec.path = fmus.join(file);
        let p = &mut spec.parameters;
        p.insert("g".into(), toml::Value::Float(preset.g));
        if p.contains_key("q1_des") {
            p.insert("q1_des".into(), toml::Value::Float(preset.q_des[0]));
            p.insert("q2_des".into(), toml::Value::Float(preset.q_des[1]));
        }
        if p.contains_key("q1_start") {
            p.insert(
                "q1_start".into(),
                toml::Value::Float(preset.q_des[0] + VSA_PUSH),
            );
            p.insert("q2_start".into(), toml::Value::Float(preset.q_des[1]));
        }
        p.insert(
            "K_psi1".into(),
            toml::Value::Float(K_D[0] * preset.stiffness_factor),
        );
        p.insert(
            "K_psi2".into(),
            toml::Value::Float(K_D[1] * preset.stiffness_factor),
        );
    }
    Ok(s)
}

/// Co-simulates the VSA system.
pub fn vsa_system(
    root: &Path,
    fmus: &Path,
    stop: f64,
    preset: Preset,
) -> Result<ResultTable, String> {
    cosimulate(&vsa_system_file(root, fmus, stop, preset)?)
}

/// Largest absolute value.
pub fn peak(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |a: f64, b| a.max(b.abs()))
}

/// Indices of the samples with `t0 <= t <= t1`.
pub fn window(time: &[f64], t0: f64, t1: f64) -> Vec<usize> {
    (0..time.len())
        .filter(|&i| time[i] >= t0 - 1e-12 && time[i] <= t1 + 1e-12)
        .collect()
}

/// Steady peak of the torque error (40) over `[t0, end]` and peak joint torque of the run.
pub fn torque_error(t: &ResultTable, t0: f64) -> Result<(f64, f64), String> {
    let idx = window(&t.time, t0, f64::INFINITY);
    let e1 = column(t, "ctrl.e_tau1")?;
    let e2 = column(t, "ctrl.e_tau2")?;
    let tau1 = column(t, "plant.tau1")?;
    let tau2 = column(t, "plant.tau2")?;
    let e = peak(idx.iter().flat_map(|&i| [e1[i], e2[i]]));
    let tau = peak(tau1.iter().chain(&tau2).copied());
    Ok((e, tau))
}

/// Largest `|H - H_d| / H_d` over `[t0, end]` of column `name`.
pub fn energy_deviation(t: &ResultTable, name: &str, t0: f64) -> Result<f64, String> {
    let h = column(t, name)?;
    Ok(peak(
        window(&t.time, t0, f64::INFINITY)
            .iter()
            .map(|&i| h[i] - H_D),
    ) / H_D)
}

/// Power ratio (43) over `[t0, t1]` on the uniform communication grid: the square roots of the
/// integrals of `P_link^2` and `P_motor^2` (the grid step cancels in the ratio).
pub fn alpha(t: &ResultTable, t0: f64, t1: f64) -> Result<f64, String> {
    let pl = column(t, "plant.P_link")?;
    let pm = column(t, "plant.P_motor")?;
    let (mut l, mut m) = (0.0, 0.0);
    for i in window(&t.time, t0, t1) {
        l += pl[i] * pl[i];
        m += pm[i] * pm[i];
    }
    Ok((l / m).sqrt())
}

/// Eq. 27 along a `ModalArm` limit-cycle run: the change of `H` over each two communication
/// steps against Simpson's rule of `-k_V (H - H_d) z1'^2`. Returns the worst residual and the
/// largest change of `H`, both absolute.
pub fn eq27_residual(t: &ResultTable) -> Result<(f64, f64), String> {
    let h = column(t, "H")?;
    let dz = column(t, "dz1")?;
    let rhs: Vec<f64> = h
        .iter()
        .zip(&dz)
        .map(|(h, dz)| -K_V * (h - H_D) * dz * dz)
        .collect();
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    let mut i = 0;
    while i + 2 < h.len() {
        let span = t.time[i + 2] - t.time[i];
        let integral = span / 6.0 * (rhs[i] + 4.0 * rhs[i + 1] + rhs[i + 2]);
        let dh = h[i + 2] - h[i];
        worst = worst.max((dh - integral).abs());
        scale = scale.max(dh.abs());
        i += 2;
    }
    Ok((worst, scale))
}

/// Eigenbasis checks at every configuration `(q1, q2)` of a `ModalArm` run, with the arm crate:
/// `max |W^T M W - I|`, `max |W^T K_d W - diag(lambda_FMU)| / lambda_2`, the FMU's eigenvalues
/// against the roots of `det(K_d - lambda M) = 0`, and its `z` against `W^T M (q - q_d)`.
pub fn eigen_checks(t: &ResultTable, q_d: [f64; 2]) -> Result<[f64; 4], String> {
    let arm = ArmParams::default();
    let k = Matrix2::new(K_D[0], 0.0, 0.0, K_D[1]);
    let [q1, q2, l1, l2, z1, z2] =
        ["q1", "q2", "lambda1", "lambda2", "z1", "z2"].map(|n| column(t, n));
    let (q1, q2, l1, l2, z1, z2) = (q1?, q2?, l1?, l2?, z1?, z2?);
    let mut worst = [0.0f64; 4];
    for i in 0..t.time.len() {
        let q = Vector2::new(q1[i], q2[i]);
        let m = arm.mass_matrix(&q);
        let b = modal_basis(&k, &m)?;
        let lam = Vector2::new(l1[i], l2[i]);
        let ortho = (b.w.transpose() * m * b.w - Matrix2::identity())
            .abs()
            .max();
        let diag = (b.w.transpose() * k * b.w - Matrix2::from_diagonal(&lam))
            .abs()
            .max()
            / lam[1];
        // det(K - lambda M) = det(M) lambda^2 - (K1 M22 + K2 M11) lambda + K1 K2
        let (a2, a1, a0) = (
            m.determinant(),
            -(K_D[0] * m[(1, 1)] + K_D[1] * m[(0, 0)]),
            K_D[0] * K_D[1],
        );
        let disc = (a1 * a1 - 4.0 * a2 * a0).sqrt();
        let roots = [(-a1 - disc) / (2.0 * a2), (-a1 + disc) / (2.0 * a2)];
        let eig = (0..2)
            .map(|j| (lam[j] - roots[j]).abs() / roots[j])
            .fold(0.0, f64::max);
        let z = b.w.transpose() * m * (q - Vector2::from(q_d));
        let zerr = (z[0] - z1[i]).abs().max((z[1] - z2[i]).abs());
        for (w, v) in worst.iter_mut().zip([ortho, diag, eig, zerr]) {
            *w = w.max(v);
        }
    }
    Ok(worst)
}

/// The plant and controller of docs/examples/vsa_arm.toml (matched preset, gravity) as the
/// arm crate's types, for a reference of the sampled loop.
fn reference_loop() -> (VsaParams, VsaController, VsaState) {
    let plant = vsa_arm::VsaArm::default().params();
    let ctrl = modal_controller::ModalLimitCycleController {
        q_des: Q_D,
        xi: [0.0, 1.0],
        limit_cycle: true,
        h_d: H_D,
        k_v: K_V,
        ..Default::default()
    }
    .controller();
    let q = Vector2::new(Q_D[0] + VSA_PUSH, Q_D[1]);
    let start = VsaState {
        q,
        dq: Vector2::zeros(),
        theta: plant.static_motor_positions(&q),
        dtheta: Vector2::zeros(),
    };
    (plant, ctrl, start)
}

/// Link positions at every sample of the loop sampled at `period` with zero-order hold,
/// integrated with RK4 (5 sub-steps per sample); with `delay` the motor torques computed at
/// sample `k` are applied from sample `k + 1` on. Independent of the co-simulation master and
/// of the FMUs' integrator (it shares the physics of the arm crate).
pub fn reference_zoh(period: f64, samples: usize, delay: bool) -> Result<Vec<[f64; 2]>, String> {
    let (plant, ctrl, start) = reference_loop();
    let sub = 5;
    let h = period / sub as f64;
    let mut x = start.to_array();
    let mut out = Vec::with_capacity(samples + 1);
    let mut pending: Option<Vector2<f64>> = None;
    for _ in 0..samples {
        out.push([x[0], x[1]]);
        let s = VsaState::from_array(&x);
        let now = ctrl.command(&plant.measure(&s), &Vector2::zeros())?.tau_m;
        let held = if delay {
            let applied = pending.unwrap_or(now);
            pending = Some(now);
            applied
        } else {
            now
        };
        for _ in 0..sub {
            x = arm::rk4::step(&|_t, x: &[f64; 8]| plant.derivatives(x, &held), 0.0, &x, h);
        }
    }
    out.push([x[0], x[1]]);
    Ok(out)
}

/// Largest `|q - q_ref|` over the samples both have.
pub fn deviation(t: &ResultTable, reference: &[[f64; 2]]) -> Result<f64, String> {
    let q1 = column(t, "plant.q1")?;
    let q2 = column(t, "plant.q2")?;
    Ok(peak(
        reference
            .iter()
            .zip(q1.iter().zip(&q2))
            .flat_map(|(r, (a, b))| [a - r[0], b - r[1]]),
    ))
}

/// `max |P_motor - theta' . tau_m|` with `tau_m` the controller's output at the same
/// communication point: zero when the plant steps from `t_k` with the torques computed from
/// its state at `t_k` (no sample of delay).
pub fn same_instant_residual(t: &ResultTable) -> Result<f64, String> {
    let pm = column(t, "plant.P_motor")?;
    let d1 = column(t, "plant.dtheta1")?;
    let d2 = column(t, "plant.dtheta2")?;
    let m1 = column(t, "ctrl.tau_m1")?;
    let m2 = column(t, "ctrl.tau_m2")?;
    Ok(peak(
        (0..pm.len()).map(|i| pm[i] - (d1[i] * m1[i] + d2[i] * m2[i])),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::ColumnKind;

    fn table(names: &[&str], time: &[f64], cols: &[Vec<f64>]) -> ResultTable {
        let mut t = ResultTable::new(
            names.iter().map(|s| s.to_string()).collect(),
            vec![ColumnKind::Real; names.len()],
        );
        for (i, &ti) in time.iter().enumerate() {
            t.push(ti, cols.iter().map(|c| c[i]).collect());
        }
        t
    }

    #[test]
    fn eq27_residual_vanishes_on_the_exact_solution() {
        // With z1' constant = c, H' = -k_V (H - H_d) c^2 has H = H_d + (H0 - H_d) e^{-k_V c^2 t}.
        let c: f64 = 0.7;
        let time: Vec<f64> = (0..=200).map(|i| i as f64 * 1e-3).collect();
        let h: Vec<f64> = time
            .iter()
            .map(|t| H_D + 0.05 * (-K_V * c * c * t).exp())
            .collect();
        let t = table(&["H", "dz1"], &time, &[h, vec![c; time.len()]]);
        let (worst, scale) = eq27_residual(&t).unwrap();
        assert!(scale > 1e-5 && worst < 1e-12 * scale.max(1.0), "{worst}");
        // and it detects a wrong gain
        let h2: Vec<f64> = time
            .iter()
            .map(|t| H_D + 0.05 * (-2.0 * K_V * c * c * t).exp())
            .collect();
        let t2 = table(&["H", "dz1"], &time, &[h2, vec![c; time.len()]]);
        let (worst2, scale2) = eq27_residual(&t2).unwrap();
        assert!(worst2 > 0.1 * scale2);
    }

    #[test]
    fn alpha_is_the_rms_ratio() {
        let time = [0.0, 1.0, 2.0];
        let t = table(
            &["plant.P_link", "plant.P_motor"],
            &time,
            &[vec![3.0, -4.0, 0.0], vec![1.0, 2.0, -2.0]],
        );
        assert!((alpha(&t, 0.0, 2.0).unwrap() - (25.0f64 / 9.0).sqrt()).abs() < 1e-15);
        assert!((alpha(&t, 1.0, 2.0).unwrap() - (16.0f64 / 8.0).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn the_delayed_reference_lags_the_prompt_one() {
        let now = reference_zoh(1e-3, 300, false).unwrap();
        let late = reference_zoh(1e-3, 300, true).unwrap();
        assert_eq!(now.len(), 301);
        assert_eq!(now[0], late[0]);
        let d = peak(now.iter().zip(&late).map(|(a, b)| a[0] - b[0]));
        assert!(d > 1e-6, "{d}");
    }
}

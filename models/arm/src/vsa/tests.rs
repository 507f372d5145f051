//! The VSA arm under its controller, in continuous time and sampled, integrated with RK4.

use super::*;
use crate::control::EnergyControl;
use crate::rk4;
use std::f64::consts::{FRAC_PI_3, FRAC_PI_6};

fn controller(plant: VsaParams) -> VsaController {
    VsaController {
        plant,
        modal: ModalController {
            q_d: Vector2::new(FRAC_PI_6, FRAC_PI_3),
            xi: Vector2::new(0.0, 1.0),
            limit_cycle: Some(EnergyControl {
                h_d: 0.08,
                k_v: 1.5,
            }),
            ..Default::default()
        },
        gains: TorqueGains::default(),
        use_ddtau_d: true,
    }
}

/// Start: pushed off `q_d` in joint 1, at rest, motors at the static deflection.
fn start(p: &VsaParams, c: &VsaController) -> [f64; 8] {
    let q = c.modal.q_d + Vector2::new(0.3, 0.0);
    VsaState {
        q,
        dq: Vector2::zeros(),
        theta: p.static_motor_positions(&q),
        dtheta: Vector2::zeros(),
    }
    .to_array()
}

struct Sample {
    t: f64,
    e: Vector2<f64>,
    tau: Vector2<f64>,
    energy: f64,
    p_link: f64,
    p_motor: f64,
    tau_d: Vector2<f64>,
    dtau_d: Vector2<f64>,
}

/// `period = None`: the controller acts continuously (evaluated in every RK4 stage);
/// `Some((T, delay))`: sampled every `T` with zero-order hold, applied at once or one sample
/// later.
fn simulate(
    p: &VsaParams,
    c: &VsaController,
    t_end: f64,
    h: f64,
    period: Option<(f64, bool)>,
) -> Vec<Sample> {
    let u = Vector2::zeros();
    let mut x = start(p, c);
    let n = (t_end / h).round() as usize;
    let mut out = Vec::with_capacity(n);
    let sub = period.map(|(tp, _)| (tp / h).round() as usize).unwrap_or(1);
    let mut held = Vector2::zeros();
    let mut pending: Option<Vector2<f64>> = None;
    for i in 0..n {
        let s = VsaState::from_array(&x);
        let cmd = c.command(&p.measure(&s), &u).unwrap();
        if let Some((_, delay)) = period {
            if i % sub == 0 {
                if delay {
                    held = pending.unwrap_or(cmd.tau_m);
                    pending = Some(cmd.tau_m);
                } else {
                    held = cmd.tau_m;
                }
            }
        }
        let tau_m = if period.is_some() { held } else { cmd.tau_m };
        let tau = p.joint_torque(&s);
        out.push(Sample {
            t: i as f64 * h,
            e: tau - cmd.demand.tau_d,
            tau,
            energy: cmd.modal.energy,
            p_link: s.dq.dot(&tau),
            p_motor: s.dtheta.dot(&tau_m),
            tau_d: cmd.demand.tau_d,
            dtau_d: cmd.demand.dtau_d,
        });
        x = if period.is_some() {
            rk4::step(&|_t, x: &[f64; 8]| p.derivatives(x, &held), 0.0, &x, h)
        } else {
            rk4::step(
                &|_t, x: &[f64; 8]| {
                    let s = VsaState::from_array(x);
                    let cmd = c.command(&p.measure(&s), &u).unwrap();
                    p.derivatives(x, &cmd.tau_m)
                },
                0.0,
                &x,
                h,
            )
        };
    }
    out
}

fn peak(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0, |a: f64, b| a.max(b.abs()))
}

/// RMS power ratio (43) over the samples with `t >= t0`.
fn alpha(s: &[Sample], t0: f64) -> f64 {
    let (mut l, mut m) = (0.0, 0.0);
    for x in s.iter().filter(|x| x.t >= t0) {
        l += x.p_link * x.p_link;
        m += x.p_motor * x.p_motor;
    }
    (l / m).sqrt()
}

#[test]
fn torque_controller_gives_the_error_dynamics_40() {
    // one evaluation: plant accelerations under tau_m make e'' + D e' + (K + psi'/B) e = 0
    let p = VsaParams::default();
    let c = controller(p);
    let mut x = start(&p, &c);
    x[6] = 0.4; // motor velocity: torque rate differs from the demand's
    let s = VsaState::from_array(&x);
    let m = p.measure(&s);
    let cmd = c.command(&m, &Vector2::zeros()).unwrap();
    let (ddq, ddth) = p.accelerations(&s, &cmd.tau_m);
    let phi = s.theta - s.q;
    for i in 0..2 {
        let sp = &p.springs[i];
        let dphi = s.dtheta[i] - s.dq[i];
        let ddtau =
            sp.stiffness_rate(phi[i]) * dphi * dphi + sp.stiffness(phi[i]) * (ddth[i] - ddq[i]);
        let e = m.tau[i] - cmd.demand.tau_d[i];
        let de = m.dtau[i] - cmd.demand.dtau_d[i];
        let d = c.gains.damping(i, sp, p.b[i], phi[i]);
        let k = c.gains.k_tau[i] + sp.stiffness(phi[i]) / p.b[i];
        let resid = (ddtau - cmd.demand.ddtau_d[i]) + d * de + k * e;
        assert!(
            resid.abs() < 1e-9 * (k * e.abs()).max(1.0),
            "joint {i}: {resid}"
        );
    }
}

#[test]
#[cfg_attr(debug_assertions, ignore = "long simulation: run with --release")]
fn continuous_tracking_energy_and_derivatives() {
    let p = VsaParams::default();
    let c = controller(p);
    let h = 2e-4;
    let s = simulate(&p, &c, 15.0, h, None);
    let tau_peak = peak(s.iter().flat_map(|x| [x.tau[0], x.tau[1]]));
    let e0 = s[0].e.abs().max();
    let e_late = peak(s.iter().filter(|x| x.t > 10.0).map(|x| x.e.abs().max()));
    let h_late: Vec<f64> = s.iter().filter(|x| x.t > 10.0).map(|x| x.energy).collect();
    let h_err = peak(h_late.iter().map(|v| v - 0.08)) / 0.08;
    // tau_d' against central differences of tau_d along the simulated motion
    let mut d_err: f64 = 0.0;
    for i in (1000..s.len() - 1).step_by(997) {
        let fd = (s[i + 1].tau_d - s[i - 1].tau_d) / (2.0 * h);
        d_err = d_err.max((fd - s[i].dtau_d).abs().max() / s[i].dtau_d.abs().max().max(1.0));
    }
    eprintln!(
        "VSA continuous: |e| {e0:.3e} -> {e_late:.3e} (peak |tau| {tau_peak:.3}), H within {:.3e} of H_d, tau_d' rel. err {d_err:.2e}",
        h_err
    );
    assert!(e_late < 1e-6 * tau_peak, "{e_late}");
    assert!(h_err < 0.02, "H off by {h_err}");
    assert!(d_err < 1e-4, "{d_err}");
}

#[test]
#[cfg_attr(debug_assertions, ignore = "long simulation: run with --release")]
fn sampled_tracking_with_and_without_delay() {
    let p = VsaParams::default();
    let c = controller(p);
    let mut ratio = Vec::new();
    for delay in [false, true] {
        let s = simulate(&p, &c, 15.0, 2e-4, Some((1e-3, delay)));
        let tau_peak = peak(s.iter().flat_map(|x| [x.tau[0], x.tau[1]]));
        let e_late = peak(s.iter().filter(|x| x.t > 10.0).map(|x| x.e.abs().max()));
        let h_err = peak(s.iter().filter(|x| x.t > 10.0).map(|x| x.energy - 0.08)) / 0.08;
        eprintln!(
            "VSA sampled 1 ms, delay {delay}: steady peak |e| {e_late:.3e} = {:.4} % of peak |tau| {tau_peak:.3}; H within {h_err:.3e}",
            100.0 * e_late / tau_peak
        );
        ratio.push(e_late / tau_peak);
        if !delay {
            assert!(h_err < 0.02, "H off by {h_err}");
        }
    }
    assert!(ratio[0] < 1e-3, "{}", ratio[0]);
    // a sample of delay roughly triples the error
    assert!(
        ratio[1] > 2.0 * ratio[0] && ratio[1] < 4.0 * ratio[0],
        "{ratio:?}"
    );
}

#[test]
#[cfg_attr(debug_assertions, ignore = "long simulation: run with --release")]
fn power_ratio_alpha_for_two_presets() {
    let mut results = Vec::new();
    for g in [9.81, 0.0] {
        for factor in [1.0, 3.0] {
            let mut p = VsaParams::default();
            p.arm.g = g;
            p.springs[0].k_psi *= factor;
            p.springs[1].k_psi *= factor;
            let c = controller(p);
            let s = simulate(&p, &c, 20.0, 2e-4, None);
            let a = alpha(&s, 10.0);
            eprintln!(
                "VSA alpha (t >= 10 s): g = {g}, K_psi x{factor}: {a:.3} (whole run {:.3})",
                alpha(&s, 0.0)
            );
            results.push(a);
        }
    }
    assert!(
        results[2] > results[3],
        "g = 0: matched {} vs stiff {}",
        results[2],
        results[3]
    );
}

//! The experiments behind the compatibility information of the arm's FMUs (`harness package
//! --compat`).

use crate::compat::experiments::{Experiment, staircase};
use crate::results::ResultTable;

pub const MODAL_ARM: Experiment = Experiment {
    model: "ModalArm",
    stop: 5.0,
    step: 1e-3,
    output_interval: 1e-2,
    record: &[
        "q1", "q2", "dq1", "dq2", "z1", "z2", "dz1", "dz2", "tau1", "tau2",
    ],
    excitation: "the external modal inputs in steps: uz1 = 50, 0 from 1.005 s; uz2 = 20 from \
                 2.005 s to 3.005 s; then uz1 = -30",
    tolerance: None,
    input: modal_arm_input,
};

pub const VSA_ARM: Experiment = Experiment {
    model: "VsaArm",
    stop: 3.0,
    step: 1e-3,
    output_interval: 1e-2,
    record: &[
        "q1", "q2", "dq1", "dq2", "theta1", "theta2", "tau1", "tau2", "P_link", "P_motor",
    ],
    excitation: "the gravity-holding motor torques 39.24 and 9.81 N.m with pulses of zero net \
                 impulse: tau_m1 +3 then -3 N.m for 0.1 s each from 0.505 s, tau_m2 +1 then \
                 -1 N.m from 1.505 s",
    tolerance: Some(1e-10),
    input: vsa_arm_input,
};

pub const CONTROLLER: Experiment = Experiment {
    model: "ModalLimitCycleController",
    stop: 10.0,
    step: 1e-3,
    output_interval: 1e-2,
    record: &[
        "tau_m1", "tau_m2", "tau_d1", "tau_d2", "e_tau1", "e_tau2", "z1", "z2", "dz1", "dz2",
    ],
    excitation: "measurements of an arm swinging about its stretched-out rest (links \
                 0.2 and 0.1 rad at 0.5 Hz, torques about the gravity torques at 0.7 Hz), \
                 held 20 ms each as from a sampled sensor; uz1 = 10 up to 5 s, then 0; uz2 = -5 \
                 up to 3 s, then 5",
    tolerance: None,
    input: controller_input,
};

fn modal_arm_input() -> Option<ResultTable> {
    Some(staircase(
        &["uz1", "uz2"],
        &[50.0, 0.0],
        &[
            (1.005, &[0.0, 0.0]),
            (2.005, &[0.0, 20.0]),
            (3.005, &[-30.0, 0.0]),
        ],
        5.0,
    ))
}

fn vsa_arm_input() -> Option<ResultTable> {
    // The torques that hold the arm against gravity at its start (39.24 and 9.81 N.m), with a
    // pulse of zero net impulse on each motor in turn: the links swing about their rest. (Under
    // constant motor torques the stretched-out rest is unstable, so the run stops at 3 s,
    // before the swing grows far.)
    Some(staircase(
        &["tau_m1", "tau_m2"],
        &[39.24, 9.81],
        &[
            (0.505, &[42.24, 9.81]),
            (0.605, &[36.24, 9.81]),
            (0.705, &[39.24, 9.81]),
            (1.505, &[39.24, 10.81]),
            (1.605, &[39.24, 8.81]),
            (1.705, &[39.24, 9.81]),
        ],
        3.0,
    ))
}

/// Step spacing of the controller's measured signals.
const CONTROLLER_HOLD: f64 = 0.02;

fn controller_input() -> Option<ResultTable> {
    // Measurements of an arm swinging about its stretched-out rest (link angles, motor angles
    // at the holding deflection, joint torques about the gravity torques), each held for 20 ms
    // as a sampled sensor would give them, and constant external modal inputs.
    let names = [
        "q1", "q2", "dq1", "dq2", "theta1", "theta2", "dtheta1", "dtheta2", "tau1", "tau2",
        "dtau1", "dtau2", "uz1", "uz2",
    ];
    let pi = std::f64::consts::PI;
    let measure = |t: f64| -> Vec<f64> {
        let (w, v) = (pi, 1.4 * pi);
        let q = [0.2 * (w * t).sin(), 0.1 * (w * t + 1.0).sin()];
        let dq = [0.2 * w * (w * t).cos(), 0.1 * w * (w * t + 1.0).cos()];
        let phi = [0.397 + 0.02 * (v * t).sin(), 0.301 + 0.01 * (v * t).sin()];
        let dphi = [0.02 * v * (v * t).cos(), 0.01 * v * (v * t).cos()];
        let tau = [39.24 + 2.0 * (v * t).sin(), 9.81 + (v * t).sin()];
        let dtau = [2.0 * v * (v * t).cos(), v * (v * t).cos()];
        vec![
            q[0],
            q[1],
            dq[0],
            dq[1],
            q[0] + phi[0],
            q[1] + phi[1],
            dq[0] + dphi[0],
            dq[1] + dphi[1],
            tau[0],
            tau[1],
            dtau[0],
            dtau[1],
            if t < 5.0 { 10.0 } else { 0.0 },
            if t < 3.0 { -5.0 } else { 5.0 },
        ]
    };
    let stop = 10.0;
    let first = 0.005;
    let n = ((stop - first) / CONTROLLER_HOLD).floor() as usize;
    let values: Vec<(f64, Vec<f64>)> = (0..=n)
        .map(|k| {
            let t = first + k as f64 * CONTROLLER_HOLD;
            (t, measure(t))
        })
        .collect();
    let steps: Vec<(f64, &[f64])> = values.iter().map(|(t, v)| (*t, v.as_slice())).collect();
    Some(staircase(&names, &measure(0.0), &steps, stop))
}

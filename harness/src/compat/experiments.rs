//! The experiment behind each model's compatibility information: its times, the variables of
//! the reference result and the input that excites it.
//!
//! Inputs are piecewise constant, each step at a communication point that is not an output
//! point. Every importer then applies the same values over every communication step (whether
//! it holds or interpolates inputs), a Model Exchange importer meets the steps as input events,
//! and no reference row sits at a step, where outputs that depend directly on an input would
//! differ between masters that set the new inputs before recording and those that record first.

use crate::results::{ColumnKind, ResultTable};

/// One model's experiment; times in seconds.
#[derive(Debug, Clone, Copy)]
pub struct Experiment {
    pub model: &'static str,
    pub stop: f64,
    /// The communication step (`StepSize` of the options file).
    pub step: f64,
    /// Spacing of the reference result's rows, a whole multiple of `step`.
    pub output_interval: f64,
    /// The reference result's variables (outputs of the FMU).
    pub record: &'static [&'static str],
    /// What the input file does, for the README.
    pub excitation: &'static str,
    /// `RelTol`; `None`: the FMU's default. Tighter where the motion is sensitive to small
    /// errors, so that other integrators can follow the reference.
    pub tolerance: Option<f64>,
    /// The input table (every input of the FMU), or `None` for an FMU without inputs.
    pub input: fn() -> Option<ResultTable>,
}

/// A piecewise-constant table: `initial` from time 0, then each `(t, values)` from `t` on (a
/// row before and a row at each step, the FMI Cross-Check way of writing a jump), held to
/// `stop`.
pub fn staircase(
    names: &[&str],
    initial: &[f64],
    steps: &[(f64, &[f64])],
    stop: f64,
) -> ResultTable {
    let mut t = ResultTable::new(
        names.iter().map(|s| s.to_string()).collect(),
        vec![ColumnKind::Real; names.len()],
    );
    let mut current = initial.to_vec();
    t.push(0.0, current.clone());
    for (ts, values) in steps {
        t.push(*ts, current.clone());
        current = values.to_vec();
        t.push(*ts, current.clone());
    }
    t.push(stop, current);
    t
}

fn thrower_input() -> Option<ResultTable> {
    Some(staircase(
        &["throttle"],
        &[0.6],
        &[(0.031, &[1.0]), (0.121, &[0.7]), (0.301, &[0.2])],
        0.5,
    ))
}

fn joint_input() -> Option<ResultTable> {
    // Under the default velocity source `u` is the motor velocity (dtheta_max = 1 rad/s): a
    // bang-bang excitation with a rest, the kind of profile the paper optimizes.
    Some(staircase(
        &["u"],
        &[1.0],
        &[(0.251, &[-1.0]), (0.501, &[0.5]), (0.751, &[0.0])],
        1.0,
    ))
}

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

fn no_input() -> Option<ResultTable> {
    None
}

/// Every model's experiment (one per FMU of [`crate::registry::models`]).
pub const EXPERIMENTS: &[Experiment] = &[
    Experiment {
        model: "Thrower",
        stop: 0.5,
        step: 1e-3,
        output_interval: 2e-3,
        record: &[
            "x_l",
            "v_l",
            "x_m",
            "v_m",
            "delta",
            "F_c",
            "phase",
            "released",
            "t_release",
            "v_release",
        ],
        excitation: "the throttle (motor force over F_max) in steps: 0.6, 1 from 31 ms, 0.7 from \
                     121 ms (the load is released in between), 0.2 from 301 ms",
        tolerance: None,
        input: thrower_input,
    },
    Experiment {
        model: "ViscoElasticJoint",
        stop: 1.0,
        step: 1e-3,
        output_interval: 2e-3,
        record: &["q", "dq", "theta", "dtheta", "phi", "tau_J", "epsilon"],
        excitation: "the motor velocity u (the default velocity source) bang-bang: 1 rad/s, -1 \
                     from 251 ms, 0.5 from 501 ms, 0 from 751 ms",
        tolerance: None,
        input: joint_input,
    },
    Experiment {
        model: "OptimalExcitation",
        stop: 1.0,
        step: 1e-3,
        output_interval: 2e-3,
        record: &["u", "sigma", "nextSwitchTime"],
        excitation: "",
        tolerance: None,
        input: no_input,
    },
    Experiment {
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
    },
    Experiment {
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
    },
    Experiment {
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
    },
];

/// The experiment of `model`.
pub fn find(model: &str) -> Option<&'static Experiment> {
    EXPERIMENTS.iter().find(|e| e.model == model)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn staircase_writes_a_jump_as_two_rows() {
        let t = staircase(&["u"], &[1.0], &[(0.25, &[2.0])], 1.0);
        assert_eq!(t.time, vec![0.0, 0.25, 0.25, 1.0]);
        assert_eq!(t.column("u"), Some(vec![1.0, 1.0, 2.0, 2.0]));
    }

    #[test]
    fn every_registered_model_has_an_experiment() {
        let models = crate::registry::models();
        for e in &models {
            assert!(find(e.model).is_some(), "{} has no experiment", e.model);
        }
        assert_eq!(EXPERIMENTS.len(), models.len());
    }

    #[test]
    fn every_input_changes() {
        // An excitation, not a constant: each model with inputs sees each of them step.
        for e in EXPERIMENTS {
            let Some(t) = (e.input)() else { continue };
            for name in &t.names {
                let c = t.column(name).unwrap_or_default();
                assert!(
                    c.iter().any(|v| *v != c[0]),
                    "{}: input {name} never changes",
                    e.model
                );
            }
        }
    }
}

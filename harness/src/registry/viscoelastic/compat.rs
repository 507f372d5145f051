//! The experiments behind the compatibility information of the joint and the excitation
//! (`harness package --compat`).

use crate::compat::experiments::{Experiment, no_input, staircase};
use crate::results::ResultTable;

pub const JOINT: Experiment = Experiment {
    model: "ViscoElasticJoint",
    stop: 1.0,
    step: 1e-3,
    output_interval: 2e-3,
    record: &["q", "dq", "theta", "dtheta", "phi", "tau_J", "epsilon"],
    excitation: "the motor velocity u (the default velocity source) bang-bang: 1 rad/s, -1 \
                 from 251 ms, 0.5 from 501 ms, 0 from 751 ms",
    tolerance: None,
    input: joint_input,
};

pub const EXCITATION: Experiment = Experiment {
    model: "OptimalExcitation",
    stop: 1.0,
    step: 1e-3,
    output_interval: 2e-3,
    record: &["u", "sigma", "nextSwitchTime"],
    excitation: "",
    tolerance: None,
    input: no_input,
};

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

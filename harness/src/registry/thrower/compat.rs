//! The experiment behind the thrower's compatibility information (`harness package
//! --compat`).

use crate::compat::experiments::{Experiment, staircase};
use crate::results::ResultTable;

pub const EXPERIMENT: Experiment = Experiment {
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
    input,
};

fn input() -> Option<ResultTable> {
    Some(staircase(
        &["throttle"],
        &[0.6],
        &[(0.031, &[1.0]), (0.121, &[0.7]), (0.301, &[0.2])],
        0.5,
    ))
}

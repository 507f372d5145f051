//! Variables of the `ModalLimitCycleController` FMU and their mapping onto `arm::vsa`.

use arm::control::{EnergyControl, ModalController};
use arm::memo::Memo;
use arm::parameters::{Gravity, Links, VsaDrive};
use arm::torque_control::TorqueGains;
use arm::vsa::{Measurement, VsaCommand, VsaController, VsaState};
use fmu::{Capabilities, Context, DefaultExperiment, Group, Model, ModelInfo, ModelResult, Var};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// Relative mismatch of a communication step and a whole multiple of the period that is still
/// accepted.
const PERIOD_TOLERANCE: f64 = 1e-9;

/// The number of sampling periods in a communication step `h`: `Some(n)` (`n >= 1`) when `h`
/// is `n` periods within [`PERIOD_TOLERANCE`] relative, else `None`. `n` is a float: a step of
/// more periods than an integer type holds is still a whole multiple.
pub fn samples_in_step(h: f64, period: f64) -> Option<f64> {
    if !(h.is_finite() && h > 0.0 && period.is_finite() && period > 0.0) {
        return None;
    }
    let n = (h / period).round();
    (n >= 1.0 && (h - n * period).abs() <= PERIOD_TOLERANCE * n * period).then_some(n)
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModalLimitCycleController {
    // the controller's model of the plant
    pub links: Links,
    pub gravity: Gravity,
    pub drive: VsaDrive,
    // modal controller
    pub kd: [f64; 2],
    pub xi: [f64; 2],
    pub q_des: [f64; 2],
    pub compensate_gamma: bool,
    pub limit_cycle: bool,
    pub mode: i32,
    pub h_d: f64,
    pub k_v: f64,
    // torque controller
    pub k_tau: [f64; 2],
    pub xi_tau: f64,
    pub use_ddtau_d: bool,
    pub period: f64,
    // inputs: q, dq, theta, dtheta, tau, dtau (2 each), uz (2)
    pub inp: [f64; 14],
    // outputs: tau_m, tau_d, e_tau, z, dz (2 each), H
    pub out: [f64; 11],
    /// The outputs last computed: a step's sample and the outputs read after it are one
    /// evaluation of the law.
    #[serde(skip)]
    pub memo: Memo<MEMO_KEY, [f64; 11]>,
}

/// Inputs and the parameters of the law: everything the outputs depend on.
const MEMO_KEY: usize = 14 + 25;

impl Default for ModalLimitCycleController {
    fn default() -> Self {
        ModalLimitCycleController {
            links: Links::default(),
            gravity: Gravity::default(),
            drive: VsaDrive::default(),
            kd: [20.0, 10.0],
            xi: [0.7, 0.0],
            q_des: [0.0; 2],
            compensate_gamma: true,
            limit_cycle: false,
            mode: 1,
            h_d: 0.08,
            k_v: 1.5,
            k_tau: [10.0, 5.0],
            xi_tau: 1.0,
            use_ddtau_d: true,
            period: 1e-3,
            inp: [0.0; 14],
            out: [0.0; 11],
            memo: Memo::default(),
        }
    }
}

impl ModalLimitCycleController {
    pub fn controller(&self) -> VsaController {
        VsaController {
            plant: self.drive.plant(self.links.arm(&self.gravity)),
            modal: ModalController {
                kd: Vector2::from(self.kd),
                xi: Vector2::from(self.xi),
                q_d: Vector2::from(self.q_des),
                compensate_gamma: self.compensate_gamma,
                mode: if self.mode == 2 { 1 } else { 0 },
                limit_cycle: self.limit_cycle.then_some(EnergyControl {
                    h_d: self.h_d,
                    k_v: self.k_v,
                }),
            },
            gains: TorqueGains {
                k_tau: Vector2::from(self.k_tau),
                xi_tau: self.xi_tau,
            },
            use_ddtau_d: self.use_ddtau_d,
        }
    }

    /// The measurement held in the inputs.
    pub fn measurement(&self) -> Measurement {
        let v = |i: usize| Vector2::new(self.inp[i], self.inp[i + 1]);
        Measurement {
            state: VsaState {
                q: v(0),
                dq: v(2),
                theta: v(4),
                dtheta: v(6),
            },
            tau: v(8),
            dtau: v(10),
        }
    }

    pub fn command(&self) -> Result<VsaCommand, String> {
        let u = Vector2::new(self.inp[12], self.inp[13]);
        self.controller().command(&self.measurement(), &u)
    }

    /// The outputs, in the order of [`ModalLimitCycleController::out`], from the current inputs.
    pub fn output_values(&self) -> Result<[f64; 11], String> {
        self.memo.get_or(&self.memo_key(), || {
            let c = self.command()?;
            let e = self.measurement().tau - c.demand.tau_d;
            Ok([
                c.tau_m[0],
                c.tau_m[1],
                c.demand.tau_d[0],
                c.demand.tau_d[1],
                e[0],
                e[1],
                c.modal.z[0],
                c.modal.z[1],
                c.modal.dz[0],
                c.modal.dz[1],
                c.modal.energy,
            ])
        })
    }

    /// The key of [`ModalLimitCycleController::memo`].
    fn memo_key(&self) -> [f64; MEMO_KEY] {
        let flag = |b: bool| if b { 1.0 } else { 0.0 };
        let params = [
            self.links.l1,
            self.links.l2,
            self.links.m1,
            self.links.m2,
            self.gravity.g,
            self.drive.b1,
            self.drive.b2,
            self.drive.k_psi1,
            self.drive.k_psi2,
            self.drive.phi0,
            self.kd[0],
            self.kd[1],
            self.xi[0],
            self.xi[1],
            self.q_des[0],
            self.q_des[1],
            flag(self.compensate_gamma),
            flag(self.limit_cycle),
            f64::from(self.mode),
            self.h_d,
            self.k_v,
            self.k_tau[0],
            self.k_tau[1],
            self.xi_tau,
            flag(self.use_ddtau_d),
        ];
        std::array::from_fn(|i| if i < 14 { self.inp[i] } else { params[i - 14] })
    }
}

const INPUTS: [(&str, &str, &str); 14] = [
    ("q1", "Measured link position of joint 1", "rad"),
    ("q2", "Measured link position of joint 2", "rad"),
    ("dq1", "Measured link velocity of joint 1", "rad/s"),
    ("dq2", "Measured link velocity of joint 2", "rad/s"),
    ("theta1", "Measured motor position of joint 1", "rad"),
    ("theta2", "Measured motor position of joint 2", "rad"),
    ("dtheta1", "Measured motor velocity of joint 1", "rad/s"),
    ("dtheta2", "Measured motor velocity of joint 2", "rad/s"),
    ("tau1", "Measured joint torque of joint 1", "N.m"),
    ("tau2", "Measured joint torque of joint 2", "N.m"),
    ("dtau1", "Measured joint torque rate of joint 1", "N.m/s"),
    ("dtau2", "Measured joint torque rate of joint 2", "N.m/s"),
    ("uz1", "External modal input of mode 1", ""),
    ("uz2", "External modal input of mode 2", ""),
];

const OUTPUTS: [(&str, &str, &str); 11] = [
    ("tau_m1", "Motor torque of joint 1 (37)", "N.m"),
    ("tau_m2", "Motor torque of joint 2 (37)", "N.m"),
    (
        "tau_d1",
        "Desired joint torque of joint 1 (2)+(15)+(26)",
        "N.m",
    ),
    (
        "tau_d2",
        "Desired joint torque of joint 2 (2)+(15)+(26)",
        "N.m",
    ),
    ("e_tau1", "Torque error tau - tau_d of joint 1 (40)", "N.m"),
    ("e_tau2", "Torque error tau - tau_d of joint 2 (40)", "N.m"),
    ("z1", "Modal coordinate of mode 1", ""),
    ("z2", "Modal coordinate of mode 2", ""),
    ("dz1", "Modal velocity of mode 1", ""),
    ("dz2", "Modal velocity of mode 2", ""),
    ("H", "Energy (24) of the chosen mode", ""),
];

macro_rules! unit {
    ($v:expr, $u:expr) => {{
        let v = $v;
        if $u.is_empty() { v } else { v.unit($u) }
    }};
}
macro_rules! inp {
    ($i:expr) => {
        unit!(
            Var::input(
                INPUTS[$i].0,
                INPUTS[$i].1,
                |m: &mut ModalLimitCycleController| &mut m.inp[$i]
            ),
            INPUTS[$i].2
        )
    };
}
macro_rules! out {
    ($i:expr) => {
        unit!(
            Var::output(
                OUTPUTS[$i].0,
                OUTPUTS[$i].1,
                |m: &mut ModalLimitCycleController| &mut m.out[$i]
            ),
            OUTPUTS[$i].2
        )
    };
}
macro_rules! par {
    ($name:expr, $desc:expr, $field:ident $([$i:expr])?) => {
        Var::parameter($name, $desc, |m: &mut ModalLimitCycleController| &mut m.$field $([$i])?)
    };
}

fmu::lens!(
    ModalLimitCycleController: LinksOf => links: Links,
    GravityOf => gravity: Gravity,
    DriveOf => drive: VsaDrive,
);

impl Model for ModalLimitCycleController {
    const INFO: ModelInfo = ModelInfo {
        name: "ModalLimitCycleController",
        description: "Sampled modal limit-cycle and joint-torque controller of a VSA arm \
                      (Lakatos et al., Sec. IV); a communication step is one sampling period or \
                      a whole multiple of it, its samples taken with the inputs held",
        author: "elastic-fmu developers",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 10.0,
            tolerance: 1e-8,
            step_size: 1e-3,
        },
        capabilities: Capabilities {
            can_handle_variable_communication_step_size: false,
            // The default `period`.
            fixed_internal_step_size: Some(1e-3),
            ..Capabilities::DEFAULT
        },
    };
    const N_STATES: usize = 0;

    fn variables() -> Vec<Var<Self>> {
        let mut v = Links::variables::<Self, LinksOf>();
        v.extend(Gravity::variables::<Self, GravityOf>());
        v.extend(VsaDrive::variables::<Self, DriveOf>());
        v.extend([
            par!("K1", "Desired joint stiffness K_d of joint 1", kd[0])
                .unit("N.m/rad")
                .min(0.0),
            par!("K2", "Desired joint stiffness K_d of joint 2", kd[1])
                .unit("N.m/rad")
                .min(0.0),
            par!("xi1", "Modal damping factor of mode 1", xi[0])
                .unit("1")
                .min(0.0),
            par!("xi2", "Modal damping factor of mode 2", xi[1])
                .unit("1")
                .min(0.0),
            par!("q1_des", "Desired position of joint 1", q_des[0]).unit("rad"),
            par!("q2_des", "Desired position of joint 2", q_des[1]).unit("rad"),
            par!(
                "compensateGamma",
                "Cancel the modal coupling gamma (eq. 14)",
                compensate_gamma
            ),
            par!(
                "limitCycle",
                "Regulate the energy of the chosen mode to H_d (eq. 26)",
                limit_cycle
            ),
            par!(
                "mode",
                "Mode (1 or 2) whose energy is reported and regulated",
                mode
            ),
            par!("H_d", "Desired modal energy", h_d).min(0.0),
            par!("k_V", "Gain of the energy controller (26)", k_v).min(0.0),
            par!(
                "K_tau1",
                "Torque controller gain K_tau of joint 1 (1/s2)",
                k_tau[0]
            )
            .unit("1/s2")
            .min(0.0),
            par!(
                "K_tau2",
                "Torque controller gain K_tau of joint 2 (1/s2)",
                k_tau[1]
            )
            .unit("1/s2")
            .min(0.0),
            par!(
                "xi_tau",
                "Damping ratio of the torque error dynamics (40)",
                xi_tau
            )
            .unit("1")
            .min(0.0),
            par!(
                "useDdTauD",
                "Feed the second derivative of the desired torque forward (39)",
                use_ddtau_d
            ),
            par!(
                "period",
                "Sampling period; every doStep must be this size or a whole multiple of it \
                 (relative 1e-9), whose samples all see the inputs held over the step",
                period
            )
            .unit("s")
            .min(0.0),
            inp!(0),
            inp!(1),
            inp!(2),
            inp!(3),
            inp!(4),
            inp!(5),
            inp!(6),
            inp!(7),
            inp!(8),
            inp!(9),
            inp!(10),
            inp!(11),
            inp!(12),
            inp!(13),
            out!(0),
            out!(1),
            out!(2),
            out!(3),
            out!(4),
            out!(5),
            out!(6),
            out!(7),
            out!(8),
            out!(9),
            out!(10),
        ]);
        v
    }

    fn validate(&self) -> ModelResult {
        if self.mode != 1 && self.mode != 2 {
            return Err(format!("mode = {} must be 1 or 2", self.mode));
        }
        if !(self.period.is_finite() && self.period > 0.0) {
            return Err(format!("period = {} must be finite and > 0", self.period));
        }
        self.controller().validate()
    }

    fn initialize(&mut self, _ctx: &mut Context) -> ModelResult {
        self.outputs(0.0);
        Ok(())
    }

    fn states(&self, _x: &mut [f64]) {}
    fn set_states(&mut self, _x: &[f64]) {}
    fn derivatives(&self, _t: f64, _x: &[f64], _dx: &mut [f64]) {}

    /// A step of `n` periods takes the samples at `t, t + period, ..., t + (n - 1) period`, all
    /// with the inputs the master set before the step (held). The law has no memory, so each of
    /// them gives the same bits as the first: it is evaluated once, and a step of any number of
    /// periods costs one sample.
    fn step_begin(&mut self, t: f64, h: f64, _ctx: &mut Context) -> ModelResult {
        if samples_in_step(h, self.period).is_none() {
            return Err(format!(
                "communication step {h} s at t = {t} s differs from the sampling period {} s \
                 and from every whole multiple of it (relative {PERIOD_TOLERANCE:e})",
                self.period
            ));
        }
        self.output_values().map(|_| ())
    }

    /// A static function of the current (sampled) inputs: the master holds them over a step.
    fn outputs(&mut self, _t: f64) {
        self.out = self.output_values().unwrap_or([f64::NAN; 11]);
    }
}

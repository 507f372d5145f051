//! Variables of the `ModalLimitCycleController` FMU and their mapping onto `arm::vsa`.

use arm::control::{EnergyControl, ModalController};
use arm::memo::Memo;
use arm::parameters::{Gravity, Links, VsaDrive};
use arm::torque_control::TorqueGains;
use arm::vsa::{Measurement, VsaCommand, VsaController, VsaState};
use fmu::{Capabilities, Context, DefaultExperiment, Model, ModelInfo, ModelResult, Var};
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

fmu::group! {
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct ModalLimitCycleController {
        // the controller's model of the plant
        pub links: Links = Links::default() => group,
        pub gravity: Gravity = Gravity::default() => group,
        pub drive: VsaDrive = VsaDrive::default() => group,
        // modal controller
        pub kd: [f64; 2] = [20.0, 10.0]
            => [0] parameter("K1", "Desired joint stiffness K_d of joint 1").unit("N.m/rad").min(0.0);
            [1] parameter("K2", "Desired joint stiffness K_d of joint 2").unit("N.m/rad").min(0.0),
        pub xi: [f64; 2] = [0.7, 0.0]
            => [0] parameter("xi1", "Modal damping factor of mode 1").unit("1").min(0.0);
            [1] parameter("xi2", "Modal damping factor of mode 2").unit("1").min(0.0),
        pub q_des: [f64; 2] = [0.0; 2]
            => [0] parameter("q1_des", "Desired position of joint 1").unit("rad");
            [1] parameter("q2_des", "Desired position of joint 2").unit("rad"),
        pub compensate_gamma: bool = true
            => parameter("compensateGamma", "Cancel the modal coupling gamma (eq. 14)"),
        pub limit_cycle: bool = false => parameter(
            "limitCycle",
            "Regulate the energy of the chosen mode to H_d (eq. 26)"
        ),
        pub mode: i32 = 1
            => parameter("mode", "Mode (1 or 2) whose energy is reported and regulated"),
        pub h_d: f64 = 0.08 => parameter("H_d", "Desired modal energy").min(0.0),
        pub k_v: f64 = 1.5 => parameter("k_V", "Gain of the energy controller (26)").min(0.0),
        // torque controller
        pub k_tau: [f64; 2] = [10.0, 5.0]
            => [0] parameter("K_tau1", "Torque controller gain K_tau of joint 1 (1/s2)")
                .unit("1/s2").min(0.0);
            [1] parameter("K_tau2", "Torque controller gain K_tau of joint 2 (1/s2)")
                .unit("1/s2").min(0.0),
        pub xi_tau: f64 = 1.0
            => parameter("xi_tau", "Damping ratio of the torque error dynamics (40)").unit("1").min(0.0),
        pub use_ddtau_d: bool = true => parameter(
            "useDdTauD",
            "Feed the second derivative of the desired torque forward (39)"
        ),
        pub period: f64 = 1e-3 => parameter(
            "period",
            "Sampling period; every doStep must be this size or a whole multiple of it \
             (relative 1e-9), whose samples all see the inputs held over the step"
        ).unit("s").min(0.0),
        /// Inputs: q, dq, theta, dtheta, tau, dtau (2 each), uz (2).
        pub inp: [f64; 14] = [0.0; 14] =>
            [0] input("q1", "Measured link position of joint 1").unit("rad");
            [1] input("q2", "Measured link position of joint 2").unit("rad");
            [2] input("dq1", "Measured link velocity of joint 1").unit("rad/s");
            [3] input("dq2", "Measured link velocity of joint 2").unit("rad/s");
            [4] input("theta1", "Measured motor position of joint 1").unit("rad");
            [5] input("theta2", "Measured motor position of joint 2").unit("rad");
            [6] input("dtheta1", "Measured motor velocity of joint 1").unit("rad/s");
            [7] input("dtheta2", "Measured motor velocity of joint 2").unit("rad/s");
            [8] input("tau1", "Measured joint torque of joint 1").unit("N.m");
            [9] input("tau2", "Measured joint torque of joint 2").unit("N.m");
            [10] input("dtau1", "Measured joint torque rate of joint 1").unit("N.m/s");
            [11] input("dtau2", "Measured joint torque rate of joint 2").unit("N.m/s");
            [12] input("uz1", "External modal input of mode 1");
            [13] input("uz2", "External modal input of mode 2"),
        /// Outputs: tau_m, tau_d, e_tau, z, dz (2 each), H.
        pub out: [f64; 11] = [0.0; 11] =>
            [0] output("tau_m1", "Motor torque of joint 1 (37)").unit("N.m");
            [1] output("tau_m2", "Motor torque of joint 2 (37)").unit("N.m");
            [2] output("tau_d1", "Desired joint torque of joint 1 (2)+(15)+(26)").unit("N.m");
            [3] output("tau_d2", "Desired joint torque of joint 2 (2)+(15)+(26)").unit("N.m");
            [4] output("e_tau1", "Torque error tau - tau_d of joint 1 (40)").unit("N.m");
            [5] output("e_tau2", "Torque error tau - tau_d of joint 2 (40)").unit("N.m");
            [6] output("z1", "Modal coordinate of mode 1");
            [7] output("z2", "Modal coordinate of mode 2");
            [8] output("dz1", "Modal velocity of mode 1");
            [9] output("dz2", "Modal velocity of mode 2");
            [10] output("H", "Energy (24) of the chosen mode"),
        /// The outputs last computed: a step's sample and the outputs read after it are one
        /// evaluation of the law.
        #[serde(skip)]
        pub memo: Memo<MEMO_KEY, [f64; 11]> = Memo::default(),
    }
}

/// Inputs and the parameters of the law: everything the outputs depend on.
const MEMO_KEY: usize = 14 + 25;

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

impl Model for ModalLimitCycleController {
    const INFO: ModelInfo = ModelInfo {
        name: "ModalLimitCycleController",
        description: "Sampled modal limit-cycle and joint-torque controller of a VSA arm \
                      (Lakatos et al., Sec. IV); a communication step is one sampling period or \
                      a whole multiple of it, its samples taken with the inputs held",
        author: "elastic-fmu developers",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: DefaultExperiment::new(0.0, 10.0, 1e-8, 1e-3),
        capabilities: Capabilities {
            can_handle_variable_communication_step_size: false,
            // The default `period`.
            fixed_internal_step_size: Some(1e-3),
            ..Capabilities::DEFAULT
        },
    };
    const N_STATES: usize = 0;

    fn variables() -> Vec<Var<Self>> {
        fmu::group::variables::<Self>()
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

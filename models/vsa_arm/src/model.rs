//! Variables of the `VsaArm` FMU and their mapping onto the `arm` physics.

use arm::parameters::{Gravity, Links, VsaDrive};
use arm::scalar;
use arm::vsa::{VsaParams, VsaState};
use fmu::{Capabilities, Context, DefaultExperiment, Model, ModelInfo, ModelResult, Var};
use nalgebra::{DMatrix, Vector2};
use serde::{Deserialize, Serialize};

/// Outputs with no direct feed-through: they follow from the states.
const STATE_ONLY: &[&str] = &[];

fmu::group! {
    /// The VSA plant. States `(q1, q2, q1', q2', theta1, theta2, theta1', theta2')`. Defaults:
    /// Sec. V.A geometry; matched stiffness preset `K_psi = (20, 10)` N m/rad; `B = 0.1` kg m^2.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct VsaArm {
        pub links: Links = Links::default() => group,
        pub gravity: Gravity = Gravity::default() => group,
        pub drive: VsaDrive = VsaDrive::default() => group,
        pub q1_start: f64 = 0.0
            => parameter("q1_start", "Initial link position of joint 1").unit("rad"),
        pub q2_start: f64 = 0.0
            => parameter("q2_start", "Initial link position of joint 2").unit("rad"),
        pub dq1_start: f64 = 0.0
            => parameter("dq1_start", "Initial link velocity of joint 1").unit("rad/s"),
        pub dq2_start: f64 = 0.0
            => parameter("dq2_start", "Initial link velocity of joint 2").unit("rad/s"),
        pub equilibrium_start: bool = true => parameter(
            "equilibriumStart",
            "Start the motors at the deflection that holds the links against gravity (else theta_start)"
        ),
        pub theta1_start: f64 = 0.0 => parameter(
            "theta1_start",
            "Initial motor position of joint 1 (without equilibriumStart)"
        ).unit("rad"),
        pub theta2_start: f64 = 0.0 => parameter(
            "theta2_start",
            "Initial motor position of joint 2 (without equilibriumStart)"
        ).unit("rad"),
        pub tau_m1: f64 = 0.0 => input("tau_m1", "Motor torque of joint 1").unit("N.m"),
        pub tau_m2: f64 = 0.0 => input("tau_m2", "Motor torque of joint 2").unit("N.m"),
        /// The continuous states.
        pub x: [f64; 8] = [0.0; 8],
        pub q1: f64 = 0.0 => output("q1", "Link position of joint 1 (from the horizontal)").state(0)
            .unit("rad").depends_on(STATE_ONLY),
        pub q2: f64 = 0.0 => output("q2", "Link position of joint 2 (relative to link 1)").state(1)
            .unit("rad").depends_on(STATE_ONLY),
        pub dq1: f64 = 0.0 => output("dq1", "Link velocity of joint 1").state(2)
            .unit("rad/s").depends_on(STATE_ONLY),
        pub dq2: f64 = 0.0 => output("dq2", "Link velocity of joint 2").state(3)
            .unit("rad/s").depends_on(STATE_ONLY),
        pub theta1: f64 = 0.0 => output("theta1", "Motor position of joint 1").state(4)
            .unit("rad").depends_on(STATE_ONLY),
        pub theta2: f64 = 0.0 => output("theta2", "Motor position of joint 2").state(5)
            .unit("rad").depends_on(STATE_ONLY),
        pub dtheta1: f64 = 0.0 => output("dtheta1", "Motor velocity of joint 1").state(6)
            .unit("rad/s").depends_on(STATE_ONLY),
        pub dtheta2: f64 = 0.0 => output("dtheta2", "Motor velocity of joint 2").state(7)
            .unit("rad/s").depends_on(STATE_ONLY),
        pub tau1: f64 = 0.0 => output("tau1", "Joint (spring) torque of joint 1")
            .unit("N.m").depends_on(STATE_ONLY),
        pub tau2: f64 = 0.0 => output("tau2", "Joint (spring) torque of joint 2")
            .unit("N.m").depends_on(STATE_ONLY),
        pub dtau1: f64 = 0.0 => output("dtau1", "Rate of the joint torque of joint 1")
            .unit("N.m/s").depends_on(STATE_ONLY),
        pub dtau2: f64 = 0.0 => output("dtau2", "Rate of the joint torque of joint 2")
            .unit("N.m/s").depends_on(STATE_ONLY),
        pub p_link: f64 = 0.0 => output("P_link", "Link power q'^T tau (eq. 42)")
            .unit("W").depends_on(STATE_ONLY),
        pub p_motor: f64 = 0.0 => output("P_motor", "Motor power theta'^T tau_m (eq. 42)")
            .unit("W").depends_on(&["tau_m1", "tau_m2"]),
    }
}

impl VsaArm {
    pub fn params(&self) -> VsaParams {
        self.drive.plant(self.links.arm(&self.gravity))
    }

    /// The motor torques (inputs).
    pub fn tau_m(&self) -> [f64; 2] {
        [self.tau_m1, self.tau_m2]
    }
}

impl Model for VsaArm {
    const INFO: ModelInfo = ModelInfo {
        name: "VsaArm",
        description: "Two-link arm with variable-stiffness joints: link dynamics, motor inertias \
                      and stiffening springs (Lakatos et al., Sec. IV)",
        author: "elastic-fmu developers",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: DefaultExperiment::new(0.0, 10.0, 1e-8, 1e-3),
        capabilities: Capabilities::DEFAULT.with_directional_derivative(),
    };
    const N_STATES: usize = 8;

    fn variables() -> Vec<Var<Self>> {
        fmu::group::variables::<Self>()
    }

    fn validate(&self) -> ModelResult {
        self.params().validate()?;
        for (name, v) in [
            ("q1_start", self.q1_start),
            ("q2_start", self.q2_start),
            ("dq1_start", self.dq1_start),
            ("dq2_start", self.dq2_start),
            ("theta1_start", self.theta1_start),
            ("theta2_start", self.theta2_start),
        ] {
            if !v.is_finite() {
                return Err(format!("{name} = {v} must be finite"));
            }
        }
        Ok(())
    }

    fn initialize(&mut self, _ctx: &mut Context) -> ModelResult {
        let p = self.params();
        let q = Vector2::new(self.q1_start, self.q2_start);
        let theta = if self.equilibrium_start {
            p.static_motor_positions(&q)
        } else {
            Vector2::new(self.theta1_start, self.theta2_start)
        };
        self.x = VsaState {
            q,
            dq: Vector2::new(self.dq1_start, self.dq2_start),
            theta,
            dtheta: Vector2::zeros(),
        }
        .to_array();
        self.outputs(0.0);
        Ok(())
    }

    fn states(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x);
    }

    fn set_states(&mut self, x: &[f64]) {
        self.x.copy_from_slice(x);
    }

    fn derivatives(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx.copy_from_slice(&self.params().derivatives(x, &Vector2::from(self.tau_m())));
    }

    /// Forward-mode automatic differentiation of the same equations of motion (rigid links,
    /// stiffening springs, motor inertias).
    fn jacobian(
        &self,
        _t: f64,
        x: &[f64],
        dfdx: &mut DMatrix<f64>,
        dfdu: &mut DMatrix<f64>,
    ) -> bool {
        let p = self.params();
        scalar::jacobian::<8, 2>(
            |x, u| Some(p.derivatives(x, &Vector2::new(u[0], u[1]))),
            x,
            &self.tau_m(),
            dfdx,
            dfdu,
        );
        true
    }

    fn outputs(&mut self, _t: f64) {
        let p = self.params();
        let s = VsaState::from_array(&self.x);
        let tau = p.joint_torque(&s);
        let dtau = p.joint_torque_rate(&s);
        [
            self.q1,
            self.q2,
            self.dq1,
            self.dq2,
            self.theta1,
            self.theta2,
            self.dtheta1,
            self.dtheta2,
        ] = self.x;
        [self.tau1, self.tau2] = [tau[0], tau[1]];
        [self.dtau1, self.dtau2] = [dtau[0], dtau[1]];
        self.p_link = s.dq.dot(&tau);
        self.p_motor = s.dtheta.dot(&Vector2::from(self.tau_m()));
    }
}

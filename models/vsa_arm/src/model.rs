//! Variables of the `VsaArm` FMU and their mapping onto the `arm` physics.

use arm::parameters::{Gravity, Links, VsaDrive};
use arm::scalar;
use arm::vsa::{VsaParams, VsaState};
use fmu::{Capabilities, Context, DefaultExperiment, Group, Model, ModelInfo, ModelResult, Var};
use nalgebra::{DMatrix, Vector2};
use serde::{Deserialize, Serialize};

/// The VSA plant. States `(q1, q2, q1', q2', theta1, theta2, theta1', theta2')`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VsaArm {
    pub links: Links,
    pub gravity: Gravity,
    pub drive: VsaDrive,
    pub q_start: [f64; 2],
    pub dq_start: [f64; 2],
    pub equilibrium_start: bool,
    pub theta_start: [f64; 2],
    pub tau_m: [f64; 2],
    pub x: [f64; 8],
    pub out: [f64; 14],
}

impl Default for VsaArm {
    /// Sec. V.A geometry; matched stiffness preset `K_psi = (20, 10)` N m/rad; `B = 0.1` kg m^2.
    fn default() -> Self {
        VsaArm {
            links: Links::default(),
            gravity: Gravity::default(),
            drive: VsaDrive::default(),
            q_start: [0.0; 2],
            dq_start: [0.0; 2],
            equilibrium_start: true,
            theta_start: [0.0; 2],
            tau_m: [0.0; 2],
            x: [0.0; 8],
            out: [0.0; 14],
        }
    }
}

impl VsaArm {
    pub fn params(&self) -> VsaParams {
        self.drive.plant(self.links.arm(&self.gravity))
    }
}

/// Output names, in the order of `VsaArm::out`.
const OUTPUTS: [(&str, &str, &str); 14] = [
    (
        "q1",
        "Link position of joint 1 (from the horizontal)",
        "rad",
    ),
    ("q2", "Link position of joint 2 (relative to link 1)", "rad"),
    ("dq1", "Link velocity of joint 1", "rad/s"),
    ("dq2", "Link velocity of joint 2", "rad/s"),
    ("theta1", "Motor position of joint 1", "rad"),
    ("theta2", "Motor position of joint 2", "rad"),
    ("dtheta1", "Motor velocity of joint 1", "rad/s"),
    ("dtheta2", "Motor velocity of joint 2", "rad/s"),
    ("tau1", "Joint (spring) torque of joint 1", "N.m"),
    ("tau2", "Joint (spring) torque of joint 2", "N.m"),
    ("dtau1", "Rate of the joint torque of joint 1", "N.m/s"),
    ("dtau2", "Rate of the joint torque of joint 2", "N.m/s"),
    ("P_link", "Link power q'^T tau (eq. 42)", "W"),
    ("P_motor", "Motor power theta'^T tau_m (eq. 42)", "W"),
];

macro_rules! out {
    ($i:expr) => {{
        let v = Var::output(OUTPUTS[$i].0, OUTPUTS[$i].1, |m: &mut VsaArm| {
            &mut m.out[$i]
        });
        if OUTPUTS[$i].2.is_empty() {
            v
        } else {
            v.unit(OUTPUTS[$i].2)
        }
    }};
}

fmu::lens!(VsaArm: LinksOf => links: Links, GravityOf => gravity: Gravity, DriveOf => drive: VsaDrive);

impl Model for VsaArm {
    const INFO: ModelInfo = ModelInfo {
        name: "VsaArm",
        description: "Two-link arm with variable-stiffness joints: link dynamics, motor inertias \
                      and stiffening springs (Lakatos et al., Sec. IV)",
        author: "elastic-fmu developers",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 10.0,
            tolerance: 1e-8,
            step_size: 1e-3,
        },
        capabilities: Capabilities {
            provides_directional_derivative: true,
            ..Capabilities::DEFAULT
        },
    };
    const N_STATES: usize = 8;
    const STATE_NAMES: &'static [&'static str] = &[
        "q1", "q2", "dq1", "dq2", "theta1", "theta2", "dtheta1", "dtheta2",
    ];

    fn variables() -> Vec<Var<Self>> {
        let none: &'static [&'static str] = &[];
        let mut v = Vec::new();
        v.extend(Links::variables::<Self, LinksOf>());
        v.extend(Gravity::variables::<Self, GravityOf>());
        v.extend(VsaDrive::variables::<Self, DriveOf>());
        v.extend([
            Var::parameter(
                "q1_start",
                "Initial link position of joint 1",
                |m: &mut Self| &mut m.q_start[0],
            )
            .unit("rad"),
            Var::parameter(
                "q2_start",
                "Initial link position of joint 2",
                |m: &mut Self| &mut m.q_start[1],
            )
            .unit("rad"),
            Var::parameter(
                "dq1_start",
                "Initial link velocity of joint 1",
                |m: &mut Self| &mut m.dq_start[0],
            )
            .unit("rad/s"),
            Var::parameter(
                "dq2_start",
                "Initial link velocity of joint 2",
                |m: &mut Self| &mut m.dq_start[1],
            )
            .unit("rad/s"),
            Var::parameter(
                "equilibriumStart",
                "Start the motors at the deflection that holds the links against gravity (else theta_start)",
                |m: &mut Self| &mut m.equilibrium_start,
            ),
            Var::parameter(
                "theta1_start",
                "Initial motor position of joint 1 (without equilibriumStart)",
                |m: &mut Self| &mut m.theta_start[0],
            )
            .unit("rad"),
            Var::parameter(
                "theta2_start",
                "Initial motor position of joint 2 (without equilibriumStart)",
                |m: &mut Self| &mut m.theta_start[1],
            )
            .unit("rad"),
            Var::input("tau_m1", "Motor torque of joint 1", |m: &mut Self| {
                &mut m.tau_m[0]
            })
            .unit("N.m"),
            Var::input("tau_m2", "Motor torque of joint 2", |m: &mut Self| {
                &mut m.tau_m[1]
            })
            .unit("N.m"),
        ]);
        v.extend([
            out!(0).depends_on(none),
            out!(1).depends_on(none),
            out!(2).depends_on(none),
            out!(3).depends_on(none),
            out!(4).depends_on(none),
            out!(5).depends_on(none),
            out!(6).depends_on(none),
            out!(7).depends_on(none),
            out!(8).depends_on(none),
            out!(9).depends_on(none),
            out!(10).depends_on(none),
            out!(11).depends_on(none),
            out!(12).depends_on(none),
        ]);
        v.push(out!(13).depends_on(&["tau_m1", "tau_m2"]));
        v
    }

    fn validate(&self) -> ModelResult {
        self.params().validate()?;
        for (name, v) in [
            ("q1_start", self.q_start[0]),
            ("q2_start", self.q_start[1]),
            ("dq1_start", self.dq_start[0]),
            ("dq2_start", self.dq_start[1]),
            ("theta1_start", self.theta_start[0]),
            ("theta2_start", self.theta_start[1]),
        ] {
            if !v.is_finite() {
                return Err(format!("{name} = {v} must be finite"));
            }
        }
        Ok(())
    }

    fn initialize(&mut self, _ctx: &mut Context) -> ModelResult {
        let p = self.params();
        let q = Vector2::from(self.q_start);
        let theta = if self.equilibrium_start {
            p.static_motor_positions(&q)
        } else {
            Vector2::from(self.theta_start)
        };
        self.x = VsaState {
            q,
            dq: Vector2::from(self.dq_start),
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
        dx.copy_from_slice(&self.params().derivatives(x, &Vector2::from(self.tau_m)));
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
            &self.tau_m,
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
        let mut o = [0.0; 14];
        o[..8].copy_from_slice(&self.x[..8]);
        o[8] = tau[0];
        o[9] = tau[1];
        o[10] = dtau[0];
        o[11] = dtau[1];
        o[12] = s.dq.dot(&tau);
        o[13] = s.dtheta.dot(&Vector2::from(self.tau_m));
        self.out = o;
    }
}

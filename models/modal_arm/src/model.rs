//! Variables of the `ModalArm` FMU and their mapping onto the `arm` physics.

use arm::control::{ClosedLoop, EnergyControl, ModalController};
use arm::memo::Memo;
use arm::parameters::{Gravity, Links};
use arm::rigid::ArmParams;
use arm::scalar::{self, Real};
use fmu::{Capabilities, Context, DefaultExperiment, Group, Model, ModelInfo, ModelResult, Var};
use nalgebra::{DMatrix, Vector2};
use serde::{Deserialize, Serialize};

/// The closed-loop arm. Field names follow the FMU variable names where Rust allows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModalArm {
    // parameters
    pub links: Links,
    pub k1: f64,
    pub k2: f64,
    pub xi1: f64,
    pub xi2: f64,
    pub q1_des: f64,
    pub q2_des: f64,
    pub q1_start: f64,
    pub q2_start: f64,
    pub dq1_start: f64,
    pub dq2_start: f64,
    pub compensate_gamma: bool,
    pub limit_cycle: bool,
    pub mode: i32,
    pub h_d: f64,
    pub k_v: f64,
    pub gravity: Gravity,
    // inputs
    pub uz1: f64,
    pub uz2: f64,
    /// Continuous states `(q1, q2, q1', q2')`.
    pub x: [f64; 4],
    // outputs
    pub q: [f64; 2],
    pub dq: [f64; 2],
    pub z: [f64; 2],
    pub dz: [f64; 2],
    pub lambda: [f64; 2],
    pub h: f64,
    pub tau: [f64; 2],
    pub uz_total: [f64; 2],
    /// The accelerations last computed by `derivatives`: the first stage of a communication
    /// step is the last stage of the step before.
    #[serde(skip)]
    pub memo: Memo<MEMO_KEY, [f64; 2]>,
}

/// States, inputs and parameters: everything the accelerations depend on.
const MEMO_KEY: usize = 4 + 2 + 16;

impl Default for ModalArm {
    /// Sec. V.A of the paper; at rest at the desired configuration (0, 0).
    fn default() -> Self {
        ModalArm {
            links: Links::default(),
            k1: 20.0,
            k2: 10.0,
            xi1: 0.7,
            xi2: 0.0,
            q1_des: 0.0,
            q2_des: 0.0,
            q1_start: 0.0,
            q2_start: 0.0,
            dq1_start: 0.0,
            dq2_start: 0.0,
            compensate_gamma: true,
            limit_cycle: false,
            mode: 1,
            h_d: 0.08,
            k_v: 1.5,
            gravity: Gravity::default(),
            uz1: 0.0,
            uz2: 0.0,
            x: [0.0; 4],
            q: [0.0; 2],
            dq: [0.0; 2],
            z: [0.0; 2],
            dz: [0.0; 2],
            lambda: [0.0; 2],
            h: 0.0,
            tau: [0.0; 2],
            uz_total: [0.0; 2],
            memo: Memo::default(),
        }
    }
}

impl ModalArm {
    /// The arm's geometry, masses and gravity.
    pub fn arm(&self) -> ArmParams {
        self.links.arm(&self.gravity)
    }

    /// The controller (2)+(15)(+26) configured by the parameters.
    pub fn controller(&self) -> ModalController {
        ModalController {
            kd: Vector2::new(self.k1, self.k2),
            xi: Vector2::new(self.xi1, self.xi2),
            q_d: Vector2::new(self.q1_des, self.q2_des),
            compensate_gamma: self.compensate_gamma,
            // validate() rejects modes other than 1 and 2
            mode: if self.mode == 2 { 1 } else { 0 },
            limit_cycle: self.limit_cycle.then_some(EnergyControl {
                h_d: self.h_d,
                k_v: self.k_v,
            }),
        }
    }

    /// The closed loop at state `x` with the current inputs.
    pub fn closed_loop(&self, x: &[f64]) -> Result<ClosedLoop, String> {
        let q = Vector2::new(x[0], x[1]);
        let dq = Vector2::new(x[2], x[3]);
        self.controller()
            .evaluate(&self.arm(), &q, &dq, &Vector2::new(self.uz1, self.uz2))
    }

    /// The key of [`ModalArm::memo`] at states `x`.
    fn memo_key(&self, x: &[f64]) -> [f64; MEMO_KEY] {
        let flag = |b: bool| if b { 1.0 } else { 0.0 };
        [
            x[0],
            x[1],
            x[2],
            x[3],
            self.uz1,
            self.uz2,
            self.links.l1,
            self.links.l2,
            self.links.m1,
            self.links.m2,
            self.k1,
            self.k2,
            self.xi1,
            self.xi2,
            self.q1_des,
            self.q2_des,
            flag(self.compensate_gamma),
            flag(self.limit_cycle),
            f64::from(self.mode),
            self.h_d,
            self.k_v,
            self.gravity.g,
        ]
    }

    /// `x' = (q', q'')` of the closed loop at state `x` with modal inputs `u`, in any scalar
    /// (dual numbers give the Jacobian).
    fn rhs<T: Real>(&self, x: &[T], u: &[T; 2]) -> Result<[T; 4], String> {
        let q = Vector2::new(x[0], x[1]);
        let dq = Vector2::new(x[2], x[3]);
        let ddq =
            self.controller()
                .accelerations(&self.arm(), &q, &dq, &Vector2::new(u[0], u[1]))?;
        Ok([x[2], x[3], ddq[0], ddq[1]])
    }
}

const STATE_ONLY: &[&str] = &[];
const MODAL_INPUTS: &[&str] = &["uz1", "uz2"];

fmu::lens!(ModalArm: LinksOf => links: Links, GravityOf => gravity: Gravity);

impl Model for ModalArm {
    const INFO: ModelInfo = ModelInfo {
        name: "ModalArm",
        description: "Planar two-link arm under computed-torque PD control, modal decoupling and \
                      energy-based limit-cycle control (Lakatos et al., Sec. V.A)",
        author: "elastic-fmu developers",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 5.0,
            tolerance: 1e-8,
            step_size: 1e-3,
        },
        capabilities: Capabilities {
            provides_directional_derivative: true,
            ..Capabilities::DEFAULT
        },
    };
    const N_STATES: usize = 4;
    const STATE_NAMES: &'static [&'static str] = &["q1", "q2", "dq1", "dq2"];

    fn variables() -> Vec<Var<Self>> {
        let mut v = Links::variables::<Self, LinksOf>();
        v.extend([
            Var::parameter(
                "K1",
                "Desired joint stiffness K_d of joint 1",
                |m: &mut Self| &mut m.k1,
            )
            .unit("N.m/rad")
            .min(0.0),
            Var::parameter(
                "K2",
                "Desired joint stiffness K_d of joint 2",
                |m: &mut Self| &mut m.k2,
            )
            .unit("N.m/rad")
            .min(0.0),
            Var::parameter("xi1", "Modal damping factor of mode 1", |m: &mut Self| {
                &mut m.xi1
            })
            .unit("1")
            .min(0.0),
            Var::parameter("xi2", "Modal damping factor of mode 2", |m: &mut Self| {
                &mut m.xi2
            })
            .unit("1")
            .min(0.0),
            Var::parameter("q1_des", "Desired position of joint 1", |m: &mut Self| {
                &mut m.q1_des
            })
            .unit("rad"),
            Var::parameter("q2_des", "Desired position of joint 2", |m: &mut Self| {
                &mut m.q2_des
            })
            .unit("rad"),
            Var::parameter("q1_start", "Initial position of joint 1", |m: &mut Self| {
                &mut m.q1_start
            })
            .unit("rad"),
            Var::parameter("q2_start", "Initial position of joint 2", |m: &mut Self| {
                &mut m.q2_start
            })
            .unit("rad"),
            Var::parameter(
                "dq1_start",
                "Initial velocity of joint 1",
                |m: &mut Self| &mut m.dq1_start,
            )
            .unit("rad/s"),
            Var::parameter(
                "dq2_start",
                "Initial velocity of joint 2",
                |m: &mut Self| &mut m.dq2_start,
            )
            .unit("rad/s"),
            Var::parameter(
                "compensateGamma",
                "Cancel the modal coupling gamma (eq. 14) in the decoupling (15)",
                |m: &mut Self| &mut m.compensate_gamma,
            ),
            Var::parameter(
                "limitCycle",
                "Regulate the energy of the chosen mode to H_d (eq. 26); that mode is then undamped",
                |m: &mut Self| &mut m.limit_cycle,
            ),
            Var::parameter(
                "mode",
                "Mode (1 = lowest eigenvalue, or 2) whose energy H is reported and regulated",
                |m: &mut Self| &mut m.mode,
            ),
            Var::parameter(
                "H_d",
                "Desired modal energy of the limit cycle",
                |m: &mut Self| &mut m.h_d,
            )
            .min(0.0),
            Var::parameter(
                "k_V",
                "Gain of the energy controller (26)",
                |m: &mut Self| &mut m.k_v,
            )
            .min(0.0),
        ]);
        v.extend(Gravity::variables::<Self, GravityOf>());
        v.extend([
            Var::input("uz1", "External modal input of mode 1", |m: &mut Self| {
                &mut m.uz1
            }),
            Var::input("uz2", "External modal input of mode 2", |m: &mut Self| {
                &mut m.uz2
            }),
            Var::output(
                "q1",
                "Position of joint 1 (from the horizontal)",
                |m: &mut Self| &mut m.q[0],
            )
            .unit("rad")
            .depends_on(STATE_ONLY),
            Var::output(
                "q2",
                "Position of joint 2 (relative to link 1)",
                |m: &mut Self| &mut m.q[1],
            )
            .unit("rad")
            .depends_on(STATE_ONLY),
            Var::output("dq1", "Velocity of joint 1", |m: &mut Self| &mut m.dq[0])
                .unit("rad/s")
                .depends_on(STATE_ONLY),
            Var::output("dq2", "Velocity of joint 2", |m: &mut Self| &mut m.dq[1])
                .unit("rad/s")
                .depends_on(STATE_ONLY),
            Var::output(
                "z1",
                "Modal coordinate of mode 1 (eq. 6)",
                |m: &mut Self| &mut m.z[0],
            )
            .depends_on(STATE_ONLY),
            Var::output(
                "z2",
                "Modal coordinate of mode 2 (eq. 6)",
                |m: &mut Self| &mut m.z[1],
            )
            .depends_on(STATE_ONLY),
            Var::output("dz1", "Modal velocity of mode 1 (eq. 8)", |m: &mut Self| {
                &mut m.dz[0]
            })
            .depends_on(STATE_ONLY),
            Var::output("dz2", "Modal velocity of mode 2 (eq. 8)", |m: &mut Self| {
                &mut m.dz[1]
            })
            .depends_on(STATE_ONLY),
            Var::output(
                "lambda1",
                "Lower generalized eigenvalue of (K_d, M(q))",
                |m: &mut Self| &mut m.lambda[0],
            )
            .unit("1/s2")
            .depends_on(STATE_ONLY),
            Var::output(
                "lambda2",
                "Higher generalized eigenvalue of (K_d, M(q))",
                |m: &mut Self| &mut m.lambda[1],
            )
            .unit("1/s2")
            .depends_on(STATE_ONLY),
            Var::output(
                "H",
                "Energy (eq. 24) of the chosen mode: dz^2/(2 lambda) + z^2/2",
                |m: &mut Self| &mut m.h,
            )
            .depends_on(STATE_ONLY),
            Var::output("tau1", "Joint torque (2) of joint 1", |m: &mut Self| {
                &mut m.tau[0]
            })
            .unit("N.m")
            .depends_on(MODAL_INPUTS),
            Var::output("tau2", "Joint torque (2) of joint 2", |m: &mut Self| {
                &mut m.tau[1]
            })
            .unit("N.m")
            .depends_on(MODAL_INPUTS),
            Var::output(
                "uz1_total",
                "Modal input of mode 1 applied: uz1 plus the energy controller's",
                |m: &mut Self| &mut m.uz_total[0],
            )
            .depends_on(MODAL_INPUTS),
            Var::output(
                "uz2_total",
                "Modal input of mode 2 applied: uz2 plus the energy controller's",
                |m: &mut Self| &mut m.uz_total[1],
            )
            .depends_on(MODAL_INPUTS),
        ]);
        v
    }

    fn validate(&self) -> ModelResult {
        if self.mode != 1 && self.mode != 2 {
            return Err(format!("mode = {} must be 1 or 2", self.mode));
        }
        self.arm().validate()?;
        self.controller().validate()?;
        for (name, v) in [
            ("q1_start", self.q1_start),
            ("q2_start", self.q2_start),
            ("dq1_start", self.dq1_start),
            ("dq2_start", self.dq2_start),
        ] {
            if !v.is_finite() {
                return Err(format!("{name} = {v} must be finite"));
            }
        }
        let start = [self.q1_start, self.q2_start, self.dq1_start, self.dq2_start];
        self.closed_loop(&start)
            .map(|_| ())
            .map_err(|e| format!("at the start state: {e}"))
    }

    fn initialize(&mut self, ctx: &mut Context) -> ModelResult {
        self.x = [self.q1_start, self.q2_start, self.dq1_start, self.dq2_start];
        let xi_k = if self.mode == 2 { self.xi2 } else { self.xi1 };
        if self.limit_cycle && xi_k != 0.0 {
            ctx.warning(format_args!(
                "limitCycle: mode {} is left undamped as eq. 23 requires (xi{} = {} is ignored)",
                self.mode, self.mode, xi_k
            ));
        }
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
        let ddq = self.memo.get_or(&self.memo_key(x), || {
            self.rhs(x, &[self.uz1, self.uz2]).map(|f| [f[2], f[3]])
        });
        match ddq {
            Ok(a) => dx.copy_from_slice(&[x[2], x[3], a[0], a[1]]),
            // No error channel here: NaN makes the integrator reject the step.
            Err(_) => dx.fill(f64::NAN),
        }
    }

    /// Forward-mode automatic differentiation of the same closed loop: through the modal basis
    /// and its derivatives, the gamma compensation with its algebraic loop in q'' and the energy
    /// controller. NaN where the closed loop is undefined (as the derivatives are).
    fn jacobian(
        &self,
        _t: f64,
        x: &[f64],
        dfdx: &mut DMatrix<f64>,
        dfdu: &mut DMatrix<f64>,
    ) -> bool {
        scalar::jacobian::<4, 2>(
            |x, u| self.rhs(x, u).ok(),
            x,
            &[self.uz1, self.uz2],
            dfdx,
            dfdu,
        );
        true
    }

    fn outputs(&mut self, _t: f64) {
        let x = self.x;
        self.q = [x[0], x[1]];
        self.dq = [x[2], x[3]];
        match self.closed_loop(&x) {
            Ok(cl) => {
                self.z = cl.z.into();
                self.dz = cl.dz.into();
                self.lambda = cl.basis.lambda.into();
                self.h = cl.energy;
                self.tau = cl.tau.into();
                self.uz_total = cl.u_z.into();
            }
            Err(_) => {
                self.z = [f64::NAN; 2];
                self.dz = [f64::NAN; 2];
                self.lambda = [f64::NAN; 2];
                self.h = f64::NAN;
                self.tau = [f64::NAN; 2];
                self.uz_total = [f64::NAN; 2];
            }
        }
    }
}

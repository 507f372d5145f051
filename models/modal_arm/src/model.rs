//! Variables of the `ModalArm` FMU and their mapping onto the `arm` physics.

use arm::control::{Accelerated, ClosedLoop, EnergyControl, ModalController};
use arm::memo::Memo;
use arm::parameters::{Gravity, Links};
use arm::rigid::ArmParams;
use arm::scalar::{self, Real};
use fmu::{Capabilities, Context, DefaultExperiment, Model, ModelInfo, ModelResult, Var};
use nalgebra::{DMatrix, Vector2};
use serde::{Deserialize, Serialize};

const STATE_ONLY: &[&str] = &[];
const MODAL_INPUTS: &[&str] = &["uz1", "uz2"];

fmu::group! {
    /// The closed-loop arm. Field names follow the FMU variable names where Rust allows.
    /// Defaults: Sec. V.A of the paper; at rest at the desired configuration (0, 0).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct ModalArm {
        pub links: Links = Links::default() => group,
        pub k1: f64 = 20.0 => parameter("K1", "Desired joint stiffness K_d of joint 1")
            .unit("N.m/rad").min(0.0),
        pub k2: f64 = 10.0 => parameter("K2", "Desired joint stiffness K_d of joint 2")
            .unit("N.m/rad").min(0.0),
        pub xi1: f64 = 0.7 => parameter("xi1", "Modal damping factor of mode 1").unit("1").min(0.0),
        pub xi2: f64 = 0.0 => parameter("xi2", "Modal damping factor of mode 2").unit("1").min(0.0),
        pub q1_des: f64 = 0.0 => parameter("q1_des", "Desired position of joint 1").unit("rad"),
        pub q2_des: f64 = 0.0 => parameter("q2_des", "Desired position of joint 2").unit("rad"),
        pub q1_start: f64 = 0.0 => parameter("q1_start", "Initial position of joint 1").unit("rad"),
        pub q2_start: f64 = 0.0 => parameter("q2_start", "Initial position of joint 2").unit("rad"),
        pub dq1_start: f64 = 0.0
            => parameter("dq1_start", "Initial velocity of joint 1").unit("rad/s"),
        pub dq2_start: f64 = 0.0
            => parameter("dq2_start", "Initial velocity of joint 2").unit("rad/s"),
        pub compensate_gamma: bool = true => parameter(
            "compensateGamma",
            "Cancel the modal coupling gamma (eq. 14) in the decoupling (15)"
        ),
        pub limit_cycle: bool = false => parameter(
            "limitCycle",
            "Regulate the energy of the chosen mode to H_d (eq. 26); that mode is then undamped"
        ),
        pub mode: i32 = 1 => parameter(
            "mode",
            "Mode (1 = lowest eigenvalue, or 2) whose energy H is reported and regulated"
        ),
        pub h_d: f64 = 0.08 => parameter("H_d", "Desired modal energy of the limit cycle").min(0.0),
        pub k_v: f64 = 1.5 => parameter("k_V", "Gain of the energy controller (26)").min(0.0),
        pub gravity: Gravity = Gravity::default() => group,
        pub uz1: f64 = 0.0 => input("uz1", "External modal input of mode 1"),
        pub uz2: f64 = 0.0 => input("uz2", "External modal input of mode 2"),
        /// Continuous states `(q1, q2, q1', q2')`.
        pub x: [f64; 4] = [0.0; 4],
        pub q1: f64 = 0.0 => output("q1", "Position of joint 1 (from the horizontal)").state(0)
            .unit("rad").depends_on(STATE_ONLY),
        pub q2: f64 = 0.0 => output("q2", "Position of joint 2 (relative to link 1)").state(1)
            .unit("rad").depends_on(STATE_ONLY),
        pub dq1: f64 = 0.0 => output("dq1", "Velocity of joint 1").state(2)
            .unit("rad/s").depends_on(STATE_ONLY),
        pub dq2: f64 = 0.0 => output("dq2", "Velocity of joint 2").state(3)
            .unit("rad/s").depends_on(STATE_ONLY),
        pub z1: f64 = 0.0 => output("z1", "Modal coordinate of mode 1 (eq. 6)").depends_on(STATE_ONLY),
        pub z2: f64 = 0.0 => output("z2", "Modal coordinate of mode 2 (eq. 6)").depends_on(STATE_ONLY),
        pub dz1: f64 = 0.0 => output("dz1", "Modal velocity of mode 1 (eq. 8)").depends_on(STATE_ONLY),
        pub dz2: f64 = 0.0 => output("dz2", "Modal velocity of mode 2 (eq. 8)").depends_on(STATE_ONLY),
        pub lambda1: f64 = 0.0 => output("lambda1", "Lower generalized eigenvalue of (K_d, M(q))")
            .unit("1/s2").depends_on(STATE_ONLY),
        pub lambda2: f64 = 0.0 => output("lambda2", "Higher generalized eigenvalue of (K_d, M(q))")
            .unit("1/s2").depends_on(STATE_ONLY),
        pub h: f64 = 0.0 => output("H", "Energy (eq. 24) of the chosen mode: dz^2/(2 lambda) + z^2/2")
            .depends_on(STATE_ONLY),
        pub tau1: f64 = 0.0 => output("tau1", "Joint torque (2) of joint 1").unit("N.m")
            .depends_on(MODAL_INPUTS),
        pub tau2: f64 = 0.0 => output("tau2", "Joint torque (2) of joint 2").unit("N.m")
            .depends_on(MODAL_INPUTS),
        pub uz1_total: f64 = 0.0 => output(
            "uz1_total",
            "Modal input of mode 1 applied: uz1 plus the energy controller's"
        ).depends_on(MODAL_INPUTS),
        pub uz2_total: f64 = 0.0 => output(
            "uz2_total",
            "Modal input of mode 2 applied: uz2 plus the energy controller's"
        ).depends_on(MODAL_INPUTS),
        /// The closed loop last computed up to its accelerations: the first stage of a
        /// communication step is the last stage of the step before, and the outputs after a
        /// step complete that same stage.
        #[serde(skip)]
        pub memo: Memo<MEMO_KEY, Accelerated> = Memo::default(),
    }
}

/// States, inputs and parameters: everything the accelerations depend on.
const MEMO_KEY: usize = 4 + 2 + 16;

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
        let (ctrl, arm) = (self.controller(), self.arm());
        self.accelerated(x, |a| a.complete(&ctrl, &arm))
    }

    /// `read` of the closed loop at state `x` with the current inputs up to its accelerations,
    /// from the memo when it was the last one asked for.
    #[inline]
    fn accelerated<R>(&self, x: &[f64], read: impl FnOnce(&Accelerated) -> R) -> Result<R, String> {
        self.memo.read_or_fill(
            &self.memo_key(x),
            |out| {
                let q = Vector2::new(x[0], x[1]);
                let dq = Vector2::new(x[2], x[3]);
                let u = Vector2::new(self.uz1, self.uz2);
                self.controller()
                    .accelerate_into(&self.arm(), &q, &dq, &u, out)
            },
            read,
        )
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

impl Model for ModalArm {
    const INFO: ModelInfo = ModelInfo {
        name: "ModalArm",
        description: "Planar two-link arm under computed-torque PD control, modal decoupling and \
                      energy-based limit-cycle control (Lakatos et al., Sec. V.A)",
        author: "elastic-fmu developers",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: DefaultExperiment::new(0.0, 5.0, 1e-8, 1e-3),
        capabilities: Capabilities::DEFAULT.with_directional_derivative(),
    };
    const N_STATES: usize = 4;

    fn variables() -> Vec<Var<Self>> {
        fmu::group::variables::<Self>()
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
        match self.accelerated(x, Accelerated::ddq) {
            Ok(ddq) => dx.copy_from_slice(&[x[2], x[3], ddq[0], ddq[1]]),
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
        [self.q1, self.q2, self.dq1, self.dq2] = x;
        let nan = [f64::NAN; 2];
        let (z, dz, lambda, h, tau, u_z) = match self.closed_loop(&x) {
            Ok(cl) => (
                cl.z.into(),
                cl.dz.into(),
                cl.basis.lambda.into(),
                cl.energy,
                cl.tau.into(),
                cl.u_z.into(),
            ),
            Err(_) => (nan, nan, nan, f64::NAN, nan, nan),
        };
        [self.z1, self.z2] = z;
        [self.dz1, self.dz2] = dz;
        [self.lambda1, self.lambda2] = lambda;
        self.h = h;
        [self.tau1, self.tau2] = tau;
        [self.uz1_total, self.uz2_total] = u_z;
    }
}

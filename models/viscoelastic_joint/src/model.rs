//! The `ViscoElasticJoint` model: parameters, states, the affine system of each source.

use fmu::{Capabilities, Context, DefaultExperiment, Model, ModelInfo, ModelResult, Var};
use nalgebra::{DMatrix, DVector, Matrix4, Vector4};
use serde::{Deserialize, Serialize};
use viscoelastic::enums::SOURCE;
use viscoelastic::{Physical, Source};

fmu::group! {
    /// The joint. States `(q, q', theta, theta')`; under the velocity source `theta' = u` is an
    /// input, so the fourth state is unused (it keeps its start value) and the output `dtheta`
    /// is `u`. Defaults: the physical parameters of [`Physical::default`].
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct ViscoElasticJoint {
        pub m: f64 = Physical::default().m
            => parameter("M", "Link inertia").unit("kg.m2").min(0.0),
        pub b: f64 = Physical::default().b
            => parameter("B", "Motor inertia (used by the torque source)").unit("kg.m2").min(0.0),
        pub k_j: f64 = Physical::default().k_j
            => parameter("K_J", "Joint stiffness").unit("N.m/rad").min(0.0),
        pub d_j: f64 = Physical::default().d_j
            => parameter("D_J", "Joint damping (damping ratio D = D_J/(2 sqrt(K_J M)))")
                .unit("N.m.s/rad").min(0.0),
        pub source: i32 = Source::Velocity.value()
            => parameter("source", "Motor model: what the input u is").enumeration(&SOURCE),
        pub dtheta_max: f64 = 1.0 => parameter(
            "dtheta_max",
            "Motor velocity limit, the reference of the speed gain epsilon"
        ).unit("rad/s").min(0.0),
        pub q0: f64 = 0.0 => parameter("q0", "Initial link position").unit("rad"),
        pub dq0: f64 = 0.0 => parameter("dq0", "Initial link velocity").unit("rad/s"),
        pub theta0: f64 = 0.0 => parameter("theta0", "Initial motor position").unit("rad"),
        pub dtheta0: f64 = 0.0 => parameter(
            "dtheta0",
            "Initial motor velocity (acceleration and torque sources; the velocity source takes u)"
        ).unit("rad/s"),
        pub u: f64 = 0.0 => input(
            "u",
            "Motor velocity theta' [rad/s] (velocity source), acceleration theta'' [rad/s2] \
             (acceleration source) or torque tau_m [N.m] (torque source)"
        ),
        pub q: f64 = 0.0 => output("q", "Link position").state(0).unit("rad").depends_on(&[]),
        pub dq: f64 = 0.0 => output("dq", "Link velocity").state(1).unit("rad/s").depends_on(&[]),
        pub theta: f64 = 0.0
            => output("theta", "Motor position").state(2).unit("rad").depends_on(&[]),
        pub dtheta: f64 = 0.0
            => output("dtheta", "Motor velocity (equals u under the velocity source)")
                .unit("rad/s").depends_on(&["u"]),
        pub phi: f64 = 0.0 => output("phi", "Joint deflection theta - q").unit("rad").depends_on(&[]),
        pub tau_j: f64 = 0.0
            => output("tau_J", "Joint torque on the link, K_J phi + D_J phi'")
                .unit("N.m").depends_on(&["u"]),
        pub epsilon: f64 = 0.0
            => output("epsilon", "Speed gain dq/dtheta_max").unit("1").depends_on(&[]),
        /// `(q, q', theta, theta')`. The fourth state has its own variable: under the velocity
        /// source the output `dtheta` is the input `u`, not the (unused) state.
        pub x: [f64; 4] = [0.0; 4] => [3] local(
            "dtheta_state",
            "Fourth continuous state theta' (under the velocity source unused: it keeps dtheta0)"
        ).state(3).unit("rad/s"),
    }
}

impl ViscoElasticJoint {
    pub fn physical(&self) -> Physical {
        Physical {
            m: self.m,
            b: self.b,
            k_j: self.k_j,
            d_j: self.d_j,
        }
    }

    /// The source; the velocity source for an invalid value (which `validate` rejects first).
    pub fn motor(&self) -> Source {
        Source::from_i32(self.source).unwrap_or(Source::Velocity)
    }

    /// `x' = A x + b` of the current source with the current input, in fixed-size matrices:
    /// the derivatives (Model Exchange calls them at every right-hand side) allocate nothing.
    fn system(&self) -> (Matrix4<f64>, Vector4<f64>) {
        let mut a = Matrix4::zeros();
        let mut b = Vector4::zeros();
        let (m, bm, k, d) = (self.m, self.b, self.k_j, self.d_j);
        let u = self.u;
        // q' = q'
        a[(0, 1)] = 1.0;
        // M q'' = K_J (theta - q) + D_J (theta' - q')
        a[(1, 0)] = -k / m;
        a[(1, 1)] = -d / m;
        a[(1, 2)] = k / m;
        match self.motor() {
            Source::Velocity => {
                b[1] = d * u / m;
                b[2] = u;
            }
            Source::Acceleration => {
                a[(1, 3)] = d / m;
                a[(2, 3)] = 1.0;
                b[3] = u;
            }
            Source::Torque => {
                a[(1, 3)] = d / m;
                a[(2, 3)] = 1.0;
                // B theta'' = tau_m - K_J (theta - q) - D_J (theta' - q')
                a[(3, 0)] = k / bm;
                a[(3, 1)] = d / bm;
                a[(3, 2)] = -k / bm;
                a[(3, 3)] = -d / bm;
                b[3] = u / bm;
            }
        }
        (a, b)
    }

    /// `d b / d u` of [`Self::system`]: the input column of the current source.
    fn input_column(&self) -> [f64; 4] {
        match self.motor() {
            Source::Velocity => [0.0, self.d_j / self.m, 1.0, 0.0],
            Source::Acceleration => [0.0, 0.0, 0.0, 1.0],
            Source::Torque => [0.0, 0.0, 0.0, 1.0 / self.b],
        }
    }
}

impl Model for ViscoElasticJoint {
    const INFO: ModelInfo = ModelInfo {
        name: "ViscoElasticJoint",
        description: "Visco-elastic joint (Ozparpucu & Haddadin): link and motor inertia coupled by a \
                      spring and a damper, driven by a motor velocity, acceleration or torque source",
        author: "elastic-fmu developers",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: DefaultExperiment::new(0.0, 1.0, 1e-10, 1e-3),
        capabilities: Capabilities::DEFAULT.with_directional_derivative(),
    };
    const N_STATES: usize = 4;

    fn variables() -> Vec<Var<Self>> {
        fmu::group::variables::<Self>()
    }

    fn validate(&self) -> ModelResult {
        self.physical().validate()?;
        Source::of_parameter(self.source)?;
        if !(self.dtheta_max.is_finite() && self.dtheta_max > 0.0) {
            return Err(format!(
                "dtheta_max = {} must be finite and > 0",
                self.dtheta_max
            ));
        }
        for (name, v) in [
            ("q0", self.q0),
            ("dq0", self.dq0),
            ("theta0", self.theta0),
            ("dtheta0", self.dtheta0),
        ] {
            if !v.is_finite() {
                return Err(format!("{name} = {v} must be finite"));
            }
        }
        Ok(())
    }

    fn initialize(&mut self, _ctx: &mut Context) -> ModelResult {
        self.x = [self.q0, self.dq0, self.theta0, self.dtheta0];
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
        let (a, b) = self.system();
        for (i, d) in dx.iter_mut().enumerate() {
            *d = b[i] + (0..4).map(|j| a[(i, j)] * x[j]).sum::<f64>();
        }
    }

    /// `A` and `b` follow from the parameters, the source and the input only.
    const STEADY_SYSTEM: bool = true;

    fn linear(&self, a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
        let (a4, b4) = self.system();
        a.copy_from(&a4);
        b.copy_from(&b4);
        true
    }

    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        dfdx: &mut DMatrix<f64>,
        dfdu: &mut DMatrix<f64>,
    ) -> bool {
        dfdx.copy_from(&self.system().0);
        for (i, v) in self.input_column().into_iter().enumerate() {
            dfdu[(i, 0)] = v;
        }
        true
    }

    fn outputs(&mut self, _t: f64) {
        let [q, dq, theta, dtheta] = self.x;
        let dtheta = if self.motor() == Source::Velocity {
            self.u
        } else {
            dtheta
        };
        self.q = q;
        self.dq = dq;
        self.theta = theta;
        self.dtheta = dtheta;
        self.phi = theta - q;
        self.tau_j = self.k_j * self.phi + self.d_j * (dtheta - dq);
        self.epsilon = dq / self.dtheta_max;
    }

    fn outputs_finite(&self) -> Option<bool> {
        let outputs = [
            self.q,
            self.dq,
            self.theta,
            self.dtheta,
            self.phi,
            self.tau_j,
            self.epsilon,
        ];
        Some(fmu::solve::events::all_finite(&outputs))
    }
}

//! The `OptimalExcitation` model: a function of time, announced switching instants.

use fmu::{Capabilities, Context, DefaultExperiment, Model, ModelInfo, ModelResult, Var};
use serde::{Deserialize, Serialize};
use viscoelastic::enums::SOURCE;
use viscoelastic::switching::{sigma, switching_instants};
use viscoelastic::{Normalized, Source};

fmu::group! {
    /// The optimal control for `|u| <= u_max` without state constraints, from the paper's
    /// closed forms.
    ///
    /// - Velocity source: bang-bang, `u = u_max sign(-sigma*(t))` (Table II).
    /// - Acceleration and torque sources: `u = u_max` throughout (eq. 23, 29).
    ///
    /// `u` is in the joint input's units (rad/s, rad/s2 or N.m), so it connects to
    /// `ViscoElasticJoint.u` directly. Beyond `t_f` the control keeps `u_max` and `sigma` its value
    /// at `t_f`. The switching instants are time events, so a solver stops exactly on them; at an
    /// instant `u` already has the value of the interval that follows.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct OptimalExcitation {
        pub omega: f64 = 10.0 => parameter("omega", "Joint eigenfrequency sqrt(K_J/M)")
            .unit("rad/s").min(0.0),
        pub damping: f64 = 0.0 => parameter("D", "Joint damping ratio D_J/(2 sqrt(K_J M))")
            .unit("1").min(0.0),
        pub alpha: f64 = 3.0 => parameter("alpha", "Inertia ratio M/B (torque source)")
            .unit("1").min(0.0),
        pub t_f: f64 = 1.0 => parameter("t_f", "Final time at which q' is maximised")
            .unit("s").min(0.0),
        pub u_max: f64 = 1.0 => parameter(
            "u_max",
            "Control bound |u| <= u_max in the joint input's units (rad/s, rad/s2 or N.m)"
        ).min(0.0),
        pub source: i32 = Source::Velocity.value()
            => parameter("source", "Motor model of the driven joint").enumeration(&SOURCE),
        pub u: f64 = 1.0
            => output("u", "Optimal control, in the joint input's units").depends_on(&[]),
        pub sigma: f64 = 0.0 => output(
            "sigma",
            "Switching function sigma*(t) (eq. 15-18, Table III, or Table III scaled)"
        ).depends_on(&[]),
        pub next_switch_time: f64 = 1.0 => output(
            "nextSwitchTime",
            "Next instant after the current time at which u switches (t_f when none is left)"
        ).unit("s").depends_on(&[]),
        /// Switching instants in `(0, t_f)`, ascending (computed at initialization).
        pub instants: Vec<f64> = Vec::new(),
    }
}

impl OptimalExcitation {
    fn params(&self) -> Normalized {
        Normalized {
            omega: self.omega,
            damping: self.damping,
            alpha: self.alpha,
        }
    }

    fn motor(&self) -> Source {
        Source::from_i32(self.source).unwrap_or(Source::Velocity)
    }

    /// Index of the first switching instant after `t` (their number when none is, or when `t`
    /// is NaN, after which no instant comes): a binary search of the ascending instants, so
    /// `len - index` is the count `viscoelastic::switching::bang_bang_sign` takes.
    pub(crate) fn later_from(&self, t: f64) -> usize {
        if t.is_nan() {
            return self.instants.len();
        }
        // A few instants (the usual case): a scan is shorter than a binary search, and gives
        // the same index, the instants being ascending.
        if self.instants.len() <= 4 {
            return self.instants.iter().take_while(|&&s| s <= t).count();
        }
        self.instants.partition_point(|&s| s <= t)
    }

    /// The switching instants of the current parameters.
    fn compute_instants(&self) -> Vec<f64> {
        match self.motor() {
            Source::Velocity => switching_instants(self.omega, self.damping, self.t_f),
            Source::Acceleration | Source::Torque => Vec::new(),
        }
    }
}

impl Model for OptimalExcitation {
    const INFO: ModelInfo = ModelInfo {
        name: "OptimalExcitation",
        description: "Optimal control maximising the link velocity of a visco-elastic joint at t_f \
                      (Ozparpucu & Haddadin): bang-bang motor velocity, or the maximum motor \
                      acceleration or torque",
        author: "elastic-fmu developers",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: DefaultExperiment::new(0.0, 1.0, 1e-10, 1e-3),
        capabilities: Capabilities::DEFAULT,
    };
    const N_STATES: usize = 0;

    fn variables() -> Vec<Var<Self>> {
        fmu::group::variables::<Self>()
    }

    fn validate(&self) -> ModelResult {
        self.params().validate()?;
        Source::of_parameter(self.source)?;
        if !(self.t_f.is_finite() && self.t_f > 0.0) {
            return Err(format!("t_f = {} must be finite and > 0", self.t_f));
        }
        if !(self.u_max.is_finite() && self.u_max > 0.0) {
            return Err(format!("u_max = {} must be finite and > 0", self.u_max));
        }
        // A lightly damped joint switches every pi/omega_d: refuse absurd numbers of events.
        let switches = self.omega * self.t_f / std::f64::consts::PI;
        if switches > 1e6 {
            return Err(format!(
                "omega = {} and t_f = {} would give about {switches:.3e} switching instants \
                 (at most 1e6 are supported)",
                self.omega, self.t_f
            ));
        }
        Ok(())
    }

    fn initialize(&mut self, _ctx: &mut Context) -> ModelResult {
        self.instants = self.compute_instants();
        self.outputs(0.0);
        Ok(())
    }

    fn states(&self, _x: &mut [f64]) {}

    fn set_states(&mut self, _x: &[f64]) {}

    fn derivatives(&self, _t: f64, _x: &[f64], _dx: &mut [f64]) {}

    fn next_time_event(&self, t: f64) -> Option<f64> {
        self.instants.get(self.later_from(t)).copied()
    }

    fn time_event(&mut self, t: f64, ctx: &mut Context) -> ModelResult {
        self.outputs(t);
        ctx.event(format_args!("t = {t}: u switches to {}", self.u));
        Ok(())
    }

    fn outputs(&mut self, t: f64) {
        let tau = (self.t_f - t).max(0.0);
        self.sigma = sigma(self.motor(), &self.params(), tau);
        // One binary search gives both the sign (the parity of the instants after `t`) and the
        // next instant: a step costs the same however many instants there are.
        let first_later = self.later_from(t);
        let later = self.instants.len() - first_later;
        self.u = self.u_max * if later % 2 == 0 { 1.0 } else { -1.0 };
        self.next_switch_time = self.instants.get(first_later).copied().unwrap_or(self.t_f);
    }

    fn outputs_finite(&self) -> Option<bool> {
        let outputs = [self.u, self.sigma, self.next_switch_time];
        Some(fmu::solve::events::all_finite(&outputs))
    }
}

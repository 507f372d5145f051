//! The FMU model: the two-mass thrower with its phase logic, for `fmu::Model`.
//!
//! Continuous states `[x_l, v_l, x_m, v_m]`. In every phase the motion is affine, so the
//! framework propagates it exactly with the matrix exponential ([`Model::linear`]); phase
//! changes are state events of the indicators below, decided in [`Model::event`].
//!
//! Indicator convention: each indicator is positive when its condition is met and is the
//! constant -1 while the condition cannot occur in the current phase, so a phase change never
//! fakes a crossing.

use crate::analytic::Params;
pub use crate::throw::VELOCITY_LIMIT;
use crate::throw::{Motor, VelocityLimit};
use fmu::{Capabilities, Context, DefaultExperiment, Model, ModelInfo, ModelResult, Var};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

fmu::enumeration! {
    /// The `phase` output.
    pub enum Phase: PHASE = ("Thrower.Phase", "Phase of the throw") {
        Push = 1 => ("push", "The motor pushes with the commanded force"),
        VelocityLimited = 2 => (
            "velocityLimited",
            "The motor is at its velocity limit (sliding or coasting)"
        ),
        MotorStopped = 3 => (
            "motorStopped",
            "The motor reached l_motor and stopped; the spring still pushes"
        ),
        Released = 4 => ("released", "The load has left the spring and flies freely"),
    }
}

/// Event indicator indices.
const STROKE: usize = 0;
const VELOCITY: usize = 1;
const SLIDING_EXIT: usize = 2;
const RELEASE: usize = 3;
const DELTA_PEAK: usize = 4;
const SPRING_LIMIT: usize = 5;
const MOTOR_PEAK: usize = 6;
const N_INDICATORS: usize = 7;

/// Relative size below which a contact-force dip counts as a touch, not a release.
const TOUCH_TOLERANCE: f64 = 1e-10;

/// Default stiffness, N/m: the best region of the paper's Fig. 5 for B = 0 (the closed form puts
/// the largest load velocity at motor stop, 13.04 m/s, at k = 3129 N/m, and the largest release
/// velocity, 13.53 m/s, at k = 2693 N/m).
pub const DEFAULT_K: f64 = 3000.0;

fmu::group! {
    /// Two-mass thrower: motor/transmission mass, spring-damper, load (Vejdani & Hurst).
    #[derive(Debug, Clone, Serialize, Deserialize)]
    pub struct Thrower {
        // Parameters.
        pub m_m: f64 = 5.0 => parameter("m_m", "Motor/transmission mass").unit("kg").min(0.0),
        pub m_l: f64 = 10.0 => parameter("m_l", "Load mass").unit("kg").min(0.0),
        pub k: f64 = DEFAULT_K => parameter("k", "Spring stiffness").unit("N/m").min(0.0),
        pub b: f64 = 0.0
            => parameter("B", "Damping of the spring-damper").unit("N.s/m").min(0.0),
        pub f_max: f64 = 1000.0
            => parameter("F_max", "Motor force limit (force at throttle 1)").unit("N").min(0.0),
        pub v_max: f64 = 5.0
            => parameter("v_max", "Motor velocity limit (used when velocityLimit > 0)")
                .unit("m/s").min(0.0),
        pub l_motor: f64 = 1.0
            => parameter("l_motor", "Motor stroke: the motor stops dead at x_m = l_motor")
                .unit("m").min(0.0),
        pub l_spring: f64 = 1.0 => parameter(
            "l_spring",
            "Allowed spring compression (design check: flagged, not enforced)"
        ).unit("m").min(0.0),
        pub velocity_limit: i32 = VelocityLimit::None.value()
            => parameter("velocityLimit", "What the motor does at v_max")
                .enumeration(&VELOCITY_LIMIT),
        // Input.
        pub throttle: f64 = 1.0 => input(
            "throttle",
            "Motor force command as a fraction of F_max, clipped to [0, 1]"
        ).unit("1"),
        // Continuous states.
        pub x_l: f64 = 0.0 => output("x_l", "Load position").state(0).unit("m").depends_on(&[]),
        pub v_l: f64 = 0.0 => output("v_l", "Load velocity").state(1).unit("m/s").depends_on(&[]),
        pub x_m: f64 = 0.0 => output("x_m", "Motor position").state(2).unit("m").depends_on(&[]),
        pub v_m: f64 = 0.0 => output("v_m", "Motor velocity").state(3).unit("m/s").depends_on(&[]),
        // Outputs (computed in `outputs`).
        pub delta: f64 = 0.0 => output(
            "delta",
            "Spring compression x_m - x_l while in contact (0 once released)"
        ).unit("m").depends_on(&[]),
        pub f_c: f64 = 0.0 => output(
            "F_c",
            "Contact force on the load k delta + B delta' (0 once released)"
        ).unit("N").depends_on(&[]),
        pub phase: i32 = Phase::Push.value()
            => output("phase", "Phase of the throw").enumeration(&PHASE).depends_on(&[]),
        pub released: bool = false
            => output("released", "The load has left the spring").depends_on(&[]),
        pub t_release: f64 = 0.0
            => output("t_release", "Release time (0 until released)").unit("s").depends_on(&[]),
        pub v_release: f64 = 0.0
            => output("v_release", "Load velocity at release (0 until released)")
                .unit("m/s").depends_on(&[]),
        pub t_stroke: f64 = 0.0
            => output("t_stroke", "Time the motor reached l_motor (0 until then)")
                .unit("s").depends_on(&[]),
        pub v_at_stroke: f64 = 0.0 => output(
            "v_at_stroke",
            "Load velocity when the motor reached l_motor (the paper's eq. 20 at t_f; 0 until then)"
        ).unit("m/s").depends_on(&[]),
        pub delta_max: f64 = 0.0
            => output("delta_max", "Largest spring compression so far").unit("m").depends_on(&[]),
        pub v_m_max: f64 = 0.0
            => output("v_m_max", "Largest motor velocity so far (the paper's Fig. 6)")
                .unit("m/s").depends_on(&[]),
        pub spring_limit_exceeded: bool = false => output(
            "springLimitExceeded",
            "The spring compression has exceeded l_spring"
        ).depends_on(&[]),
        // Discrete state: phase logic and the peaks recorded at events.
        pub(crate) contact: bool = true,
        pub(crate) motor: Motor = Motor::Driving,
        pub(crate) peak_delta: f64 = 0.0,
        pub(crate) peak_v_m: f64 = 0.0,
        pub(crate) spring_flag: bool = false,
    }
}

/// The affine dynamics `x' = A x + b` of one phase, written once and used by both
/// [`Model::linear`] and [`Model::derivatives`].
struct Affine {
    a: [[f64; 4]; 4],
    b: [f64; 4],
}

impl Thrower {
    /// The parameters as the closed forms take them, with the current commanded force.
    pub fn params(&self) -> Params {
        Params {
            m_m: self.m_m,
            m_l: self.m_l,
            k: self.k,
            b: self.b,
            force: self.commanded_force(),
            v_max: self.v_max,
            l_motor: self.l_motor,
            l_spring: self.l_spring,
        }
    }

    /// `throttle` clipped to `[0, 1]` times `F_max` (a NaN command counts as zero).
    pub fn commanded_force(&self) -> f64 {
        let u = if self.throttle.is_nan() {
            0.0
        } else {
            self.throttle.clamp(0.0, 1.0)
        };
        u * self.f_max
    }

    /// Derivative of [`Thrower::commanded_force`] with respect to `throttle`: `F_max` inside
    /// `[0, 1]`, zero where the throttle is clipped (or NaN). At the ends 0 and 1 it is the
    /// one-sided derivative into the range, the direction in which the force still responds.
    pub fn commanded_force_gain(&self) -> f64 {
        if (0.0..=1.0).contains(&self.throttle) {
            self.f_max
        } else {
            0.0
        }
    }

    fn limit(&self) -> VelocityLimit {
        VelocityLimit::from_value(self.velocity_limit).unwrap_or_default()
    }

    /// Motor force of the current phase, given the contact force (sliding: what the load needs).
    fn motor_force(&self, f_c: f64) -> f64 {
        match self.motor {
            Motor::Driving => self.commanded_force(),
            Motor::Sliding => f_c,
            Motor::Coasting | Motor::Stopped => 0.0,
        }
    }

    fn contact_force_of(&self, x: &[f64]) -> f64 {
        if self.contact {
            self.k * (x[2] - x[0]) + self.b * (x[3] - x[1])
        } else {
            0.0
        }
    }

    fn dynamics(&self) -> Affine {
        let mut a = [[0.0; 4]; 4];
        let mut b = [0.0; 4];
        a[0][1] = 1.0;
        a[2][3] = 1.0;
        if self.contact {
            let (k, c, m_l, m_m) = (self.k, self.b, self.m_l, self.m_m);
            a[1] = [-k / m_l, -c / m_l, k / m_l, c / m_l];
            if matches!(self.motor, Motor::Driving | Motor::Coasting) {
                a[3] = [k / m_m, c / m_m, -k / m_m, -c / m_m];
            }
        }
        if self.motor == Motor::Driving {
            b[3] = self.commanded_force() / self.m_m;
        }
        Affine { a, b }
    }

    /// Second derivative of `x_m - x_l` (for the touch test and peak directions).
    fn delta_acc(&self, x: &[f64]) -> f64 {
        let f_c = self.contact_force_of(x);
        let a_m = match self.motor {
            Motor::Driving | Motor::Coasting => (self.motor_force(f_c) - f_c) / self.m_m,
            Motor::Sliding | Motor::Stopped => 0.0,
        };
        a_m - f_c / self.m_l
    }

    fn motor_acc(&self, x: &[f64]) -> f64 {
        self.motor_acc_at(self.contact_force_of(x))
    }

    /// [`Thrower::motor_acc`] given the contact force `f_c` of the states.
    fn motor_acc_at(&self, f_c: f64) -> f64 {
        match self.motor {
            Motor::Driving | Motor::Coasting => (self.motor_force(f_c) - f_c) / self.m_m,
            Motor::Sliding | Motor::Stopped => 0.0,
        }
    }

    #[cfg(test)]
    pub(crate) fn set_phase_for_test(&mut self, contact: bool, motor: Motor) {
        self.contact = contact;
        self.motor = motor;
    }

    fn state_vec(&self) -> [f64; 4] {
        [self.x_l, self.v_l, self.x_m, self.v_m]
    }

    /// Whether a zero of the contact force at the current state is a release: the force goes
    /// negative. A zero with zero slope and positive curvature (the undamped push touches zero
    /// at t = 2 pi n/w_e) is a touch; so is a dip smaller than rounding.
    fn is_release(&self) -> bool {
        let x = self.state_vec();
        let f_c = self.contact_force_of(&x);
        let scale = self.f_max.max(f_c.abs()).max(f64::MIN_POSITIVE);
        if f_c < -TOUCH_TOLERANCE * scale {
            return true;
        }
        let acc = self.delta_acc(&x);
        let slope = self.k * (x[3] - x[1]) + self.b * acc;
        if slope >= 0.0 {
            return false;
        }
        // Curvature of F_c from the third derivative of delta (affine dynamics: exact).
        let curv = self.k * acc + self.b * self.delta_jerk(&x);
        // Lowest point of the local parabola F_c + slope s + curv s^2/2.
        let dip = if curv > 0.0 {
            f_c - slope * slope / (2.0 * curv)
        } else {
            f64::NEG_INFINITY
        };
        dip < -TOUCH_TOLERANCE * scale
    }

    /// Third derivative of `delta`, differentiating the affine dynamics once more.
    fn delta_jerk(&self, x: &[f64]) -> f64 {
        let d = self.dynamics();
        let mut dx = [0.0; 4];
        for (i, row) in d.a.iter().enumerate() {
            dx[i] = row.iter().zip(x).map(|(a, v)| a * v).sum::<f64>() + d.b[i];
        }
        // x'' = A x' (b constant).
        let mut ddx = [0.0; 4];
        for (i, row) in d.a.iter().enumerate() {
            ddx[i] = row.iter().zip(&dx).map(|(a, v)| a * v).sum::<f64>();
        }
        ddx[3] - ddx[1]
    }

    fn record_peaks(&mut self) {
        if self.contact {
            self.peak_delta = self.peak_delta.max(self.x_m - self.x_l);
        }
        self.peak_v_m = self.peak_v_m.max(self.v_m);
    }

    fn release(&mut self, t: f64, why: &str, ctx: &mut Context) {
        self.contact = false;
        self.t_release = t;
        self.v_release = self.v_l;
        ctx.event(format_args!(
            "t = {t:.15e} s: released ({why}), v_l = {:.15e} m/s, x_l = {:.15e} m",
            self.v_l, self.x_l
        ));
    }

    /// Whether [`Thrower::resolve`] without crossings might change more than the peaks: each of
    /// its conditions, or a weaker one, as one branch-free test (a step's usual case is a no).
    fn may_change_phase(&self) -> bool {
        let over_spring = self.contact & !self.spring_flag & (self.x_m - self.x_l > self.l_spring);
        let stroke = (self.motor != Motor::Stopped) & (self.x_m > self.l_motor);
        let velocity = (self.motor == Motor::Driving)
            & (self.velocity_limit != VelocityLimit::None.value())
            & (self.v_m > self.v_max);
        let sliding = self.motor == Motor::Sliding;
        let negative = self.contact & (self.contact_force_of(&self.state_vec()) < 0.0);
        over_spring | stroke | velocity | sliding | negative
    }

    /// The phase logic at a step's start, out of line, so that the usual step that skips it
    /// saves no registers for it.
    #[inline(never)]
    fn resolve_at_step_begin(&mut self, t: f64, ctx: &mut Context) {
        // The phase decides the system; it and the spring flag, the indicators.
        let phase = (self.contact, self.motor, self.spring_flag);
        self.resolve(t, &[], ctx);
        if (self.contact, self.motor, self.spring_flag) != phase {
            ctx.system_changed();
        }
    }

    /// Applies every phase change whose condition holds at the current state. `crossed` says
    /// which indicators changed sign; each is checked against the state and the direction of
    /// motion, so a crossing in the wrong direction or a touch changes nothing.
    fn resolve(&mut self, t: f64, crossed: &[bool], ctx: &mut Context) {
        let hit = |i: usize| crossed.get(i).copied().unwrap_or(false);
        let x = self.state_vec();
        self.record_peaks();
        // Spring limit (a design check: flagged and logged, not enforced).
        if self.contact && !self.spring_flag {
            let d = self.x_m - self.x_l;
            if d > self.l_spring || (hit(SPRING_LIMIT) && self.v_m - self.v_l >= 0.0) {
                self.spring_flag = true;
                ctx.event(format_args!(
                    "t = {t:.15e} s: spring compression {d:.15e} m exceeds l_spring = {} m",
                    self.l_spring
                ));
            }
        }
        // Stroke end: the motor stops dead at l_motor.
        if self.motor != Motor::Stopped
            && (self.x_m > self.l_motor || (hit(STROKE) && self.v_m > 0.0))
        {
            self.motor = Motor::Stopped;
            self.t_stroke = t;
            self.v_at_stroke = self.v_l;
            ctx.event(format_args!(
                "t = {t:.15e} s: motor reached l_motor = {} m at v_m = {:.15e} m/s and stopped; \
                 v_l = {:.15e} m/s",
                self.l_motor, self.v_m, self.v_l
            ));
            self.x_m = self.l_motor;
            self.v_m = 0.0;
            if self.contact {
                // The damper force jumps with the motor velocity.
                let f_c = self.contact_force_of(&self.state_vec());
                if f_c <= 0.0 {
                    self.release(t, "contact force not positive once the motor stopped", ctx);
                }
            }
            return;
        }
        let limit = self.limit();
        // Velocity limit reached while pushing.
        if self.motor == Motor::Driving
            && limit != VelocityLimit::None
            && self.motor_acc(&x) > 0.0
            && (self.v_m > self.v_max || hit(VELOCITY))
        {
            self.v_m = self.v_max;
            self.motor = if limit == VelocityLimit::Coast {
                Motor::Coasting
            } else {
                Motor::Sliding
            };
            ctx.event(format_args!(
                "t = {t:.15e} s: motor reached v_max = {} m/s ({}) at x_m = {:.15e} m",
                self.v_max,
                if self.motor == Motor::Coasting {
                    "force cut"
                } else {
                    "holding it"
                },
                self.x_m
            ));
        } else if self.motor == Motor::Sliding && self.contact {
            // The load needs more than the motor can give: full push resumes.
            let f_c = self.contact_force_of(&x);
            let f_cmd = self.commanded_force();
            let rising = self.k * (self.v_m - self.v_l) + self.b * self.delta_acc(&x) > 0.0;
            if f_c > f_cmd || (hit(SLIDING_EXIT) && rising) {
                self.motor = Motor::Driving;
                ctx.event(format_args!(
                    "t = {t:.15e} s: contact force {f_c:.15e} N exceeds the motor force \
                     {f_cmd} N: velocity limit left, pushing"
                ));
            }
        }
        if self.contact && (hit(RELEASE) || self.contact_force_of(&self.state_vec()) < 0.0) {
            if self.is_release() {
                self.release(t, "contact force crossed zero", ctx);
            } else if hit(RELEASE) {
                ctx.debug(format_args!(
                    "t = {t:.15e} s: contact force touched zero (no release)"
                ));
            }
        }
    }
}

fn check_positive(name: &str, v: f64) -> ModelResult {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!("parameter {name} must be finite and > 0, got {v}"))
    }
}

impl Model for Thrower {
    const INFO: ModelInfo = ModelInfo {
        name: "Thrower",
        description: "Two-mass elastic thrower: motor mass, spring-damper and load \
                      (Vejdani & Hurst), with motor stroke and velocity limits",
        author: "elastic-fmu developers",
        version: "0.1.0",
        default_experiment: DefaultExperiment::new(0.0, 0.5, 1e-10, 1e-3),
        capabilities: Capabilities::DEFAULT.with_directional_derivative(),
    };
    const N_STATES: usize = 4;
    const N_EVENT_INDICATORS: usize = N_INDICATORS;

    fn variables() -> Vec<Var<Self>> {
        fmu::group::variables::<Self>()
    }

    fn validate(&self) -> ModelResult {
        check_positive("m_m", self.m_m)?;
        check_positive("m_l", self.m_l)?;
        check_positive("k", self.k)?;
        if !(self.b.is_finite() && self.b >= 0.0) {
            return Err(format!(
                "parameter B must be finite and >= 0, got {}",
                self.b
            ));
        }
        check_positive("F_max", self.f_max)?;
        check_positive("v_max", self.v_max)?;
        check_positive("l_motor", self.l_motor)?;
        check_positive("l_spring", self.l_spring)?;
        if VelocityLimit::from_value(self.velocity_limit).is_none() {
            return Err(format!(
                "parameter velocityLimit must be 0 (none), 1 (sliding) or 2 (coast), got {}",
                self.velocity_limit
            ));
        }
        Ok(())
    }

    fn initialize(&mut self, _ctx: &mut Context) -> ModelResult {
        self.validate()?;
        // From rest, spring relaxed, in contact, motor pushing.
        self.x_l = 0.0;
        self.v_l = 0.0;
        self.x_m = 0.0;
        self.v_m = 0.0;
        self.contact = true;
        self.motor = Motor::Driving;
        self.peak_delta = 0.0;
        self.peak_v_m = 0.0;
        self.spring_flag = false;
        self.t_release = 0.0;
        self.v_release = 0.0;
        self.t_stroke = 0.0;
        self.v_at_stroke = 0.0;
        self.outputs(0.0);
        Ok(())
    }

    fn states(&self, x: &mut [f64]) {
        x[..4].copy_from_slice(&self.state_vec());
    }

    fn set_states(&mut self, x: &[f64]) {
        self.x_l = x[0];
        self.v_l = x[1];
        self.x_m = x[2];
        self.v_m = x[3];
    }

    fn derivatives(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        // Written from the equations of motion (not from the matrix), so that the consistency
        // test compares two formulations.
        let f_c = self.contact_force_of(x);
        dx[0] = x[1];
        dx[1] = f_c / self.m_l;
        dx[2] = x[3];
        dx[3] = match self.motor {
            Motor::Driving | Motor::Coasting => (self.motor_force(f_c) - f_c) / self.m_m,
            Motor::Sliding | Motor::Stopped => 0.0,
        };
    }

    /// The phase (contact, motor) changes in events and in `step_begin`, which says so; the
    /// rest of `A` and `b` are parameters and the throttle.
    const STEADY_SYSTEM: bool = true;

    /// The indicators read the states, the parameters, the throttle, the phase and the spring
    /// flag, never the time; `step_begin` says when it changes the latter two.
    const STEADY_INDICATORS: bool = true;

    fn linear(&self, a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
        let d = self.dynamics();
        for i in 0..4 {
            for j in 0..4 {
                a[(i, j)] = d.a[i][j];
            }
            b[i] = d.b[i];
        }
        true
    }

    /// The affine dynamics of the current phase: `A`, and the throttle column, nonzero only
    /// while the motor pushes with the commanded force (sliding holds the velocity whatever the
    /// command, coasting and the stopped motor apply none; the phase switches themselves are
    /// events, not part of the derivative).
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        dfdx: &mut DMatrix<f64>,
        dfdu: &mut DMatrix<f64>,
    ) -> bool {
        let d = self.dynamics();
        for i in 0..4 {
            for j in 0..4 {
                dfdx[(i, j)] = d.a[i][j];
            }
        }
        if self.motor == Motor::Driving {
            dfdu[(3, 0)] = self.commanded_force_gain() / self.m_m;
        }
        true
    }

    fn event_indicators(&self, _t: f64, x: &[f64], z: &mut [f64]) {
        // The lengths checked once; the contact force computed once.
        let (x, z) = (&x[..4], &mut z[..N_INDICATORS]);
        z.fill(-1.0);
        let f_c = self.contact_force_of(x);
        if self.motor != Motor::Stopped {
            z[STROKE] = x[2] - self.l_motor;
        }
        if self.motor == Motor::Driving && self.limit() != VelocityLimit::None {
            z[VELOCITY] = x[3] - self.v_max;
        }
        if self.contact {
            if self.motor == Motor::Sliding {
                z[SLIDING_EXIT] = f_c - self.commanded_force();
            }
            z[RELEASE] = -f_c;
            z[DELTA_PEAK] = -(x[3] - x[1]);
            if !self.spring_flag {
                z[SPRING_LIMIT] = x[2] - x[0] - self.l_spring;
            }
        }
        if matches!(self.motor, Motor::Driving | Motor::Coasting) {
            z[MOTOR_PEAK] = -self.motor_acc_at(f_c);
        }
    }

    fn event(&mut self, t: f64, crossed: &[bool], ctx: &mut Context) -> ModelResult {
        self.resolve(t, crossed, ctx);
        Ok(())
    }

    fn step_begin(&mut self, t: f64, _h: f64, ctx: &mut Context) -> ModelResult {
        // A changed throttle may leave the current phase inconsistent (the held velocity needs
        // more force than is now commanded, or a force dip already below zero).
        if !self.may_change_phase() {
            // What `resolve` does then: it records the peaks and nothing else.
            self.record_peaks();
            return Ok(());
        }
        self.resolve_at_step_begin(t, ctx);
        Ok(())
    }

    fn outputs(&mut self, _t: f64) {
        let x = self.state_vec();
        self.f_c = self.contact_force_of(&x);
        self.delta = if self.contact { x[2] - x[0] } else { 0.0 };
        self.phase = if !self.contact {
            Phase::Released
        } else {
            match self.motor {
                Motor::Driving => Phase::Push,
                Motor::Sliding | Motor::Coasting => Phase::VelocityLimited,
                Motor::Stopped => Phase::MotorStopped,
            }
        }
        .value();
        self.released = !self.contact;
        self.delta_max = self.peak_delta.max(self.delta);
        self.v_m_max = self.peak_v_m.max(self.v_m);
        self.spring_limit_exceeded = self.spring_flag || self.delta_max > self.l_spring;
    }

    fn outputs_finite(&self) -> Option<bool> {
        let outputs = [
            self.x_l,
            self.v_l,
            self.x_m,
            self.v_m,
            self.delta,
            self.f_c,
            self.t_release,
            self.v_release,
            self.t_stroke,
            self.v_at_stroke,
            self.delta_max,
            self.v_m_max,
        ];
        Some(fmu::solve::events::all_finite(&outputs))
    }
}

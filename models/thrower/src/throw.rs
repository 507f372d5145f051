//! A whole throw, piece by piece in closed form: the analytic reference of every scenario.
//!
//! Each phase (push, velocity-limited, motor stopped, released) has a closed-form solution from
//! arbitrary initial conditions ([`crate::analytic`]); a throw chains them, locating each phase
//! change as the first crossing of a closed-form event function ([`crate::roots`]). The phase
//! logic is the model's ([`crate::Thrower`]), written again here independently of the FMU
//! machinery so that the two can be compared.

use crate::analytic::{Params, State, push, sliding, stopped};
use crate::roots::{Refine, first_up_crossing};
use serde::{Deserialize, Serialize};

fmu::enumeration! {
    /// What the motor does when it reaches `v_max`: the `velocityLimit` parameter.
    #[derive(Default, Serialize, Deserialize)]
    pub enum VelocityLimit: VELOCITY_LIMIT = (
        "Thrower.VelocityLimit",
        "What the motor does at its velocity limit v_max"
    ) {
        /// No velocity limit (scenario A of the paper).
        #[default]
        None = 0 => ("none", "No velocity limit (the paper's scenario A)"),
        /// The motor holds `v_max` with the force the load needs, within `[0, F]` (scenario B).
        Sliding = 1 => (
            "sliding",
            "Hold v_max with the force the load needs, up to the commanded force (scenario B)"
        ),
        /// The motor force is cut for good once `v_max` is first reached.
        Coast = 2 => ("coast", "Cut the motor force for good once v_max is reached"),
    }
}

/// What drives the motor mass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Motor {
    /// Pushing with the commanded force.
    #[default]
    Driving,
    /// Held at `v_max` (sliding mode of the velocity limit).
    Sliding,
    /// Force cut after reaching `v_max` (coast variant).
    Coasting,
    /// At the end of its stroke, at rest for good.
    Stopped,
}

/// One phase of a throw: from `t0` and `s0` on, with this contact and motor mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub t0: f64,
    pub s0: State,
    pub contact: bool,
    pub motor: Motor,
}

impl Segment {
    /// The state at absolute time `t >= t0`.
    pub fn state(&self, p: &Params, t: f64) -> State {
        let tau = t - self.t0;
        if self.contact {
            match self.motor {
                Motor::Driving => push(p, &self.s0, p.force, tau),
                Motor::Coasting => push(p, &self.s0, 0.0, tau),
                Motor::Sliding => sliding(p, &self.s0, self.s0.v_m, tau),
                Motor::Stopped => stopped(p, &self.s0, tau),
            }
        } else {
            let s = &self.s0;
            let (x_m, v_m) = match self.motor {
                Motor::Driving => {
                    let acc = p.force / p.m_m;
                    (
                        s.x_m + s.v_m * tau + 0.5 * acc * tau * tau,
                        s.v_m + acc * tau,
                    )
                }
                Motor::Sliding | Motor::Coasting => (s.x_m + s.v_m * tau, s.v_m),
                Motor::Stopped => (s.x_m, 0.0),
            };
            State {
                x_l: s.x_l + s.v_l * tau,
                v_l: s.v_l,
                x_m,
                v_m,
            }
        }
    }

    /// Contact force at `t` (zero once released).
    pub fn contact_force(&self, p: &Params, t: f64) -> f64 {
        if self.contact {
            self.state(p, t).spring_force(p)
        } else {
            0.0
        }
    }

    /// Motor acceleration at `t`.
    pub fn motor_acceleration(&self, p: &Params, t: f64) -> f64 {
        match self.motor {
            Motor::Driving => (p.force - self.contact_force(p, t)) / p.m_m,
            Motor::Coasting => -self.contact_force(p, t) / p.m_m,
            Motor::Sliding | Motor::Stopped => 0.0,
        }
    }
}

/// The phase changes of a throw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Event {
    /// The motor reached `l_motor` and stopped.
    Stroke,
    /// The motor reached `v_max`.
    VelocityLimit,
    /// The load needed more than the motor force: sliding ends, full push resumes.
    SlidingExit,
    /// The contact force crossed zero going down.
    Release,
}

/// A throw computed phase by phase in closed form.
#[derive(Debug, Clone)]
pub struct Throw {
    pub params: Params,
    pub limit: VelocityLimit,
    /// Consecutive phases; the last one lasts for ever (or until the horizon).
    pub segments: Vec<Segment>,
    /// `(time, event)` of every phase change.
    pub events: Vec<(f64, Event)>,
    /// When the motor reached `l_motor`.
    pub t_stroke: Option<f64>,
    /// Load velocity when the motor reached `l_motor` (eq. 20 at `t_f` in scenario A).
    pub v_at_stroke: Option<f64>,
    pub t_release: Option<f64>,
    pub v_release: Option<f64>,
    /// Largest motor velocity over the computed horizon (Fig. 6).
    pub v_motor_peak: f64,
    /// Largest spring compression while in contact.
    pub delta_max: f64,
}

/// A horizon long enough for the release in every scenario: the rigid stroke twice (a
/// velocity-limited stroke takes at most `l_motor/v_max` longer), three periods of the load on
/// the spring and, when overdamped, many times the slowest decay.
pub fn default_horizon(p: &Params) -> f64 {
    let load = p.load_alone();
    let mut h = 2.0 * p.rigid_stroke_time()
        + 2.0 * p.l_motor / p.v_max
        + 3.0 * 2.0 * std::f64::consts::PI / load.w2.sqrt();
    if load.q() < 0.0 {
        h += 40.0 / (2.0 * (-load.q()).sqrt());
    }
    h
}

/// Grid step for the event scan: finer than the fastest oscillation or decay in the throw.
fn scan_step(p: &Params) -> f64 {
    let mut dt = p.rigid_stroke_time() / 128.0;
    for o in [p.relative(), p.load_alone()] {
        dt = dt.min(2.0 * std::f64::consts::PI / o.w2.sqrt() / 64.0);
        dt = dt.min(1.0 / (8.0 * (o.a + (-o.q()).max(0.0).sqrt())).max(1e-300));
    }
    dt
}

/// All instants in `(t0, t1]` where `g` changes from `<= 0` to `> 0`.
fn all_up_crossings(g: &impl Fn(f64) -> f64, t0: f64, t1: f64, dt: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut from = t0;
    while let Some(t) = first_up_crossing(g, from, t1, dt, Refine::Illinois) {
        out.push(t);
        if t >= t1 || out.len() > 100_000 {
            break;
        }
        from = t;
    }
    out
}

impl Throw {
    /// Computes a throw from rest up to `horizon` (or until the load is released and the motor
    /// stopped), with the bracket refinement `refine` for the phase changes.
    pub fn compute(p: Params, limit: VelocityLimit, horizon: f64, refine: Refine) -> Throw {
        let mut th = Throw {
            params: p,
            limit,
            segments: Vec::new(),
            events: Vec::new(),
            t_stroke: None,
            v_at_stroke: None,
            t_release: None,
            v_release: None,
            v_motor_peak: 0.0,
            delta_max: 0.0,
        };
        let dt = scan_step(&p);
        let mut seg = Segment {
            t0: 0.0,
            s0: State::default(),
            contact: true,
            motor: Motor::Driving,
        };
        for _ in 0..10_000 {
            th.segments.push(seg);
            let next = th.next_event(&seg, horizon, dt, refine);
            let t_end = next.map_or(horizon, |(t, _)| t);
            th.track_peaks(&seg, t_end, dt);
            let Some((t, ev)) = next else { break };
            let mut s = seg.state(&p, t);
            th.events.push((t, ev));
            match ev {
                Event::Stroke => {
                    th.t_stroke = Some(t);
                    th.v_at_stroke = Some(s.v_l);
                    s.x_m = p.l_motor;
                    s.v_m = 0.0;
                    seg.motor = Motor::Stopped;
                    // The motor velocity jumps to zero, and with it the damper force.
                    if seg.contact && s.spring_force(&p) <= 0.0 {
                        th.events.push((t, Event::Release));
                        th.release(&mut seg, t, &s);
                    }
                }
                Event::VelocityLimit => {
                    s.v_m = p.v_max;
                    seg.motor = match limit {
                        VelocityLimit::Coast => Motor::Coasting,
                        _ => Motor::Sliding,
                    };
                }
                Event::SlidingExit => seg.motor = Motor::Driving,
                Event::Release => th.release(&mut seg, t, &s),
            }
            seg.t0 = t;
            seg.s0 = s;
            if !seg.contact && seg.motor == Motor::Stopped {
                th.segments.push(seg);
                break;
            }
        }
        th
    }

    /// The paper's default horizon and refinement.
    pub fn new(p: Params, limit: VelocityLimit) -> Throw {
        Throw::compute(p, limit, default_horizon(&p), Refine::Illinois)
    }

    fn release(&mut self, seg: &mut Segment, t: f64, s: &State) {
        self.t_release = Some(t);
        self.v_release = Some(s.v_l);
        seg.contact = false;
    }

    /// The earliest phase change of `seg` before `horizon`.
    fn next_event(
        &self,
        seg: &Segment,
        horizon: f64,
        dt: f64,
        refine: Refine,
    ) -> Option<(f64, Event)> {
        let p = &self.params;
        let mut best: Option<(f64, Event)> = None;
        let mut consider = |g: &dyn Fn(f64) -> f64, ev: Event| {
            if let Some(t) = first_up_crossing(g, seg.t0, horizon, dt, refine)
                && best.is_none_or(|(tb, _)| t < tb)
            {
                best = Some((t, ev));
            }
        };
        if seg.motor != Motor::Stopped {
            consider(&|t| seg.state(p, t).x_m - p.l_motor, Event::Stroke);
        }
        if seg.motor == Motor::Driving && self.limit != VelocityLimit::None {
            consider(&|t| seg.state(p, t).v_m - p.v_max, Event::VelocityLimit);
        }
        if seg.contact {
            if seg.motor == Motor::Sliding {
                consider(&|t| seg.contact_force(p, t) - p.force, Event::SlidingExit);
            }
            consider(&|t| -seg.contact_force(p, t), Event::Release);
        }
        best
    }

    /// Updates the peak motor velocity and compression over `[seg.t0, t_end]`.
    fn track_peaks(&mut self, seg: &Segment, t_end: f64, dt: f64) {
        let p = &self.params;
        let mut times = vec![seg.t0, t_end];
        if !t_end.is_finite() {
            return;
        }
        if matches!(seg.motor, Motor::Driving | Motor::Coasting) {
            times.extend(all_up_crossings(
                &|t| -seg.motor_acceleration(p, t),
                seg.t0,
                t_end,
                dt,
            ));
        }
        for &t in &times {
            self.v_motor_peak = self.v_motor_peak.max(seg.state(p, t).v_m);
        }
        if seg.contact {
            let mut times = vec![seg.t0, t_end];
            times.extend(all_up_crossings(
                &|t| -seg.state(p, t).delta_dot(),
                seg.t0,
                t_end,
                dt,
            ));
            for t in times {
                self.delta_max = self.delta_max.max(seg.state(p, t).delta());
            }
        }
    }

    /// The segment in force at `t` (the later one at a phase change).
    pub fn segment_at(&self, t: f64) -> &Segment {
        let i = self.segments.partition_point(|s| s.t0 <= t);
        &self.segments[i.saturating_sub(1).min(self.segments.len() - 1)]
    }

    /// The state at `t`.
    pub fn state_at(&self, t: f64) -> State {
        self.segment_at(t).state(&self.params, t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analytic::PushFromRest;

    #[test]
    fn scenario_a_strokes_then_releases() {
        for (k, b) in [(2000.0, 0.0), (500.0, 50.0), (100.0, 50.0), (20000.0, 0.0)] {
            let p = Params::paper(k, b);
            let th = Throw::new(p, VelocityLimit::None);
            let t_f = PushFromRest::new(p).stroke_time().unwrap();
            assert!((th.t_stroke.unwrap() - t_f).abs() < 1e-14, "k {k} B {b}");
            assert!((th.v_at_stroke.unwrap() - PushFromRest::new(p).v_l(t_f)).abs() < 1e-12);
            let t_r = th.t_release.unwrap();
            assert!(t_r >= t_f);
            assert_eq!(th.events[0].1, Event::Stroke);
            assert_eq!(th.events.last().unwrap().1, Event::Release);
            // After release the load flies at the release velocity.
            let later = th.state_at(t_r + 1.0);
            assert_eq!(later.v_l, th.v_release.unwrap());
            // Energy: the load can never get more than the motor's work F l_motor.
            let v = th.v_release.unwrap();
            assert!(0.5 * p.m_l * v * v <= p.force * p.l_motor * (1.0 + 1e-12));
        }
    }

    #[test]
    fn bisection_reference_agrees_with_default_refinement() {
        for limit in [
            VelocityLimit::None,
            VelocityLimit::Sliding,
            VelocityLimit::Coast,
        ] {
            for (k, b) in [(2000.0, 0.0), (500.0, 50.0), (100.0, 50.0)] {
                let p = Params::paper(k, b);
                let h = default_horizon(&p);
                let a = Throw::compute(p, limit, h, Refine::Illinois);
                let r = Throw::compute(p, limit, h, Refine::Bisection);
                assert_eq!(a.events.len(), r.events.len());
                for ((ta, ea), (tr, er)) in a.events.iter().zip(&r.events) {
                    assert_eq!(ea, er);
                    assert!(
                        (ta - tr).abs() <= 4.0 * f64::EPSILON * ta.abs(),
                        "{ta} {tr}"
                    );
                }
                let (va, vr) = (a.v_release.unwrap(), r.v_release.unwrap());
                assert!((va - vr).abs() <= 1e-12 * vr.abs());
            }
        }
    }
}

//! Closed forms of the two-mass thrower (Vejdani & Hurst, "Optimal Passive Dynamics for
//! Physical Interaction: Throwing a Mass"), with the paper's errata corrected.
//!
//! Equations of motion (eq. 1-4), with the compression `delta = x_m - x_l` and the contact force
//! on the load `F_c = k delta + B delta'`:
//!
//! ```text
//! m_l x_l'' = F_c,        m_m x_m'' = F_m - F_c
//! ```
//!
//! Modal form (eq. 5-12): `mu = m_l/m_m`, mode shapes (1, 1) and (1, -mu), rigid motion
//! `(m_l + m_m) z1'' = F_m` (eq. 7), relative motion `m_e z2'' + B_e z2' + k_e z2 = -mu F_m`
//! (eq. 8) with `m_e = m_l (1 + mu)`, `B_e = B (1 + mu)^2`, `k_e = k (1 + mu)^2`, and
//! `delta = -(1 + mu) z2`. The relative equation is the same as
//! `delta'' + 2 zeta w_e delta' + w_e^2 delta = F_m/m_m`.
//!
//! Errata (each shown by a test against an independent numerical integration):
//! - eq. 16: `w_e = sqrt(k (1 + mu)/m_l)`; the printed form lacks the square root.
//! - eq. 14: `z2 = -mu F/k_e (1 - A)`; the printed extra factor `1/(1 + mu)` is wrong.
//! - eq. 19: the peak spring compression is
//!   `mu F/((1 + mu) k) (1 + exp(-zeta pi/sqrt(1 - zeta^2)))` for `zeta < 1` (the printed form
//!   is the peak of `|z2|`, off by `1 + mu`, and drops `sqrt(1 - zeta^2)`); for `zeta >= 1` the
//!   compression rises to the static value `mu F/((1 + mu) k)` without overshoot.
//! - eq. 15/18/20-25 hold for `zeta >= 1` too once `sin(w_d t)/w_d` and `cos(w_d t)` are read as
//!   entire functions of `w_d^2 = w_e^2 (1 - zeta^2)` (hyperbolic when overdamped);
//!   [`Oscillator`] evaluates them that way, accurately through `zeta = 1`.

use crate::oscillator::Oscillator;
use crate::roots::{Refine, first_up_crossing};
use fmu::math::PortableMath as _;

/// Physical parameters of one throw. `force` is the motor force applied while pushing
/// (`F_max` times the throttle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Motor/transmission mass, kg.
    pub m_m: f64,
    /// Load mass, kg.
    pub m_l: f64,
    /// Spring stiffness, N/m.
    pub k: f64,
    /// Damping, N s/m.
    pub b: f64,
    /// Motor force while pushing, N.
    pub force: f64,
    /// Motor velocity limit, m/s (used only by the velocity-limited scenarios).
    pub v_max: f64,
    /// Motor stroke, m.
    pub l_motor: f64,
    /// Allowed spring compression, m (a design check, not a stop).
    pub l_spring: f64,
}

impl Params {
    /// The paper's Section V values with the given spring and damper.
    pub fn paper(k: f64, b: f64) -> Self {
        Params {
            m_m: 5.0,
            m_l: 10.0,
            k,
            b,
            force: 1000.0,
            v_max: 5.0,
            l_motor: 1.0,
            l_spring: 1.0,
        }
    }

    /// Total mass `m_l + m_m`.
    pub fn total_mass(&self) -> f64 {
        self.m_l + self.m_m
    }

    /// Reduced mass `m_l m_m/(m_l + m_m)` of the relative motion.
    pub fn reduced_mass(&self) -> f64 {
        self.m_l * self.m_m / self.total_mass()
    }

    /// Modal quantities (eq. 9-12, 16-18 corrected).
    pub fn modal(&self) -> Modal {
        let mu = self.m_l / self.m_m;
        let m_e = self.m_l * (1.0 + mu);
        let k_e = self.k * (1.0 + mu).powi(2);
        let b_e = self.b * (1.0 + mu).powi(2);
        let w_e = (self.k * (1.0 + mu) / self.m_l).sqrt();
        let zeta = b_e / (2.0 * m_e * w_e);
        Modal {
            mu,
            m_e,
            k_e,
            b_e,
            w_e,
            zeta,
        }
    }

    /// The relative motion `delta` as an oscillator: `w2 = k/m_r`, `a = B/(2 m_r)`.
    pub fn relative(&self) -> Oscillator {
        let m_r = self.reduced_mass();
        Oscillator {
            w2: self.k / m_r,
            a: self.b / (2.0 * m_r),
        }
    }

    /// The load alone on the spring-damper (motor stopped, or moving at constant speed).
    pub fn load_alone(&self) -> Oscillator {
        Oscillator {
            w2: self.k / self.m_l,
            a: self.b / (2.0 * self.m_l),
        }
    }

    /// Static compression under a constant push: `mu F/((1 + mu) k) = m_l F/((m_l + m_m) k)`.
    pub fn static_compression(&self) -> f64 {
        self.m_l * self.force / (self.total_mass() * self.k)
    }

    /// Rigid-connection release velocity `sqrt(2 F l_motor/(m_l + m_m))` (Fig. 5 dashed line):
    /// load and motor accelerate together over the whole stroke.
    pub fn rigid_velocity(&self) -> f64 {
        (2.0 * self.force * self.l_motor / self.total_mass()).sqrt()
    }

    /// Duration of the rigid stroke `sqrt(2 l_motor (m_l + m_m)/F)`; an upper bound of the
    /// elastic stroke time (the compression under push from rest is never negative).
    pub fn rigid_stroke_time(&self) -> f64 {
        (2.0 * self.l_motor * self.total_mass() / self.force).sqrt()
    }

    /// Peak spring compression under a constant push from rest (eq. 19, corrected). For
    /// `zeta >= 1` this is the supremum (the static value, approached but not overshot).
    pub fn peak_compression(&self) -> f64 {
        let zeta = self.modal().zeta;
        let overshoot = if zeta < 1.0 {
            (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp_p()
        } else {
            0.0
        };
        self.static_compression() * (1.0 + overshoot)
    }

    /// Eq. 19 exactly as printed: `mu F/((1 + mu)^2 k) (1 + exp(-zeta pi))`, kept to show the
    /// erratum in tests.
    pub fn peak_compression_as_printed(&self) -> f64 {
        let m = self.modal();
        m.mu * self.force / ((1.0 + m.mu).powi(2) * self.k)
            * (1.0 + (-m.zeta * std::f64::consts::PI).exp_p())
    }
}

/// Modal quantities of eq. 9-12 and 16-18.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Modal {
    /// Mass ratio `m_l/m_m` (eq. 12).
    pub mu: f64,
    /// `m_l (1 + mu)` (eq. 9).
    pub m_e: f64,
    /// `k (1 + mu)^2` (eq. 11).
    pub k_e: f64,
    /// `B (1 + mu)^2` (eq. 10).
    pub b_e: f64,
    /// Natural frequency `sqrt(k (1 + mu)/m_l)` (eq. 16 corrected), rad/s.
    pub w_e: f64,
    /// Damping ratio `B_e/(2 m_e w_e)` (eq. 17).
    pub zeta: f64,
}

impl Modal {
    /// Damped frequency `w_e sqrt(1 - zeta^2)` (eq. 18); `None` when `zeta >= 1`.
    pub fn w_d(&self) -> Option<f64> {
        (self.zeta < 1.0).then(|| self.w_e * (1.0 - self.zeta * self.zeta).sqrt())
    }
}

/// Positions and velocities of both masses.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    pub x_l: f64,
    pub v_l: f64,
    pub x_m: f64,
    pub v_m: f64,
}

impl State {
    /// Spring compression `x_m - x_l`.
    pub fn delta(&self) -> f64 {
        self.x_m - self.x_l
    }
    /// Compression rate `v_m - v_l`.
    pub fn delta_dot(&self) -> f64 {
        self.v_m - self.v_l
    }
    /// Spring-damper force `k delta + B delta'` (the contact force while in contact).
    pub fn spring_force(&self, p: &Params) -> f64 {
        p.k * self.delta() + p.b * self.delta_dot()
    }
}

/// The push from rest under the constant force `p.force`: the paper's eq. 13-25, corrected.
#[derive(Debug, Clone, Copy)]
pub struct PushFromRest {
    p: Params,
    osc: Oscillator,
}

impl PushFromRest {
    pub fn new(p: Params) -> Self {
        PushFromRest {
            p,
            osc: p.relative(),
        }
    }

    /// Rigid-body coordinate, eq. 13: `F t^2/(2 (m_l + m_m))`.
    pub fn z1(&self, t: f64) -> f64 {
        self.p.force * t * t / (2.0 * self.p.total_mass())
    }

    /// Eq. 15/24 generalised to every damping ratio: the free response to a unit displacement.
    pub fn a(&self, t: f64) -> f64 {
        self.osc.basis(t).g
    }

    /// Relative coordinate, eq. 14 corrected: `-mu F/k_e (1 - A(t))`.
    pub fn z2(&self, t: f64) -> f64 {
        let m = self.p.modal();
        -m.mu * self.p.force / m.k_e * (1.0 - self.a(t))
    }

    /// Load velocity, eq. 20: `F/(m_l + m_m) (t - e^{-zeta w_e t} sin(w_d t)/w_d)`.
    pub fn v_l(&self, t: f64) -> f64 {
        self.p.force / self.p.total_mass() * (t - self.osc.basis(t).s)
    }

    /// Motor velocity, eq. 21: `F/(m_l + m_m) (t + mu e^{-zeta w_e t} sin(w_d t)/w_d)`.
    pub fn v_m(&self, t: f64) -> f64 {
        let mu = self.p.m_l / self.p.m_m;
        self.p.force / self.p.total_mass() * (t + mu * self.osc.basis(t).s)
    }

    /// Load position, eq. 22: `F/(m_l + m_m) (t^2/2 - (1 - A)/w_e^2)`.
    pub fn x_l(&self, t: f64) -> f64 {
        self.p.force / self.p.total_mass() * (0.5 * t * t - (1.0 - self.a(t)) / self.osc.w2)
    }

    /// Motor position, eq. 23: `F/(m_l + m_m) (t^2/2 + mu (1 - A)/w_e^2)`.
    pub fn x_m(&self, t: f64) -> f64 {
        let mu = self.p.m_l / self.p.m_m;
        self.p.force / self.p.total_mass() * (0.5 * t * t + mu * (1.0 - self.a(t)) / self.osc.w2)
    }

    /// Spring compression `mu F/((1 + mu) k) (1 - A(t))`.
    pub fn delta(&self, t: f64) -> f64 {
        self.p.static_compression() * (1.0 - self.a(t))
    }

    /// Contact force `k delta + B delta'`, never negative (eq. 14 and Fig. 4).
    pub fn contact_force(&self, t: f64) -> f64 {
        self.state(t).spring_force(&self.p)
    }

    /// The full state at `t`.
    pub fn state(&self, t: f64) -> State {
        State {
            x_l: self.x_l(t),
            v_l: self.v_l(t),
            x_m: self.x_m(t),
            v_m: self.v_m(t),
        }
    }

    /// Eq. 25 solved for the stroke time `t_f` (`x_m(t_f) = l_motor`), with the given refinement.
    /// The root is bracketed in `(0, rigid stroke time]`, scanning finer than the oscillation.
    pub fn stroke_time_with(&self, refine: Refine) -> Option<f64> {
        let t_max = self.p.rigid_stroke_time();
        let period = 2.0 * std::f64::consts::PI / self.osc.w2.sqrt();
        let dt = (period / 64.0).min(t_max / 64.0);
        let l = self.p.l_motor;
        // Tiny margin: at t_max, x_m >= l holds exactly but rounding may put it an ulp below.
        first_up_crossing(|t| self.x_m(t) - l, 0.0, t_max * (1.0 + 1e-12), dt, refine)
    }

    /// Eq. 25 solved for `t_f`.
    pub fn stroke_time(&self) -> Option<f64> {
        self.stroke_time_with(Refine::Illinois)
    }
}

/// Push phase from an arbitrary state: constant motor force `force` on the motor mass, both
/// masses coupled by the spring-damper. Centre of mass in uniform acceleration, compression as
/// a forced [`Oscillator`]. `force = 0` is the coasting motor.
pub fn push(p: &Params, s0: &State, force: f64, t: f64) -> State {
    let m = p.total_mass();
    let x_c0 = (p.m_l * s0.x_l + p.m_m * s0.x_m) / m;
    let v_c0 = (p.m_l * s0.v_l + p.m_m * s0.v_m) / m;
    let x_c = x_c0 + v_c0 * t + 0.5 * force / m * t * t;
    let v_c = v_c0 + force / m * t;
    let (d, dd) = p
        .relative()
        .response(s0.delta(), s0.delta_dot(), force / p.m_m, t);
    State {
        x_l: x_c - p.m_m / m * d,
        v_l: v_c - p.m_m / m * dd,
        x_m: x_c + p.m_l / m * d,
        v_m: v_c + p.m_l / m * dd,
    }
}

/// Motor-stopped phase: the load on the spring-damper anchored at the motor's position
/// (`l_motor` after a full stroke), from an arbitrary load state. The motor velocity is zero.
pub fn stopped(p: &Params, s0: &State, t: f64) -> State {
    let (d, dd) = p.load_alone().response(s0.delta(), -s0.v_l, 0.0, t);
    State {
        x_l: s0.x_m - d,
        v_l: -dd,
        x_m: s0.x_m,
        v_m: 0.0,
    }
}

/// Velocity-limited sliding phase: the motor holds `v_base` (the base of the spring-damper moves
/// uniformly), the load rides on the spring-damper, from an arbitrary load state.
pub fn sliding(p: &Params, s0: &State, v_base: f64, t: f64) -> State {
    let (d, dd) = p.load_alone().response(s0.delta(), v_base - s0.v_l, 0.0, t);
    let x_m = s0.x_m + v_base * t;
    State {
        x_l: x_m - d,
        v_l: v_base - dd,
        x_m,
        v_m: v_base,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::{Dynamics, integrate};

    /// (k, B) covering B = 0, underdamped, critically damped and overdamped with the paper's
    /// masses (zeta = B/(2 sqrt(k m_r)), m_r = 10/3 kg).
    pub(crate) fn cases() -> Vec<(f64, f64, &'static str)> {
        let m_r: f64 = 10.0 / 3.0;
        let k_crit = 2000.0;
        let b_crit = 2.0 * (k_crit * m_r).sqrt();
        vec![
            (2000.0, 0.0, "B = 0"),
            (500.0, 50.0, "underdamped"),
            (k_crit, b_crit, "critically damped"),
            (100.0, 50.0, "overdamped (B = 50, k < 187.5)"),
            (20000.0, 0.0, "stiff, B = 0"),
        ]
    }

    fn rel(a: f64, b: f64, scale: f64) -> f64 {
        (a - b).abs() / scale
    }

    #[test]
    fn modal_quantities() {
        let p = Params::paper(1000.0, 50.0);
        let m = p.modal();
        assert_eq!(m.mu, 2.0);
        assert_eq!(m.m_e, 30.0);
        assert_eq!(m.k_e, 9000.0);
        assert_eq!(m.b_e, 450.0);
        assert!((m.w_e - 300.0f64.sqrt()).abs() < 1e-12);
        // zeta from eq. 17 equals B/(2 sqrt(k m_r)) of the relative oscillator.
        assert!((m.zeta - p.relative().zeta()).abs() < 1e-15);
        // Overdamped for B = 50 below k = 187.5 N/m.
        assert!(Params::paper(187.4, 50.0).modal().zeta > 1.0);
        assert!(Params::paper(187.6, 50.0).modal().zeta < 1.0);
        assert!(Params::paper(187.6, 50.0).modal().w_d().is_some());
        assert!(Params::paper(187.4, 50.0).modal().w_d().is_none());
    }

    #[test]
    fn push_from_rest_matches_integration() {
        for (k, b, name) in cases() {
            let p = Params::paper(k, b);
            let closed = PushFromRest::new(p);
            let t_end = p.rigid_stroke_time();
            let n = 200_000;
            let traj = integrate(Dynamics::push(&p, p.force), State::default(), t_end, n, 10);
            for (t, s) in traj {
                let c = closed.state(t);
                let vs = p.rigid_velocity();
                let xs = p.l_motor;
                assert!(
                    rel(c.x_l, s.x_l, xs) < 1e-10,
                    "{name} t {t}: x_l {} {}",
                    c.x_l,
                    s.x_l
                );
                assert!(rel(c.x_m, s.x_m, xs) < 1e-10, "{name} t {t}: x_m");
                assert!(
                    rel(c.v_l, s.v_l, vs) < 1e-10,
                    "{name} t {t}: v_l {} {}",
                    c.v_l,
                    s.v_l
                );
                assert!(rel(c.v_m, s.v_m, vs) < 1e-10, "{name} t {t}: v_m");
                // The general push from rest agrees with the paper's forms.
                let g = push(&p, &State::default(), p.force, t);
                assert!(rel(g.x_l, c.x_l, xs) < 1e-13 && rel(g.v_m, c.v_m, vs) < 1e-13);
                // Eq. 13/14 decomposition: x_l = z1 + z2, x_m = z1 - mu z2.
                let mu = p.modal().mu;
                assert!(rel(closed.z1(t) + closed.z2(t), c.x_l, xs) < 1e-13);
                assert!(rel(closed.z1(t) - mu * closed.z2(t), c.x_m, xs) < 1e-13);
                // The contact force under push from rest never goes negative (Fig. 4).
                assert!(
                    closed.contact_force(t) >= -1e-9 * p.force,
                    "{name}: F_c < 0"
                );
            }
        }
    }

    #[test]
    fn later_phases_match_integration_from_arbitrary_states() {
        let s0 = State {
            x_l: 0.6,
            v_l: 7.0,
            x_m: 0.75,
            v_m: 4.0,
        };
        for (k, b, name) in cases() {
            let p = Params::paper(k, b);
            let t_end = 0.2;
            let n = 100_000;
            for (dynamics, label) in [
                (Dynamics::push(&p, 300.0), "push"),
                (Dynamics::push(&p, 0.0), "coast"),
                (Dynamics::stopped(&p), "stopped"),
                (Dynamics::sliding(&p), "sliding"),
            ] {
                let mut start = s0;
                if label == "stopped" {
                    start.v_m = 0.0;
                }
                let traj = integrate(dynamics, start, t_end, n, 8);
                for (t, s) in traj {
                    let c = match label {
                        "push" => push(&p, &start, 300.0, t),
                        "coast" => push(&p, &start, 0.0, t),
                        "stopped" => stopped(&p, &start, t),
                        _ => sliding(&p, &start, start.v_m, t),
                    };
                    for (x, y, sc) in [
                        (c.x_l, s.x_l, 1.0),
                        (c.x_m, s.x_m, 1.0),
                        (c.v_l, s.v_l, 10.0),
                        (c.v_m, s.v_m, 10.0),
                    ] {
                        assert!(rel(x, y, sc) < 1e-10, "{name} {label} t {t}: {x} vs {y}");
                    }
                }
            }
        }
    }

    #[test]
    fn stroke_time_solves_eq_25() {
        for (k, b, name) in cases() {
            let p = Params::paper(k, b);
            let c = PushFromRest::new(p);
            let t_f = c.stroke_time().unwrap();
            let t_ref = c.stroke_time_with(Refine::Bisection).unwrap();
            assert!(
                (t_f - t_ref).abs() <= 4.0 * f64::EPSILON * t_f,
                "{name}: {t_f} {t_ref}"
            );
            assert!((c.x_m(t_f) - p.l_motor).abs() < 1e-14, "{name}");
            assert!(t_f <= p.rigid_stroke_time());
            // First root: x_m stays below the stroke before t_f (checked on a fine grid).
            for i in 0..1000 {
                assert!(c.x_m(t_f * i as f64 / 1000.0) < p.l_motor);
            }
        }
    }

    #[test]
    fn erratum_eq16_natural_frequency_needs_the_square_root() {
        // B = 0: the compression returns to zero (a touch) after one period 2 pi/w_e.
        let p = Params::paper(1000.0, 0.0);
        let m = p.modal();
        let w_printed = p.k * (1.0 + m.mu) / p.m_l;
        let period = 2.0 * std::f64::consts::PI / m.w_e;
        let n = 400_000;
        let traj = integrate(
            Dynamics::push(&p, p.force),
            State::default(),
            1.5 * period,
            n,
            n,
        );
        // The integrated compression's first return to (near) zero after its peak.
        let (t_touch, _) = traj
            .iter()
            .filter(|(t, _)| *t > 0.5 * period)
            .map(|(t, s)| (*t, s.delta()))
            .fold(
                (0.0, f64::INFINITY),
                |acc, x| if x.1 < acc.1 { x } else { acc },
            );
        assert!(
            (t_touch - period).abs() < 2.0 * 1.5 * period / n as f64,
            "{t_touch} vs {period}"
        );
        let period_printed = 2.0 * std::f64::consts::PI / w_printed;
        assert!(
            (t_touch - period_printed).abs() > 0.5 * period,
            "printed eq. 16 would agree"
        );
    }

    #[test]
    fn erratum_eq14_has_no_extra_factor() {
        for (k, b, name) in cases() {
            let p = Params::paper(k, b);
            let m = p.modal();
            let c = PushFromRest::new(p);
            let t = 0.05;
            let s = integrate(Dynamics::push(&p, p.force), State::default(), t, 50_000, 1)[0].1;
            // z2 from the mode shapes: x_l - x_m = (1 + mu) z2.
            let z2 = (s.x_l - s.x_m) / (1.0 + m.mu);
            let corrected = -m.mu * p.force / m.k_e * (1.0 - c.a(t));
            let printed = corrected / (1.0 + m.mu);
            assert!(
                rel(corrected, z2, z2.abs()) < 1e-9,
                "{name}: {corrected} vs {z2}"
            );
            assert!(
                rel(printed, z2, z2.abs()) > 0.5,
                "{name}: printed eq. 14 would agree"
            );
        }
    }

    #[test]
    fn erratum_eq19_peak_compression() {
        for (k, b, name) in cases() {
            let p = Params::paper(k, b);
            let t_end = 4.0 * 2.0 * std::f64::consts::PI / p.modal().w_e;
            let n = 400_000;
            let traj = integrate(Dynamics::push(&p, p.force), State::default(), t_end, n, n);
            let peak = traj.iter().map(|(_, s)| s.delta()).fold(0.0, f64::max);
            let expect = p.peak_compression();
            if p.modal().zeta < 1.0 {
                // Sampled maximum: within the grid's quadratic error of the true peak.
                assert!(
                    rel(peak, expect, expect) < 1e-7,
                    "{name}: {peak} vs {expect}"
                );
            } else {
                // No overshoot: approaches the static compression from below.
                assert!(peak <= expect * (1.0 + 1e-12), "{name}: {peak} vs {expect}");
                assert!(
                    rel(peak, expect, expect) < 1e-4,
                    "{name}: {peak} vs {expect}"
                );
            }
            let printed = p.peak_compression_as_printed();
            assert!(
                rel(printed, peak, peak) > 0.3,
                "{name}: printed eq. 19 would agree"
            );
        }
    }
}

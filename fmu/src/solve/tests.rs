//! Engine tests on small models with closed-form solutions.

use super::{Advance, Engine};
use crate::math::PortableMath as _;
use crate::model::{Capabilities, Context, DefaultExperiment, Model, ModelInfo, ModelResult, Var};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

const fn info(name: &'static str) -> ModelInfo {
    ModelInfo {
        name,
        description: "solver test model",
        author: "",
        version: "0",
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            tolerance: 1e-6,
            step_size: 1e-3,
        },
        capabilities: Capabilities::DEFAULT,
    }
}

/// `x'' + c x' + k x = u`, indicator `x - level`; records every state event.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Osc {
    x: [f64; 2],
    k: f64,
    c: f64,
    u: f64,
    level: f64,
    /// Use the DOPRI5 path instead of exact propagation.
    nonlinear: bool,
    events: Vec<f64>,
}

impl Osc {
    fn new(k: f64, c: f64, u: f64, x: [f64; 2], level: f64, nonlinear: bool) -> Self {
        Osc {
            x,
            k,
            c,
            u,
            level,
            nonlinear,
            events: Vec::new(),
        }
    }

    /// Closed form (underdamped) from `x0` at time `t`.
    fn exact(&self, x0: [f64; 2], t: f64) -> [f64; 2] {
        let xe = self.u / self.k;
        let s = self.c / 2.0;
        let wd = (self.k - s * s).sqrt();
        let (y0, v0) = (x0[0] - xe, x0[1]);
        let bb = (v0 + s * y0) / wd;
        let (sn, cs) = (wd * t).sin_cos_p();
        let e = (-s * t).exp_p();
        [
            xe + e * (y0 * cs + bb * sn),
            e * (v0 * cs + (-s * bb - wd * y0) * sn),
        ]
    }
}

impl Model for Osc {
    const INFO: ModelInfo = info("Osc");
    const N_STATES: usize = 2;
    const N_EVENT_INDICATORS: usize = 1;
    fn variables() -> Vec<Var<Self>> {
        Vec::new()
    }
    fn initialize(&mut self, _: &mut Context) -> ModelResult {
        Ok(())
    }
    fn states(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x);
    }
    fn set_states(&mut self, x: &[f64]) {
        self.x.copy_from_slice(x);
    }
    fn derivatives(&self, _: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -self.k * x[0] - self.c * x[1] + self.u;
    }
    fn linear(&self, a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
        if self.nonlinear {
            return false;
        }
        a[(0, 1)] = 1.0;
        a[(1, 0)] = -self.k;
        a[(1, 1)] = -self.c;
        b[1] = self.u;
        true
    }
    fn event_indicators(&self, _: f64, x: &[f64], z: &mut [f64]) {
        z[0] = x[0] - self.level;
    }
    fn event(&mut self, t: f64, crossed: &[bool], _: &mut Context) -> ModelResult {
        assert!(crossed[0]);
        self.events.push(t);
        Ok(())
    }
    fn outputs(&mut self, _: f64) {}
}

/// A mass under gravity, indicator `h - level`; bounces (v -> -e v) when falling through 0
/// if `bounce`. Records `(t, v)` of every state event.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Ball {
    h: f64,
    v: f64,
    g: f64,
    e: f64,
    level: f64,
    bounce: bool,
    nonlinear: bool,
    events: Vec<(f64, f64)>,
}

impl Model for Ball {
    const INFO: ModelInfo = info("Ball");
    const N_STATES: usize = 2;
    const N_EVENT_INDICATORS: usize = 1;
    fn variables() -> Vec<Var<Self>> {
        Vec::new()
    }
    fn initialize(&mut self, _: &mut Context) -> ModelResult {
        Ok(())
    }
    fn states(&self, x: &mut [f64]) {
        x[0] = self.h;
        x[1] = self.v;
    }
    fn set_states(&mut self, x: &[f64]) {
        self.h = x[0];
        self.v = x[1];
    }
    fn derivatives(&self, _: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -self.g;
    }
    fn linear(&self, a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
        a[(0, 1)] = 1.0;
        b[1] = -self.g;
        !self.nonlinear
    }
    fn event_indicators(&self, _: f64, x: &[f64], z: &mut [f64]) {
        z[0] = x[0] - self.level;
    }
    fn event(&mut self, t: f64, _: &[bool], _: &mut Context) -> ModelResult {
        self.events.push((t, self.v));
        if self.bounce && self.v < 0.0 {
            self.v *= -self.e;
        }
        Ok(())
    }
    fn outputs(&mut self, _: f64) {}
}

/// `x' = u` with `u` toggled between +1 and -1 by time events every `period`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Toggle {
    x: f64,
    u: f64,
    period: f64,
    nonlinear: bool,
    events: Vec<f64>,
}

impl Model for Toggle {
    const INFO: ModelInfo = info("Toggle");
    const N_STATES: usize = 1;
    fn variables() -> Vec<Var<Self>> {
        Vec::new()
    }
    fn initialize(&mut self, _: &mut Context) -> ModelResult {
        Ok(())
    }
    fn states(&self, x: &mut [f64]) {
        x[0] = self.x;
    }
    fn set_states(&mut self, x: &[f64]) {
        self.x = x[0];
    }
    fn derivatives(&self, _: f64, _: &[f64], dx: &mut [f64]) {
        dx[0] = self.u;
    }
    fn linear(&self, _: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
        b[0] = self.u;
        !self.nonlinear
    }
    fn next_time_event(&self, t: f64) -> Option<f64> {
        let k = (t / self.period).floor() + 1.0;
        let te = k * self.period;
        Some(if te > t { te } else { te + self.period })
    }
    fn time_event(&mut self, t: f64, _: &mut Context) -> ModelResult {
        self.events.push(t);
        self.u = -self.u;
        Ok(())
    }
    fn outputs(&mut self, _: f64) {}
}

fn run<M: Model>(model: &mut M, engine: &mut Engine, t0: f64, t1: f64, dt: f64, tol: f64) {
    let mut ctx = Context::discard();
    let n = ((t1 - t0) / dt).round() as usize;
    let mut t = t0;
    for i in 1..=n {
        let t_end = if i == n { t1 } else { t0 + i as f64 * dt };
        let r = engine
            .advance(model, t, t_end, tol, false, &mut ctx)
            .unwrap();
        assert_eq!(r.time, t_end);
        t = t_end;
    }
}

#[test]
fn damped_oscillator_exact_in_one_step_and_in_many() {
    let x0 = [0.2, -1.0];
    let proto = Osc::new(4.0 * PI * PI, 0.3, 1.5, x0, 1e9, false);
    let t1 = 3.7;
    let want = proto.exact(x0, t1);

    let mut one = proto.clone();
    run(&mut one, &mut Engine::new::<Osc>(), 0.0, t1, t1, 1e-6);
    let mut many = proto.clone();
    run(
        &mut many,
        &mut Engine::new::<Osc>(),
        0.0,
        t1,
        t1 / 1000.0,
        1e-6,
    );
    let mut split = proto.clone();
    run(&mut split, &mut Engine::new::<Osc>(), 0.0, t1, 0.37, 1e-6);

    for (name, m) in [("one", &one), ("many", &many), ("split", &split)] {
        let err = (m.x[0] - want[0]).abs().max((m.x[1] - want[1]).abs() / 6.0);
        println!("{name}: error {err:e}");
        assert!(err < 1e-13, "{name}: {:?} vs {want:?} ({err:e})", m.x);
    }
    assert!((one.x[0] - many.x[0]).abs() < 1e-12);
    assert!((one.x[1] - split.x[1]).abs() < 1e-12);
}

/// Crossing times of `cos(w t) = level` in `(0, t1]`.
fn cos_crossings(w: f64, level: f64, t1: f64) -> Vec<f64> {
    let a = level.acos_p();
    let mut out = Vec::new();
    for j in 0..1000 {
        let base = 2.0 * PI * f64::from(j);
        for t in [(base + a) / w, (base + 2.0 * PI - a) / w] {
            if t <= t1 {
                out.push(t);
            }
        }
    }
    out
}

fn check_crossings(nonlinear: bool, tol: f64, accuracy: f64) {
    let w = 2.0;
    let t1 = 10.0;
    let want = cos_crossings(w, 0.3, t1);
    for dt in [1e-3, 0.01, 0.37, 2.0, 10.0] {
        let mut m = Osc::new(w * w, 0.0, 0.0, [1.0, 0.0], 0.3, nonlinear);
        let mut e = Engine::new::<Osc>();
        run(&mut m, &mut e, 0.0, t1, dt, tol);
        assert_eq!(m.events.len(), want.len(), "dt {dt}: {:?}", m.events);
        let worst = m
            .events
            .iter()
            .zip(&want)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!("nonlinear {nonlinear} dt {dt}: worst event time error {worst:e}");
        assert!(worst < accuracy, "dt {dt}: {worst:e}");
        let end = m.exact([1.0, 0.0], t1);
        assert!((m.x[0] - end[0]).abs() < 1e3 * accuracy, "dt {dt}");
    }
}

#[test]
fn threshold_crossings_located_on_the_exact_path() {
    // dt = 2 and 10 hold several crossings per step, including pairs around a maximum.
    check_crossings(false, 1e-6, 1e-12);
}

#[test]
fn threshold_crossings_located_with_dopri() {
    check_crossings(true, 1e-10, 1e-9);
}

fn ball_bounces(nonlinear: bool, dt: f64, tol: f64) -> Vec<f64> {
    let mut b = Ball {
        h: 1.0,
        g: 9.81,
        e: 0.8,
        bounce: true,
        nonlinear,
        ..Ball::default()
    };
    run(&mut b, &mut Engine::new::<Ball>(), 0.0, 3.0, dt, tol);
    // Upward touches right after a bounce are reported too; keep the falling impacts.
    b.events
        .iter()
        .filter(|(_, v)| *v < 0.0)
        .map(|(t, _)| *t)
        .collect()
}

fn ball_exact(t1: f64) -> Vec<f64> {
    let (g, e) = (9.81_f64, 0.8);
    let mut t = (2.0 / g).sqrt();
    let mut v = g * t;
    let mut out = Vec::new();
    while t <= t1 {
        out.push(t);
        v *= e;
        t += 2.0 * v / g;
    }
    out
}

#[test]
fn bouncing_ball_impacts_at_several_step_sizes() {
    let want = ball_exact(3.0);
    assert!(want.len() >= 5);
    for (nonlinear, tol, acc) in [(false, 1e-6, 1e-12), (true, 1e-10, 1e-9)] {
        for dt in [1e-3, 0.01, 0.1, 0.75, 3.0] {
            let got = ball_bounces(nonlinear, dt, tol);
            assert_eq!(
                got.len(),
                want.len(),
                "nonlinear {nonlinear} dt {dt}: {got:?}"
            );
            let worst = got
                .iter()
                .zip(&want)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            println!("ball nonlinear {nonlinear} dt {dt}: worst impact time error {worst:e}");
            assert!(worst < acc, "nonlinear {nonlinear} dt {dt}: {worst:e}");
        }
    }
}

#[test]
fn double_crossing_of_a_thrown_mass_in_one_step() {
    // Thrown up through level 1 and back below it within one step; ρ(A) = 0 here, so only
    // the extremum check can see it.
    let (v0, g) = (5.0, 9.81);
    let mut b = Ball {
        v: v0,
        g,
        level: 1.0,
        ..Ball::default()
    };
    let mut e = Engine::new::<Ball>();
    let r = e
        .advance(&mut b, 0.0, 1.0, 1e-6, false, &mut Context::discard())
        .unwrap();
    assert!(r.event);
    let d = (v0 * v0 - 2.0 * g).sqrt();
    let want = [(v0 - d) / g, (v0 + d) / g];
    assert_eq!(b.events.len(), 2, "{:?}", b.events);
    for (got, want) in b.events.iter().zip(want) {
        assert!((got.0 - want).abs() < 1e-12, "{got:?} vs {want}");
    }
    assert!((b.h - (v0 - 0.5 * g)).abs() < 1e-13);
}

#[test]
fn time_events_are_hit_exactly() {
    for nonlinear in [false, true] {
        for dt in [0.25, 0.1, 1.0, 0.03] {
            let mut m = Toggle {
                u: 1.0,
                period: 0.25,
                nonlinear,
                ..Toggle::default()
            };
            run(&mut m, &mut Engine::new::<Toggle>(), 0.0, 1.0, dt, 1e-8);
            assert_eq!(m.events, vec![0.25, 0.5, 0.75, 1.0], "dt {dt}");
            // Triangle wave: up to 0.25, down to 0, up, down.
            assert!(m.x.abs() < 1e-14, "nonlinear {nonlinear} dt {dt}: {}", m.x);
        }
    }
}

#[test]
fn early_return_stops_at_each_event() {
    for nonlinear in [false, true] {
        let w = 2.0;
        let mut m = Osc::new(w * w, 0.0, 0.0, [1.0, 0.0], 0.3, nonlinear);
        let mut e = Engine::new::<Osc>();
        let mut ctx = Context::discard();
        let want = cos_crossings(w, 0.3, 5.0);
        let mut t = 0.0;
        let mut seen = Vec::new();
        while t < 5.0 {
            let r = e.advance(&mut m, t, 5.0, 1e-10, true, &mut ctx).unwrap();
            if r.event {
                seen.push(r.time);
                // The model holds the states at the event.
                let x = m.exact([1.0, 0.0], r.time);
                assert!((m.x[0] - x[0]).abs() < 1e-8);
            } else {
                assert_eq!(
                    r,
                    Advance {
                        time: 5.0,
                        event: false,
                        exhausted: false
                    }
                );
            }
            t = r.time;
        }
        assert_eq!(seen.len(), want.len());
        for (a, b) in seen.iter().zip(&want) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        assert_eq!(m.events, seen);
    }
}

#[test]
fn time_event_with_early_return() {
    let mut m = Toggle {
        u: 1.0,
        period: 0.25,
        ..Toggle::default()
    };
    let mut e = Engine::new::<Toggle>();
    let r = e
        .advance(&mut m, 0.0, 1.0, 1e-6, true, &mut Context::discard())
        .unwrap();
    assert_eq!(
        r,
        Advance {
            time: 0.25,
            event: true,
            exhausted: false
        }
    );
    assert_eq!(m.x, 0.25);
    assert_eq!(m.u, -1.0);
}

/// Pendulum `θ'' = -sin θ` (nonlinear), indicator θ.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Pendulum {
    x: [f64; 2],
    events: Vec<f64>,
}

impl Model for Pendulum {
    const INFO: ModelInfo = info("Pendulum");
    const N_STATES: usize = 2;
    const N_EVENT_INDICATORS: usize = 1;
    fn variables() -> Vec<Var<Self>> {
        Vec::new()
    }
    fn initialize(&mut self, _: &mut Context) -> ModelResult {
        Ok(())
    }
    fn states(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x);
    }
    fn set_states(&mut self, x: &[f64]) {
        self.x.copy_from_slice(x);
    }
    fn derivatives(&self, _: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -x[0].sin_p();
    }
    fn event_indicators(&self, _: f64, x: &[f64], z: &mut [f64]) {
        z[0] = x[0];
    }
    fn event(&mut self, t: f64, _: &[bool], _: &mut Context) -> ModelResult {
        self.events.push(t);
        Ok(())
    }
    fn outputs(&mut self, _: f64) {}
}

/// The pendulum released at 1 rad, with a fresh engine.
fn swinging() -> (Pendulum, Engine) {
    let m = Pendulum {
        x: [1.0, 0.0],
        events: Vec::new(),
    };
    (m, Engine::new::<Pendulum>())
}

#[test]
fn restored_state_continues_bit_identically() {
    let (mut m, mut e) = swinging();
    run(&mut m, &mut e, 0.0, 1.0, 0.1, 1e-8);
    assert!(e.step_size() > 0.0);
    let saved_model = postcard::to_allocvec(&m).unwrap();
    let saved_engine = postcard::to_allocvec(&e).unwrap();

    run(&mut m, &mut e, 1.0, 10.0, 0.1, 1e-8);
    let mut m2: Pendulum = postcard::from_bytes(&saved_model).unwrap();
    let mut e2: Engine = postcard::from_bytes(&saved_engine).unwrap();
    run(&mut m2, &mut e2, 1.0, 10.0, 0.1, 1e-8);
    assert_eq!(m.x[0].to_bits(), m2.x[0].to_bits());
    assert_eq!(m.x[1].to_bits(), m2.x[1].to_bits());
    assert_eq!(m.events, m2.events);
    assert!(m.events.len() >= 3);
}

/// A call asked to cover an endless horizon stops at its work budget with consistent states,
/// and a following call goes on from there.
#[test]
fn work_budget_stops_an_endless_step_where_it_is() {
    let (mut m, mut e) = swinging();
    let mut ctx = Context::discard();
    let r = e
        .advance(&mut m, 0.0, 1e300, 1e-8, false, &mut ctx)
        .unwrap();
    assert!(r.exhausted, "{r:?}");
    assert!(r.time > 100.0 && r.time < 1e300, "{r:?}");
    assert!(m.x.iter().all(|v| v.is_finite()));
    // Energy 1 - cos(1) is kept by an accurate integration up to where it stopped.
    let energy = 0.5 * m.x[1] * m.x[1] + 1.0 - m.x[0].cos();
    assert!((energy - (1.0 - 1f64.cos())).abs() < 1e-3, "{energy}");
    let events = m.events.len();
    let r2 = e
        .advance(&mut m, r.time, r.time + 10.0, 1e-8, false, &mut ctx)
        .unwrap();
    assert!(!r2.exhausted);
    assert_eq!(r2.time, r.time + 10.0);
    assert!(m.events.len() >= events + 2);
}

/// `x' = ±1`, switching direction at every crossing of `x = 0`: chatters.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Chatter {
    x: f64,
    up: bool,
}

impl Model for Chatter {
    const INFO: ModelInfo = info("Chatter");
    const N_STATES: usize = 1;
    const N_EVENT_INDICATORS: usize = 1;
    fn variables() -> Vec<Var<Self>> {
        Vec::new()
    }
    fn initialize(&mut self, _: &mut Context) -> ModelResult {
        Ok(())
    }
    fn states(&self, x: &mut [f64]) {
        x[0] = self.x;
    }
    fn set_states(&mut self, x: &[f64]) {
        self.x = x[0];
    }
    fn derivatives(&self, _: f64, _: &[f64], dx: &mut [f64]) {
        dx[0] = if self.up { 1.0 } else { -1.0 };
    }
    fn linear(&self, _: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
        b[0] = if self.up { 1.0 } else { -1.0 };
        true
    }
    fn event_indicators(&self, _: f64, x: &[f64], z: &mut [f64]) {
        z[0] = x[0];
    }
    fn event(&mut self, _: f64, _: &[bool], _: &mut Context) -> ModelResult {
        self.up = !self.up;
        Ok(())
    }
    fn outputs(&mut self, _: f64) {}
}

#[test]
fn chattering_is_an_error_not_a_hang() {
    let mut m = Chatter { x: -1.0, up: true };
    let err = Engine::new::<Chatter>()
        .advance(&mut m, 0.0, 2.0, 1e-6, false, &mut Context::discard())
        .unwrap_err();
    assert!(err.contains("events at t = 1"), "{err}");
}

/// `x' = x²` blows up at t = 1 (from x = 1), or `x' = λ x` with huge λ on the exact path.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Blowup {
    x: f64,
    lambda: f64,
}

impl Model for Blowup {
    const INFO: ModelInfo = info("Blowup");
    const N_STATES: usize = 1;
    fn variables() -> Vec<Var<Self>> {
        Vec::new()
    }
    fn initialize(&mut self, _: &mut Context) -> ModelResult {
        Ok(())
    }
    fn states(&self, x: &mut [f64]) {
        x[0] = self.x;
    }
    fn set_states(&mut self, x: &[f64]) {
        self.x = x[0];
    }
    fn derivatives(&self, _: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[0] * x[0];
    }
    fn linear(&self, a: &mut DMatrix<f64>, _: &mut DVector<f64>) -> bool {
        a[(0, 0)] = self.lambda;
        self.lambda != 0.0
    }
    fn outputs(&mut self, _: f64) {}
}

#[test]
fn divergence_is_an_error_naming_the_time() {
    let mut ctx = Context::discard();
    let mut m = Blowup {
        x: 1.0,
        lambda: 0.0,
    };
    let err = Engine::new::<Blowup>()
        .advance(&mut m, 0.0, 2.0, 1e-6, false, &mut ctx)
        .unwrap_err();
    assert!(err.contains("t = "), "{err}");
    let mut m = Blowup {
        x: 1.0,
        lambda: 1000.0,
    };
    let err = Engine::new::<Blowup>()
        .advance(&mut m, 0.0, 2.0, 1e-6, false, &mut ctx)
        .unwrap_err();
    assert!(err.contains("overflow"), "{err}");
    let mut e = Engine::new::<Blowup>();
    assert!(e.advance(&mut m, 1.0, 0.5, 1e-6, false, &mut ctx).is_err());
    assert!(e.advance(&mut m, 0.0, 0.5, 0.0, false, &mut ctx).is_err());
}

/// Two masses coupled by springs and dampers (4 states), indicator: spring deflection.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct TwoMass {
    x: [f64; 4],
    f: f64,
}

impl Model for TwoMass {
    const INFO: ModelInfo = info("TwoMass");
    const N_STATES: usize = 4;
    const N_EVENT_INDICATORS: usize = 1;
    fn variables() -> Vec<Var<Self>> {
        Vec::new()
    }
    fn initialize(&mut self, _: &mut Context) -> ModelResult {
        Ok(())
    }
    fn states(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x);
    }
    fn set_states(&mut self, x: &[f64]) {
        self.x.copy_from_slice(x);
    }
    fn derivatives(&self, _: f64, x: &[f64], dx: &mut [f64]) {
        let (k1, k2, c) = (100.0, 400.0, 0.5);
        dx[0] = x[1];
        dx[1] = -k1 * x[0] - k2 * (x[0] - x[2]) - c * x[1] + self.f;
        dx[2] = x[3];
        dx[3] = -k2 * (x[2] - x[0]) - c * x[3];
    }
    fn linear(&self, a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
        let (k1, k2, c) = (100.0, 400.0, 0.5);
        a[(0, 1)] = 1.0;
        a[(1, 0)] = -k1 - k2;
        a[(1, 2)] = k2;
        a[(1, 1)] = -c;
        a[(2, 3)] = 1.0;
        a[(3, 2)] = -k2;
        a[(3, 0)] = k2;
        a[(3, 3)] = -c;
        b[1] = self.f;
        true
    }
    fn event_indicators(&self, _: f64, x: &[f64], z: &mut [f64]) {
        z[0] = x[2] - x[0] - 10.0;
    }
    fn outputs(&mut self, _: f64) {}
}

#[test]
fn two_mass_linear_agrees_with_dopri() {
    let mut a = TwoMass {
        x: [0.01, 0.0, -0.02, 0.0],
        f: 1.0,
    };
    let mut b = a.clone();
    run(&mut a, &mut Engine::new::<TwoMass>(), 0.0, 1.0, 1e-3, 1e-6);
    // One exact step over the whole interval, then fixed-step DOPRI5 on `derivatives`.
    let mut e = Engine::new::<TwoMass>();
    let mut ctx = Context::discard();
    e.advance(&mut b, 0.0, 1.0, 1e-6, false, &mut ctx).unwrap();
    for i in 0..4 {
        assert!((a.x[i] - b.x[i]).abs() < 1e-12, "{i}");
    }
    let mut st = super::dopri::Stages::default();
    st.resize(4);
    let mut y = [0.01, 0.0, -0.02, 0.0];
    let model = TwoMass { x: y, f: 1.0 };
    let h = 1e-4;
    for k in 0..10_000 {
        let t = f64::from(k) * h;
        model.derivatives(t, &y, &mut st.k1);
        st.step(
            &mut |t, x, d| model.derivatives(t, x, d),
            t,
            t + h,
            &y,
            h,
            1.0,
        );
        y.copy_from_slice(&st.y_new);
    }
    for (ea, ed) in a.x.iter().zip(&y) {
        assert!((ea - ed).abs() < 1e-9, "{ea} vs {ed}");
    }
}

/// Prints the cost of one 1e-3 communication step of a 4-state linear model with one event
/// indicator and a cached transition. Run with
/// `cargo test -p fmu --release -- --ignored --nocapture bench_linear_step`.
#[test]
#[ignore]
fn bench_linear_step() {
    let mut m = TwoMass {
        x: [0.01, 0.0, -0.02, 0.0],
        f: 1.0,
    };
    let mut e = Engine::new::<TwoMass>();
    let mut ctx = Context::discard();
    let dt = 1e-3;
    let n = 2_000_000;
    // Warm up the cache over the rounding variants of `(t + dt) - t`.
    let mut t = 0.0;
    for _ in 0..1000 {
        e.advance(&mut m, t, t + dt, 1e-6, false, &mut ctx).unwrap();
        t += dt;
    }
    let report = |what: &str, wall: std::time::Duration, cpu0: Option<u64>| {
        let wall_ns = wall.as_secs_f64() * 1e9 / f64::from(n);
        let cpu_ns = cpu0
            .zip(thread_cpu_ns())
            .map(|(a, b)| (b - a) as f64 / f64::from(n));
        println!("{what}: {wall_ns:.1} ns per step (wall), {cpu_ns:.1?} ns on CPU");
    };
    let (start, cpu) = (std::time::Instant::now(), thread_cpu_ns());
    for _ in 0..n {
        let t_end = t + dt;
        e.advance(&mut m, t, t_end, 1e-6, false, &mut ctx).unwrap();
        t = t_end;
    }
    report(
        "linear 4-state step, dt = 1e-3, 1 indicator, cached transition",
        start.elapsed(),
        cpu,
    );
    // The same interval every time: a single cache slot.
    let (start, cpu) = (std::time::Instant::now(), thread_cpu_ns());
    for _ in 0..n {
        e.advance(&mut m, 0.0, dt, 1e-6, false, &mut ctx).unwrap();
    }
    report("same, always [0, 1e-3]", start.elapsed(), cpu);
    // DOPRI5 on the pendulum (2 states, 1 indicator), tolerance 1e-6.
    let mut p = Pendulum {
        x: [1.0, 0.0],
        events: Vec::new(),
    };
    let mut e = Engine::new::<Pendulum>();
    let mut t = 0.0;
    let (start, cpu) = (std::time::Instant::now(), thread_cpu_ns());
    for _ in 0..n {
        let t_end = t + dt;
        e.advance(&mut p, t, t_end, 1e-6, false, &mut ctx).unwrap();
        t = t_end;
    }
    report(
        "DOPRI5 pendulum step, dt = 1e-3, tol 1e-6, 1 indicator",
        start.elapsed(),
        cpu,
    );
    assert!(m.x.iter().all(|v| v.is_finite()));
}

/// CPU time of the current thread (Linux), to separate the cost from a busy machine's waits.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

#[test]
fn new_input_reuses_the_cached_transition() {
    let mut m = Osc::new(4.0 * PI * PI, 0.3, 0.0, [0.2, -1.0], 1e9, false);
    let mut e = Engine::new::<Osc>();
    let mut ctx = Context::discard();
    let dt = 0.01;
    for i in 0..100 {
        let t = f64::from(i) * dt;
        m.u = (3.0 * t).sin_p(); // a new input every step
        e.advance(&mut m, t, t + dt, 1e-6, false, &mut ctx).unwrap();
    }
    // A few rounding variants of `(t + dt) - t`, each computed once.
    assert!(
        e.transitions_computed() <= 8,
        "{}",
        e.transitions_computed()
    );
    // A changed A is seen and computed anew.
    let before = e.transitions_computed();
    m.k *= 2.0;
    e.advance(&mut m, 1.0, 1.0 + dt, 1e-6, false, &mut ctx)
        .unwrap();
    assert_eq!(e.transitions_computed(), before + 1);
}

/// A ball with restitution 0.8 bounces infinitely often before t = t1 (1 + e) / (1 - e). The
/// engine must not hang: it follows the impacts down to its time resolution and then either
/// reports too many events at one instant or lets the (then resting) ball pass; keeping a
/// ball at rest is the model's job. The impacts it does report are right.
#[test]
fn zeno_ball_terminates_with_correct_impacts() {
    let t1 = (2.0_f64 / 9.81).sqrt();
    let t_zeno = t1 * 1.8 / 0.2;
    let want = ball_exact(t_zeno);
    for nonlinear in [false, true] {
        let mut b = Ball {
            h: 1.0,
            g: 9.81,
            e: 0.8,
            bounce: true,
            nonlinear,
            ..Ball::default()
        };
        let start = std::time::Instant::now();
        let r =
            Engine::new::<Ball>().advance(&mut b, 0.0, 10.0, 1e-10, false, &mut Context::discard());
        assert!(start.elapsed().as_secs() < 20);
        let impacts: Vec<f64> = b.events.iter().filter(|e| e.1 < 0.0).map(|e| e.0).collect();
        println!(
            "Zeno ball, nonlinear {nonlinear}: {} impacts, result {r:?}",
            impacts.len()
        );
        assert!(impacts.len() >= 60);
        for (k, (got, want)) in impacts.iter().zip(&want).take(40).enumerate() {
            assert!((got - want).abs() < 1e-8, "impact {k}: {got} vs {want}");
        }
    }
}

/// `x' = 1` (or time-event driven, see `Toggle`), indicators `x - 0.5`, `3 (x - 0.5)`,
/// `x - 0.7`: two indicators cross at the same instant.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Multi {
    x: f64,
    nonlinear: bool,
    calls: Vec<(f64, Vec<bool>)>,
}

impl Model for Multi {
    const INFO: ModelInfo = info("Multi");
    const N_STATES: usize = 1;
    const N_EVENT_INDICATORS: usize = 3;
    fn variables() -> Vec<Var<Self>> {
        Vec::new()
    }
    fn initialize(&mut self, _: &mut Context) -> ModelResult {
        Ok(())
    }
    fn states(&self, x: &mut [f64]) {
        x[0] = self.x;
    }
    fn set_states(&mut self, x: &[f64]) {
        self.x = x[0];
    }
    fn derivatives(&self, _: f64, _: &[f64], dx: &mut [f64]) {
        dx[0] = 1.0;
    }
    fn linear(&self, _: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
        b[0] = 1.0;
        !self.nonlinear
    }
    fn event_indicators(&self, _: f64, x: &[f64], z: &mut [f64]) {
        z[0] = x[0] - 0.5;
        z[1] = 3.0 * (x[0] - 0.5);
        z[2] = x[0] - 0.7;
    }
    fn event(&mut self, t: f64, crossed: &[bool], _: &mut Context) -> ModelResult {
        self.calls.push((t, crossed.to_vec()));
        Ok(())
    }
    fn outputs(&mut self, _: f64) {}
}

#[test]
fn simultaneous_crossings_are_one_event() {
    for nonlinear in [false, true] {
        for dt in [0.1, 1.0] {
            let mut m = Multi {
                nonlinear,
                ..Multi::default()
            };
            run(&mut m, &mut Engine::new::<Multi>(), 0.0, 1.0, dt, 1e-8);
            assert_eq!(m.calls.len(), 2, "{:?}", m.calls);
            assert!((m.calls[0].0 - 0.5).abs() < 1e-13);
            assert_eq!(m.calls[0].1, vec![true, true, false]);
            assert!((m.calls[1].0 - 0.7).abs() < 1e-13);
            assert_eq!(m.calls[1].1, vec![false, false, true]);
        }
    }
}

/// `Toggle` plus an indicator `x - 0.25`: the state reaches the level exactly at the time
/// event that turns it back. A touch, not a crossing.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct TouchAtTimeEvent {
    inner: Toggle,
    state_events: usize,
}

impl Model for TouchAtTimeEvent {
    const INFO: ModelInfo = info("Touch");
    const N_STATES: usize = 1;
    const N_EVENT_INDICATORS: usize = 1;
    fn variables() -> Vec<Var<Self>> {
        Vec::new()
    }
    fn initialize(&mut self, _: &mut Context) -> ModelResult {
        Ok(())
    }
    fn states(&self, x: &mut [f64]) {
        self.inner.states(x);
    }
    fn set_states(&mut self, x: &[f64]) {
        self.inner.set_states(x);
    }
    fn derivatives(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.inner.derivatives(t, x, dx);
    }
    fn linear(&self, a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
        self.inner.linear(a, b)
    }
    fn next_time_event(&self, t: f64) -> Option<f64> {
        self.inner.next_time_event(t)
    }
    fn time_event(&mut self, t: f64, ctx: &mut Context) -> ModelResult {
        self.inner.time_event(t, ctx)
    }
    fn event_indicators(&self, _: f64, x: &[f64], z: &mut [f64]) {
        z[0] = x[0] - 0.25;
    }
    fn event(&mut self, _: f64, _: &[bool], _: &mut Context) -> ModelResult {
        self.state_events += 1;
        Ok(())
    }
    fn outputs(&mut self, _: f64) {}
}

#[test]
fn touch_at_a_time_event_is_no_crossing() {
    for nonlinear in [false, true] {
        let mut m = TouchAtTimeEvent {
            inner: Toggle {
                u: 1.0,
                period: 0.25,
                nonlinear,
                ..Toggle::default()
            },
            state_events: 0,
        };
        run(
            &mut m,
            &mut Engine::new::<TouchAtTimeEvent>(),
            0.0,
            1.0,
            0.1,
            1e-8,
        );
        assert_eq!(m.inner.events, vec![0.25, 0.5, 0.75, 1.0]);
        assert_eq!(m.state_events, 0);
    }
}

#[test]
fn restored_state_continues_bit_identically_on_the_exact_path() {
    let w = 2.0;
    let mut m = Osc::new(w * w, 0.1, 0.2, [1.0, 0.0], 0.3, false);
    let mut e = Engine::new::<Osc>();
    run(&mut m, &mut e, 0.0, 1.0, 0.01, 1e-6);
    let saved = (
        postcard::to_allocvec(&m).unwrap(),
        postcard::to_allocvec(&e).unwrap(),
    );
    run(&mut m, &mut e, 1.0, 8.0, 0.01, 1e-6);
    let mut m2: Osc = postcard::from_bytes(&saved.0).unwrap();
    let mut e2: Engine = postcard::from_bytes(&saved.1).unwrap();
    run(&mut m2, &mut e2, 1.0, 8.0, 0.01, 1e-6);
    assert_eq!(m.x.map(f64::to_bits), m2.x.map(f64::to_bits));
    assert_eq!(m.events, m2.events);
    assert!(m.events.len() >= 3);
}

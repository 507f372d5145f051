//! The FMU model driven by the framework's solver, against the closed forms.

use crate::analytic::{Params, State};
use crate::roots::Refine;
use crate::testkit::rk4_step;
use crate::throw::{Event, Throw, VelocityLimit, default_horizon};
use crate::{PHASE, Thrower, VELOCITY_LIMIT};
use fmu::solve::Engine;
use fmu::{Context, LogLevel, Model};
use nalgebra::{DMatrix, DVector};

fn model(k: f64, b: f64, limit: i32) -> Thrower {
    Thrower {
        k,
        b,
        velocity_limit: limit,
        ..Thrower::default()
    }
}

fn limit_of(v: i32) -> VelocityLimit {
    VelocityLimit::from_value(v).unwrap()
}

/// Co-simulates `m` from 0 to `t_end` in steps of `h`; returns `(t, model)` after every step
/// and the event log.
fn run(mut m: Thrower, h: f64, t_end: f64) -> (Vec<(f64, Thrower)>, Vec<String>) {
    let mut log = Vec::new();
    let mut sink = |level: LogLevel, msg: &str| {
        if level == LogLevel::Event {
            log.push(msg.to_string());
        }
    };
    let mut ctx = Context::new(&mut sink);
    m.initialize(&mut ctx).unwrap();
    let mut engine = Engine::new::<Thrower>();
    let n = (t_end / h).round() as usize;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let t0 = i as f64 * h;
        let t1 = (i + 1) as f64 * h;
        m.step_begin(t0, h, &mut ctx).unwrap();
        engine
            .advance(&mut m, t0, t1, 1e-10, false, &mut ctx)
            .unwrap();
        m.outputs(t1);
        out.push((t1, m.clone()));
    }
    (out, log)
}

fn cases() -> Vec<(f64, f64, &'static str)> {
    let m_r: f64 = 10.0 / 3.0;
    vec![
        (2000.0, 0.0, "B = 0"),
        (500.0, 50.0, "underdamped"),
        (2000.0, 2.0 * (2000.0 * m_r).sqrt(), "critically damped"),
        (100.0, 50.0, "overdamped"),
        (crate::DEFAULT_K, 0.0, "default k"),
    ]
}

/// Relative error with a floor: positions against `l_motor`, velocities against the rigid
/// velocity, so that values crossing zero are compared sensibly.
fn err(a: f64, b: f64, floor: f64) -> f64 {
    (a - b).abs() / b.abs().max(floor)
}

#[test]
fn trajectories_match_closed_forms_at_every_step_size() {
    for limit in [0, 1, 2] {
        for (k, b, name) in cases() {
            let p = Params::paper(k, b);
            let th = Throw::new(p, limit_of(limit));
            let t_end = 0.6;
            let mut finals = Vec::new();
            for h in [1e-4, 1e-3, 1e-2] {
                let (traj, _) = run(model(k, b, limit), h, t_end);
                let mut worst: f64 = 0.0;
                for (t, m) in &traj {
                    let s = th.state_at(*t);
                    for (a, r, fl) in [
                        (m.x_l, s.x_l, p.l_motor),
                        (m.x_m, s.x_m, p.l_motor),
                        (m.v_l, s.v_l, p.rigid_velocity()),
                        (m.v_m, s.v_m, p.rigid_velocity()),
                    ] {
                        worst = worst.max(err(a, r, fl));
                    }
                }
                assert!(
                    worst < 1e-9,
                    "{name}, limit {limit}, h {h}: error {worst:e}"
                );
                let last = traj.last().unwrap().1.clone();
                finals.push(last);
            }
            // The same answer at every step size.
            for m in &finals[1..] {
                assert!(err(m.x_l, finals[0].x_l, 1.0) < 1e-10, "{name} {limit}");
                assert!(err(m.t_release, finals[0].t_release, 1.0) < 1e-10);
            }
        }
    }
}

#[test]
fn release_and_stroke_against_bisection_reference() {
    for limit in [0, 1, 2] {
        for (k, b, name) in cases() {
            let p = Params::paper(k, b);
            let reference =
                Throw::compute(p, limit_of(limit), default_horizon(&p), Refine::Bisection);
            let t_end = reference
                .t_release
                .unwrap()
                .max(reference.t_stroke.unwrap_or(0.0))
                + 0.01;
            let (traj, log) = run(model(k, b, limit), 1e-3, t_end);
            let m = &traj.last().unwrap().1;
            assert!(m.released, "{name} {limit}: not released");
            assert_eq!(m.phase, 4);
            let (tr, vr) = (reference.t_release.unwrap(), reference.v_release.unwrap());
            assert!(
                (m.t_release - tr).abs() < 1e-11,
                "{name} {limit}: t {} vs {tr}",
                m.t_release
            );
            assert!(
                err(m.v_release, vr, 1.0) < 1e-9,
                "{name} {limit}: v {} vs {vr}",
                m.v_release
            );
            match reference.t_stroke {
                Some(ts) => {
                    assert!((m.t_stroke - ts).abs() < 1e-11, "{name} {limit}: stroke");
                    assert!(err(m.v_at_stroke, reference.v_at_stroke.unwrap(), 1.0) < 1e-9);
                }
                None => assert_eq!(m.phase, 4, "{name} {limit}: {:?}", reference.events),
            }
            // Exact peaks located by events.
            assert!(
                err(m.delta_max, reference.delta_max, 1e-3) < 1e-9,
                "{name} {limit}: delta_max {} vs {}",
                m.delta_max,
                reference.delta_max
            );
            assert!(
                err(m.v_m_max, reference.v_motor_peak, 1.0) < 1e-9,
                "{name} {limit}: v_m_max {} vs {}",
                m.v_m_max,
                reference.v_motor_peak
            );
            // Every phase change of the reference is logged, in order.
            let kinds: Vec<&str> = log
                .iter()
                .filter_map(|l| {
                    if l.contains("released") {
                        Some("release")
                    } else if l.contains("reached l_motor") {
                        Some("stroke")
                    } else if l.contains("reached v_max") {
                        Some("velocity")
                    } else if l.contains("velocity limit left") {
                        Some("exit")
                    } else {
                        None
                    }
                })
                .collect();
            let expect: Vec<&str> = reference
                .events
                .iter()
                .map(|(_, e)| match e {
                    Event::Release => "release",
                    Event::Stroke => "stroke",
                    Event::VelocityLimit => "velocity",
                    Event::SlidingExit => "exit",
                })
                .collect();
            assert_eq!(kinds, expect, "{name} {limit}");
        }
    }
}

#[test]
fn undamped_push_touches_are_not_releases() {
    // A long stroke: the push lasts many periods, F_c touches zero at t = 2 pi n/w_e.
    let mut m = model(2000.0, 0.0, 0);
    m.l_motor = 1000.0;
    let w_e = (2000.0_f64 * 3.0 / 10.0).sqrt();
    let period = 2.0 * std::f64::consts::PI / w_e;
    let (traj, log) = run(m, 1e-3, 6.0 * period);
    assert!(
        traj.iter().all(|(_, m)| m.phase == 1 && !m.released),
        "{log:?}"
    );
    // The peak compression is twice the static one (no damping).
    let last = &traj.last().unwrap().1;
    let p = last.params();
    assert!(err(last.delta_max, 2.0 * p.static_compression(), 1e-3) < 1e-9);
    assert!(err(last.delta_max, p.peak_compression(), 1e-3) < 1e-9);
    // And the engine-driven trajectory stays on eq. 22/23 through the touches.
    let c = crate::analytic::PushFromRest::new(p);
    for (t, m) in &traj {
        assert!((m.x_l - c.x_l(*t)).abs() < 1e-9 * c.x_l(*t).max(1.0));
    }
}

#[test]
fn strong_damping_releases_the_instant_the_motor_stops() {
    let p = Params::paper(500.0, 400.0);
    let th = Throw::new(p, VelocityLimit::None);
    assert_eq!(th.t_release, th.t_stroke, "reference: immediate release");
    let (traj, log) = run(model(500.0, 400.0, 0), 1e-3, 0.3);
    let m = &traj.last().unwrap().1;
    assert!(m.released);
    assert_eq!(m.t_release, m.t_stroke);
    assert!(err(m.v_release, th.v_release.unwrap(), 1.0) < 1e-9);
    assert!(log.iter().any(|l| l.contains("once the motor stopped")));
}

#[test]
fn derivatives_agree_with_the_affine_form_in_every_phase() {
    use crate::throw::Motor;
    let x = [0.3, 4.0, 0.5, 6.0];
    for contact in [true, false] {
        for motor in [
            Motor::Driving,
            Motor::Sliding,
            Motor::Coasting,
            Motor::Stopped,
        ] {
            let mut m = model(700.0, 30.0, 1);
            m.throttle = 0.6;
            m.set_phase_for_test(contact, motor);
            let mut a = DMatrix::zeros(4, 4);
            let mut b = DVector::zeros(4);
            assert!(m.linear(&mut a, &mut b));
            let lin = &a * DVector::from_row_slice(&x) + &b;
            let mut dx = [0.0; 4];
            m.derivatives(0.0, &x, &mut dx);
            for i in 0..4 {
                assert!((lin[i] - dx[i]).abs() < 1e-12, "{contact} {motor:?} {i}");
            }
        }
    }
}

#[test]
fn validation_names_the_parameter() {
    assert!(Thrower::default().validate().is_ok());
    type Break = fn(&mut Thrower);
    let cases: Vec<(&str, Break)> = vec![
        ("m_m", |m| m.m_m = 0.0),
        ("m_l", |m| m.m_l = -1.0),
        ("k", |m| m.k = 0.0),
        ("B", |m| m.b = -0.1),
        ("F_max", |m| m.f_max = 0.0),
        ("v_max", |m| m.v_max = f64::NAN),
        ("l_motor", |m| m.l_motor = 0.0),
        ("l_spring", |m| m.l_spring = -2.0),
        ("velocityLimit", |m| m.velocity_limit = 3),
    ];
    for (name, f) in cases {
        let mut m = Thrower::default();
        f(&mut m);
        let e = m.validate().unwrap_err();
        assert!(e.contains(name), "{e}");
        assert!(m.initialize(&mut Context::discard()).is_err());
    }
    // B = 0 is allowed.
    assert!(model(100.0, 0.0, 0).validate().is_ok());
}

#[test]
fn declarations_are_complete() {
    let vars = Thrower::variables();
    let names: Vec<&str> = vars.iter().map(|v| v.name).collect();
    let expected = [
        "m_m m_l k B F_max v_max l_motor l_spring velocityLimit",
        "throttle",
        "x_l v_l x_m v_m delta F_c phase released t_release v_release v_at_stroke delta_max",
        "springLimitExceeded",
    ];
    for n in expected.iter().flat_map(|line| line.split_whitespace()) {
        assert!(names.contains(&n), "{n} missing");
    }
    assert_eq!(VELOCITY_LIMIT.items.len(), 3);
    assert!(PHASE.contains(4) && !PHASE.contains(0));
    // Outputs have no feed-through from the throttle.
    for v in &vars {
        if v.causality == fmu::Causality::Output {
            assert_eq!(v.depends_on, Some(&[] as &[&str]), "{}", v.name);
        }
    }
}

#[test]
fn throttle_scales_the_force_and_is_clipped() {
    let mut half = model(850.0, 0.0, 0);
    half.throttle = 0.5;
    let mut over = model(850.0, 0.0, 0);
    over.throttle = 7.0;
    let p_half = Params {
        force: 500.0,
        ..Params::paper(850.0, 0.0)
    };
    let th = Throw::new(p_half, VelocityLimit::None);
    let (traj, _) = run(half, 1e-3, 0.5);
    let m = &traj.last().unwrap().1;
    assert!(err(m.v_release, th.v_release.unwrap(), 1.0) < 1e-9);
    let (traj, _) = run(over, 1e-3, 0.5);
    let full = Throw::new(Params::paper(850.0, 0.0), VelocityLimit::None);
    assert!(
        err(
            traj.last().unwrap().1.v_release,
            full.v_release.unwrap(),
            1.0
        ) < 1e-9
    );
}

#[test]
fn spring_limit_is_flagged_and_logged() {
    let mut m = model(100.0, 0.0, 0);
    m.l_spring = 0.2; // static compression 0.667 m, peak well above
    let (traj, log) = run(m, 1e-3, 0.5);
    let last = &traj.last().unwrap().1;
    assert!(last.spring_limit_exceeded);
    assert!(log.iter().any(|l| l.contains("exceeds l_spring")));
    let (traj, _) = run(model(100.0, 0.0, 0), 1e-3, 0.5);
    assert!(!traj.last().unwrap().1.spring_limit_exceeded);
}

/// The paper's velocity limit read literally: the motor pushes with `F_max` below `v_max` and
/// not at all at or above it, sampled every fixed step of size `h` (RK4 within the step).
/// Returns the release velocity.
fn brute_force_on_off(p: &Params, h: f64) -> f64 {
    let mut y = [0.0; 4];
    let mut stopped = false;
    for _ in 0..((2.0 / h) as usize) {
        let force = if y[3] < p.v_max { p.force } else { 0.0 };
        let f = |y: [f64; 4]| {
            let f_c = p.k * (y[2] - y[0]) + p.b * (y[3] - y[1]);
            if stopped {
                [y[1], f_c / p.m_l, 0.0, 0.0]
            } else {
                [y[1], f_c / p.m_l, y[3], (force - f_c) / p.m_m]
            }
        };
        y = rk4_step(&f, y, h);
        if !stopped && y[2] >= p.l_motor {
            stopped = true;
            y[2] = p.l_motor;
            y[3] = 0.0;
        }
        let s = State {
            x_l: y[0],
            v_l: y[1],
            x_m: y[2],
            v_m: y[3],
        };
        if s.spring_force(p) < 0.0 {
            return s.v_l;
        }
    }
    f64::NAN
}

#[test]
fn sliding_mode_is_the_limit_of_the_literal_on_off_rule() {
    for (k, b) in [(850.0, 0.0), (500.0, 50.0), (3000.0, 0.0)] {
        let p = Params::paper(k, b);
        let (traj, _) = run(model(k, b, 1), 1e-3, 1.0);
        let v_model = traj.last().unwrap().1.v_release;
        let coarse = brute_force_on_off(&p, 1e-5);
        let fine = brute_force_on_off(&p, 1e-6);
        let (e_coarse, e_fine) = ((coarse - v_model).abs(), (fine - v_model).abs());
        // Within the step error of the on/off rule, and converging to the model as h -> 0.
        assert!(
            e_fine < 1e-3 * v_model,
            "k {k}: model {v_model}, on/off {fine}"
        );
        assert!(
            e_fine < 0.5 * e_coarse.max(1e-9),
            "k {k}: {e_coarse:e} -> {e_fine:e}"
        );
    }
}

#[test]
fn state_snapshot_round_trips() {
    let (traj, _) = run(model(500.0, 50.0, 1), 1e-3, 0.15);
    let m = &traj.last().unwrap().1;
    let bytes = postcard::to_allocvec(m).unwrap();
    let back: Thrower = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(format!("{m:?}"), format!("{back:?}"));
}

#[test]
fn grazing_velocity_limit_is_caught_by_model_and_reference() {
    // Near the coast optimum the motor velocity grazes v_max: both must see the same events.
    for k in [8676.56, 8674.21] {
        let p = Params::paper(k, 0.0);
        let reference = Throw::compute(
            p,
            VelocityLimit::Coast,
            default_horizon(&p),
            Refine::Bisection,
        );
        let (traj, _) = run(model(k, 0.0, 2), 1e-3, reference.t_release.unwrap() + 0.01);
        let m = &traj.last().unwrap().1;
        assert!(
            err(m.v_release, reference.v_release.unwrap(), 1.0) < 1e-9,
            "k {k}"
        );
        assert!(m.v_m_max <= p.v_max * (1.0 + 1e-12), "k {k}: {}", m.v_m_max);
    }
}

/// `step_begin` skips the phase logic when none of its conditions can hold: over phases,
/// options and states on both sides of every threshold, it leaves the model exactly as the
/// full logic (an event without crossings) does.
#[test]
fn step_begin_shortcut_matches_the_full_phase_logic() {
    use crate::throw::Motor;
    let motors = [
        Motor::Driving,
        Motor::Sliding,
        Motor::Coasting,
        Motor::Stopped,
    ];
    let positions = [0.0, 0.5, 1.0, 1.5, f64::NAN];
    let velocities = [-1.0, 0.0, 5.0, 6.0, f64::NAN];
    let mut phases = Vec::new();
    for contact in [true, false] {
        for motor in motors {
            for spring_flag in [true, false] {
                for limit in [0, 1, 2, 7] {
                    phases.push((contact, motor, spring_flag, limit));
                }
            }
        }
    }
    let mut states = Vec::new();
    for x_l in positions {
        for v_l in velocities {
            for x_m in positions {
                for v_m in velocities {
                    states.push([x_l, v_l, x_m, v_m]);
                }
            }
        }
    }
    let (mut changed, mut cases) = (0, 0);
    for (contact, motor, spring_flag, limit) in phases {
        for throttle in [1.0, 0.01] {
            for &[x_l, v_l, x_m, v_m] in &states {
                let mut m = Thrower {
                    velocity_limit: limit,
                    throttle,
                    x_l,
                    v_l,
                    x_m,
                    v_m,
                    spring_flag,
                    ..Thrower::default()
                };
                m.set_phase_for_test(contact, motor);
                let mut full = m.clone();
                let mut ctx = Context::discard();
                full.event(0.25, &[], &mut ctx).unwrap();
                m.step_begin(0.25, 1e-3, &mut ctx).unwrap();
                assert_eq!(
                    format!("{m:?}"),
                    format!("{full:?}"),
                    "contact {contact}, {motor:?}, flag {spring_flag}, limit {limit}, \
                     throttle {throttle}, x = {x_l} {v_l} {x_m} {v_m}"
                );
                cases += 1;
                if (full.contact, full.motor, full.spring_flag) != (contact, motor, spring_flag) {
                    changed += 1;
                }
            }
        }
    }
    // Both kinds of case occur: phase changes and steps that only record the peaks.
    assert!(changed > 0 && changed < cases, "{changed} of {cases}");
}

//! The excitation against the switching functions, and connected to the joint FMU model.

use crate::OptimalExcitation;
use fmu::solve::Engine;
use fmu::{Context, Model};
use viscoelastic::Normalized;
use viscoelastic::Source;
use viscoelastic::speed_gain::speed_gain;
use viscoelastic::switching::{sigma_acceleration, sigma_torque, sigma_velocity};
use viscoelastic_joint::ViscoElasticJoint;

fn excitation(source: Source, d: f64, u_max: f64) -> OptimalExcitation {
    let mut m = OptimalExcitation {
        source: source.value(),
        damping: d,
        u_max,
        ..OptimalExcitation::default()
    };
    m.validate().unwrap();
    m.initialize(&mut Context::discard()).unwrap();
    m
}

#[test]
fn declarations_are_consistent() {
    fmu::description::check::<OptimalExcitation>().unwrap();
    let xml = fmu::description::fmi2_xml::<OptimalExcitation>().unwrap();
    assert!(xml.contains("nextSwitchTime"));
}

/// u = u_max where sigma* < 0 and u_min where sigma* > 0 (eq. 11), sigma as in eq. 15-18.
#[test]
fn bang_bang_follows_the_switching_function() {
    for d in [0.0, 0.4, 0.8, 1.0, 2.0] {
        let mut m = excitation(Source::Velocity, d, 2.5);
        for i in 0..1000 {
            let t = (i as f64 + 0.5) / 1000.0;
            m.outputs(t);
            let s = sigma_velocity(10.0, d, 1.0 - t);
            assert_eq!(m.sigma, s);
            if s.abs() > 1e-9 {
                assert_eq!(m.u, -2.5 * s.signum(), "D={d} t={t}");
            }
            assert!(m.next_switch_time > t && m.next_switch_time <= 1.0);
        }
    }
}

/// The binary search of the instants gives what counting them one by one gives: the sign of
/// `bang_bang_sign` and the first later instant, on the instants, between them, beyond them and
/// at NaN; with many instants (a light damping over a long horizon).
#[test]
fn searched_instants_agree_with_counting_them() {
    let mut m = excitation(Source::Velocity, 0.05, 1.0);
    m.omega = 2000.0;
    m.t_f = 3.0;
    m.initialize(&mut Context::discard()).unwrap();
    assert!(m.instants.len() > 1000);
    let instants = m.instants.clone();
    let mut times = vec![-1.0, 0.0, 3.0, 4.0, f64::NAN];
    for &s in &instants {
        times.extend([s, s.next_down(), s.next_up()]);
    }
    for t in times {
        m.outputs(t);
        let counted = viscoelastic::switching::bang_bang_sign(&instants, t);
        assert_eq!(m.u, counted, "t = {t}");
        let first = instants.iter().copied().find(|&s| s > t);
        assert_eq!(m.next_time_event(t), first, "t = {t}");
        assert_eq!(m.next_switch_time, first.unwrap_or(m.t_f), "t = {t}");
    }
}

#[test]
fn switching_instants_and_next_switch_time() {
    let mut m = excitation(Source::Velocity, 1.0, 1.0);
    // D = 1: one switch, at t_f - 2/omega.
    assert_eq!(m.instants.len(), 1);
    let ts = m.instants[0];
    assert!((ts - 0.8).abs() < 1e-15);
    m.outputs(0.0);
    assert_eq!((m.u, m.next_switch_time), (-1.0, ts));
    // At the instant, u has the value of the interval that follows.
    m.outputs(ts);
    assert_eq!((m.u, m.next_switch_time), (1.0, 1.0));
    assert_eq!(m.next_time_event(0.0), Some(ts));
    assert_eq!(m.next_time_event(ts), None);
    // D = 0: three switches in (0, 1), alternating, ending on +u_max.
    let mut m = excitation(Source::Velocity, 0.0, 1.0);
    assert_eq!(m.instants.len(), 3);
    let mut signs = Vec::new();
    for &s in &m.instants.clone() {
        m.outputs(s);
        signs.push(m.u);
    }
    assert_eq!(signs, vec![1.0, -1.0, 1.0]);
    m.outputs(0.0);
    assert_eq!(m.u, -1.0);
    // Acceleration and torque sources: the maximum throughout, nothing to switch.
    for source in [Source::Acceleration, Source::Torque] {
        let mut m = excitation(source, 0.4, 20.0);
        for t in [0.0, 0.5, 1.0, 2.0] {
            m.outputs(t);
            assert_eq!((m.u, m.next_switch_time), (20.0, 1.0));
        }
        assert_eq!(m.next_time_event(0.0), None);
    }
}

#[test]
fn sigma_of_each_source() {
    let p = Normalized {
        omega: 10.0,
        damping: 0.4,
        alpha: 3.0,
    };
    let mut m = excitation(Source::Acceleration, 0.4, 1.0);
    m.outputs(0.3);
    assert_eq!(m.sigma, sigma_acceleration(10.0, 0.4, 0.7));
    let mut m = excitation(Source::Torque, 0.4, 1.0);
    m.outputs(0.3);
    assert_eq!(m.sigma, sigma_torque(&p, 0.7));
}

#[test]
fn validate_names_the_parameter() {
    let bad = |m: OptimalExcitation, what: &str| {
        assert!(m.validate().is_err_and(|e| e.contains(what)), "{what}");
    };
    bad(
        OptimalExcitation {
            t_f: 0.0,
            ..Default::default()
        },
        "t_f",
    );
    bad(
        OptimalExcitation {
            u_max: f64::INFINITY,
            ..Default::default()
        },
        "u_max",
    );
    bad(
        OptimalExcitation {
            damping: -0.1,
            ..Default::default()
        },
        "D = -0.1",
    );
    bad(
        OptimalExcitation {
            source: 0,
            ..Default::default()
        },
        "source = 0",
    );
    bad(
        OptimalExcitation {
            omega: 1e9,
            ..Default::default()
        },
        "switching instants",
    );
    assert!(OptimalExcitation::default().validate().is_ok());
}

/// The framework's solver stops on every switching instant and the model logs it.
#[test]
fn engine_stops_on_the_switching_instants() {
    let mut m = excitation(Source::Velocity, 0.0, 1.0);
    let mut engine = Engine::new::<OptimalExcitation>();
    let mut events = Vec::new();
    let mut sink = |_level: fmu::LogLevel, msg: &str| events.push(msg.to_string());
    let mut stops = Vec::new();
    {
        let mut ctx = Context::new(&mut sink);
        let mut t = 0.0;
        while t < 1.0 {
            let a = engine
                .advance(&mut m, t, 1.0, 1e-10, true, &mut ctx)
                .unwrap();
            t = a.time;
            if a.event {
                stops.push(t);
            }
        }
    }
    assert_eq!(stops, m.instants);
    assert_eq!(events.len(), 3);
}

/// Joint parameters equivalent to the excitation's omega, D, alpha (M = 1 kg m^2).
fn joint_for(ex: &OptimalExcitation) -> ViscoElasticJoint {
    let mut j = ViscoElasticJoint {
        m: 1.0,
        k_j: ex.omega * ex.omega,
        d_j: 2.0 * ex.damping * ex.omega,
        b: 1.0 / ex.alpha,
        source: ex.source,
        dtheta_max: if ex.source == Source::Velocity.value() {
            ex.u_max
        } else {
            1.0
        },
        ..ViscoElasticJoint::default()
    };
    j.validate().unwrap();
    j.initialize(&mut Context::discard()).unwrap();
    j
}

/// Co-simulation as a master does it: step both models, feed u across, put a communication
/// point on every announced nextSwitchTime. Returns the joint at t_f.
fn cosimulate(
    ex: &mut OptimalExcitation,
    joint: &mut ViscoElasticJoint,
    h: f64,
) -> ViscoElasticJoint {
    let (mut e1, mut e2) = (
        Engine::new::<OptimalExcitation>(),
        Engine::new::<ViscoElasticJoint>(),
    );
    let mut ctx = Context::discard();
    let t_f = ex.t_f;
    let mut t = 0.0;
    let mut k = 0usize;
    while t < t_f {
        ex.outputs(t);
        joint.u = ex.u;
        let grid = ((k + 1) as f64 * h).min(t_f);
        let next = if ex.next_switch_time > t {
            grid.min(ex.next_switch_time)
        } else {
            grid
        };
        e1.advance(ex, t, next, 1e-10, false, &mut ctx).unwrap();
        e2.advance(joint, t, next, 1e-10, false, &mut ctx).unwrap();
        if next >= grid {
            k += 1;
        }
        t = next;
    }
    joint.outputs(t_f);
    joint.clone()
}

/// Velocity source: dq(t_f) = u_max epsilon(t_f) of eq. 40, to near machine precision, at
/// communication steps that do and do not contain the switching instants.
#[test]
fn connected_velocity_source_reaches_eq40() {
    for d in [0.0, 0.4, 1.0, 2.0] {
        for h in [1.0, 0.1, 0.013, 0.001] {
            let mut ex = excitation(Source::Velocity, d, 1.0);
            let mut j = joint_for(&ex);
            let end = cosimulate(&mut ex, &mut j, h);
            let eps = speed_gain(10.0, d, 1.0);
            assert!(
                (end.epsilon - eps).abs() < 1e-12,
                "D={d} h={h}: {} vs {eps}",
                end.epsilon
            );
        }
    }
}

/// Composite Simpson over [0, t_f] of a smooth integrand.
fn simpson(f: impl Fn(f64) -> f64, t_f: f64, n: usize) -> f64 {
    let h = t_f / n as f64;
    let mut s = f(0.0) + f(t_f);
    for i in 1..n {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h);
    }
    s * h / 3.0
}

/// Acceleration and torque sources: with u = u_max throughout, q'(t_f) = -u1_max integral of
/// lambda3* (eq. 39 from rest), computed by quadrature of the switching function.
#[test]
fn connected_acceleration_and_torque_sources_follow_eq39() {
    for d in [0.0, 0.4, 1.0, 2.0] {
        let p = Normalized {
            omega: 10.0,
            damping: d,
            alpha: 3.0,
        };
        // Acceleration source, u1 = theta''.
        let mut ex = excitation(Source::Acceleration, d, 20.0);
        let mut j = joint_for(&ex);
        let end = cosimulate(&mut ex, &mut j, 0.01);
        let want = -20.0 * simpson(|t| sigma_acceleration(10.0, d, 1.0 - t), 1.0, 20_000);
        assert!(
            (end.dq - want).abs() < 1e-10 * want.abs(),
            "acc D={d}: {} vs {want}",
            end.dq
        );
        // Torque source: the FMU takes tau_m [N m]; u1 = tau_m/B.
        let mut ex = excitation(Source::Torque, d, 5.0);
        let mut j = joint_for(&ex);
        let end = cosimulate(&mut ex, &mut j, 0.01);
        let want = -(5.0 / j.b) * simpson(|t| sigma_torque(&p, 1.0 - t), 1.0, 20_000);
        assert!(
            (end.dq - want).abs() < 1e-10 * want.abs(),
            "torque D={d}: {} vs {want}",
            end.dq
        );
    }
}

/// Hostile-host regression: a frequency that would need ~3e8 switching instants, set in
/// Initialization Mode and followed by a read, is refused by the parameter check before the
/// initialization allocates anything (it used to abort the host process).
#[test]
fn reading_with_absurd_parameters_in_initialization_is_an_error() {
    use fmu::instance::{Instance, Lifecycle};
    use fmu::log::{MemorySink, Status};
    let vr = fmu::testing::vr::<OptimalExcitation>;
    let mut i =
        Instance::<OptimalExcitation>::new("ex", false, Box::new(MemorySink::default())).unwrap();
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    for omega in [1e9, 1e300] {
        assert_eq!(i.set(&[vr("omega")], &[omega]), Status::Ok);
        let mut u = [0.0];
        assert_eq!(i.get(&[vr("u")], &mut u), Status::Error);
        assert_eq!(i.lifecycle(), Lifecycle::InitializationMode);
    }
    assert_eq!(i.set(&[vr("omega")], &[10.0]), Status::Ok);
    let mut u = [0.0];
    assert_eq!(i.get(&[vr("u")], &mut u), Status::Ok);
}

#[test]
fn own_finite_check_covers_every_output() {
    for source in Source::ALL {
        let mut m = excitation(source, 0.3, 2.0);
        m.initialize(&mut Context::discard()).unwrap();
        m.outputs(0.4);
        fmu::testing::check_outputs_finite(&m);
    }
}

/// Steps over the switching instants (time events), with a restore and a reset between steps,
/// agree to the bit with a fresh instance restored from the serialized state before each step.
#[test]
fn steps_agree_with_fresh_instances() {
    use fmu::instance::Instance;
    use fmu::log::Status;
    use fmu::testing::{Between, check_steps_against_fresh_instances, vr};
    let init = |i: &mut Instance<OptimalExcitation>| {
        assert_eq!(i.set(&[vr::<OptimalExcitation>("D")], &[0.2]), Status::Ok);
    };
    let between = |k: usize| match k {
        700 => Between::Restore(150),
        900 => Between::Reset,
        _ => Between::Nothing,
    };
    check_steps_against_fresh_instances(&init, &between, 1e-3, 1300);
}

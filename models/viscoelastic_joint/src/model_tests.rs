//! The joint FMU model against the closed-form response of the `viscoelastic` library, driven
//! by the framework's solver as a co-simulation master would drive it.

use crate::ViscoElasticJoint;
use fmu::math::PortableMath as _;
use fmu::solve::Engine;
use fmu::{Context, Model};
use nalgebra::{DMatrix, DVector};
use viscoelastic::response::{JointState, constant_input};
use viscoelastic::{Physical, Source};

/// `D_J` for the damping ratios 0, 0.4, 1 and 2 with the default `M` and `K_J`.
const DAMPINGS: [f64; 4] = [0.0, 8.0, 20.0, 40.0];

fn joint(source: Source, d_j: f64, x0: JointState) -> ViscoElasticJoint {
    let mut m = ViscoElasticJoint {
        source: source.value(),
        d_j,
        q0: x0.q,
        dq0: x0.dq,
        theta0: x0.theta,
        dtheta0: x0.dtheta,
        ..ViscoElasticJoint::default()
    };
    m.validate().unwrap();
    m.initialize(&mut Context::discard()).unwrap();
    m
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

fn assert_state(m: &ViscoElasticJoint, r: &JointState, p: &Physical, what: &str) {
    let tol = 1e-10;
    for (name, a, b) in [
        ("q", m.q, r.q),
        ("dq", m.dq, r.dq),
        ("theta", m.theta, r.theta),
        ("dtheta", m.dtheta, r.dtheta),
        ("phi", m.phi, r.phi()),
        ("tau_J", m.tau_j, r.tau_j(p)),
        ("epsilon", m.epsilon, r.dq / m.dtheta_max),
    ] {
        assert!(
            close(a, b, tol),
            "{what} {name}: {a} vs {b} (diff {})",
            a - b
        );
    }
}

/// A piecewise-constant input sequence in the source's units.
fn input(source: Source, k: usize) -> f64 {
    let scale = if source == Source::Velocity {
        1.0
    } else {
        20.0
    };
    scale * (0.7 * k as f64 + 0.3).sin_p()
}

#[test]
fn declarations_are_consistent() {
    fmu::description::check::<ViscoElasticJoint>().unwrap();
    let xml = fmu::description::fmi2_xml::<ViscoElasticJoint>().unwrap();
    assert!(xml.contains("MotorSource"));
    assert!(xml.contains("\"kg.m2\""));
}

#[test]
fn derivatives_agree_with_the_affine_system() {
    let x0 = JointState {
        q: 0.1,
        dq: -0.2,
        theta: 0.3,
        dtheta: 0.4,
    };
    for source in Source::ALL {
        let mut m = joint(source, 8.0, x0);
        m.u = 1.7;
        let mut a = DMatrix::zeros(4, 4);
        let mut b = DVector::zeros(4);
        assert!(m.linear(&mut a, &mut b));
        let x = [0.5, -1.0, 2.0, 0.25];
        let mut dx = [0.0; 4];
        m.derivatives(0.0, &x, &mut dx);
        let lin = &a * DVector::from_row_slice(&x) + &b;
        for i in 0..4 {
            assert!((dx[i] - lin[i]).abs() < 1e-12, "{source:?} {i}");
        }
        // The equations of motion, written out.
        let p = m.physical();
        let dth = if source == Source::Velocity {
            m.u
        } else {
            x[3]
        };
        let tau_j = p.k_j * (x[2] - x[0]) + p.d_j * (dth - x[1]);
        assert!((dx[1] - tau_j / p.m).abs() < 1e-12);
        assert!((dx[2] - dth).abs() < 1e-15);
        if source == Source::Torque {
            assert!((dx[3] - (m.u - tau_j) / p.b).abs() < 1e-11);
        }
    }
}

/// Held input over many steps: each step against the closed form from the previous reference
/// state, at several communication step sizes.
#[test]
fn engine_matches_closed_form_step_by_step() {
    let x0 = JointState {
        q: 0.1,
        dq: -0.3,
        theta: 0.15,
        dtheta: 0.2,
    };
    for source in Source::ALL {
        for d_j in DAMPINGS {
            for h in [0.1, 0.01, 0.0137] {
                let mut m = joint(source, d_j, x0);
                let p = m.physical();
                let mut engine = Engine::new::<ViscoElasticJoint>();
                let mut ctx = Context::discard();
                let mut r = x0;
                let steps = (1.0 / h) as usize;
                for k in 0..steps {
                    let u = input(source, k);
                    m.u = u;
                    let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
                    engine
                        .advance(&mut m, t0, t1, 1e-10, false, &mut ctx)
                        .unwrap();
                    m.outputs(t1);
                    r = constant_input(&p, source, r, u, h);
                    assert_state(&m, &r, &p, &format!("{source:?} D_J={d_j} h={h} k={k}"));
                }
            }
        }
    }
}

/// A constant input: the response after N steps equals the single closed-form evaluation at
/// the final time, whatever the step.
#[test]
fn engine_matches_closed_form_over_the_horizon() {
    let x0 = JointState {
        q: -0.05,
        dq: 0.4,
        theta: 0.0,
        dtheta: -0.6,
    };
    for source in Source::ALL {
        for d_j in DAMPINGS {
            for steps in [1, 7, 100, 1000] {
                let mut m = joint(source, d_j, x0);
                let p = m.physical();
                let u = input(source, 3);
                m.u = u;
                let mut engine = Engine::new::<ViscoElasticJoint>();
                let mut ctx = Context::discard();
                let t_end = 1.3;
                let h = t_end / steps as f64;
                for k in 0..steps {
                    engine
                        .advance(
                            &mut m,
                            k as f64 * h,
                            (k + 1) as f64 * h,
                            1e-10,
                            false,
                            &mut ctx,
                        )
                        .unwrap();
                }
                m.outputs(t_end);
                let mut r = constant_input(&p, source, x0, u, t_end);
                if source == Source::Velocity {
                    r.dtheta = u;
                }
                assert_state(&m, &r, &p, &format!("{source:?} D_J={d_j} steps={steps}"));
            }
        }
    }
}

/// The torque source conserves the total momentum balance M q' + B theta' = tau_m t.
#[test]
fn torque_source_momentum() {
    let mut m = joint(Source::Torque, 8.0, JointState::default());
    m.u = 2.0;
    let mut engine = Engine::new::<ViscoElasticJoint>();
    engine
        .advance(&mut m, 0.0, 0.77, 1e-10, false, &mut Context::discard())
        .unwrap();
    m.outputs(0.77);
    let momentum = m.m * m.dq + m.b * m.dtheta;
    assert!((momentum - 2.0 * 0.77).abs() < 1e-12);
}

#[test]
fn validate_names_the_parameter() {
    type Spoil = fn(&mut ViscoElasticJoint);
    let cases: [(Spoil, &str); 4] = [
        (|m| m.source = 4, "source = 4"),
        (|m| m.k_j = -1.0, "K_J"),
        (|m| m.dtheta_max = 0.0, "dtheta_max"),
        (|m| m.q0 = f64::NAN, "q0"),
    ];
    for (spoil, name) in cases {
        let mut m = ViscoElasticJoint::default();
        spoil(&mut m);
        assert!(m.validate().is_err_and(|e| e.contains(name)), "{name}");
    }
    assert!(ViscoElasticJoint::default().validate().is_ok());
}

/// Table V's optimal profiles from the LP, replayed through the joint with the communication
/// step t_f/N and the input held over each step: dq(t_f) equals the LP's objective.
#[test]
fn lp_profiles_replay_through_the_joint() {
    use viscoelastic::lp::{Problem, solve};
    for source in Source::ALL {
        for d in [0.0, 1.0] {
            let problem = Problem::table5(source, d, 200);
            let sol = solve(&problem).unwrap();
            let mut m = joint(source, 20.0 * d, JointState::default());
            let mut engine = Engine::new::<ViscoElasticJoint>();
            let mut ctx = Context::discard();
            let h = problem.t_f / problem.intervals as f64;
            for (k, &u1) in sol.u.iter().enumerate() {
                // The FMU's torque input is tau_m = B u1.
                m.u = if source == Source::Torque {
                    m.b * u1
                } else {
                    u1
                };
                engine
                    .advance(
                        &mut m,
                        k as f64 * h,
                        (k + 1) as f64 * h,
                        1e-10,
                        false,
                        &mut ctx,
                    )
                    .unwrap();
            }
            m.outputs(problem.t_f);
            let rel = (m.dq - sol.objective).abs() / sol.objective;
            assert!(
                rel < 1e-9,
                "{source:?} D={d}: {} vs {}",
                m.dq,
                sol.objective
            );
            // The motor velocity bound holds at the grid points (up to the solver tolerance).
            assert!(m.dtheta.abs() <= 1.0 + 1e-7);
        }
    }
}

//! The FMU model driven by the framework's adaptive solver, against the paper's claims and
//! against the fixed-step reference integrator.

use crate::ModalArm;
use arm::parameters::Links;
use arm::rk4;
use fmu::solve::Engine;
use fmu::{Access, Context, Model};
use std::f64::consts::{FRAC_PI_3, FRAC_PI_6};

/// Runs `m` from 0 to `t_end` in communication steps `h` with the framework's engine; returns
/// the model after every step (outputs computed).
fn run(mut m: ModalArm, h: f64, t_end: f64, tol: f64) -> Vec<(f64, ModalArm)> {
    let mut ctx = Context::discard();
    m.validate().unwrap();
    m.initialize(&mut ctx).unwrap();
    let mut engine = Engine::new::<ModalArm>();
    let n = (t_end / h).round() as usize;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let (t0, t1) = (i as f64 * h, (i + 1) as f64 * h);
        m.step_begin(t0, h, &mut ctx).unwrap();
        engine
            .advance(&mut m, t0, t1, tol, false, &mut ctx)
            .unwrap();
        m.outputs(t1);
        out.push((t1, m.clone()));
    }
    out
}

fn real(m: &mut ModalArm, name: &str) -> f64 {
    let vars = ModalArm::variables();
    let v = vars.iter().find(|v| v.name == name).unwrap();
    match v.access {
        Access::Real(f) => *f(m),
        _ => panic!("{name} is not Real"),
    }
}

#[test]
fn description_is_consistent() {
    fmu::description::check::<ModalArm>().unwrap();
    let xml = fmu::description::fmi2_xml::<ModalArm>().unwrap();
    for name in [
        "l1",
        "l2",
        "m1",
        "m2",
        "K1",
        "K2",
        "xi1",
        "xi2",
        "q1_des",
        "q2_des",
        "q1_start",
        "q2_start",
        "dq1_start",
        "dq2_start",
        "compensateGamma",
        "limitCycle",
        "mode",
        "H_d",
        "k_V",
        "g",
        "uz1",
        "uz2",
        "q1",
        "q2",
        "dq1",
        "dq2",
        "z1",
        "z2",
        "dz1",
        "dz2",
        "lambda1",
        "lambda2",
        "H",
        "tau1",
        "tau2",
    ] {
        assert!(xml.contains(&format!("name=\"{name}\"")), "{name} missing");
    }
}

/// Defaults as the issue and Sec. V.A state them (read through the declarations).
#[test]
fn defaults_are_those_of_the_paper() {
    let mut m = ModalArm::default();
    for (name, v) in [
        ("l1", 0.4),
        ("l2", 0.4),
        ("m1", 5.0),
        ("m2", 5.0),
        ("K1", 20.0),
        ("K2", 10.0),
        ("xi1", 0.7),
        ("xi2", 0.0),
        ("q1_des", 0.0),
        ("q2_des", 0.0),
        ("q1_start", 0.0),
        ("dq2_start", 0.0),
        ("H_d", 0.08),
        ("k_V", 1.5),
        ("g", 9.81),
        ("uz1", 0.0),
    ] {
        assert_eq!(real(&mut m, name), v, "{name}");
    }
    assert!(m.compensate_gamma && !m.limit_cycle && m.mode == 1);
    for v in ModalArm::variables() {
        if v.causality == fmu::Causality::Parameter {
            assert_eq!(v.variability, fmu::Variability::Fixed, "{}", v.name);
        }
    }
}

#[test]
fn validation_names_the_parameter() {
    let bad = [
        (
            ModalArm {
                mode: 3,
                ..Default::default()
            },
            "mode",
        ),
        (
            ModalArm {
                links: Links {
                    l1: -1.0,
                    ..Links::default()
                },
                ..Default::default()
            },
            "l1",
        ),
        (
            ModalArm {
                k2: 0.0,
                ..Default::default()
            },
            "K2",
        ),
        (
            ModalArm {
                xi1: -0.1,
                ..Default::default()
            },
            "xi1",
        ),
        (
            ModalArm {
                limit_cycle: true,
                h_d: 0.0,
                ..Default::default()
            },
            "H_d",
        ),
        (
            ModalArm {
                q2_start: f64::NAN,
                ..Default::default()
            },
            "q2_start",
        ),
    ];
    for (m, name) in bad {
        let e = m.validate().unwrap_err();
        assert!(e.contains(name), "{e}");
    }
    ModalArm::default().validate().unwrap();
}

/// Fig. 3 with the adaptive integrator at tolerance 1e-10: over 5 s of uz1 = 100 the
/// non-excited mode stays below 1e-8 with gamma compensated, and peaks between 0.1 and 2
/// without.
#[test]
fn decoupling_at_tolerance_1e_10() {
    let mut peaks = Vec::new();
    for compensate in [true, false] {
        let m = ModalArm {
            uz1: 100.0,
            compensate_gamma: compensate,
            ..Default::default()
        };
        let traj = run(m, 1e-3, 5.0, 1e-10);
        let peak_z2 = traj.iter().map(|(_, m)| m.z2.abs()).fold(0.0, f64::max);
        let peak_z1 = traj.iter().map(|(_, m)| m.z1.abs()).fold(0.0, f64::max);
        peaks.push((peak_z1, peak_z2));
    }
    eprintln!(
        "ModalArm decoupling (tol 1e-10): peaks (|z1|, |z2|) compensated {:?}, uncompensated {:?}",
        peaks[0], peaks[1]
    );
    assert!(peaks[0].0 > 1.0);
    assert!(peaks[0].1 < 1e-8, "compensated peak |z2| = {}", peaks[0].1);
    assert!(
        peaks[1].1 > 0.1 && peaks[1].1 < 2.0,
        "uncompensated peak |z2| = {}",
        peaks[1].1
    );
}

/// The adaptive engine and the fixed-step RK4 reference agree on the state after 2 s.
#[test]
fn engine_agrees_with_reference_integrator() {
    let m = ModalArm {
        uz1: 100.0,
        uz2: -20.0,
        q1_start: 0.3,
        dq2_start: 1.0,
        ..Default::default()
    };
    let traj = run(m.clone(), 1e-2, 2.0, 1e-10);
    let end = &traj.last().unwrap().1;
    let f = |t: f64, x: &[f64; 4]| {
        let mut dx = [0.0; 4];
        m.derivatives(t, x, &mut dx);
        dx
    };
    let mut x = [m.q1_start, m.q2_start, m.dq1_start, m.dq2_start];
    let h = 1e-4;
    for i in 0..20000 {
        x = rk4::step(&f, i as f64 * h, &x, h);
    }
    let diff = x
        .iter()
        .zip(&end.x)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!("ModalArm engine vs RK4 after 2 s: max state difference {diff:.2e}");
    assert!(diff < 1e-7, "{diff}");
}

/// The limit cycle reaches H_d from below and from above (mode 1, the experiments' setting,
/// q_d = (pi/6, pi/3)), and eq. 27 holds along the integrated trajectory: the change of H over
/// each step equals the integral of -k_V (H - H_d) z'^2 (Simpson's rule on the 2 ms grid).
#[test]
fn energy_control_from_below_and_above() {
    for (offset, below) in [(0.05, true), (0.6, false)] {
        let m = ModalArm {
            limit_cycle: true,
            xi1: 0.0,
            xi2: 1.0,
            q1_des: FRAC_PI_6,
            q2_des: FRAC_PI_3,
            q1_start: FRAC_PI_6 + offset,
            q2_start: FRAC_PI_3,
            ..Default::default()
        };
        let h = 1e-3;
        let traj = run(m.clone(), h, 12.0, 1e-10);
        let mut first = m.clone();
        first.initialize(&mut Context::discard()).unwrap();
        assert_eq!(first.h < m.h_d, below, "start H = {}", first.h);
        let rhs: Vec<f64> = traj
            .iter()
            .map(|(_, s)| -s.k_v * (s.h - s.h_d) * s.dz1 * s.dz1)
            .collect();
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for i in (0..traj.len() - 2).step_by(2) {
            let dh = traj[i + 2].1.h - traj[i].1.h;
            let integral = 2.0 * h / 6.0 * (rhs[i] + 4.0 * rhs[i + 1] + rhs[i + 2]);
            worst = worst.max((dh - integral).abs());
            scale = scale.max(dh.abs());
        }
        let last = traj.last().unwrap().1.h;
        eprintln!(
            "ModalArm energy: H {:.5} -> {last:.8}; eq. 27 integrated residual {worst:.2e} (step change up to {scale:.2e})",
            first.h
        );
        assert!(worst < 1e-6 * scale, "eq. 27 residual {worst}");
        assert!((last - m.h_d).abs() < 1e-4 * m.h_d, "H -> {last}");
    }
}

/// Without a push the equilibrium stays at rest under the limit cycle (z = z' = 0 is a fixed
/// point of (26)); gravity is compensated exactly.
#[test]
fn equilibrium_stays_at_rest() {
    let m = ModalArm {
        limit_cycle: true,
        q1_des: 0.4,
        q2_des: -0.9,
        q1_start: 0.4,
        q2_start: -0.9,
        ..Default::default()
    };
    let traj = run(m, 0.1, 2.0, 1e-10);
    let end = &traj.last().unwrap().1;
    assert!((end.q1 - 0.4).abs() < 1e-12 && (end.q2 + 0.9).abs() < 1e-12);
    assert!(end.h.abs() < 1e-20);
    // the holding torque is the gravity torque
    let g = end.arm().gravity(&nalgebra::Vector2::new(0.4, -0.9));
    assert!((end.tau1 - g[0]).abs() < 1e-10 && (end.tau2 - g[1]).abs() < 1e-10);
}

/// Hostile-host regression: a step over an endless horizon with the arm moving ends at the
/// solver's work budget with Discard (step failed) and the time reached, instead of running
/// for minutes.
#[test]
fn an_endless_step_is_discarded_at_the_work_budget() {
    use fmu::instance::{Instance, Lifecycle};
    use fmu::log::{MemorySink, Status};
    let vr = fmu::testing::vr::<ModalArm>;
    let mut i = Instance::<ModalArm>::new("arm", false, Box::new(MemorySink::default())).unwrap();
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.set(&[vr("uz1")], &[-0.0726]), Status::Ok);
    assert_eq!(i.do_step(0.0, 1e300), Status::Discard);
    assert_eq!(i.lifecycle(), Lifecycle::StepFailed);
    assert!(i.time() > 0.0 && i.time() < 1e300, "{}", i.time());
    // Step failed: no further step, but values and the time reached can be read.
    assert_eq!(i.do_step(i.time(), 1e-3), Status::Error);
    let mut q = [0.0];
    assert_eq!(i.get(&[vr("q1")], &mut q), Status::Ok);
    assert!(q[0].is_finite());
}

/// The memo of the accelerations never changes a result: after a change of a state, an input
/// or a parameter the derivatives are those of a model that never evaluated anything.
#[test]
fn memoized_derivatives_follow_every_change() {
    let fresh = |m: &ModalArm, x: &[f64; 4]| {
        let mut dx = [0.0; 4];
        let m = ModalArm {
            memo: Default::default(),
            ..m.clone()
        };
        m.derivatives(0.0, x, &mut dx);
        dx
    };
    let mut m = ModalArm::default();
    let x = [0.3, -0.4, 1.2, 0.7];
    let mut dx = [0.0; 4];
    let mut seen = Vec::new();
    let changes: [fn(&mut ModalArm); 5] = [
        |_| {},
        |m| m.uz1 = 3.0,
        |m| m.k1 = 25.0,
        |m| m.compensate_gamma = false,
        |m| m.q2_des = -0.0,
    ];
    for change in changes {
        change(&mut m);
        for _ in 0..2 {
            m.derivatives(0.0, &x, &mut dx);
            assert_eq!(dx.map(f64::to_bits), fresh(&m, &x).map(f64::to_bits));
        }
        seen.push(dx);
    }
    // Each change (but the sign of a zero) moved the accelerations.
    for i in 1..4 {
        assert_ne!(seen[i], seen[i - 1], "change {i}");
    }
    let x2 = [0.3, -0.4, 1.2, 0.8];
    m.derivatives(0.0, &x2, &mut dx);
    assert_eq!(dx, fresh(&m, &x2));
    assert_ne!(dx, seen[4]);
}

//! The plant FMU model under the framework's solver.

use crate::VsaArm;
use arm::parameters::VsaDrive;
use fmu::solve::Engine;
use fmu::{Context, Model};

fn run(mut m: VsaArm, h: f64, t_end: f64) -> VsaArm {
    let mut ctx = Context::discard();
    m.validate().unwrap();
    m.initialize(&mut ctx).unwrap();
    let mut engine = Engine::new::<VsaArm>();
    let n = (t_end / h).round() as usize;
    for i in 0..n {
        let (t0, t1) = (i as f64 * h, (i + 1) as f64 * h);
        m.step_begin(t0, h, &mut ctx).unwrap();
        engine
            .advance(&mut m, t0, t1, 1e-10, false, &mut ctx)
            .unwrap();
    }
    m.outputs(t_end);
    m
}

/// Links, motors and springs conserve their total energy with the motor torques at zero.
fn total_energy(m: &VsaArm) -> f64 {
    let p = m.params();
    let s = arm::vsa::VsaState::from_array(&m.x);
    let mut e = p.arm.energy(&s.q, &s.dq);
    for i in 0..2 {
        let phi = s.theta[i] - s.q[i];
        let k = p.springs[i].k_psi;
        e += 0.5 * p.b[i] * s.dtheta[i] * s.dtheta[i]
            + k * (0.5 * phi * phi + phi.powi(4) / (4.0 * p.springs[i].phi0.powi(2)));
    }
    e
}

#[test]
fn description_is_consistent() {
    fmu::description::check::<VsaArm>().unwrap();
    let xml = fmu::description::fmi2_xml::<VsaArm>().unwrap();
    for name in [
        "K_psi1", "B2", "phi0", "tau_m1", "theta2", "dtau1", "P_motor",
    ] {
        assert!(xml.contains(&format!("name=\"{name}\"")), "{name}");
    }
}

#[test]
fn unforced_motion_conserves_energy() {
    let mut m = VsaArm {
        q1_start: 0.3,
        q2_start: -0.5,
        dq1_start: 1.0,
        dq2_start: 0.5,
        equilibrium_start: false,
        theta1_start: 0.5,
        theta2_start: -0.6,
        ..Default::default()
    };
    m.initialize(&mut Context::discard()).unwrap();
    let e0 = total_energy(&m);
    let end = run(m, 0.01, 3.0);
    let e1 = total_energy(&end);
    assert!((e1 - e0).abs() < 1e-7 * e0.abs(), "{e0} -> {e1}");
}

/// Started at the static deflection and held by motor torques equal to the gravity torques,
/// the arm stays at rest.
#[test]
fn equilibrium_start_is_at_rest() {
    let q = [0.4, 0.7];
    let mut m = VsaArm {
        q1_start: q[0],
        q2_start: q[1],
        ..Default::default()
    };
    let g = m.params().arm.gravity(&nalgebra::Vector2::from(q));
    [m.tau_m1, m.tau_m2] = [g[0], g[1]];
    let end = run(m, 0.1, 2.0);
    assert!((end.x[0] - q[0]).abs() < 1e-9 && (end.x[1] - q[1]).abs() < 1e-9);
    assert!((end.tau1 - g[0]).abs() < 1e-6, "{} {g}", end.tau1);
}

#[test]
fn validation_names_the_parameter() {
    let e = VsaArm {
        drive: VsaDrive {
            b2: 0.0,
            ..VsaDrive::default()
        },
        ..Default::default()
    }
    .validate()
    .unwrap_err();
    assert!(e.contains("B2"), "{e}");
    let e = VsaArm {
        drive: VsaDrive {
            k_psi1: -1.0,
            ..VsaDrive::default()
        },
        ..Default::default()
    }
    .validate()
    .unwrap_err();
    assert!(e.contains("K_psi1"), "{e}");
}

/// Hostile-host regression: parameters that make the dynamics extremely stiff (accepted at
/// initialization) end a 1 ms step at the solver's work budget with Discard, in bounded time.
#[test]
fn a_stiff_step_is_discarded_at_the_work_budget() {
    use fmu::instance::{Instance, Lifecycle};
    use fmu::log::{MemorySink, Status};
    let vr = fmu::testing::vr::<VsaArm>;
    let mut i = Instance::<VsaArm>::new("arm", false, Box::new(MemorySink::default())).unwrap();
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(
        i.set(&[vr("l1"), vr("dq1_start")], &[1e20, -1.0]),
        Status::Ok
    );
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let s = i.do_step(0.0, 1e-3);
    assert_eq!(s, Status::Discard);
    assert_eq!(i.lifecycle(), Lifecycle::StepFailed);
    assert!(i.time() < 1e-3);
}

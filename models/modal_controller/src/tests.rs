//! The controller FMU model: declarations, sampling period, and its outputs against `arm::vsa`.

use crate::ModalLimitCycleController;
use fmu::{Context, Model};

#[test]
fn description_is_consistent() {
    fmu::description::check::<ModalLimitCycleController>().unwrap();
    let xml = fmu::description::fmi2_xml::<ModalLimitCycleController>().unwrap();
    for name in [
        "tau_m1", "tau_m2", "K_tau1", "xi_tau", "period", "dtau2", "uz1",
    ] {
        assert!(xml.contains(&format!("name=\"{name}\"")), "{name}");
    }
}

#[test]
fn a_step_of_another_size_is_an_error() {
    let mut c = ModalLimitCycleController::default();
    c.validate().unwrap();
    let mut ctx = Context::discard();
    c.initialize(&mut ctx).unwrap();
    c.step_begin(0.0, 1e-3, &mut ctx).unwrap();
    let e = c.step_begin(1e-3, 2e-3, &mut ctx).unwrap_err();
    assert!(e.contains("period"), "{e}");
}

/// At the plant's static equilibrium at q_d the desired torque is the gravity torque, the
/// torque error is zero and the motor torque equals it.
#[test]
fn equilibrium_gives_the_holding_torque() {
    let mut c = ModalLimitCycleController {
        q_des: [0.5, 0.3],
        ..Default::default()
    };
    let p = c.controller().plant;
    let q = nalgebra::Vector2::new(0.5, 0.3);
    let s = arm::vsa::VsaState {
        q,
        dq: nalgebra::Vector2::zeros(),
        theta: p.static_motor_positions(&q),
        dtheta: nalgebra::Vector2::zeros(),
    };
    let m = p.measure(&s);
    c.inp[..8].copy_from_slice(&s.to_array());
    c.inp[8..10].copy_from_slice(m.tau.as_slice());
    c.inp[10..12].copy_from_slice(m.dtau.as_slice());
    c.outputs(0.0);
    let g = p.arm.gravity(&q);
    for i in 0..2 {
        assert!(
            (c.out[i] - g[i]).abs() < 1e-9,
            "tau_m{}: {} vs {}",
            i + 1,
            c.out[i],
            g[i]
        );
        assert!(c.out[4 + i].abs() < 1e-9);
    }
}

/// Hostile-host regressions: finite parameters that make the torques overflow are accepted
/// as values, but an initialization or a step that would leave a non-finite output fails
/// instead of returning OK with `inf`/`nan`, naming the output.
#[test]
fn overflowing_torques_are_never_returned_with_ok() {
    use fmu::instance::{Instance, Lifecycle};
    use fmu::log::{MemorySink, Status};
    let vr = fmu::testing::vr::<ModalLimitCycleController>;
    let new = || {
        Instance::<ModalLimitCycleController>::new("c", false, Box::new(MemorySink::default()))
            .unwrap()
    };
    let mut i = new();
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.set(&[vr("xi_tau")], &[1.7e308]), Status::Ok);
    let s = i.exit_initialization_mode();
    if s == Status::Ok {
        // Accepted only if every torque stayed finite.
        let mut tau = [0.0; 2];
        assert_eq!(i.get(&[vr("tau_m1"), vr("tau_m2")], &mut tau), Status::Ok);
        assert!(tau.iter().all(|v| v.is_finite()), "{tau:?}");
    } else {
        assert_eq!(s, Status::Error);
        assert_eq!(i.lifecycle(), Lifecycle::Error);
    }
    let mut i = new();
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.set(&[vr("K_psi2")], &[5e-324]), Status::Ok);
    let init = i.exit_initialization_mode();
    let mut ok_steps = 0;
    if init == Status::Ok {
        for k in 0..20 {
            let s = i.do_step(k as f64 * 1e-3, 1e-3);
            if s != Status::Ok {
                assert!(matches!(s, Status::Discard | Status::Error), "{s:?}");
                break;
            }
            ok_steps += 1;
            let mut tau = [0.0; 2];
            assert_eq!(i.get(&[vr("tau_m1"), vr("tau_m2")], &mut tau), Status::Ok);
            assert!(tau.iter().all(|v| v.is_finite()), "{tau:?}");
        }
    }
    println!("K_psi2 = 5e-324: init {init:?}, {ok_steps} OK steps");
}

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
    assert!(xml.contains("canHandleVariableCommunicationStepSize=\"false\""));
    assert!(xml.contains("whole multiple"));
    // FMI 2.0 has no fixedInternalStepSize; FMI 3.0 declares the default period.
    assert!(!xml.contains("fixedInternalStepSize"));
    let xml3 = fmu::description::fmi3_xml::<ModalLimitCycleController>().unwrap();
    assert!(
        xml3.contains("fixedInternalStepSize=\"0.001\""),
        "{}",
        &xml3[..xml3.find("<UnitDefinitions").unwrap_or(xml3.len())]
    );
    assert_eq!(
        Some(ModalLimitCycleController::default().period),
        ModalLimitCycleController::INFO
            .capabilities
            .fixed_internal_step_size
    );
}

#[test]
fn a_step_of_another_size_is_an_error() {
    let mut c = ModalLimitCycleController::default();
    c.validate().unwrap();
    let mut ctx = Context::discard();
    c.initialize(&mut ctx).unwrap();
    c.step_begin(0.0, 1e-3, &mut ctx).unwrap();
    for h in [
        2.5e-3,
        1.5e-3,
        0.5e-3,
        1e-3 * (1.0 + 3e-9),
        1e-2 * (1.0 - 3e-9),
    ] {
        let e = c.step_begin(1e-3, h, &mut ctx).unwrap_err();
        assert!(e.contains("differs from the sampling period"), "{h}: {e}");
    }
}

#[test]
fn whole_multiples_of_the_period_are_accepted() {
    use crate::samples_in_step;
    assert_eq!(samples_in_step(1e-3, 1e-3), Some(1.0));
    assert_eq!(samples_in_step(1e-2, 1e-3), Some(10.0));
    // Within 1e-9 relative, as a host's accumulated step sizes are.
    assert_eq!(samples_in_step(0.1 + 0.2 - 0.3 + 1e-2, 1e-3), Some(10.0));
    assert_eq!(samples_in_step(1e-2 * (1.0 + 5e-10), 1e-3), Some(10.0));
    assert_eq!(samples_in_step(1e3, 1e-3), Some(1e6));
    for (h, p) in [
        (1e-2 * (1.0 + 2e-9), 1e-3),
        (2.5e-3, 1e-3),
        (4e-4, 1e-3),
        (0.0, 1e-3),
        (-1e-3, 1e-3),
        (f64::NAN, 1e-3),
        (f64::INFINITY, 1e-3),
        (1e-3, 0.0),
    ] {
        assert_eq!(samples_in_step(h, p), None, "h = {h}, period = {p}");
    }
    let mut c = ModalLimitCycleController::default();
    let mut ctx = Context::discard();
    c.initialize(&mut ctx).unwrap();
    for h in [1e-2, 2e-2, 1e3] {
        c.step_begin(0.0, h, &mut ctx).unwrap();
    }
}

/// A step of ten periods gives, bit for bit, what ten single-period steps with the same held
/// inputs give, through the FMI layer (outputs as after the last sample), and a step of 1e6
/// periods is one call of bounded work that returns OK.
#[test]
fn a_step_of_many_periods_equals_its_single_samples() {
    use fmu::instance::Instance;
    use fmu::log::{MemorySink, Status};
    let vr = fmu::testing::vr::<ModalLimitCycleController>;
    let outs: Vec<u32> = [
        "tau_m1", "tau_m2", "tau_d1", "tau_d2", "e_tau1", "e_tau2", "z1", "z2", "dz1", "dz2", "H",
    ]
    .iter()
    .map(|n| vr(n))
    .collect();
    let inputs = [
        (vr("q1"), 0.3),
        (vr("dq1"), -0.2),
        (vr("theta1"), 0.35),
        (vr("tau1"), 1.5),
        (vr("dtau2"), 0.7),
    ];
    let run = |steps: &[f64]| {
        let mut i =
            Instance::<ModalLimitCycleController>::new("c", false, Box::new(MemorySink::default()))
                .unwrap();
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        let mut t = 0.0;
        let mut last = vec![0.0; outs.len()];
        for (k, &h) in steps.iter().enumerate() {
            // The inputs change once, before the first step, and are held afterwards.
            if k == 0 {
                for (r, v) in inputs {
                    assert_eq!(i.set(&[r], &[v]), Status::Ok);
                }
            }
            assert_eq!(i.do_step(t, h), Status::Ok, "step {k} of {h} s");
            t += h;
            assert_eq!(i.get(&outs, &mut last), Status::Ok);
        }
        last
    };
    let one = run(&[1e-2]);
    let ten = run(&[1e-3; 10]);
    assert!(
        one.iter().all(|v| v.is_finite()) && one[0] != 0.0,
        "{one:?}"
    );
    assert_eq!(
        one.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        ten.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(run(&[1e3]), one);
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

/// The memo of the outputs never changes a result: after a change of an input or a parameter
/// the outputs are those of a controller that never evaluated anything.
#[test]
fn memoized_outputs_follow_every_change() {
    let fresh = |m: &ModalLimitCycleController| {
        let mut m = ModalLimitCycleController {
            memo: Default::default(),
            ..m.clone()
        };
        m.outputs(0.0);
        m.out
    };
    let mut m = ModalLimitCycleController::default();
    m.inp[..4].copy_from_slice(&[0.2, 0.1, 0.5, -0.3]);
    let changes: [fn(&mut ModalLimitCycleController); 5] = [
        |_| {},
        |m| m.inp[3] = 0.4,
        |m| m.inp[13] = 2.0,
        |m| m.k_tau[1] = 7.0,
        |m| m.use_ddtau_d = false,
    ];
    let mut last: Option<[f64; 11]> = None;
    for (i, change) in changes.into_iter().enumerate() {
        change(&mut m);
        let mut ctx = Context::discard();
        m.step_begin(0.0, m.period, &mut ctx).unwrap();
        m.outputs(0.0);
        assert_eq!(m.out.map(f64::to_bits), fresh(&m).map(f64::to_bits));
        if let Some(prev) = last {
            assert_ne!(m.out, prev, "change {i}");
        }
        last = Some(m.out);
    }
}

//! docs/examples/vsa_arm.toml through `harness::cosim`: the VSA plant under the sampled modal
//! limit-cycle controller, with freshly packaged FMUs.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;
use std::sync::OnceLock;

use harness::cosim::cosimulate;
use harness::package::{package, workspace_root};
use harness::registry::models;
use harness::registry::vsa_arm::runs::{
    H_D, Preset, deviation, energy_deviation, reference_zoh, same_instant_residual, torque_error,
    vsa_system_file,
};

/// Packages VsaArm and ModalLimitCycleController once per test binary into a private directory.
fn fmus() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("harness-vsa-system-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let entries: Vec<_> = models()
            .iter()
            .filter(|e| e.model == "VsaArm" || e.model == "ModalLimitCycleController")
            .copied()
            .collect();
        assert_eq!(entries.len(), 2);
        package(&workspace_root(), &entries, &dir, false).unwrap();
        dir
    })
}

#[test]
fn the_example_names_the_packaged_fmus_and_steps_at_the_controller_period() {
    let s = harness::cosim::SystemFile::read(&workspace_root().join("docs/examples/vsa_arm.toml"))
        .unwrap();
    let files: Vec<_> = s
        .fmus
        .iter()
        .map(|f| f.path.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(files, ["VsaArm.fmu", "ModalLimitCycleController.fmu"]);
    let period = s.fmus[1].parameters["period"].as_float().unwrap();
    assert_eq!(s.experiment.step, period);
    assert_eq!(s.connections.len(), 14);
}

#[test]
#[cfg_attr(debug_assertions, ignore = "co-simulation of 5 s: run with --release")]
fn sampled_vsa_loop_tracks_the_torque_and_reaches_the_energy() {
    let stop = 5.0;
    let system = vsa_system_file(&workspace_root(), fmus(), stop, Preset::MATCHED).unwrap();
    let t = cosimulate(&system).unwrap();
    assert_eq!(t.time.len(), 5001);

    let (e, tau) = torque_error(&t, 3.0).unwrap();
    let e0 = t.column("ctrl.e_tau1").unwrap()[0].abs();
    let h_dev = energy_deviation(&t, "ctrl.H", 3.0).unwrap();
    let h0 = t.column("ctrl.H").unwrap()[0];
    eprintln!(
        "VSA system 1 ms: |e1(0)| {e0:.3} N m; steady peak |e| (3-5 s) {e:.3e} N m = {:.4} % of peak |tau| {tau:.3} N m; \
         H {h0:.5} -> within {:.3} % of H_d",
        100.0 * e / tau,
        100.0 * h_dev
    );
    assert!(e0 > 1.0, "the run must start with a torque error: {e0}");
    assert!(
        e / tau < 1e-3,
        "steady torque error {e} vs peak torque {tau}"
    );
    assert!((h0 - H_D).abs() / H_D > 0.05, "H must start off H_d: {h0}");
    assert!(h_dev < 0.02, "H off H_d by {h_dev}");

    // No sample of delay: the plant's motor power at t_k uses the controller's tau_m(t_k) ...
    let same = same_instant_residual(&t).unwrap();
    assert!(same < 1e-9, "{same}");
    // ... and the trajectory follows a zero-order-hold loop without delay, not one with.
    let now = reference_zoh(1e-3, 5000, false).unwrap();
    let late = reference_zoh(1e-3, 5000, true).unwrap();
    let (d_now, d_late) = (deviation(&t, &now).unwrap(), deviation(&t, &late).unwrap());
    eprintln!("max |q - q_ref|: {d_now:.3e} (no delay), {d_late:.3e} (one sample of delay)");
    assert!(d_now < 1e-6, "{d_now}");
    assert!(d_late > 100.0 * d_now, "{d_late} vs {d_now}");
}

#[test]
fn a_step_other_than_a_whole_multiple_of_the_period_is_refused() {
    let mut system = vsa_system_file(&workspace_root(), fmus(), 0.01, Preset::MATCHED).unwrap();
    system.experiment.step = 2.5e-3;
    let e = cosimulate(&system).unwrap_err();
    assert!(e.contains("differs from the sampling period"), "{e}");
}

/// A master stepping at 10 ms drives the 1 ms controller like a 10 ms one: the ten samples of
/// each step see the inputs held, so the loop is the same, bit for bit, as with period = 10 ms.
#[test]
fn the_loop_at_ten_periods_per_step_is_the_loop_sampled_at_that_step() {
    let run = |period: f64| {
        let mut s = vsa_system_file(&workspace_root(), fmus(), 0.5, Preset::MATCHED).unwrap();
        s.experiment.step = 1e-2;
        s.fmus[1]
            .parameters
            .insert("period".into(), toml::Value::Float(period));
        cosimulate(&s).unwrap()
    };
    let (multi, single) = (run(1e-3), run(1e-2));
    assert_eq!(multi.time.len(), 51);
    for name in [
        "plant.q1",
        "plant.q2",
        "plant.theta1",
        "ctrl.tau_m1",
        "ctrl.H",
    ] {
        let (a, b) = (multi.column(name).unwrap(), single.column(name).unwrap());
        assert!(a.iter().any(|v| *v != a[0]), "{name} does not move");
        assert_eq!(a, b, "{name}");
    }
}

/// Through the packaged binaries, FMI 2.0 and 3.0: one step of 10 periods gives what 10 steps
/// of one period give with the same held inputs, 1e6 periods in one step are accepted, a step
/// of 2.5 periods is refused with the message, and FMI 3.0 declares the period as
/// `fixedInternalStepSize`.
#[test]
fn the_controller_fmus_take_whole_multiples_of_the_period() {
    use harness::import::{Fmu, InstanceOptions};
    let dir = fmus();
    for (path, fixed) in [
        (dir.join("ModalLimitCycleController.fmu"), None),
        (
            harness::package::fmi3_dir(dir).join("ModalLimitCycleController.fmu"),
            Some(1e-3),
        ),
    ] {
        let fmu = Fmu::open(&path).unwrap();
        let d = fmu.description();
        let cs = d.co_simulation.as_ref().unwrap();
        assert_eq!(cs.fixed_internal_step_size, fixed, "{}", path.display());
        assert!(!cs.can_handle_variable_communication_step_size);
        let vr = |n: &str| d.variable(n).unwrap().value_reference;
        let outs: Vec<u32> = ["tau_m1", "tau_m2", "tau_d1", "e_tau2", "z1", "dz2", "H"]
            .iter()
            .map(|n| vr(n))
            .collect();
        let run = |steps: &[f64]| -> Result<Vec<f64>, String> {
            let options = InstanceOptions {
                logging_on: true,
                ..Default::default()
            };
            let mut i = fmu
                .instantiate("ctrl", options)
                .map_err(|e| e.to_string())?;
            i.setup_experiment(None, 0.0, None).unwrap();
            i.enter_initialization_mode().unwrap();
            i.exit_initialization_mode().unwrap();
            i.set_real(&[vr("q1"), vr("dq2"), vr("tau1")], &[0.4, -0.3, 2.0])
                .unwrap();
            let mut t = 0.0;
            for &h in steps {
                i.do_step(t, h, true).map_err(|e| e.to_string())?;
                t += h;
            }
            Ok(i.get_real(&outs).unwrap())
        };
        let one = run(&[1e-2]).unwrap();
        assert!(
            one.iter().all(|v| v.is_finite()) && one[0] != 0.0,
            "{one:?}"
        );
        assert_eq!(run(&[1e-3; 10]).unwrap(), one, "{}", path.display());
        assert_eq!(run(&[1e3]).unwrap(), one, "{}", path.display());
        let e = run(&[1e-3, 2.5e-3]).unwrap_err();
        assert!(
            e.contains("differs from the sampling period 0.001 s"),
            "{}: {e}",
            path.display()
        );
    }
}

/// The `harness verify` rows of this model, on the freshly packaged FMUs (ModalArm included).
#[test]
#[cfg_attr(debug_assertions, ignore = "long simulations: run with --release")]
fn verify_rows_pass() {
    let dir = std::env::temp_dir().join(format!("harness-vsa-verify-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let entries: Vec<_> = models()
        .iter()
        .filter(|e| ["VsaArm", "ModalLimitCycleController", "ModalArm"].contains(&e.model))
        .copied()
        .collect();
    package(&workspace_root(), &entries, &dir, false).unwrap();
    let ctx = harness::verify::Context {
        root: workspace_root(),
        fmus: dir.clone(),
        test_fmus: dir.clone(),
        scratch: dir.clone(),
    };
    let scenario = harness::registry::scenarios()
        .into_iter()
        .find(|s| s.name == harness::registry::vsa_arm::verify::NAME)
        .expect("the scenario is registered");
    let rows = harness::verify::run(&ctx, &[scenario]);
    eprint!("{}", harness::verify::table(&rows));
    assert!(rows.len() >= 15, "{} rows", rows.len());
    assert!(rows.iter().all(|r| r.pass));
}

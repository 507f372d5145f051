//! The packaged Thrower.fmu through the C ABI (the importer), as any FMI host sees it, against
//! the `thrower` crate's closed forms.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;
use std::sync::OnceLock;

use harness::import::{Fmu, InstanceOptions, Value};
use harness::registry::thrower::runs::{Sample, Setup, ThrowerRun, throw_until_released};
use harness::registry::thrower::verify::{cases, floored, reference, run_samples};
use thrower::throw::Event;

/// target/fmus/Thrower.fmu, packaged (Thrower only) if it is missing.
fn thrower_fmu() -> Fmu {
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    let path = PATH.get_or_init(|| {
        let root = harness::package::workspace_root();
        let out = harness::package::output_dir(&root, false);
        let path = out.join("Thrower.fmu");
        if !path.is_file() {
            let entries: Vec<_> = harness::registry::models()
                .iter()
                .filter(|e| e.model == "Thrower")
                .copied()
                .collect();
            assert_eq!(entries.len(), 1, "Thrower is not registered");
            harness::package::package(&root, &entries, &out, false).unwrap();
        }
        path
    });
    Fmu::open(path).unwrap()
}

#[test]
fn trajectories_match_closed_forms_at_every_step_size() {
    let fmu = thrower_fmu();
    for limit in 0..3 {
        for (k, b, name) in cases() {
            let setup = Setup::paper(k, b).with_limit(limit);
            let p = setup.params();
            let th = reference(&setup);
            let t_end = 0.6;
            let mut finals = Vec::new();
            for h in [1e-4, 1e-3, 1e-2] {
                let end = if h < 1e-3 { 0.1 } else { t_end };
                let samples = run_samples(&fmu, &setup, h, end).unwrap();
                assert_eq!(samples.len(), (end / h).round() as usize);
                for s in &samples {
                    let r = th.state_at(s.t);
                    for (a, b, floor, what) in [
                        (s.x_l, r.x_l, p.l_motor, "x_l"),
                        (s.v_l, r.v_l, p.rigid_velocity(), "v_l"),
                        (s.x_m, r.x_m, p.l_motor, "x_m"),
                        (s.v_m, r.v_m, p.rigid_velocity(), "v_m"),
                    ] {
                        let e = floored(a, b, floor);
                        assert!(
                            e < 1e-9,
                            "{name}, limit {limit}, h {h}, t {}: {what} {a} vs {b} ({e:e})",
                            s.t
                        );
                    }
                }
                if h >= 1e-3 {
                    finals.push(*samples.last().unwrap());
                }
            }
            // The same answer at h = 1e-3 and 1e-2.
            let (a, c) = (finals[0], finals[1]);
            assert!((a.t - c.t).abs() < 1e-12);
            for (x, y) in [
                (a.x_l, c.x_l),
                (a.v_l, c.v_l),
                (a.x_m, c.x_m),
                (a.v_m, c.v_m),
                (a.t_release, c.t_release),
                (a.v_release, c.v_release),
            ] {
                assert!(floored(x, y, 1.0) < 1e-10, "{name} {limit}: {x} vs {y}");
            }
        }
    }
}

#[test]
fn release_and_stroke_against_the_bisection_reference() {
    let fmu = thrower_fmu();
    for limit in 0..3 {
        for (k, b, name) in cases() {
            let setup = Setup::paper(k, b).with_limit(limit);
            let th = reference(&setup);
            let (tr, vr) = (th.t_release.unwrap(), th.v_release.unwrap());
            for h in [1e-3, 1e-2] {
                let s = throw_until_released(&fmu, &setup, h).unwrap();
                assert!(s.released, "{name} {limit} h {h}: not released");
                // Stopped at the first communication point at or after the release.
                assert!(s.t >= tr && s.t < tr + h + 1e-12, "{name} {limit} h {h}");
                assert!(
                    (s.t_release - tr).abs() < 1e-11,
                    "{name} {limit} h {h}: t_release {} vs {tr}",
                    s.t_release
                );
                assert!(
                    floored(s.v_release, vr, 1.0) < 1e-9,
                    "{name} {limit} h {h}: v_release {} vs {vr}",
                    s.v_release
                );
                match th.t_stroke {
                    Some(ts) if ts <= tr => {
                        assert!((s.t_stroke - ts).abs() < 1e-11, "{name} {limit}: t_stroke");
                        let vs = th.v_at_stroke.unwrap();
                        assert!(floored(s.v_at_stroke, vs, 1.0) < 1e-9, "{name} {limit}");
                    }
                    // Released before the stroke end: not reached yet.
                    _ => assert_eq!((s.t_stroke, s.v_at_stroke), (0.0, 0.0)),
                }
            }
        }
    }
}

fn bits(s: &Sample) -> Vec<u64> {
    [
        s.t,
        s.x_l,
        s.v_l,
        s.x_m,
        s.v_m,
        s.t_stroke,
        s.v_at_stroke,
        s.t_release,
        s.v_release,
        s.v_m_max,
        s.delta_max,
        f64::from(u8::from(s.released)),
    ]
    .iter()
    .map(|v| v.to_bits())
    .collect()
}

fn continue_to(run: &mut ThrowerRun, from: usize, to: usize, h: f64) -> Vec<Vec<u64>> {
    (from + 1..=to)
        .map(|i| {
            run.advance_to(i as f64 * h).unwrap();
            bits(&run.sample().unwrap())
        })
        .collect()
}

#[test]
fn serialized_state_mid_throw_continues_bit_identically() {
    let fmu = thrower_fmu();
    // Sliding at v_max: the saved state must carry the motor mode, not only x and v.
    let setup = Setup::paper(2000.0, 0.0).with_limit(1);
    let th = reference(&setup);
    let (t_limit, _) = *th
        .events
        .iter()
        .find(|(_, e)| *e == Event::VelocityLimit)
        .unwrap();
    let t_next = th.events.iter().find(|(t, _)| *t > t_limit).unwrap().0;
    let h = 1e-3;
    let mid = ((0.5 * (t_limit + t_next)) / h).round() as usize;
    assert!((mid as f64 * h) > t_limit && (mid as f64 * h) < t_next);
    let end = ((th.t_release.unwrap() + 0.05) / h).ceil() as usize;

    let mut a = ThrowerRun::start(&fmu, "a", &setup).unwrap();
    for i in 1..=mid {
        a.advance_to(i as f64 * h).unwrap();
    }
    assert_eq!(a.instance().get("phase").unwrap(), Value::Integer(2));
    let state = a.instance().get_fmu_state().unwrap();
    let bytes = a.instance().serialize_fmu_state(&state).unwrap();
    a.instance().free_fmu_state(state).unwrap();
    let original = continue_to(&mut a, mid, end, h);
    assert_eq!(*original.last().unwrap().last().unwrap(), 1f64.to_bits());

    // Into a fresh instance (initialized with the defaults, not the throw's parameters).
    let mut b = ThrowerRun::start(&fmu, "b", &Setup::paper(500.0, 10.0)).unwrap();
    let restored = b.instance().deserialize_fmu_state(&bytes).unwrap();
    b.instance().set_fmu_state(&restored).unwrap();
    b.instance().free_fmu_state(restored).unwrap();
    b.set_time(mid as f64 * h);
    assert_eq!(continue_to(&mut b, mid, end, h), original);

    // Back into the instance that saved it, after it ran on.
    let restored = a.instance().deserialize_fmu_state(&bytes).unwrap();
    a.instance().set_fmu_state(&restored).unwrap();
    a.instance().free_fmu_state(restored).unwrap();
    a.set_time(mid as f64 * h);
    assert_eq!(continue_to(&mut a, mid, end, h), original);
}

#[test]
fn invalid_parameters_are_rejected_by_name() {
    let fmu = thrower_fmu();
    for (name, value) in [("m_m", 0.0), ("B", -1.0)] {
        let mut inst = fmu.instantiate("bad", InstanceOptions::default()).unwrap();
        inst.set(name, &Value::Real(value)).unwrap();
        inst.setup_experiment(None, 0.0, None).unwrap();
        let err = inst
            .enter_initialization_mode()
            .and_then(|()| inst.exit_initialization_mode())
            .expect_err("an invalid parameter must fail the initialization")
            .to_string();
        assert!(
            err.contains(&format!("parameter {name} ")),
            "{name}: error does not name it: {err}"
        );
        assert!(
            inst.log()
                .iter()
                .any(|m| m.to_string().contains(&format!("parameter {name} "))),
            "{name}: not logged"
        );
    }
}

#[test]
fn the_verify_scenario_reports_only_passing_rows() {
    let _ = thrower_fmu();
    let root = harness::package::workspace_root();
    let ctx = harness::verify::Context {
        fmus: harness::package::output_dir(&root, false),
        test_fmus: harness::package::output_dir(&root, true),
        scratch: std::env::temp_dir(),
        root,
    };
    let scenario: Vec<_> = harness::registry::scenarios()
        .into_iter()
        .filter(|s| s.name == harness::registry::thrower::verify::NAME)
        .collect();
    assert_eq!(scenario.len(), 1, "the Thrower scenario is not registered");
    let begin = std::time::Instant::now();
    let rows = (scenario[0].run)(&ctx).unwrap();
    println!(
        "{}({:.1} s)",
        harness::verify::table(&rows),
        begin.elapsed().as_secs_f64()
    );
    // Per limit and case: 3 trajectories, the release (2), the stroke end (2, if the motor
    // reaches it in the reference) and the same-answer row.
    let mut expected = 0;
    for limit in 0..3 {
        for (k, b, _) in cases() {
            let th = reference(&Setup::paper(k, b).with_limit(limit));
            expected += 6 + if th.t_stroke.is_some() { 2 } else { 0 };
        }
    }
    assert_eq!(rows.len(), expected);
    let failed: Vec<_> = rows.iter().filter(|r| !r.pass).collect();
    assert!(failed.is_empty(), "{failed:#?}");
}

//! The importer against a third-party FMU: the C model in tests/c_fmu, compiled by the test.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;

use harness::c_fmu::{DAHLQUIST_XML, Variant, build_dahlquist, write_zip};
use harness::import::{Fmu, ImportError, InstanceOptions, Status, Value};
use harness::input::InputTable;
use harness::simulate::{SimulationOptions, simulate};

mod common;

/// A fresh scratch directory per test.
fn scratch(test: &str) -> PathBuf {
    common::scratch("it", test)
}

fn dahlquist(test: &str, variant: &Variant) -> (PathBuf, Fmu) {
    common::built("it", test, |dir| {
        build_dahlquist(dir, "Dahlquist.fmu", variant)
    })
}

fn open_err(test: &str, variant: &Variant) -> ImportError {
    common::built_err("it", test, |dir| {
        build_dahlquist(dir, "Dahlquist.fmu", variant)
    })
}

#[test]
fn simulation_matches_the_euler_recurrence() {
    let (_dir, fmu) = dahlquist("euler", &Variant::default());
    let (k, h, x0) = (2.0, 0.05, 3.0);
    let table = simulate(
        &fmu,
        &SimulationOptions {
            stop: 1.0,
            step: h,
            set: vec![("k".into(), k.to_string()), ("x0".into(), x0.to_string())],
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(table.names, ["x", "steps", "positive", "y", "nextEvent"]);
    assert_eq!(table.time.len(), 21);
    for (n, (t, row)) in table.time.iter().zip(&table.rows).enumerate() {
        assert!((t - n as f64 * h).abs() < 1e-12);
        let expected = x0 * (1.0 - k * h).powi(n as i32);
        assert!(
            (row[0] - expected).abs() <= 1e-13 * expected.abs(),
            "step {n}"
        );
        assert_eq!(row[1], n as f64);
        assert_eq!(row[2], 1.0);
    }
}

#[test]
fn values_of_every_type_by_name_and_reference() {
    let (_dir, fmu) = dahlquist("values", &Variant::default());
    let mut inst = fmu
        .instantiate("values", InstanceOptions::default())
        .unwrap();
    inst.set("k", &Value::Real(0.5)).unwrap();
    inst.set_text("x0", "2").unwrap();
    inst.set("label", &Value::String("renamed".into())).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    assert_eq!(inst.get("k").unwrap(), Value::Real(0.5));
    assert_eq!(inst.get("x").unwrap(), Value::Real(2.0));
    assert_eq!(inst.get("label").unwrap(), Value::String("renamed".into()));
    inst.do_step(0.0, 0.1, true).unwrap();
    assert_eq!(inst.get("steps").unwrap(), Value::Integer(1));
    assert_eq!(inst.get("positive").unwrap(), Value::Boolean(true));
    assert_eq!(
        inst.get_real(&[2, 0]).unwrap(),
        vec![2.0 * (1.0 - 0.05), 0.5]
    );
    assert!((inst.last_successful_time().unwrap() - 0.1).abs() < 1e-15);
    assert!(!inst.terminated().unwrap());

    let e = inst.get("nope").unwrap_err().to_string();
    assert!(e.contains("no variable 'nope'"), "{e}");
    let e = inst
        .set("steps", &Value::Boolean(true))
        .unwrap_err()
        .to_string();
    assert!(e.contains("'steps' is Integer"), "{e}");
    let e = inst.set_text("k", "fast").unwrap_err().to_string();
    assert!(e.contains("'fast' is not a Real number"), "{e}");
    let e = inst.set_real(&[0, 1], &[1.0]).unwrap_err().to_string();
    assert!(e.contains("2 value references but 1 values"), "{e}");
    // The FMU itself rejects writing its output.
    let e = inst.set_real(&[2], &[1.0]).unwrap_err();
    assert_eq!(e.status(), Some(Status::Error));
    assert!(
        e.to_string().contains("cannot set Real value reference 2"),
        "{e}"
    );
    inst.terminate().unwrap();
    inst.reset().unwrap();
    assert_eq!(inst.get("k").unwrap(), Value::Real(1.0));
}

#[test]
fn state_is_saved_restored_and_serialized() {
    let (_dir, fmu) = dahlquist("state", &Variant::default());
    let mut inst = fmu
        .instantiate("state", InstanceOptions::default())
        .unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.do_step(0.0, 0.1, false).unwrap();
    let mut saved = inst.get_fmu_state().unwrap();
    let x1 = inst.get_real(&[2]).unwrap()[0];
    inst.do_step(0.1, 0.1, false).unwrap();
    let x2 = inst.get_real(&[2]).unwrap()[0];
    assert_ne!(x1, x2);
    inst.set_fmu_state(&saved).unwrap();
    assert_eq!(inst.get_real(&[2]).unwrap()[0], x1);

    inst.do_step(0.1, 0.1, false).unwrap();
    inst.update_fmu_state(&mut saved).unwrap();
    let bytes = inst.serialize_fmu_state(&saved).unwrap();
    inst.free_fmu_state(saved).unwrap();
    // A second instance continues from the serialized state.
    let mut other = fmu
        .instantiate("other", InstanceOptions::default())
        .unwrap();
    let restored = other.deserialize_fmu_state(&bytes).unwrap();
    other.set_fmu_state(&restored).unwrap();
    assert_eq!(other.get_real(&[2]).unwrap()[0], x2);
    other.free_fmu_state(restored).unwrap();
    let e = other.deserialize_fmu_state(&bytes[1..]).unwrap_err();
    assert!(e.to_string().contains("fmi2DeSerializeFMUstate"), "{e}");
    assert!(e.to_string().contains("expected"), "{e}");
}

#[test]
fn logging_reaches_the_instance_buffer_with_its_category() {
    let (_dir, fmu) = dahlquist("log", &Variant::default());
    let inst = fmu
        .instantiate(
            "logged",
            InstanceOptions {
                logging_on: true,
                ..Default::default()
            },
        )
        .unwrap();
    let log = inst.log();
    assert_eq!(log.len(), 1);
    assert_eq!(log[0].category, "logAll");
    assert_eq!(log[0].message, "instantiated logged");
    assert_eq!(log[0].instance, "logged");
    let binary = fmu.load().unwrap();
    assert_eq!(binary.version(), "2.0");
    assert_eq!(binary.missing_model_exchange_functions().len(), 10);
}

#[test]
fn two_instances_are_independent() {
    let (_dir, fmu) = dahlquist("two", &Variant::default());
    let mut a = fmu.instantiate("a", InstanceOptions::default()).unwrap();
    let mut b = fmu.instantiate("b", InstanceOptions::default()).unwrap();
    a.set_real(&[0], &[1.0]).unwrap();
    b.set_real(&[0], &[3.0]).unwrap();
    for inst in [&mut a, &mut b] {
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
    }
    for i in 0..10 {
        a.do_step(i as f64 * 0.1, 0.1, true).unwrap();
        b.do_step(i as f64 * 0.1, 0.1, true).unwrap();
    }
    let (xa, xb) = (a.get_real(&[2]).unwrap()[0], b.get_real(&[2]).unwrap()[0]);
    assert!((xa - 0.9f64.powi(10)).abs() < 1e-14, "{xa}");
    assert!((xb - 0.7f64.powi(10)).abs() < 1e-14, "{xb}");
}

#[test]
fn input_csv_is_interpolated_and_steps_at_repeated_times() {
    let (dir, fmu) = dahlquist("input", &Variant::default());
    let csv = dir.join("in.csv");
    std::fs::write(&csv, "\"time\",\"u\"\n0,0\n1,1\n1,3\n2,3\n").unwrap();
    let h = 0.1;
    let table = simulate(
        &fmu,
        &SimulationOptions {
            stop: 2.0,
            step: h,
            set: vec![("k".into(), "0".into())],
            input: Some(InputTable::read(&csv).unwrap()),
            record: Some(vec!["x".into()]),
            ..Default::default()
        },
    )
    .unwrap();
    // With k = 0 each step adds h * u(t_n) at the step's start: u = t before 1 s, 3 from 1 s.
    let u = |t: f64| if t < 1.0 - 1e-9 { t } else { 3.0 };
    let mut x = 1.0;
    for n in 0..20 {
        x += h * u(n as f64 * h);
        let got = table.rows[n + 1][0];
        assert!(
            (got - x).abs() < 1e-12,
            "t = {}: {got} vs {x}",
            (n + 1) as f64 * h
        );
    }

    // A column that is not an input is rejected with its name.
    std::fs::write(&csv, "time,k\n0,1\n").unwrap();
    let e = simulate(
        &fmu,
        &SimulationOptions {
            stop: 1.0,
            step: h,
            input: Some(InputTable::read(&csv).unwrap()),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(
        e.contains("'k' is a parameter variable, not an input"),
        "{e}"
    );
}

// ----- error paths: each an Err naming the problem, never a panic -----

#[test]
fn corrupt_zip_is_reported() {
    let dir = scratch("corrupt");
    let path = dir.join("Broken.fmu");
    std::fs::write(&path, b"PK\x03\x04 this is not really a zip archive").unwrap();
    let e = Fmu::open(&path).unwrap_err();
    assert!(matches!(e, ImportError::Archive { .. }), "{e:?}");
    assert!(
        e.to_string()
            .contains("Broken.fmu is not a valid FMU archive"),
        "{e}"
    );
    let e = Fmu::open(dir.join("missing.fmu")).unwrap_err();
    assert!(e.to_string().contains("cannot open FMU"), "{e}");
}

#[test]
fn missing_model_description_is_reported() {
    let dir = scratch("nodesc");
    let path = dir.join("Empty.fmu");
    write_zip(&path, &[("documentation/index.html", b"<html/>")]).unwrap();
    let e = Fmu::open(&path).unwrap_err().to_string();
    assert!(e.contains("cannot read modelDescription.xml"), "{e}");
}

#[test]
fn missing_binary_is_reported() {
    let e = open_err(
        "nobinary",
        &Variant {
            omit_binary: true,
            ..Default::default()
        },
    );
    assert!(matches!(e, ImportError::Binary { .. }), "{e:?}");
    let m = e.to_string();
    assert!(m.contains("binaries/linux64/dahlquist.so"), "{m}");
    assert!(m.contains("not in the archive"), "{m}");
}

#[test]
fn wrong_model_identifier_is_reported_with_what_is_there() {
    let xml = DAHLQUIST_XML.replace(
        "modelIdentifier=\"dahlquist\"",
        "modelIdentifier=\"Dahlquist\"",
    );
    let e = open_err(
        "wrongid",
        &Variant {
            xml: Some(xml),
            ..Default::default()
        },
    )
    .to_string();
    assert!(e.contains("binaries/linux64/Dahlquist.so"), "{e}");
    assert!(
        e.contains("it contains binaries/linux64/dahlquist.so"),
        "{e}"
    );
}

#[test]
fn malformed_and_inconsistent_xml_are_reported() {
    let xml = DAHLQUIST_XML.replace("</ModelVariables>", "");
    let e = open_err(
        "badxml",
        &Variant {
            xml: Some(xml),
            ..Default::default()
        },
    );
    assert!(matches!(e, ImportError::Xml { .. }), "{e:?}");
    assert!(e.to_string().contains("modelDescription.xml of"), "{e}");

    let xml = DAHLQUIST_XML.replace(
        "<Unknown index=\"5\" dependencies=\"\"/>",
        "<Unknown index=\"99\"/>",
    );
    let e = open_err(
        "badindex",
        &Variant {
            xml: Some(xml),
            ..Default::default()
        },
    );
    assert!(matches!(e, ImportError::Description { .. }), "{e:?}");
    assert!(e.to_string().contains("index=\"99\" out of range"), "{e}");
}

#[test]
fn missing_function_is_named() {
    let e = open_err(
        "nosymbol",
        &Variant {
            omit_cancel_step: true,
            ..Default::default()
        },
    );
    match &e {
        ImportError::MissingFunctions { names, .. } => assert_eq!(names, &["fmi2CancelStep"]),
        other => panic!("expected MissingFunctions, got {other:?}"),
    }
    assert!(e.to_string().contains("fmi2CancelStep"), "{e}");
}

#[test]
fn a_failing_do_step_names_function_instance_status_and_log() {
    let (_dir, fmu) = dahlquist("dostep", &Variant::default());
    let e = simulate(
        &fmu,
        &SimulationOptions {
            stop: 1.0,
            step: 0.1,
            set: vec![("k".into(), "-1".into())],
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(
        e.contains("fmi2DoStep on instance 'Dahlquist' returned fmi2Error"),
        "{e}"
    );
    assert!(e.contains("[logStatusError]"), "{e}");
    assert!(e.contains("k = -1 is negative"), "{e}");
    assert!(e.contains("step from t = 0.0"), "{e}");
}

#[test]
fn a_foreign_guid_fails_instantiation_with_the_fmu_log() {
    let xml = DAHLQUIST_XML.replace("{8c4e810f-3df3-4a00-8276-176fa3c9f000}", "{other}");
    let e = open_err(
        "guid",
        &Variant {
            xml: Some(xml),
            ..Default::default()
        },
    );
    assert!(matches!(e, ImportError::Instantiate { .. }), "{e:?}");
    let m = e.to_string();
    assert!(
        m.contains("fmi2Instantiate returned NULL for instance 'i'"),
        "{m}"
    );
    assert!(m.contains("wrong GUID {other}"), "{m}");
}

//! The importer against a third-party FMI 3.0 FMU: the C model in tests/c_fmu3 (x' = -r x,
//! recharged to x0 when x falls to a threshold), compiled by the test.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;

use harness::c_fmu::{DECAY3_XML, Variant, Variant3, build_dahlquist, build_decay3};
use harness::import::{
    CoSimulationOptions, FmiVersion, Fmu, ImportError, Instance, InstanceOptions, Status, Value,
};
use harness::simulate::{SimulationOptions, simulate};

mod common;

/// A fresh scratch directory per test.
fn scratch(test: &str) -> PathBuf {
    common::scratch("it3", test)
}

fn decay3(test: &str, variant: &Variant3) -> (PathBuf, Fmu) {
    common::built("it3", test, |dir| build_decay3(dir, "Decay3.fmu", variant))
}

fn open_err(test: &str, variant: &Variant3) -> ImportError {
    common::built_err("it3", test, |dir| build_decay3(dir, "Decay3.fmu", variant))
}

/// The FMU with `xml` as its model description.
fn with_xml(xml: String) -> Variant3 {
    Variant3 {
        xml: Some(xml),
        ..Default::default()
    }
}

/// The closed form: recharges every T = ln(x0/threshold)/r, exponential decay in between.
struct Closed {
    r: f64,
    x0: f64,
    period: f64,
}

impl Closed {
    fn new(r: f64, x0: f64, threshold: f64) -> Closed {
        Closed {
            r,
            x0,
            period: (x0 / threshold).ln() / r,
        }
    }
    fn events(&self, t: f64) -> i32 {
        (t / self.period).floor() as i32
    }
    fn x(&self, t: f64) -> f64 {
        let since = t - f64::from(self.events(t)) * self.period;
        self.x0 * (-self.r * since).exp()
    }
}

fn started(fmu: &Fmu, modes: CoSimulationOptions, set: &[(&str, &str)]) -> Instance {
    let mut inst = fmu
        .instantiate_with("decay", InstanceOptions::default(), modes)
        .unwrap();
    inst.setup_experiment(None, 0.0, Some(10.0)).unwrap();
    for (name, value) in set {
        inst.set_text(name, value).unwrap();
    }
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst
}

const EARLY: CoSimulationOptions = CoSimulationOptions {
    event_mode_used: false,
    early_return_allowed: true,
};
const EVENTS: CoSimulationOptions = CoSimulationOptions {
    event_mode_used: true,
    early_return_allowed: true,
};

#[test]
fn opens_and_loads_an_fmi3_fmu() {
    let (_dir, fmu) = decay3("open", &Variant3::default());
    assert_eq!(fmu.fmi_version(), FmiVersion::Fmi3);
    assert_eq!(fmu.model_identifier(), "decay3");
    assert!(
        fmu.binary_path()
            .ends_with("binaries/x86_64-linux/decay3.so")
    );
    let binary = fmu.load().unwrap();
    assert_eq!(binary.version(), "3.0");
    // A Co-Simulation-only binary: all Model Exchange and Scheduled Execution functions absent.
    assert_eq!(binary.missing_model_exchange_functions().len(), 13);
    let inst = fmu.instantiate("i", InstanceOptions::default()).unwrap();
    assert_eq!(inst.fmi_version(), FmiVersion::Fmi3);
    assert_eq!(inst.co_simulation_options(), CoSimulationOptions::default());
    assert!(inst.free().is_empty());
}

#[test]
fn simulate_matches_the_closed_form() {
    let (_dir, fmu) = decay3("simulate", &Variant3::default());
    let (k, x0, th) = (0.8, 2.0, 0.5);
    let table = simulate(
        &fmu,
        &SimulationOptions {
            stop: 6.0,
            step: 0.1,
            set: vec![
                ("k".into(), k.to_string()),
                ("x0".into(), x0.to_string()),
                ("threshold".into(), th.to_string()),
            ],
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(table.names, ["x", "events", "reached", "x32", "count8"]);
    assert_eq!(table.time.len(), 61);
    let closed = Closed::new(k, x0, th);
    for (t, row) in table.time.iter().zip(&table.rows) {
        let expected = closed.x(*t);
        assert!(
            (row[0] - expected).abs() <= 1e-12 * expected,
            "x({t}) = {} vs {expected}",
            row[0]
        );
        assert_eq!(row[1], f64::from(closed.events(*t)), "events at {t}");
        assert_eq!(row[2], if closed.events(*t) > 0 { 1.0 } else { 0.0 });
        assert_eq!(row[3], f64::from(row[0] as f32), "Float32 copy");
        assert_eq!(row[4], row[1], "UInt8 count");
    }
    // Three recharges in 6 s with T = ln 4 / 0.8 = 1.733 s.
    assert_eq!(table.last("events"), Some(3.0));
}

#[test]
fn values_of_every_type_by_name_and_reference() {
    let (_dir, fmu) = decay3("values", &Variant3::default());
    let mut inst = started(
        &fmu,
        CoSimulationOptions::default(),
        &[("mode", "doubled"), ("k", "0.5"), ("label", "renamed")],
    );
    assert_eq!(inst.get("mode").unwrap(), Value::Integer(2));
    assert_eq!(inst.get("label").unwrap(), Value::String("renamed".into()));
    assert_eq!(inst.get("reached").unwrap(), Value::Boolean(false));
    inst.do_step(0.0, 0.3, true).unwrap();
    let x = (-2.0 * 0.5 * 0.3f64).exp();
    assert_eq!(inst.get("x").unwrap(), Value::Real(x));
    assert_eq!(inst.get("level").unwrap(), Value::Real(x), "alias of x");
    assert_eq!(inst.get("der(x)").unwrap(), Value::Real(-x));
    // Float32 and Float64 in one call; Int32 and UInt8 in one call.
    let both = inst.get_real(&[8, 4, 0]).unwrap();
    assert_eq!(both, [f64::from(x as f32), x, 0.3]);
    assert_eq!(inst.get_integer(&[6, 9, 15]).unwrap(), [0, 0, 0]);
    assert_eq!(inst.get_boolean(&[7]).unwrap(), [false]);
    // Writing an output the FMU refuses, a value outside UInt8, an unknown name.
    let e = inst.set_integer(&[9], &[1]).unwrap_err();
    assert_eq!(e.status(), Some(Status::Error));
    assert!(e.to_string().contains("fmi3SetUInt8"), "{e}");
    let e = inst.set_integer(&[9], &[300]).unwrap_err();
    assert!(matches!(e, ImportError::Usage { .. }), "{e:?}");
    let e = inst.set_text("mode", "tripled").unwrap_err();
    assert!(e.to_string().contains("plain=1"), "{e}");
    assert!(inst.get("nothing").is_err());
    assert!(
        inst.cancel_step()
            .unwrap_err()
            .to_string()
            .contains("fmi3CancelStep")
    );
}

#[test]
fn early_return_stops_at_the_event_with_its_time() {
    let (_dir, fmu) = decay3("early", &Variant3::default());
    let mut inst = started(&fmu, EARLY, &[]);
    let closed = Closed::new(1.0, 1.0, 0.25);
    let first = inst.do_step_reporting(0.0, 2.0, false).unwrap();
    assert!(first.early_return);
    assert!(!first.event_handling_needed && first.event.is_none());
    assert!(
        (first.last_successful_time - closed.period).abs() < 1e-15,
        "{} vs ln 4 = {}",
        first.last_successful_time,
        closed.period
    );
    assert_eq!(
        inst.last_successful_time().unwrap(),
        first.last_successful_time
    );
    assert_eq!(inst.get("events").unwrap(), Value::Integer(1));
    assert_eq!(inst.get("x").unwrap(), Value::Real(1.0), "recharged");
    // The rest of the step has no event (the next is at 2 ln 4 > 2).
    let t = first.last_successful_time;
    let rest = inst.do_step_reporting(t, 2.0 - t, false).unwrap();
    assert!(!rest.early_return);
    assert_eq!(rest.last_successful_time, 2.0);
    // The plain do_step completes its interval across the next event.
    inst.do_step(2.0, 1.0, false).unwrap();
    assert_eq!(inst.last_successful_time().unwrap(), 3.0);
    assert_eq!(inst.get("events").unwrap(), Value::Integer(2));
    let x = inst.get_real(&[4]).unwrap()[0];
    assert!(
        (x - closed.x(3.0)).abs() < 1e-14,
        "{x} vs {}",
        closed.x(3.0)
    );
}

#[test]
fn event_mode_runs_the_event_iteration() {
    let (_dir, fmu) = decay3("events", &Variant3::default());
    // exit_initialization_mode must leave the FMU in Step Mode, or fmi3DoStep fails.
    let mut inst = started(&fmu, EVENTS, &[("k", "2")]);
    let closed = Closed::new(2.0, 1.0, 0.25);
    let outcome = inst.do_step_reporting(0.0, 1.0, false).unwrap();
    assert!(outcome.early_return && outcome.event_handling_needed);
    assert!((outcome.last_successful_time - closed.period).abs() < 1e-15);
    let event = outcome.event.expect("the event iteration ran");
    assert_eq!(event.iterations, 1);
    assert!(event.values_changed && !event.terminate_simulation);
    assert_eq!(event.next_event_time, None);
    assert_eq!(inst.get("events").unwrap(), Value::Integer(1));
    assert_eq!(inst.get("x").unwrap(), Value::Real(1.0));
    assert!(
        inst.log()
            .iter()
            .any(|m| m.category == "logEvents" && m.message.starts_with("recharge at t = "))
    );
    // The raw calls, in the order the standard asks for.
    inst.enter_event_mode().unwrap();
    let s = inst.update_discrete_states().unwrap();
    assert!(!s.discrete_states_need_update && !s.terminate_simulation);
    inst.enter_step_mode().unwrap();
    // Out of order: the FMU refuses, the importer reports it.
    let e = inst.enter_step_mode().unwrap_err();
    assert!(e.to_string().contains("fmi3EnterStepMode"), "{e}");
    // A grid of plain steps through several events matches the closed form.
    let t = outcome.last_successful_time;
    inst.do_step(t, 0.7 - t, false).unwrap();
    let h = 0.05;
    for n in 14..=60 {
        let t0 = 0.05 * f64::from(n);
        inst.do_step(t0, h, false).unwrap();
        let t1 = t0 + h;
        let x = inst.get_real(&[4]).unwrap()[0];
        assert!(
            (x - closed.x(t1)).abs() < 1e-12,
            "x({t1}) = {x} vs {}",
            closed.x(t1)
        );
        assert_eq!(inst.get_integer(&[6]).unwrap()[0], closed.events(t1));
    }
}

#[test]
fn termination_requests_are_reported() {
    let (_dir, fmu) = decay3("terminate", &Variant3::default());
    let mut inst = started(&fmu, CoSimulationOptions::default(), &[("max_events", "1")]);
    let e = inst.do_step(0.0, 5.0, false).unwrap_err();
    match &e {
        ImportError::Terminated { function, time, .. } => {
            assert_eq!(*function, "fmi3DoStep");
            assert!((time - 4f64.ln()).abs() < 1e-15, "{time}");
        }
        other => panic!("expected Terminated, got {other:?}"),
    }
    assert!(e.to_string().contains("asked to terminate"), "{e}");
    assert!(inst.terminated().unwrap());

    let mut inst = started(&fmu, EVENTS, &[("max_events", "1")]);
    let outcome = inst.do_step_reporting(0.0, 5.0, false).unwrap();
    assert!(outcome.terminate_simulation);
    assert!(outcome.event.unwrap().terminate_simulation);
    assert!(inst.terminated().unwrap());
}

#[test]
fn fmu_state_can_be_saved_restored_and_serialized() {
    let (_dir, fmu) = decay3("state", &Variant3::default());
    let mut inst = started(&fmu, CoSimulationOptions::default(), &[]);
    inst.do_step(0.0, 1.0, false).unwrap();
    let state = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&state).unwrap();
    let x1 = inst.get_real(&[4]).unwrap()[0];
    inst.do_step(1.0, 1.0, false).unwrap();
    let x2 = inst.get_real(&[4]).unwrap()[0];
    assert_eq!(inst.get("events").unwrap(), Value::Integer(1));
    inst.set_fmu_state(&state).unwrap();
    assert_eq!(inst.get_real(&[4]).unwrap()[0], x1);
    assert_eq!(inst.get("events").unwrap(), Value::Integer(0));
    inst.do_step(1.0, 1.0, false).unwrap();
    assert_eq!(
        inst.get_real(&[4]).unwrap()[0],
        x2,
        "same step, same result"
    );
    let restored = inst.deserialize_fmu_state(&bytes).unwrap();
    inst.set_fmu_state(&restored).unwrap();
    assert_eq!(inst.get_real(&[4]).unwrap()[0], x1);
    inst.free_fmu_state(state).unwrap();
    inst.free_fmu_state(restored).unwrap();
    assert!(inst.deserialize_fmu_state(&bytes[1..]).is_err());
}

#[test]
fn reset_returns_to_the_instantiated_state() {
    let (_dir, fmu) = decay3("reset", &Variant3::default());
    let mut inst = started(&fmu, CoSimulationOptions::default(), &[("k", "3")]);
    inst.do_step(0.0, 2.0, false).unwrap();
    inst.terminate().unwrap();
    inst.reset().unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    assert_eq!(inst.get("k").unwrap(), Value::Real(1.0));
    assert_eq!(inst.get("events").unwrap(), Value::Integer(0));
}

#[test]
fn co_simulation_mixes_fmi2_and_fmi3_fmus() {
    let dir = scratch("cosim");
    build_decay3(&dir, "Decay3.fmu", &Variant3::default()).unwrap();
    build_dahlquist(&dir, "Dahlquist.fmu", &Variant::default()).unwrap();
    let toml = r#"
[experiment]
stop = 2.0
step = 0.1
algorithm = "jacobi"

[[fmu]]
name = "a"
path = "Decay3.fmu"

[[fmu]]
name = "b"
path = "Dahlquist.fmu"
parameters = { k = 0 }

[[connection]]
from = "a.x"
to = "b.u"
"#;
    let t = common::run_system(&dir, toml).unwrap();
    // b integrates a's output with forward Euler, fed from the previous communication point.
    let closed = Closed::new(1.0, 1.0, 0.25);
    let expected: f64 = 1.0
        + (0..20)
            .map(|i| 0.1 * closed.x(0.1 * f64::from(i)))
            .sum::<f64>();
    let got = t.last("b.x").unwrap();
    assert!((got - expected).abs() < 1e-12, "{got} vs {expected}");
    assert!((t.last("a.x").unwrap() - closed.x(2.0)).abs() < 1e-12);
    assert_eq!(t.last("a.events"), Some(1.0));
}

#[test]
fn fmi3_calls_on_an_fmi2_instance_are_usage_errors() {
    let dir = scratch("fmi2");
    let path = build_dahlquist(&dir, "Dahlquist.fmu", &Variant::default()).unwrap();
    let fmu = Fmu::open(&path).unwrap();
    assert_eq!(fmu.fmi_version(), FmiVersion::Fmi2);
    let e = fmu
        .instantiate_with("i", InstanceOptions::default(), EARLY)
        .unwrap_err();
    assert!(e.to_string().contains("FMI 3.0 feature"), "{e}");
    let e = fmu
        .instantiate_with("i", InstanceOptions::default(), EVENTS)
        .unwrap_err();
    assert!(e.to_string().contains("hasEventMode"), "{e}");
    let mut inst = fmu.instantiate("i", InstanceOptions::default()).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let outcome = inst.do_step_reporting(0.0, 0.5, true).unwrap();
    assert_eq!(outcome.last_successful_time, 0.5);
    assert!(!outcome.early_return);
    assert!(matches!(
        inst.handle_event().unwrap_err(),
        ImportError::Usage { .. }
    ));
    assert!(inst.update_discrete_states().is_err());
}

// ----- error paths: clear errors, never a panic -----

#[test]
fn a_missing_binary_names_the_fmi3_platform_folder() {
    let e = open_err(
        "nobinary",
        &Variant3 {
            omit_binary: true,
            ..Default::default()
        },
    );
    assert!(matches!(e, ImportError::Binary { .. }), "{e:?}");
    let m = e.to_string();
    assert!(m.contains("binaries/x86_64-linux/decay3.so"), "{m}");
    assert!(m.contains("no binaries/x86_64-linux/*.so"), "{m}");

    // An FMI 2.0 platform folder does not count for an FMI 3.0 FMU.
    let e = open_err(
        "linux64",
        &Variant3 {
            fmi2_platform_dir: true,
            ..Default::default()
        },
    );
    assert!(e.to_string().contains("binaries/x86_64-linux"), "{e}");
}

#[test]
fn a_wrong_instantiation_token_fails_instantiation_with_the_log() {
    let e = open_err(
        "token",
        &with_xml(DECAY3_XML.replace("{d3c4a7e2-", "{00000000-")),
    );
    assert!(matches!(e, ImportError::Instantiate { .. }), "{e:?}");
    let m = e.to_string();
    assert!(
        m.contains("fmi3InstantiateCoSimulation returned NULL for instance 'i'"),
        "{m}"
    );
    assert!(m.contains("wrong instantiation token"), "{m}");
}

#[test]
fn malformed_or_inconsistent_xml_is_reported() {
    let e = open_err(
        "malformed",
        &with_xml(DECAY3_XML.replace("</ModelVariables>", "")),
    );
    assert!(matches!(e, ImportError::Xml { .. }), "{e:?}");
    assert!(e.to_string().contains("FMI 3.0"), "{e}");
    let e = open_err(
        "inconsistent",
        &with_xml(DECAY3_XML.replace(r#"derivative="4""#, r#"derivative="40""#)),
    );
    assert!(matches!(e, ImportError::Description { .. }), "{e:?}");
    let e = open_err(
        "nocs",
        &with_xml(DECAY3_XML.replace(
            "<CoSimulation modelIdentifier",
            "<ModelExchange modelIdentifier",
        )),
    );
    assert!(e.to_string().contains("Co-Simulation"), "{e}");
}

#[test]
fn a_missing_required_function_is_named() {
    let e = open_err(
        "missing",
        &Variant3 {
            omit_evaluate_discrete_states: true,
            ..Default::default()
        },
    );
    match &e {
        ImportError::MissingFunctions { names, .. } => {
            assert_eq!(names, &["fmi3EvaluateDiscreteStates"])
        }
        other => panic!("expected MissingFunctions, got {other:?}"),
    }
    assert!(e.to_string().contains("required FMI 3.0 function"), "{e}");
}

#[test]
fn failing_calls_carry_the_fmi3_status_and_log() {
    let (_dir, fmu) = decay3("fail", &Variant3::default());
    let mut inst = started(&fmu, CoSimulationOptions::default(), &[("k", "-1")]);
    let e = inst.do_step(0.0, 0.1, true).unwrap_err();
    assert_eq!(e.status(), Some(Status::Error));
    let m = e.to_string();
    assert!(
        m.contains("fmi3DoStep on instance 'decay' returned fmi3Error"),
        "{m}"
    );
    assert!(m.contains("k = -1 must be positive"), "{m}");

    // Event Mode without early return: this FMU refuses a step across an event.
    let modes = CoSimulationOptions {
        event_mode_used: true,
        early_return_allowed: false,
    };
    let mut inst = started(&fmu, modes, &[]);
    let e = inst.do_step(0.0, 5.0, false).unwrap_err();
    assert!(e.to_string().contains("allow early return"), "{e}");

    // Event Mode on an FMU that does not declare it.
    let dir = scratch("noevents");
    let path = build_decay3(
        &dir,
        "Decay3.fmu",
        &with_xml(DECAY3_XML.replace(r#"hasEventMode="true""#, r#"hasEventMode="false""#)),
    )
    .unwrap();
    let fmu = Fmu::open(&path).unwrap();
    let e = fmu
        .instantiate_with("i", InstanceOptions::default(), EVENTS)
        .unwrap_err();
    assert!(matches!(e, ImportError::Usage { .. }), "{e:?}");
    let mut inst = fmu.instantiate("i", InstanceOptions::default()).unwrap();
    assert!(
        inst.enter_event_mode()
            .unwrap_err()
            .to_string()
            .contains("Event Mode")
    );
}

#[test]
fn info_shows_the_fmi3_specifics() {
    let (_dir, fmu) = decay3("info", &Variant3::default());
    let text = harness::info::describe(&fmu);
    for needle in [
        "FMI version  3.0",
        "Token        {d3c4a7e2-5b1f-4c8e-9a60-3f3e0c1d0a03}",
        "hasEventMode                             true",
        "mightReturnEarlyFromDoStep               true",
        "Float32",
        "UInt8",
        "RateMode",
        "history (array), blob (Binary)",
        "Event indicators  z",
    ] {
        assert!(text.contains(needle), "'{needle}' missing from:\n{text}");
    }
}

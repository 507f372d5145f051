use super::tests::{edited, inconsistent};
use super::*;
/// The hand-written description of the harness's C test FMU.
const DECAY3_XML: &str = include_str!("../../../harness/tests/c_fmu3/modelDescription.xml");

fn with(from: &str, to: &str) -> String {
    edited(DECAY3_XML, from, to)
}

#[test]
fn parses_the_fmi3_description() {
    let d = ModelDescription::parse(DECAY3_XML).unwrap();
    assert_eq!(d.fmi, FmiVersion::Fmi3);
    assert_eq!(d.fmi_version, "3.0");
    assert_eq!(d.model_name, "Decay3");
    assert_eq!(d.guid, "{d3c4a7e2-5b1f-4c8e-9a60-3f3e0c1d0a03}");
    let cs = d.co_simulation.as_ref().unwrap();
    assert_eq!(cs.model_identifier, "decay3");
    assert!(cs.has_event_mode && cs.might_return_early_from_do_step);
    assert!(!cs.can_return_early_after_intermediate_update && !cs.provides_intermediate_update);
    assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state);
    assert!(cs.can_handle_variable_communication_step_size);
    assert_eq!(d.default_experiment.stop_time, Some(3.0));
    assert_eq!(d.default_experiment.step_size, Some(0.1));
    assert_eq!(d.log_categories.len(), 2);

    // The array and the Binary are left out, with a note.
    assert_eq!(d.skipped_variables, ["history (array)", "blob (Binary)"]);
    assert!(d.variable("history").is_none());
    // 16 declared, 2 skipped, 1 alias added.
    assert_eq!(d.variables.len(), 15);

    let k = d.variable("k").unwrap();
    assert_eq!(
        (k.value_reference, k.causality, k.variability),
        (1, Causality::Parameter, Variability::Fixed)
    );
    assert_eq!(k.start, Some(Value::Real(1.0)));
    assert_eq!(k.unit.as_deref(), Some("1/s"), "unit inherited from Rate");
    assert_eq!(k.min, Some(0.0));
    assert_eq!(k.fmi3_type, Some(Fmi3Type::Float64));

    let x = d.variable("x").unwrap();
    assert_eq!(x.causality, Causality::Output);
    assert_eq!(
        x.variability,
        Variability::Continuous,
        "default for Float64"
    );
    assert_eq!(x.initial, Some(Initial::Calculated));
    let level = d.variable("level").unwrap();
    assert_eq!(level.value_reference, 4);
    assert_eq!(level.alias_of.as_deref(), Some("x"));
    assert_eq!(level.description.as_deref(), Some("another name of x"));

    let der = d.variable("der(x)").unwrap();
    assert_eq!(der.derivative, d.index_of("x"));

    let events = d.variable("events").unwrap();
    assert_eq!(
        (events.ty, events.fmi3_type),
        (VariableType::Integer, Some(Fmi3Type::Int32))
    );
    assert_eq!(events.start, Some(Value::Integer(0)));
    let reached = d.variable("reached").unwrap();
    assert_eq!(reached.ty, VariableType::Boolean);
    assert_eq!(reached.start, Some(Value::Boolean(false)));
    assert_eq!(d.variable("x32").unwrap().ty, VariableType::Real);
    assert_eq!(
        d.variable("x32").unwrap().fmi3_type,
        Some(Fmi3Type::Float32)
    );
    assert_eq!(d.variable("count8").unwrap().ty, VariableType::Integer);
    assert_eq!(
        d.variable("label").unwrap().start,
        Some(Value::String("decay".into()))
    );
    let mode = d.variable("mode").unwrap();
    assert_eq!(mode.ty, VariableType::Enumeration);
    assert_eq!(mode.start, Some(Value::Integer(1)));
    assert_eq!(d.parse_value(mode, "doubled").unwrap(), Value::Integer(2));
    assert_eq!(d.simple_type("RateMode").unwrap().items.len(), 2);

    // Outputs in declaration order, aliases left out.
    let outputs: Vec<&str> = d.output_variables().map(|v| v.name.as_str()).collect();
    assert_eq!(outputs, ["x", "events", "reached", "x32", "count8"]);

    // ModelStructure: value references became positions; the dependency on the skipped
    // array was dropped together with its kind.
    let x_index = d.index_of("x").unwrap();
    let out_x32 = d
        .outputs
        .iter()
        .find(|u| u.variable == d.index_of("x32").unwrap())
        .unwrap();
    assert_eq!(out_x32.dependencies, Some(vec![x_index]));
    assert_eq!(
        out_x32.dependencies_kind,
        Some(vec![DependencyKind::Dependent])
    );
    assert_eq!(d.derivatives.len(), 1);
    assert_eq!(d.derivatives[0].variable, d.index_of("der(x)").unwrap());
    assert_eq!(d.initial_unknowns.len(), 2);
    assert_eq!(
        d.initial_unknowns[1].dependencies,
        Some(vec![
            d.index_of("k").unwrap(),
            d.index_of("x0").unwrap(),
            d.index_of("mode").unwrap()
        ])
    );
    assert_eq!(d.number_of_event_indicators, 1);
    assert_eq!(d.event_indicators[0].variable, d.index_of("z").unwrap());
}

#[test]
fn malformed_fmi3_xml_is_an_xml_error() {
    let broken = DECAY3_XML.replace("</ModelVariables>", "");
    assert!(matches!(
        ModelDescription::parse(&broken),
        Err(DescriptionError::Xml(_))
    ));
    let unknown_element = with("<Float64 name=\"z\"", "<Float128 name=\"z\"");
    match ModelDescription::parse(&unknown_element) {
        Err(DescriptionError::Xml(m)) => assert!(m.contains("FMI 3.0"), "{m}"),
        other => panic!("expected an XML error, got {other:?}"),
    }
}

#[test]
fn fmi2_elements_under_version_3_are_named() {
    let xml = r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t">
      <ModelVariables><ScalarVariable name="x" valueReference="0"><Real/></ScalarVariable></ModelVariables>
    </fmiModelDescription>"#;
    let m = inconsistent(xml);
    assert!(m.contains("ScalarVariable"), "{m}");
}

#[test]
fn required_attributes_and_references_are_checked() {
    let m = inconsistent(&with(
        r#"instantiationToken="{d3c4a7e2-5b1f-4c8e-9a60-3f3e0c1d0a03}""#,
        "",
    ));
    assert!(m.contains("instantiationToken"), "{m}");
    let m = inconsistent(&with(
        r#"name="x0" valueReference="2""#,
        r#"name="x0" valueReference="1""#,
    ));
    assert!(m.contains("duplicate valueReference 1"), "{m}");
    let m = inconsistent(&with(r#"derivative="4""#, r#"derivative="99""#));
    assert!(m.contains("derivative=\"99\""), "{m}");
    let m = inconsistent(&with(
        r#"<Output valueReference="9" dependencies=""/>"#,
        r#"<Output valueReference="9" dependencies="77"/>"#,
    ));
    assert!(m.contains("valueReference 77"), "{m}");
    let m = inconsistent(&with(r#"<Output valueReference="9" dependencies=""/>"#, ""));
    assert!(m.contains("'count8'") && m.contains("missing"), "{m}");
    let m = inconsistent(&with(
        r#"<Output valueReference="4" dependencies=""/>"#,
        r#"<Output valueReference="1" dependencies=""/>"#,
    ));
    assert!(m.contains("not output"), "{m}");
    let m = inconsistent(&with(
        r#"declaredType="Rate""#,
        r#"declaredType="RateMode""#,
    ));
    assert!(
        m.contains("is Float64 but its declaredType 'RateMode' is Enumeration"),
        "{m}"
    );
}

#[test]
fn fmi3_causality_rules_are_checked() {
    let m = inconsistent(&with(r#"causality="independent""#, r#"causality="local""#));
    assert!(m.contains("independent"), "{m}");
    let m = inconsistent(&with(
        r#"<Int32 name="events" valueReference="6" causality="output" variability="discrete""#,
        r#"<Int32 name="events" valueReference="6" causality="output" variability="continuous""#,
    ));
    assert!(m.contains("only Float32 and Float64"), "{m}");
    let m = inconsistent(&with(
        r#"<Float64 name="x0" valueReference="2" causality="parameter" variability="fixed" start="1"/>"#,
        r#"<Float64 name="x0" valueReference="2" causality="parameter" variability="fixed"/>"#,
    ));
    assert!(
        m.contains("'x0'") && m.contains("needs a start value"),
        "{m}"
    );
    let m = inconsistent(&with(
        r#"<UInt8 name="count8" valueReference="9" causality="output" variability="discrete" initial="exact" start="0"/>"#,
        r#"<UInt8 name="count8" valueReference="9" causality="output" variability="discrete" initial="exact" start="300"/>"#,
    ));
    assert!(m.contains("outside the range of UInt8"), "{m}");
    // A structural parameter is accepted as a parameter kind.
    let d = ModelDescription::parse(&with(
        r#"name="max_events" valueReference="15" causality="parameter""#,
        r#"name="max_events" valueReference="15" causality="structuralParameter""#,
    ))
    .unwrap();
    assert_eq!(
        d.variable("max_events").unwrap().causality,
        Causality::StructuralParameter
    );
}

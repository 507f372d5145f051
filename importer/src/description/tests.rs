use super::*;

/// A small but complete description; tests break one thing at a time.
const GOOD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Demo" guid="{abc}" description="demo model"
    generationTool="hand" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Demo" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUstate="true" canSerializeFMUstate="false"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/><DisplayUnit name="kN/m" factor="0.001"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Stiffness"><Real unit="N/m" min="0"/></SimpleType>
    <SimpleType name="Mode"><Enumeration><Item name="off" value="1"/><Item name="on" value="2"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <LogCategories><Category name="logEvents" description="events"/><Category name="logAll"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" tolerance="1e-8" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent"><Real/></ScalarVariable>
    <ScalarVariable name="k" valueReference="1" causality="parameter" variability="fixed" initial="exact"><Real declaredType="Stiffness" start="100"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="output" initial="exact"><Real unit="m" start="1"/></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="3" causality="local"><Real derivative="3"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="4" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="0" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="2"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="0" causality="output" variability="discrete"><Boolean/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies=""/><Unknown index="7" dependencies="5" dependenciesKind="dependent"/></Outputs>
    <Derivatives><Unknown index="4" dependencies="3 5"/></Derivatives>
    <InitialUnknowns><Unknown index="7"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>"#;

/// `base` with the first `from` replaced by `to`.
pub(super) fn edited(base: &str, from: &str, to: &str) -> String {
    assert!(base.contains(from), "test fixture lacks {from}");
    base.replacen(from, to, 1)
}

fn with(from: &str, to: &str) -> String {
    edited(GOOD, from, to)
}

pub(super) fn inconsistent(xml: &str) -> String {
    match ModelDescription::parse(xml) {
        Err(DescriptionError::Inconsistent(m)) => m,
        other => panic!("expected an inconsistency, got {other:?}"),
    }
}

#[test]
fn parses_a_complete_description() {
    let d = ModelDescription::parse(GOOD).unwrap();
    assert_eq!(d.model_name, "Demo");
    assert_eq!(d.guid, "{abc}");
    assert_eq!(d.variable_naming_convention, "structured");
    let cs = d.co_simulation.as_ref().unwrap();
    assert_eq!(cs.model_identifier, "Demo");
    assert!(cs.can_handle_variable_communication_step_size);
    assert!(cs.can_get_and_set_fmu_state);
    assert!(!cs.can_serialize_fmu_state);
    assert_eq!(d.units.len(), 2);
    assert_eq!(d.units[1].base_unit.as_ref().unwrap().s, -2);
    assert_eq!(d.units[1].display_units[0].factor, 0.001);
    assert_eq!(d.log_categories[0].name, "logEvents");
    assert_eq!(d.default_experiment.step_size, Some(0.001));
    assert_eq!(d.default_experiment.tolerance, Some(1e-8));

    let k = d.variable("k").unwrap();
    assert_eq!(k.causality, Causality::Parameter);
    assert_eq!(k.variability, Variability::Fixed);
    assert_eq!(k.start, Some(Value::Real(100.0)));
    // Inherited from the declared type.
    assert_eq!(k.unit.as_deref(), Some("N/m"));
    assert_eq!(k.min, Some(0.0));

    let x = d.variable("x").unwrap();
    assert_eq!(x.variability, Variability::Continuous);
    assert_eq!(d.variable("der(x)").unwrap().derivative, Some(2));
    let mode = d.variable("mode").unwrap();
    assert_eq!(mode.ty, VariableType::Enumeration);
    assert_eq!(mode.ty.base(), BaseType::Integer);
    assert_eq!(d.parse_value(mode, "off"), Ok(Value::Integer(1)));
    assert_eq!(d.parse_value(mode, "2"), Ok(Value::Integer(2)));
    assert!(d.parse_value(mode, "3").is_err());

    assert_eq!(d.outputs.len(), 2);
    assert_eq!(d.outputs[0].variable, 2);
    assert_eq!(d.outputs[0].dependencies, Some(vec![]));
    assert_eq!(d.outputs[1].dependencies, Some(vec![4]));
    assert_eq!(
        d.outputs[1].dependencies_kind,
        Some(vec![DependencyKind::Dependent])
    );
    assert_eq!(d.derivatives[0].dependencies, Some(vec![2, 4]));
    assert_eq!(d.initial_unknowns[0].dependencies, None);
    let outs: Vec<&str> = d.output_variables().map(|v| v.name.as_str()).collect();
    assert_eq!(outs, ["x", "on"]);
}

#[test]
fn malformed_xml_is_an_xml_error() {
    let broken = GOOD.replace("</ModelVariables>", "");
    assert!(matches!(
        ModelDescription::parse(&broken),
        Err(DescriptionError::Xml(_))
    ));
    assert!(matches!(
        ModelDescription::parse("not xml at all"),
        Err(DescriptionError::Xml(_))
    ));
}

#[test]
fn rejects_other_fmi_versions_and_missing_attributes() {
    assert!(inconsistent(&with(r#"fmiVersion="2.0""#, r#"fmiVersion="3.0""#)).contains("3.0"));
    assert!(inconsistent(&with(r#"guid="{abc}""#, "")).contains("guid"));
    assert!(
        inconsistent(&with(
            r#"modelIdentifier="Demo""#,
            r#"modelIdentifier="../x""#
        ))
        .contains("modelIdentifier")
    );
}

#[test]
fn rejects_duplicate_value_references_and_names() {
    // Two parameters on the same Real value reference.
    let m = inconsistent(&with(
        r#"name="u" valueReference="4""#,
        r#"name="u" valueReference="1""#,
    ));
    assert!(m.contains("duplicate valueReference 1"), "{m}");
    assert!(m.contains("'k'") && m.contains("'u'"), "{m}");
    let m = inconsistent(&with(r#"name="u""#, r#"name="x""#));
    assert!(m.contains("'x' is used twice"), "{m}");
}

#[test]
fn value_references_are_per_base_type() {
    // `time` (Real), `mode` (Integer) and `on` (Boolean) all use valueReference 0: allowed.
    assert!(ModelDescription::parse(GOOD).is_ok());
}

#[test]
fn rejects_indices_out_of_range() {
    let m = inconsistent(&with(
        r#"<Unknown index="3" dependencies=""/>"#,
        r#"<Unknown index="8" dependencies=""/>"#,
    ));
    assert!(m.contains("index=\"8\" out of range 1..=7"), "{m}");
    let m = inconsistent(&with(r#"dependencies="5" "#, r#"dependencies="0" "#));
    assert!(m.contains("dependency 0 out of range"), "{m}");
    let m = inconsistent(&with(r#"derivative="3""#, r#"derivative="30""#));
    assert!(m.contains("derivative=\"30\""), "{m}");
}

#[test]
fn rejects_outputs_listed_wrongly() {
    let m = inconsistent(&with(r#"<Unknown index="3" dependencies=""/>"#, ""));
    assert!(m.contains("output 'x' (index 3) is missing"), "{m}");
    let m = inconsistent(&with(
        r#"<Unknown index="3" dependencies=""/>"#,
        r#"<Unknown index="2"/><Unknown index="3"/>"#,
    ));
    assert!(m.contains("'k'"), "{m}");
}

#[test]
fn rejects_unknown_types_and_units() {
    let m = inconsistent(&with(
        r#"declaredType="Stiffness""#,
        r#"declaredType="Spring""#,
    ));
    assert!(m.contains("declaredType=\"Spring\""), "{m}");
    let m = inconsistent(&with(
        r#"declaredType="Mode""#,
        r#"declaredType="Stiffness""#,
    ));
    assert!(
        m.contains("is Enumeration but its declaredType 'Stiffness' is Real"),
        "{m}"
    );
    let m = inconsistent(&with(r#"unit="m" start="1""#, r#"unit="mm" start="1""#));
    assert!(m.contains("unit 'mm'"), "{m}");
}

#[test]
fn rejects_bad_attribute_values() {
    let m = inconsistent(&with(r#"start="100""#, r#"start="hundred""#));
    assert!(m.contains("start=\"hundred\"") && m.contains("'k'"), "{m}");
    let m = inconsistent(&with(r#"causality="input""#, r#"causality="inlet""#));
    assert!(m.contains("causality=\"inlet\""), "{m}");
    let m = inconsistent(&with(r#"start="100""#, r#"start="-1""#));
    assert!(m.contains("outside [min, max]"), "{m}");
    let m = inconsistent(&with(
        r#"<Enumeration declaredType="Mode" start="2"/>"#,
        r#"<Enumeration declaredType="Mode" start="5"/>"#,
    ));
    assert!(m.contains("no item"), "{m}");
    let m = inconsistent(&with(r#"stepSize="0.001""#, r#"stepSize="-1""#));
    assert!(m.contains("stepSize"), "{m}");
}

#[test]
fn checks_causality_rules() {
    let m = inconsistent(&with(
        r#"<Real start="0"/></ScalarVariable>"#,
        "<Real/></ScalarVariable>",
    ));
    assert!(
        m.contains("'u'") && m.contains("needs a start value"),
        "{m}"
    );
    let m = inconsistent(&with(
        r#"causality="output" variability="discrete"><Boolean/>"#,
        r#"causality="output"><Boolean/>"#,
    ));
    assert!(m.contains("only Real variables can be continuous"), "{m}");
    let m = inconsistent(&with(
        r#"causality="input">"#,
        r#"causality="input" variability="fixed">"#,
    ));
    assert!(m.contains("does not allow"), "{m}");
}

#[test]
fn aliases_without_conflicting_starts_are_accepted() {
    // `der(x)` as an alias of a new local `v` (same valueReference, neither has start).
    let xml = with(
        r#"<ScalarVariable name="u""#,
        r#"<ScalarVariable name="v" valueReference="3" causality="local"><Real/></ScalarVariable><ScalarVariable name="u""#,
    )
    .replace(r#"index="7""#, r#"index="8""#)
    .replace(r#"dependencies="5""#, r#"dependencies="6""#)
    .replace(r#"dependencies="3 5""#, r#"dependencies="3 6""#);
    let d = ModelDescription::parse(&xml).unwrap();
    assert_eq!(d.variable("v").unwrap().value_reference, 3);
}

#[test]
fn annotations_and_source_files_are_skipped() {
    let xml = with(
        r#"canSerializeFMUstate="false"/>"#,
        r#"canSerializeFMUstate="false"><SourceFiles><File name="a.c"/></SourceFiles></CoSimulation>
  <VendorAnnotations><Tool name="x"><Anything deep="1"/></Tool></VendorAnnotations>"#,
    )
    .replace(
        r#"<Real unit="m" start="1"/></ScalarVariable>"#,
        r#"<Real unit="m" start="1"/><Annotations><Tool name="t"/></Annotations></ScalarVariable>"#,
    );
    let d = ModelDescription::parse(&xml).unwrap();
    assert_eq!(d.variable("x").unwrap().start, Some(Value::Real(1.0)));
    assert_eq!(d.variables.len(), 7);
}

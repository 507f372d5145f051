//! The description read back with an XML parser, the token, the check, and (when
//! `FMI2_SCHEMA_DIR` names the directory of the official FMI 2.0 XSD files and `xmllint` is
//! installed) validation against the schema.

use super::test_model::Demo;
use super::*;
use crate::model::{Causality, EnumType, Initial, Var, Variability};
use quick_xml::XmlVersion;
use quick_xml::events::{BytesStart, Event};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;

#[derive(Debug, Default)]
pub(crate) struct Node {
    pub name: String,
    pub attrs: BTreeMap<String, String>,
    pub children: Vec<Node>,
}

impl Node {
    pub fn child(&self, name: &str) -> &Node {
        self.children
            .iter()
            .find(|c| c.name == name)
            .unwrap_or_else(|| panic!("no <{name}> in <{}>", self.name))
    }
    pub fn has_child(&self, name: &str) -> bool {
        self.children.iter().any(|c| c.name == name)
    }
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs.get(key).map(String::as_str)
    }
}

fn node(e: &BytesStart) -> Node {
    Node {
        name: e.name().as_ref().to_string(),
        attrs: e
            .attributes()
            .map(|a| {
                let a = a.unwrap();
                (
                    a.key.as_ref().to_string(),
                    a.normalized_value(XmlVersion::Implicit1_0)
                        .unwrap()
                        .into_owned(),
                )
            })
            .collect(),
        children: vec![],
    }
}

/// Parses `xml` into a tree (quick-xml checks well-formedness and matching end tags).
pub(crate) fn parse(xml: &str) -> Node {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut stack = vec![Node::default()];
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) => stack.push(node(&e)),
            Event::Empty(e) => {
                let n = node(&e);
                stack.last_mut().unwrap().children.push(n);
            }
            Event::End(_) => {
                let n = stack.pop().unwrap();
                stack.last_mut().unwrap().children.push(n);
            }
            Event::Eof => break,
            _ => {}
        }
    }
    assert_eq!(stack.len(), 1);
    let mut doc = stack.pop().unwrap();
    assert_eq!(doc.children.len(), 1);
    doc.children.remove(0)
}

fn demo_xml() -> String {
    fmi2_xml::<Demo>().unwrap()
}

/// Variables of the parsed description by name: (1-based index, ScalarVariable node).
fn by_name(root: &Node) -> BTreeMap<String, (usize, &Node)> {
    root.child("ModelVariables")
        .children
        .iter()
        .enumerate()
        .map(|(i, v)| (v.attr("name").unwrap().to_string(), (i + 1, v)))
        .collect()
}

fn typed(sv: &Node) -> &Node {
    assert_eq!(sv.children.len(), 1, "{sv:?}");
    &sv.children[0]
}

#[test]
fn header_and_capabilities() {
    let root = parse(&demo_xml());
    assert_eq!(root.name, "fmiModelDescription");
    assert_eq!(root.attr("fmiVersion"), Some("2.0"));
    assert_eq!(root.attr("modelName"), Some("Demo"));
    assert_eq!(root.attr("guid"), Some(token::<Demo>().as_str()));
    assert_eq!(
        root.attr("description"),
        Some("Mass-spring-damper <test> & \"model\"")
    );
    assert_eq!(root.attr("author"), Some("elastic-fmu developers"));
    assert_eq!(root.attr("version"), Some("0.1.0"));
    assert_eq!(
        root.attr("generationTool"),
        Some(format!("elastic-fmu {}", env!("CARGO_PKG_VERSION")).as_str())
    );
    assert_eq!(root.attr("variableNamingConvention"), Some("flat"));
    assert_eq!(root.attr("numberOfEventIndicators"), Some("1"));
    let date = root.attr("generationDateAndTime").unwrap();
    let b = date.as_bytes();
    assert_eq!(b.len(), 20, "{date}");
    for (i, c) in b.iter().enumerate() {
        match i {
            4 | 7 => assert_eq!(*c, b'-'),
            10 => assert_eq!(*c, b'T'),
            13 | 16 => assert_eq!(*c, b':'),
            19 => assert_eq!(*c, b'Z'),
            _ => assert!(c.is_ascii_digit(), "{date}"),
        }
    }

    let cs = root.child("CoSimulation");
    for (k, v) in [
        ("modelIdentifier", "Demo"),
        ("needsExecutionTool", "false"),
        ("canHandleVariableCommunicationStepSize", "true"),
        ("canInterpolateInputs", "false"),
        ("maxOutputDerivativeOrder", "0"),
        ("canRunAsynchronuously", "false"),
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("canNotUseMemoryManagementFunctions", "true"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("providesDirectionalDerivative", "false"),
    ] {
        assert_eq!(cs.attr(k), Some(v), "{k}");
    }

    let ex = root.child("DefaultExperiment");
    assert_eq!(ex.attr("stopTime").unwrap().parse::<f64>().unwrap(), 2.0);
    assert_eq!(ex.attr("tolerance").unwrap().parse::<f64>().unwrap(), 1e-9);
    assert_eq!(ex.attr("stepSize").unwrap().parse::<f64>().unwrap(), 1e-3);

    let cats: Vec<&str> = root
        .child("LogCategories")
        .children
        .iter()
        .map(|c| {
            assert!(!c.attr("description").unwrap_or("").is_empty());
            c.attr("name").unwrap()
        })
        .collect();
    assert_eq!(
        cats,
        [
            "logEvents",
            "logStatusWarning",
            "logStatusDiscard",
            "logStatusError",
            "logStatusFatal",
            "logAll"
        ]
    );
}

#[test]
fn date_comes_from_the_given_time() {
    let root = parse(&fmi2_xml_at::<Demo>(1_700_000_000).unwrap());
    // 1700000000 s after the epoch is 2023-11-14T22:13:20Z.
    assert_eq!(
        root.attr("generationDateAndTime"),
        Some("2023-11-14T22:13:20Z")
    );
    if let Ok(epoch) = std::env::var("SOURCE_DATE_EPOCH") {
        let secs: i64 = epoch.trim().parse().unwrap();
        let root = parse(&demo_xml());
        assert_eq!(
            root.attr("generationDateAndTime").unwrap(),
            date::Civil::from_unix(secs).iso8601()
        );
    }
}

#[test]
fn variables_value_references_and_attributes() {
    let root = parse(&demo_xml());
    let vars = Demo::variables();
    let svs = &root.child("ModelVariables").children;
    // The declared variables, then one generated derivative per state.
    assert_eq!(svs.len(), vars.len() + Demo::N_STATES);
    for (k, state) in ["x", "v"].iter().enumerate() {
        let sv = &svs[vars.len() + k];
        assert_eq!(sv.attr("name"), Some(format!("der({state})").as_str()));
        assert_eq!(
            sv.attr("valueReference"),
            Some((vars.len() + k).to_string().as_str())
        );
        assert_eq!(sv.attr("causality"), Some("local"));
        assert_eq!(sv.attr("variability"), Some("continuous"));
        let state_index = vars.iter().position(|v| v.name == *state).unwrap() + 1;
        assert_eq!(
            typed(sv).attr("derivative"),
            Some(state_index.to_string().as_str())
        );
    }
    for (i, (sv, var)) in svs.iter().zip(&vars).enumerate() {
        assert_eq!(sv.name, "ScalarVariable");
        assert_eq!(sv.attr("name"), Some(var.name));
        assert_eq!(sv.attr("valueReference"), Some(i.to_string().as_str()));
        assert_eq!(sv.attr("description"), Some(var.description));
    }
    let v = by_name(&root);
    let expect = |name: &str, c: &str, var: &str, init: Option<&str>, ty: &str| {
        let sv = v[name].1;
        assert_eq!(sv.attr("causality"), Some(c), "{name}");
        assert_eq!(sv.attr("variability"), Some(var), "{name}");
        assert_eq!(sv.attr("initial"), init, "{name}");
        assert_eq!(typed(sv).name, ty, "{name}");
    };
    expect("mass", "parameter", "fixed", Some("exact"), "Real");
    expect("damping", "parameter", "tunable", Some("exact"), "Real");
    expect("source", "parameter", "fixed", Some("exact"), "Enumeration");
    expect("limited", "parameter", "fixed", Some("exact"), "Boolean");
    expect("n_cycles", "parameter", "fixed", Some("exact"), "Integer");
    expect(
        "omega",
        "calculatedParameter",
        "fixed",
        Some("calculated"),
        "Real",
    );
    expect("force", "input", "continuous", None, "Real");
    expect("enable", "input", "discrete", None, "Boolean");
    expect("x", "output", "continuous", Some("calculated"), "Real");
    expect("phase", "output", "discrete", Some("calculated"), "Integer");
    expect("energy", "local", "continuous", Some("calculated"), "Real");

    let t = |name: &str| typed(v[name].1);
    assert_eq!(t("mass").attr("unit"), Some("kg"));
    assert_eq!(t("mass").attr("min"), Some("0.0"));
    assert_eq!(t("mass").attr("nominal"), Some("1.0"));
    assert_eq!(
        t("stiffness").attr("max").unwrap().parse::<f64>().unwrap(),
        1e6
    );
    assert_eq!(t("n_cycles").attr("min"), Some("1"));
    assert_eq!(t("n_cycles").attr("max"), Some("10"));
    assert_eq!(t("source").attr("declaredType"), Some("Source"));
    assert_eq!(t("phase").attr("unit"), None);
}

#[test]
fn start_values_only_where_the_standard_wants_them() {
    let root = parse(&demo_xml());
    let v = by_name(&root);
    let start = |name: &str| typed(v[name].1).attr("start").map(str::to_string);
    let real = |name: &str| start(name).unwrap().parse::<f64>().unwrap();
    let d = Demo::default();
    assert_eq!(real("mass"), d.mass);
    assert_eq!(real("stiffness"), d.stiffness);
    assert_eq!(real("damping"), d.damping);
    assert_eq!(real("gap"), 1e-10);
    assert_eq!(start("gap").as_deref(), Some("1e-10"));
    assert_eq!(start("stiffness").as_deref(), Some("1000.0"));
    assert_eq!(real("force"), -12.5);
    assert_eq!(start("source").as_deref(), Some("2"));
    assert_eq!(start("limited").as_deref(), Some("true"));
    assert_eq!(start("enable").as_deref(), Some("false"));
    assert_eq!(start("n_cycles").as_deref(), Some("3"));
    for calculated in ["omega", "x", "v", "f_spring", "phase", "energy"] {
        assert_eq!(start(calculated), None, "{calculated}");
    }
}

#[test]
fn units_are_defined_once_with_base_units() {
    let root = parse(&demo_xml());
    let defs = &root.child("UnitDefinitions").children;
    let names: Vec<&str> = defs.iter().map(|u| u.attr("name").unwrap()).collect();
    assert_eq!(names, ["kg", "N/m", "N.s/m", "m", "rad/s", "N", "m/s", "J"]);
    let base = |name: &str| {
        defs.iter()
            .find(|u| u.attr("name") == Some(name))
            .unwrap()
            .child("BaseUnit")
            .attrs
            .clone()
    };
    let map = |pairs: &[(&str, &str)]| -> BTreeMap<String, String> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    };
    assert_eq!(base("N"), map(&[("kg", "1"), ("m", "1"), ("s", "-2")]));
    assert_eq!(base("N.s/m"), map(&[("kg", "1"), ("s", "-1")]));
    assert_eq!(base("rad/s"), map(&[("rad", "1"), ("s", "-1")]));
    assert_eq!(base("J"), map(&[("kg", "1"), ("m", "2"), ("s", "-2")]));
    // Every unit a variable uses is defined.
    for sv in &root.child("ModelVariables").children {
        if let Some(u) = typed(sv).attr("unit") {
            assert!(names.contains(&u), "{u}");
        }
    }
}

#[test]
fn enumeration_type_definition() {
    let root = parse(&demo_xml());
    let types = &root.child("TypeDefinitions").children;
    assert_eq!(types.len(), 1);
    let st = &types[0];
    assert_eq!(st.attr("name"), Some("Source"));
    assert_eq!(st.attr("description"), Some("What drives the mass"));
    let items = &st.child("Enumeration").children;
    let got: Vec<(&str, &str, &str)> = items
        .iter()
        .map(|i| {
            (
                i.attr("name").unwrap(),
                i.attr("value").unwrap(),
                i.attr("description").unwrap(),
            )
        })
        .collect();
    assert_eq!(
        got,
        [
            ("force", "1", "The input force acts on the mass"),
            (
                "velocity",
                "2",
                "The input is the velocity <of the base> & \"quoted\""
            )
        ]
    );
}

#[test]
fn model_structure_indices_and_dependencies() {
    let root = parse(&demo_xml());
    let v = by_name(&root);
    let ms = root.child("ModelStructure");
    let outputs: Vec<&Node> = ms.child("Outputs").children.iter().collect();
    let idx = |name: &str| v[name].0.to_string();
    let out_idx: Vec<&str> = outputs.iter().map(|u| u.attr("index").unwrap()).collect();
    assert_eq!(out_idx, [idx("x"), idx("v"), idx("f_spring"), idx("phase")]);
    // Each index really points at an output.
    let svs = &root.child("ModelVariables").children;
    for u in &outputs {
        let i: usize = u.attr("index").unwrap().parse().unwrap();
        assert_eq!(svs[i - 1].attr("causality"), Some("output"));
    }
    // x: depends on no input; v: undeclared (no attributes); f_spring: force and enable.
    assert_eq!(outputs[0].attr("dependencies"), Some(""));
    assert_eq!(outputs[0].attr("dependenciesKind"), Some(""));
    assert_eq!(outputs[1].attr("dependencies"), None);
    assert_eq!(outputs[1].attr("dependenciesKind"), None);
    assert_eq!(
        outputs[2].attr("dependencies"),
        Some(format!("{} {}", idx("force"), idx("enable")).as_str())
    );
    assert_eq!(
        outputs[2].attr("dependenciesKind"),
        Some("dependent dependent")
    );
    for dep in outputs[2].attr("dependencies").unwrap().split(' ') {
        let i: usize = dep.parse().unwrap();
        assert_eq!(svs[i - 1].attr("causality"), Some("input"));
    }

    let iu: Vec<&str> = ms
        .child("InitialUnknowns")
        .children
        .iter()
        .map(|u| {
            assert_eq!(u.attr("dependencies"), None);
            u.attr("index").unwrap()
        })
        .collect();
    assert_eq!(
        iu,
        [
            idx("omega"),
            idx("x"),
            idx("v"),
            idx("f_spring"),
            idx("phase"),
            idx("der(x)"),
            idx("der(v)"),
        ]
    );
    let der: Vec<&str> = ms
        .child("Derivatives")
        .children
        .iter()
        .map(|u| u.attr("index").unwrap())
        .collect();
    assert_eq!(der, [idx("der(x)"), idx("der(v)")]);
    let me = root.child("ModelExchange");
    assert_eq!(me.attr("modelIdentifier"), Some("Demo"));
    assert_eq!(me.attr("completedIntegratorStepNotNeeded"), Some("true"));
}

#[test]
fn token_is_stable_and_tracks_every_change() {
    let t = token::<Demo>();
    assert_eq!(t, token::<Demo>());
    let b = t.as_bytes();
    assert_eq!(b.len(), 38);
    assert!(b[0] == b'{' && b[37] == b'}');
    for (i, c) in b[1..37].iter().enumerate() {
        if [8, 13, 18, 23].contains(&i) {
            assert_eq!(*c, b'-');
        } else {
            assert!(c.is_ascii_hexdigit() && !c.is_ascii_uppercase());
        }
    }
    // The date does not enter the token.
    let a = parse(&fmi2_xml_at::<Demo>(0).unwrap());
    let z = parse(&fmi2_xml_at::<Demo>(2_000_000_000).unwrap());
    assert_eq!(a.attr("guid"), z.attr("guid"));

    let base = token_of(&Decl::<Demo>::of());
    assert_eq!(base, t);
    let changed = |f: &dyn Fn(&mut Decl<Demo>)| {
        let mut d = Decl::<Demo>::of();
        f(&mut d);
        token_of(&d)
    };
    let variants = [
        changed(&|d| d.vars[0].unit = Some("g")),
        changed(&|d| d.vars[1].max = Some(2e6)),
        changed(&|d| d.vars[2].description = "Damping"),
        changed(&|d| d.defaults.mass = 2.5000000000000004),
        changed(&|d| d.vars.swap(0, 1)),
        changed(&|d| {
            d.vars.pop();
        }),
        changed(&|d| d.info.capabilities.can_interpolate_inputs = true),
        changed(&|d| d.vars[11].depends_on = Some(&["force"])),
    ];
    for (i, v) in variants.iter().enumerate() {
        assert_ne!(v, &base, "variant {i}");
    }
}

fn problems_with(f: impl Fn(&mut Decl<Demo>)) -> String {
    let mut d = Decl::<Demo>::of();
    f(&mut d);
    check::problems(&d).join("\n")
}

fn var(d: &mut Decl<Demo>, name: &str) -> usize {
    d.vars.iter().position(|v| v.name == name).unwrap()
}

#[test]
fn check_accepts_the_demo_model() {
    assert_eq!(check::<Demo>(), Ok(()));
    assert_eq!(problems_with(|_| {}), "");
}

#[test]
fn check_rejects_inconsistent_declarations() {
    static BAD_ENUM: EnumType = EnumType {
        name: "Bad",
        description: "",
        items: &[("a", 1, ""), ("a", 1, "")],
    };
    static OTHER_SOURCE: EnumType = EnumType {
        name: "Source",
        description: "",
        items: &[("a", 0, "")],
    };
    static EMPTY_ENUM: EnumType = EnumType {
        name: "Nothing",
        description: "",
        items: &[],
    };
    type Breakage = Box<dyn Fn(&mut Decl<Demo>)>;
    let cases: Vec<(Breakage, &[&str])> = vec![
        (
            Box::new(|d| {
                let i = var(d, "v");
                d.vars[i].name = "x"
            }),
            &["\"x\"", "declared twice"],
        ),
        (Box::new(|d| d.vars[0].name = ""), &["name is empty"]),
        (Box::new(|d| d.vars[0].name = "a\tb"), &["\"a\\tb\"", "tab"]),
        (
            Box::new(|d| d.vars[0].unit = Some("furlong")),
            &["\"mass\"", "unknown unit \"furlong\""],
        ),
        (
            Box::new(|d| {
                let i = var(d, "n_cycles");
                d.vars[i].unit = Some("1")
            }),
            &["\"n_cycles\"", "only Real"],
        ),
        (
            Box::new(|d| {
                let i = var(d, "force");
                d.vars[i].min = Some(-10.0)
            }),
            &["\"force\"", "start value -12.5 is outside [-10, 100]"],
        ),
        (
            Box::new(|d| d.defaults.mass = -1.0),
            &["\"mass\"", "outside [0, inf]"],
        ),
        (
            Box::new(|d| d.defaults.source = 7),
            &["\"source\"", "7 is not an item of enumeration Source"],
        ),
        (
            Box::new(|d| d.defaults.gap = f64::NAN),
            &["\"gap\"", "finite"],
        ),
        (
            Box::new(|d| {
                let i = var(d, "x");
                d.vars[i].depends_on = Some(&["mass"])
            }),
            &["\"x\"", "\"mass\", which is a parameter, not an input"],
        ),
        (
            Box::new(|d| {
                let i = var(d, "x");
                d.vars[i].depends_on = Some(&["nowhere"])
            }),
            &["\"x\"", "\"nowhere\", which is not declared"],
        ),
        (
            Box::new(|d| {
                let i = var(d, "x");
                d.vars[i].depends_on = Some(&["force", "force"])
            }),
            &["\"x\"", "\"force\" twice"],
        ),
        (
            Box::new(|d| d.vars[0].depends_on = Some(&["force"])),
            &["\"mass\"", "only outputs can declare depends_on"],
        ),
        (
            Box::new(|d| {
                let i = var(d, "enable");
                d.vars[i].variability = Variability::Continuous
            }),
            &["\"enable\"", "Boolean variable cannot be continuous"],
        ),
        (
            Box::new(|d| d.vars[0].variability = Variability::Continuous),
            &[
                "\"mass\"",
                "causality=\"parameter\" with variability=\"continuous\" is not allowed",
            ],
        ),
        (
            Box::new(|d| {
                let i = var(d, "force");
                d.vars[i].initial = Some(Initial::Exact)
            }),
            &["\"force\"", "must not declare initial"],
        ),
        (
            Box::new(|d| {
                let i = var(d, "omega");
                d.vars[i].initial = Some(Initial::Exact)
            }),
            &["\"omega\"", "initial=\"exact\" is not allowed"],
        ),
        (
            Box::new(|d| {
                let i = var(d, "energy");
                d.vars[i].causality = Causality::Input;
                d.vars[i].variability = Variability::Fixed;
            }),
            &[
                "\"energy\"",
                "causality=\"input\" with variability=\"fixed\"",
            ],
        ),
        (
            Box::new(|d| {
                d.vars[1].min = Some(5.0);
                d.vars[1].max = Some(1.0);
            }),
            &["\"stiffness\"", "min (5) is greater than max (1)"],
        ),
        (
            Box::new(|d| d.vars[1].max = Some(f64::INFINITY)),
            &["\"stiffness\"", "max must be finite"],
        ),
        (
            Box::new(|d| {
                let i = var(d, "n_cycles");
                d.vars[i].max = Some(2.5)
            }),
            &["\"n_cycles\"", "32-bit integer"],
        ),
        (
            Box::new(|d| {
                let i = var(d, "limited");
                d.vars[i].min = Some(0.0)
            }),
            &["\"limited\"", "Boolean cannot have a min"],
        ),
        (
            Box::new(|d| d.vars[0].nominal = Some(0.0)),
            &["\"mass\"", "nominal must be positive"],
        ),
        (
            Box::new(|d| d.vars[0].description = "bell\u{7}"),
            &["\"mass\"", "control character"],
        ),
        (
            Box::new(|d| {
                let x = var(d, "x");
                d.vars[x].state = None;
                let force = var(d, "force");
                d.vars[force].state = Some(0);
            }),
            &["\"force\" (state 0)", "continuous Real output or local"],
        ),
        (
            Box::new(|d| {
                let v = var(d, "v");
                d.vars[v].state = Some(0);
            }),
            &["\"v\": state 0 is already shown by \"x\""],
        ),
        (
            Box::new(|d| {
                let v = var(d, "v");
                d.vars[v].state = Some(2);
            }),
            &["\"v\": state index 2 is out of range"],
        ),
        (
            Box::new(|d| d.n_states = 3),
            &["2 variables are declared as states (.state(k)) but N_STATES is 3"],
        ),
        (
            Box::new(|d| {
                let v = var(d, "v");
                d.vars[v].state = None;
            }),
            &["1 variables are declared as states (.state(k)) but N_STATES is 2"],
        ),
        (
            Box::new(|d| {
                d.vars
                    .push(Var::local("der(x)", "", |m: &mut Demo| &mut m.energy));
            }),
            &["\"der(x)\": the name is reserved for the derivative of state \"x\""],
        ),
        (
            Box::new(|d| d.info.name = "my model"),
            &["\"my model\"", "C identifier"],
        ),
        (
            Box::new(|d| d.info.default_experiment.step_size = 0.0),
            &["DefaultExperiment"],
        ),
        (
            Box::new(|d| {
                d.vars.push(
                    Var::parameter("mode", "", |m: &mut Demo| &mut m.phase).enumeration(&BAD_ENUM),
                )
            }),
            &[
                "enumeration \"Bad\": item name \"a\" is used twice",
                "enumeration \"Bad\": item value 1 is used twice",
            ],
        ),
        (
            Box::new(|d| {
                d.vars.push(
                    Var::parameter("mode", "", |m: &mut Demo| &mut m.phase)
                        .enumeration(&OTHER_SOURCE),
                )
            }),
            &["\"mode\": its enumeration type \"Source\" differs"],
        ),
        (
            Box::new(|d| {
                d.vars.push(
                    Var::parameter("none", "", |m: &mut Demo| &mut m.phase)
                        .enumeration(&EMPTY_ENUM),
                )
            }),
            &["enumeration \"Nothing\": has no items"],
        ),
    ];
    for (i, (mutate, expected)) in cases.iter().enumerate() {
        let msg = problems_with(mutate);
        for e in *expected {
            assert!(msg.contains(e), "case {i}: expected {e:?} in:\n{msg}");
        }
    }
}

#[test]
fn structured_names_switch_the_convention() {
    let mut d = Decl::<Demo>::of();
    d.vars[0].name = "body.mass";
    d.vars[1].name = "spring.k";
    let root = parse(&xml::render(&d, Some("{x}"), None));
    assert_eq!(root.attr("variableNamingConvention"), Some("structured"));
}

#[test]
fn escapes_are_parsed_back() {
    let mut d = Decl::<Demo>::of();
    d.vars[0].description = "a < b && c > \"d\" 'e'\nline two\ttab";
    let root = parse(&xml::render(&d, None, None));
    let v = by_name(&root);
    assert_eq!(
        v["mass"].1.attr("description"),
        Some("a < b && c > \"d\" 'e'\nline two\ttab")
    );
}

/// A model without outputs, units or enumerations still renders a well-formed description.
#[test]
fn minimal_declaration() {
    let mut d = Decl::<Demo>::of();
    d.vars.retain(|v| v.name == "limited");
    let root = parse(&xml::render(&d, Some("{x}"), None));
    assert!(!root.has_child("UnitDefinitions"));
    assert!(!root.has_child("TypeDefinitions"));
    assert!(root.child("ModelStructure").children.is_empty());
}

/// The official schema directory, if given and present, and `xmllint`.
fn schema() -> Option<PathBuf> {
    let Ok(dir) = std::env::var("FMI2_SCHEMA_DIR") else {
        eprintln!("note: FMI2_SCHEMA_DIR not set, schema validation skipped");
        return None;
    };
    let xsd = PathBuf::from(dir).join("fmi2ModelDescription.xsd");
    if !xsd.is_file() {
        eprintln!("note: {} missing, schema validation skipped", xsd.display());
        return None;
    }
    if Command::new("xmllint").arg("--version").output().is_err() {
        eprintln!("note: xmllint not installed, schema validation skipped");
        return None;
    }
    Some(xsd)
}

fn validate(xsd: &std::path::Path, xml: &str, tag: &str) {
    let file =
        std::env::temp_dir().join(format!("elastic-fmu-desc-{}-{tag}.xml", std::process::id()));
    std::fs::write(&file, xml).unwrap();
    let out = Command::new("xmllint")
        .arg("--noout")
        .arg("--schema")
        .arg(xsd)
        .arg(&file)
        .output()
        .unwrap();
    let _ = std::fs::remove_file(&file);
    assert!(
        out.status.success(),
        "{tag}: schema validation failed:\n{}\n{xml}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn validates_against_the_fmi2_schema() {
    let Some(xsd) = schema() else { return };
    validate(&xsd, &demo_xml(), "demo");
    let mut d = Decl::<Demo>::of();
    d.vars.retain(|v| v.name == "limited");
    validate(
        &xsd,
        &xml::render(&d, Some("{x}"), Some("2020-01-01T00:00:00Z")),
        "minimal",
    );
    let mut d = Decl::<Demo>::of();
    d.vars[0].name = "body.mass";
    validate(
        &xsd,
        &xml::render(&d, Some("{x}"), Some("2020-01-01T00:00:00Z")),
        "structured",
    );
}

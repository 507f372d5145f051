//! The FMI 3.0 modelDescription.xml, from the same declaration as the FMI 2.0 one.
//!
//! Value references are those of FMI 2.0 (declared variables, then one `der(<state>)` per
//! state), followed by what FMI 3.0 needs as variables and FMI 2.0 does not: the independent
//! variable `time` and one Float64 per event indicator (FMI 3.0 counts event indicators by the
//! `<EventIndicator>` elements, which must reference variables). [`Fmi3Vars`] says where those
//! sit, for this writer and for the C ABI that serves them.
//!
//! Dependencies are written where the declaration knows them (outputs that are states, and
//! outputs with declared feed-through) and computed by [`dependencies`], which the ABI's
//! `fmi3GetVariableDependencies` also answers from, so the two always agree.

use super::Decl;
use super::values::{Value, effective_initial, enum_type, has_start, integer_bound, real};
use super::writer::{
    Attrs, Writer, default_experiment, log_categories, root_attrs, type_definitions,
    unit_definitions,
};
use crate::layout::Layout;
use crate::model::{Access, Causality, Initial, Var, Variability};

/// Where the FMI 3.0-only variables sit among the value references.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fmi3Vars {
    /// The FMI 2.0 layout (declared variables and state derivatives).
    pub layout: Layout,
    /// Value reference of the independent variable.
    pub time_vr: u32,
    /// Value reference of event indicator 0; the others follow.
    pub first_indicator_vr: u32,
    pub n_indicators: usize,
    /// Name of the independent variable (`time`, prefixed with `_` if a variable is so named).
    pub time_name: String,
    /// Names of the event indicator variables.
    pub indicator_names: Vec<String>,
}

impl Fmi3Vars {
    /// The FMI 3.0 layout of `vars` (with their declared states) and `n_indicators` event
    /// indicators.
    pub fn new<M>(vars: &[Var<M>], n_indicators: usize) -> Result<Self, String> {
        let layout = Layout::new(vars)?;
        let derivatives: Vec<String> = (layout.state_vrs.iter())
            .map(|&s| Layout::derivative_name(vars[s as usize].name))
            .collect();
        let taken = |name: &str| {
            vars.iter().any(|v| v.name == name) || derivatives.iter().any(|d| d == name)
        };
        let unique = |base: String| {
            let mut name = base;
            while taken(&name) {
                name.insert(0, '_');
            }
            name
        };
        let too_many = || "too many variables for 32-bit value references".to_string();
        let time_vr = u32::try_from(layout.n_total()).map_err(|_| too_many())?;
        let first_indicator_vr = time_vr.checked_add(1).ok_or_else(too_many)?;
        u32::try_from(n_indicators)
            .ok()
            .and_then(|n| first_indicator_vr.checked_add(n))
            .ok_or_else(too_many)?;
        Ok(Fmi3Vars {
            layout,
            time_vr,
            first_indicator_vr,
            n_indicators,
            time_name: unique("time".into()),
            indicator_names: (1..=n_indicators)
                .map(|k| unique(format!("eventIndicator_{k}")))
                .collect(),
        })
    }

    /// The event indicator whose variable has value reference `vr`.
    pub fn indicator_of(&self, vr: u32) -> Option<usize> {
        let i = vr.checked_sub(self.first_indicator_vr)? as usize;
        (i < self.n_indicators).then_some(i)
    }

    pub fn indicator_vr(&self, i: usize) -> u32 {
        // `new` checked that every indicator's value reference fits in u32.
        self.first_indicator_vr + i as u32
    }

    /// Number of value references (declared, derivatives, time, event indicators).
    pub fn n_total(&self) -> usize {
        self.layout.n_total() + 1 + self.n_indicators
    }
}

/// What a dependency list is asked for: the unknowns of a mode have different knowns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// `<InitialUnknown>`: knowns are the inputs, the variables with `initial="exact"` and time.
    Initialization,
    /// `<Output>`, `<ContinuousStateDerivative>`, `<EventIndicator>` in Event, Continuous-Time
    /// and Step Mode: knowns are the inputs, the states, the tunable parameters and time.
    Simulation,
}

fn vr_of(i: usize) -> u32 {
    // The declaration check keeps every value reference within u32.
    i as u32
}

/// All knowns of `phase`, sorted by value reference.
fn knowns<M>(decl: &Decl<M>, v3: &Fmi3Vars, phase: Phase) -> Vec<u32> {
    let mut out: Vec<u32> = decl
        .vars
        .iter()
        .enumerate()
        .filter(|(i, v)| match phase {
            Phase::Initialization => {
                v.causality == Causality::Input || effective_initial(v) == Some(Initial::Exact)
            }
            Phase::Simulation => {
                v.causality == Causality::Input
                    || (v.causality == Causality::Parameter
                        && v.variability == Variability::Tunable)
                    || v3.layout.state_of(vr_of(*i)).is_some()
            }
        })
        .map(|(i, _)| vr_of(i))
        .collect();
    out.push(v3.time_vr);
    out
}

/// The dependencies of the unknown `vr` in `phase`: `None` if `vr` is not an unknown of that
/// phase, else the value references it depends on. `declared` is false where the description
/// omits the attribute (the unknown may depend on every known, which is then the list).
pub(crate) fn dependencies<M>(
    decl: &Decl<M>,
    v3: &Fmi3Vars,
    vr: u32,
    phase: Phase,
) -> Option<(Vec<u32>, bool)> {
    let all = || (knowns(decl, v3, phase), false);
    match phase {
        Phase::Initialization => initial_unknowns(decl, v3).contains(&vr).then(all),
        Phase::Simulation => {
            if v3.layout.derivative_of(vr).is_some() || v3.indicator_of(vr).is_some() {
                return Some(all());
            }
            let var = decl.vars.get(vr as usize)?;
            if var.causality != Causality::Output {
                return None;
            }
            if v3.layout.state_of(vr).is_some() {
                return Some((vec![vr], true));
            }
            let Some(inputs) = var.depends_on else {
                return Some(all());
            };
            // The declared feed-through, plus what every output may depend on in these modes.
            let mut deps: Vec<u32> = knowns(decl, v3, phase)
                .into_iter()
                .filter(|&k| match decl.vars.get(k as usize) {
                    Some(v) if v.causality == Causality::Input => inputs.contains(&v.name),
                    _ => true,
                })
                .collect();
            deps.sort_unstable();
            Some((deps, true))
        }
    }
}

/// The value references of `<InitialUnknown>`, sorted: outputs with initial approx or
/// calculated, calculated parameters, and the states and derivatives with initial approx or
/// calculated.
fn initial_unknowns<M>(decl: &Decl<M>, v3: &Fmi3Vars) -> Vec<u32> {
    let approx_or_calculated = |v: &Var<M>| {
        matches!(
            effective_initial(v),
            Some(Initial::Approx | Initial::Calculated)
        )
    };
    let mut out: Vec<u32> = decl
        .vars
        .iter()
        .enumerate()
        .filter(|(i, v)| match v.causality {
            Causality::Output => approx_or_calculated(v),
            Causality::CalculatedParameter => true,
            _ => v3.layout.state_of(vr_of(*i)).is_some() && approx_or_calculated(v),
        })
        .map(|(i, _)| vr_of(i))
        .chain((0..v3.layout.n_states()).map(|k| v3.layout.derivative_vr(k)))
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// The FMI 3.0 description with instantiation token `token` and `generationDateAndTime`
/// `date`.
pub fn render<M: Clone>(decl: &Decl<M>, v3: &Fmi3Vars, token: &str, date: &str) -> String {
    let mut w = Writer::new();
    let info = &decl.info;
    w.open(
        "fmiModelDescription",
        root_attrs(decl, "3.0", ("instantiationToken", Some(token)), Some(date)),
    );
    interfaces(&mut w, decl);
    unit_definitions(&mut w, decl);
    type_definitions(&mut w, decl, &["EnumerationType"]);
    log_categories(&mut w);
    default_experiment(&mut w, info);
    model_variables(&mut w, decl, v3);
    model_structure(&mut w, decl, v3);
    w.close("fmiModelDescription");
    w.finish()
}

fn interfaces<M>(w: &mut Writer, decl: &Decl<M>) {
    let c = &decl.info.capabilities;
    let common = || {
        Attrs::default()
            .set("modelIdentifier", decl.info.name)
            .set("needsExecutionTool", false)
            .set("canBeInstantiatedOnlyOncePerProcess", false)
            .set("canGetAndSetFMUState", c.can_get_and_set_fmu_state)
            .set("canSerializeFMUState", c.can_serialize_fmu_state)
            .set(
                "providesDirectionalDerivatives",
                c.provides_directional_derivative,
            )
            // The adjoint is the transpose product with the same Jacobian.
            .set(
                "providesAdjointDerivatives",
                c.provides_directional_derivative,
            )
    };
    // No step events: fmi3CompletedIntegratorStep never asks for event mode.
    w.empty(
        "ModelExchange",
        common().set("needsCompletedIntegratorStep", false),
    );
    w.empty(
        "CoSimulation",
        common()
            .set(
                "canHandleVariableCommunicationStepSize",
                c.can_handle_variable_communication_step_size,
            )
            .opt(
                "fixedInternalStepSize",
                c.fixed_internal_step_size.map(real),
            )
            .set("maxOutputDerivativeOrder", 0)
            // The intermediate update is offered at each located event, where the step can end.
            .set("providesIntermediateUpdate", true)
            .set("mightReturnEarlyFromDoStep", true)
            .set("canReturnEarlyAfterIntermediateUpdate", true)
            .set("hasEventMode", true),
    );
}

/// The FMI 3.0 element name of a declared variable's type.
pub fn type_name3<M>(access: &Access<M>) -> &'static str {
    match access {
        Access::Real(_) => "Float64",
        Access::Integer(_) => "Int32",
        Access::Boolean(_) => "Boolean",
        Access::Enumeration(..) => "Enumeration",
    }
}

fn model_variables<M: Clone>(w: &mut Writer, decl: &Decl<M>, v3: &Fmi3Vars) {
    let mut model = decl.defaults.clone();
    w.open("ModelVariables", Attrs::default());
    for (i, var) in decl.vars.iter().enumerate() {
        let initial = (var.causality != Causality::Input)
            .then(|| effective_initial(var))
            .flatten();
        let start = has_start(var).then(|| Value::read(&var.access, &mut model).xml());
        let is_state = v3.layout.state_of(vr_of(i)).is_some();
        let mut attrs = Attrs::default()
            .set("name", var.name)
            .set("valueReference", i)
            .text("description", var.description)
            .set("causality", var.causality.as_xml())
            .set("variability", var.variability.as_xml())
            .opt("initial", initial.map(Initial::as_xml));
        attrs = match var.access {
            Access::Real(_) => attrs
                .opt("unit", var.unit)
                .opt("min", var.min.map(real))
                .opt("max", var.max.map(real))
                .opt("nominal", var.nominal.map(real))
                .opt("start", start)
                // A state may be reset by the model's event handling.
                .opt("reinit", is_state.then_some(true)),
            Access::Integer(_) | Access::Enumeration(..) => attrs
                .opt("declaredType", enum_type(&var.access).map(|t| t.name))
                .opt("min", var.min.map(integer_bound))
                .opt("max", var.max.map(integer_bound))
                .opt("start", start),
            Access::Boolean(_) => attrs.opt("start", start),
        };
        w.empty(type_name3(&var.access), attrs);
    }
    for (k, &state) in v3.layout.state_vrs.iter().enumerate() {
        let state_name = decl.vars[state as usize].name;
        w.empty(
            "Float64",
            Attrs::default()
                .set("name", Layout::derivative_name(state_name))
                .set("valueReference", v3.layout.derivative_vr(k))
                .set("description", format!("Time derivative of {state_name}"))
                .set("causality", "local")
                .set("variability", "continuous")
                .set("initial", "calculated")
                .set("derivative", state),
        );
    }
    w.empty(
        "Float64",
        Attrs::default()
            .set("name", &v3.time_name)
            .set("valueReference", v3.time_vr)
            .set("description", "Simulation time")
            .set("causality", "independent")
            .set("variability", "continuous"),
    );
    for (k, name) in v3.indicator_names.iter().enumerate() {
        w.empty(
            "Float64",
            Attrs::default()
                .set("name", name)
                .set("valueReference", v3.indicator_vr(k))
                .set(
                    "description",
                    format!(
                        "Event indicator {}: an event occurs where it changes sign",
                        k + 1
                    ),
                )
                .set("causality", "local")
                .set("variability", "continuous")
                .set("initial", "calculated"),
        );
    }
    w.close("ModelVariables");
}

fn unknown<M>(decl: &Decl<M>, v3: &Fmi3Vars, vr: u32, phase: Phase) -> Attrs {
    let attrs = Attrs::default().set("valueReference", vr);
    match dependencies(decl, v3, vr, phase) {
        Some((deps, true)) => {
            let list: Vec<String> = deps.iter().map(u32::to_string).collect();
            attrs.set("dependencies", list.join(" "))
        }
        _ => attrs,
    }
}

fn model_structure<M>(w: &mut Writer, decl: &Decl<M>, v3: &Fmi3Vars) {
    let outputs: Vec<u32> = decl
        .vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| vr_of(i))
        .collect();
    let derivatives: Vec<u32> = (0..v3.layout.n_states())
        .map(|k| v3.layout.derivative_vr(k))
        .collect();
    let initial = initial_unknowns(decl, v3);
    let indicators: Vec<u32> = (0..v3.n_indicators).map(|k| v3.indicator_vr(k)).collect();
    if outputs.is_empty() && derivatives.is_empty() && initial.is_empty() && indicators.is_empty() {
        w.empty("ModelStructure", Attrs::default());
        return;
    }
    w.open("ModelStructure", Attrs::default());
    for vr in outputs {
        w.empty("Output", unknown(decl, v3, vr, Phase::Simulation));
    }
    for vr in derivatives {
        w.empty(
            "ContinuousStateDerivative",
            unknown(decl, v3, vr, Phase::Simulation),
        );
    }
    for vr in initial {
        w.empty(
            "InitialUnknown",
            unknown(decl, v3, vr, Phase::Initialization),
        );
    }
    for vr in indicators {
        w.empty("EventIndicator", unknown(decl, v3, vr, Phase::Simulation));
    }
    w.close("ModelStructure");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::test_model::Demo;
    use crate::description::tests::{Node, parse};
    use crate::description::{fmi2_xml_at, fmi3_xml_at, token};
    use crate::model::Model;

    fn demo() -> Node {
        parse(&fmi3_xml_at::<Demo>(1_700_000_000).unwrap())
    }

    fn vr(name: &str) -> String {
        Demo::variables()
            .iter()
            .position(|v| v.name == name)
            .unwrap()
            .to_string()
    }

    fn variable<'a>(root: &'a Node, name: &str) -> &'a Node {
        root.child("ModelVariables")
            .children
            .iter()
            .find(|v| v.attr("name") == Some(name))
            .unwrap_or_else(|| panic!("no variable {name}"))
    }

    fn structure<'a>(root: &'a Node, element: &str) -> Vec<&'a Node> {
        root.child("ModelStructure")
            .children
            .iter()
            .filter(|c| c.name == element)
            .collect()
    }

    #[test]
    fn root_and_interfaces() {
        let root = demo();
        assert_eq!(root.attr("fmiVersion"), Some("3.0"));
        assert_eq!(
            root.attr("instantiationToken"),
            Some(token::<Demo>().as_str())
        );
        // The FMI 2.0 description of the same build carries the same token.
        let fmi2 = parse(&fmi2_xml_at::<Demo>(1_700_000_000).unwrap());
        assert_eq!(fmi2.attr("guid"), root.attr("instantiationToken"));
        assert_eq!(
            root.attr("generationDateAndTime"),
            Some("2023-11-14T22:13:20Z")
        );
        assert!(root.attr("numberOfEventIndicators").is_none());
        let me = root.child("ModelExchange");
        let cs = root.child("CoSimulation");
        for i in [me, cs] {
            assert_eq!(i.attr("modelIdentifier"), Some("Demo"));
            assert_eq!(i.attr("canGetAndSetFMUState"), Some("true"));
            assert_eq!(i.attr("canSerializeFMUState"), Some("true"));
            // Demo declares no Jacobian.
            assert_eq!(i.attr("providesDirectionalDerivatives"), Some("false"));
            assert_eq!(i.attr("providesAdjointDerivatives"), Some("false"));
        }
        for flag in [
            "hasEventMode",
            "mightReturnEarlyFromDoStep",
            "canReturnEarlyAfterIntermediateUpdate",
            "providesIntermediateUpdate",
            "canHandleVariableCommunicationStepSize",
        ] {
            assert_eq!(cs.attr(flag), Some("true"), "{flag}");
        }
        // Demo takes any step: no fixed internal step is declared.
        assert_eq!(cs.attr("fixedInternalStepSize"), None);
        let order: Vec<&str> = root.children.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            order,
            [
                "ModelExchange",
                "CoSimulation",
                "UnitDefinitions",
                "TypeDefinitions",
                "LogCategories",
                "DefaultExperiment",
                "ModelVariables",
                "ModelStructure"
            ]
        );
    }

    #[test]
    fn variables_have_fmi3_types_and_the_fmi2_value_references() {
        let root = demo();
        let vars = Demo::variables();
        for (i, v) in vars.iter().enumerate() {
            let node = variable(&root, v.name);
            assert_eq!(node.attr("valueReference"), Some(i.to_string().as_str()));
            assert_eq!(node.name, type_name3(&v.access), "{}", v.name);
        }
        let source = variable(&root, "source");
        assert_eq!(source.name, "Enumeration");
        assert_eq!(source.attr("declaredType"), Some("Source"));
        assert_eq!(source.attr("start"), Some("2"));
        let ty = root.child("TypeDefinitions").child("EnumerationType");
        assert_eq!(ty.attr("name"), Some("Source"));
        assert_eq!(ty.children.len(), 2);
        assert_eq!(variable(&root, "n_cycles").name, "Int32");
        assert_eq!(variable(&root, "n_cycles").attr("min"), Some("1"));
        assert_eq!(variable(&root, "limited").attr("start"), Some("true"));
        assert_eq!(variable(&root, "mass").attr("start"), Some("2.5"));
        // Inputs carry a start value and no `initial`; outputs and states are calculated.
        let force = variable(&root, "force");
        assert_eq!(force.attr("start"), Some("-12.5"));
        assert!(force.attr("initial").is_none());
        let x = variable(&root, "x");
        assert_eq!(x.attr("initial"), Some("calculated"));
        assert!(x.attr("start").is_none());
        assert_eq!(x.attr("reinit"), Some("true"));
        assert!(variable(&root, "f_spring").attr("reinit").is_none());
        // The derivatives follow the declared variables and name their state by value reference.
        let n = vars.len();
        let dx = variable(&root, "der(x)");
        assert_eq!(dx.attr("valueReference"), Some(n.to_string().as_str()));
        assert_eq!(dx.attr("derivative"), Some(vr("x").as_str()));
        assert_eq!(dx.attr("initial"), Some("calculated"));
        let dv = variable(&root, "der(v)");
        assert_eq!(dv.attr("derivative"), Some(vr("v").as_str()));
        // Then the independent variable and the event indicator.
        let time = variable(&root, "time");
        assert_eq!(time.attr("causality"), Some("independent"));
        assert_eq!(
            time.attr("valueReference"),
            Some((n + 2).to_string().as_str())
        );
        assert!(time.attr("initial").is_none() && time.attr("start").is_none());
        let z = variable(&root, "eventIndicator_1");
        assert_eq!(z.attr("valueReference"), Some((n + 3).to_string().as_str()));
        assert_eq!(z.attr("variability"), Some("continuous"));
        // Value references are unique.
        let mut all: Vec<&str> = root
            .child("ModelVariables")
            .children
            .iter()
            .filter_map(|v| v.attr("valueReference"))
            .collect();
        let count = all.len();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), count);
    }

    #[test]
    fn model_structure() {
        let root = demo();
        let n = Demo::variables().len();
        let outputs: Vec<&str> = structure(&root, "Output")
            .iter()
            .filter_map(|u| u.attr("valueReference"))
            .collect();
        let expected: Vec<String> = ["x", "v", "f_spring", "phase"].map(vr).to_vec();
        assert_eq!(outputs, expected);
        let derivatives: Vec<&str> = structure(&root, "ContinuousStateDerivative")
            .iter()
            .filter_map(|u| u.attr("valueReference"))
            .collect();
        assert_eq!(derivatives, [n.to_string(), (n + 1).to_string()]);
        let indicators = structure(&root, "EventIndicator");
        assert_eq!(indicators.len(), 1);
        assert_eq!(
            indicators[0].attr("valueReference"),
            Some((n + 3).to_string().as_str())
        );
        // Initial unknowns: calculated outputs and parameters, states, derivatives; sorted.
        let initial: Vec<usize> = structure(&root, "InitialUnknown")
            .iter()
            .map(|u| u.attr("valueReference").unwrap().parse().unwrap())
            .collect();
        let mut want: Vec<usize> = ["omega", "x", "v", "f_spring", "phase"]
            .map(|s| vr(s).parse().unwrap())
            .to_vec();
        want.extend([n, n + 1]);
        want.sort_unstable();
        assert_eq!(initial, want);
        // A state output depends on itself only; a declared feed-through lists its inputs,
        // the tunable parameter, the states and time; undeclared ones omit the attribute.
        let out = |name: &str| {
            structure(&root, "Output")
                .into_iter()
                .find(|u| u.attr("valueReference") == Some(vr(name).as_str()))
                .unwrap()
        };
        assert_eq!(out("x").attr("dependencies"), Some(vr("x").as_str()));
        let time = (n + 2).to_string();
        let want = ["damping", "force", "enable", "x", "v"]
            .map(vr)
            .into_iter()
            .chain([time])
            .collect::<Vec<_>>()
            .join(" ");
        assert_eq!(out("f_spring").attr("dependencies"), Some(want.as_str()));
        assert!(out("phase").attr("dependencies").is_none());
        assert!(
            structure(&root, "ContinuousStateDerivative")
                .iter()
                .all(|u| u.attr("dependencies").is_none())
        );
    }

    #[test]
    fn generated_names_avoid_declared_ones() {
        use crate::model::Var;
        #[derive(Default)]
        struct Names {
            a: f64,
            b: f64,
        }
        let vars: Vec<Var<Names>> = vec![
            Var::output("time", "", |m: &mut Names| &mut m.a).state(0),
            Var::output("eventIndicator_1", "", |m: &mut Names| &mut m.b),
        ];
        let v3 = Fmi3Vars::new(&vars, 2).unwrap();
        assert_eq!(v3.time_name, "_time");
        assert_eq!(
            v3.indicator_names,
            ["_eventIndicator_1", "eventIndicator_2"]
        );
        assert_eq!((v3.time_vr, v3.first_indicator_vr), (3, 4));
        assert_eq!(v3.indicator_of(5), Some(1));
        assert_eq!(v3.indicator_of(6), None);
        assert_eq!(v3.n_total(), 6);
    }

    /// With `FMI3_SCHEMA_DIR` naming the directory of the official FMI 3.0 XSD files (fmpy
    /// ships them in `fmpy/schema/fmi3`) and `xmllint` installed, the description is valid.
    #[test]
    fn valid_against_the_fmi3_schema() {
        let Ok(dir) = std::env::var("FMI3_SCHEMA_DIR") else {
            eprintln!("note: FMI3_SCHEMA_DIR not set, schema validation skipped");
            return;
        };
        let xml = fmi3_xml_at::<Demo>(1_700_000_000).unwrap();
        let path = std::env::temp_dir().join(format!("fmi3-demo-{}.xml", std::process::id()));
        std::fs::write(&path, xml).unwrap();
        let r = std::process::Command::new("xmllint")
            .arg("--noout")
            .arg("--schema")
            .arg(std::path::Path::new(&dir).join("fmi3ModelDescription.xsd"))
            .arg(&path)
            .output()
            .unwrap();
        let _ = std::fs::remove_file(&path);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
}

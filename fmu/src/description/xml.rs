//! Rendering the FMI 2.0 modelDescription.xml from a declaration, with the writer and the
//! elements it shares with FMI 3.0 ([`super::writer`]).

use super::Decl;
use super::values::{
    Value, effective_initial, enum_type, has_start, integer_bound, real, type_name,
};
use super::writer::{
    Attrs, Writer, default_experiment, log_categories, root_attrs, type_definitions,
    unit_definitions,
};
use crate::layout::Layout;
use crate::model::{Access, Capabilities, Causality, Initial, Var};

/// The description; `guid` and `date` are left out when `None` (the token hashes that form).
pub fn render<M: Clone>(decl: &Decl<M>, guid: Option<&str>, date: Option<&str>) -> String {
    let mut w = Writer::new();
    let info = &decl.info;
    w.open(
        "fmiModelDescription",
        root_attrs(decl, "2.0", ("guid", guid), date)
            .set("numberOfEventIndicators", decl.n_event_indicators),
    );
    model_exchange(&mut w, decl);
    co_simulation(&mut w, decl);
    unit_definitions(&mut w, decl);
    type_definitions(&mut w, decl, &["SimpleType", "Enumeration"]);
    log_categories(&mut w);
    default_experiment(&mut w, info);
    model_variables(&mut w, decl);
    model_structure(&mut w, decl);
    w.close("fmiModelDescription");
    w.finish()
}

fn model_exchange<M>(w: &mut Writer, decl: &Decl<M>) {
    let c = &decl.info.capabilities;
    w.empty(
        "ModelExchange",
        Attrs::default()
            .set("modelIdentifier", decl.info.name)
            .set("needsExecutionTool", false)
            // No step events: fmi2CompletedIntegratorStep never asks for event mode.
            .set("completedIntegratorStepNotNeeded", true)
            .common_flags(c),
    );
}

fn co_simulation<M>(w: &mut Writer, decl: &Decl<M>) {
    let c = &decl.info.capabilities;
    w.empty(
        "CoSimulation",
        Attrs::default()
            .set("modelIdentifier", decl.info.name)
            .set("needsExecutionTool", false)
            .set(
                "canHandleVariableCommunicationStepSize",
                c.can_handle_variable_communication_step_size,
            )
            .set("canInterpolateInputs", c.can_interpolate_inputs)
            .set("maxOutputDerivativeOrder", 0)
            // The schema's spelling.
            .set("canRunAsynchronuously", false)
            .common_flags(c),
    );
}

/// The attributes `<ModelExchange>` and `<CoSimulation>` end with alike, in schema order.
trait CommonFlags {
    fn common_flags(self, c: &Capabilities) -> Self;
}

impl CommonFlags for Attrs {
    fn common_flags(self, c: &Capabilities) -> Self {
        self.set("canBeInstantiatedOnlyOncePerProcess", false)
            .set("canNotUseMemoryManagementFunctions", true)
            .set("canGetAndSetFMUstate", c.can_get_and_set_fmu_state)
            .set("canSerializeFMUstate", c.can_serialize_fmu_state)
            .set(
                "providesDirectionalDerivative",
                c.provides_directional_derivative,
            )
    }
}

fn model_variables<M: Clone>(w: &mut Writer, decl: &Decl<M>) {
    let mut model = decl.defaults.clone();
    w.open("ModelVariables", Attrs::default());
    for (i, var) in decl.vars.iter().enumerate() {
        w.comment(&format!("index {}", i + 1));
        let initial = (var.causality != Causality::Input)
            .then(|| effective_initial(var))
            .flatten();
        w.open(
            "ScalarVariable",
            Attrs::default()
                .set("name", var.name)
                .set("valueReference", i)
                .text("description", var.description)
                .set("causality", var.causality.as_xml())
                .set("variability", var.variability.as_xml())
                .opt("initial", initial.map(Initial::as_xml)),
        );
        let start = has_start(var).then(|| Value::read(&var.access, &mut model).xml());
        w.empty(type_name(&var.access), type_attrs(var, start));
        w.close("ScalarVariable");
    }
    // The state derivatives, generated after the declared variables.
    let n = decl.vars.len();
    for (k, state) in decl.state_indices().into_iter().enumerate() {
        let name = Layout::derivative_name(decl.vars[state - 1].name);
        w.comment(&format!("index {}", n + k + 1));
        w.open(
            "ScalarVariable",
            Attrs::default()
                .set("name", &name)
                .set("valueReference", n + k)
                .set(
                    "description",
                    format!("Time derivative of {}", decl.vars[state - 1].name),
                )
                .set("causality", "local")
                .set("variability", "continuous")
                .set("initial", "calculated"),
        );
        w.empty("Real", Attrs::default().set("derivative", state));
        w.close("ScalarVariable");
    }
    w.close("ModelVariables");
}

/// Attributes of the `Real`/`Integer`/`Boolean`/`Enumeration` child, in schema order.
fn type_attrs<M>(var: &Var<M>, start: Option<String>) -> Attrs {
    match var.access {
        Access::Real(_) => Attrs::default()
            .opt("unit", var.unit)
            .opt("min", var.min.map(real))
            .opt("max", var.max.map(real))
            .opt("nominal", var.nominal.map(real))
            .opt("start", start),
        Access::Integer(_) | Access::Enumeration(..) => Attrs::default()
            .opt("declaredType", enum_type(&var.access).map(|t| t.name))
            .opt("min", var.min.map(integer_bound))
            .opt("max", var.max.map(integer_bound))
            .opt("start", start),
        Access::Boolean(_) => Attrs::default().opt("start", start),
    }
}

fn model_structure<M>(w: &mut Writer, decl: &Decl<M>) {
    let outputs: Vec<(usize, &Var<M>)> = decl
        .vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| (i + 1, v))
        .collect();
    let states = decl.state_indices();
    let derivatives: Vec<usize> = (0..states.len()).map(|k| decl.vars.len() + k + 1).collect();
    // Outputs with initial approx/calculated, all calculated parameters, the states (all
    // calculated) and all derivatives, in ModelVariables order.
    let mut initial_unknowns: Vec<usize> = decl
        .vars
        .iter()
        .enumerate()
        .filter(|(_, v)| match v.causality {
            Causality::Output => matches!(
                effective_initial(v),
                Some(Initial::Approx | Initial::Calculated)
            ),
            Causality::CalculatedParameter => true,
            _ => false,
        })
        .map(|(i, _)| i + 1)
        .chain(states.iter().copied())
        .chain(derivatives.iter().copied())
        .collect();
    initial_unknowns.sort_unstable();
    initial_unknowns.dedup();
    if outputs.is_empty() && initial_unknowns.is_empty() {
        w.empty("ModelStructure", Attrs::default());
        return;
    }
    w.open("ModelStructure", Attrs::default());
    if !outputs.is_empty() {
        w.open("Outputs", Attrs::default());
        for (index, var) in outputs {
            let mut attrs = Attrs::default().set("index", index);
            if let Some(inputs) = var.depends_on {
                let mut deps: Vec<usize> = inputs.iter().filter_map(|n| decl.index_of(n)).collect();
                deps.sort_unstable();
                deps.dedup();
                let list: Vec<String> = deps.iter().map(usize::to_string).collect();
                attrs = attrs
                    .set("dependencies", list.join(" "))
                    .set("dependenciesKind", vec!["dependent"; deps.len()].join(" "));
            }
            w.empty("Unknown", attrs);
        }
        w.close("Outputs");
    }
    if !derivatives.is_empty() {
        w.open("Derivatives", Attrs::default());
        for index in derivatives {
            w.empty("Unknown", Attrs::default().set("index", index));
        }
        w.close("Derivatives");
    }
    if !initial_unknowns.is_empty() {
        w.open("InitialUnknowns", Attrs::default());
        for index in initial_unknowns {
            w.empty("Unknown", Attrs::default().set("index", index));
        }
        w.close("InitialUnknowns");
    }
    w.close("ModelStructure");
}

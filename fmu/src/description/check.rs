//! The declaration check: everything FMI 2.0 and the exporter require of a declaration, so
//! that a model with a mistake fails at packaging (or in its tests) with a message naming the
//! variable, rather than producing an FMU that an importer rejects or misreads.

use super::values::{Value, allowed_initial, has_start, type_name};
use super::{Decl, names, text};
use crate::layout::Layout;
use crate::model::{Access, Causality, Var, Variability};
use crate::units;
// Ordered, not hashed: std's hashed collections seed from thread-local keys, and an FMU
// touches thread-local storage only when it catches a panic (see `crate::ffi`).
use std::collections::BTreeSet;

/// Every problem found, one message each.
pub fn problems<M: Clone>(decl: &Decl<M>) -> Vec<String> {
    let mut out = Vec::new();
    model_info(decl, &mut out);
    let mut seen = BTreeSet::new();
    let mut model = decl.defaults.clone();
    for (i, var) in decl.vars.iter().enumerate() {
        let who = format!("variable {:?} (value reference {i})", var.name);
        if var.name.is_empty() {
            out.push(format!("{who}: the name is empty"));
        } else if !seen.insert(var.name) {
            out.push(format!("{who}: the name is declared twice"));
        }
        // The naming convention is chosen from the names (structured only if all fit that
        // grammar), so a name only has to be valid under the flat convention.
        if !var.name.is_empty() && !names::is_flat(var.name) {
            out.push(format!(
                "{who}: the name contains a carriage return, line feed or tab"
            ));
        }
        text_ok(&who, "name", var.name, &mut out);
        text_ok(&who, "description", var.description, &mut out);
        combination(&who, var, &mut out);
        attributes(&who, var, &mut out);
        let value = Value::read(&var.access, &mut model);
        start_value(&who, var, value, &mut out);
        dependencies(&who, var, decl, &mut out);
    }
    enumerations(decl, &mut out);
    states(decl, &mut out);
    out
}

/// The variables declared as states are continuous Real outputs or locals numbered
/// `0..N_STATES`, one per state; no declared name collides with a generated `der(...)` name.
fn states<M>(decl: &Decl<M>, out: &mut Vec<String>) {
    let id = decl.info.name;
    let declared: Vec<&str> = decl
        .state_indices()
        .into_iter()
        .map(|i| decl.vars[i - 1].name)
        .collect();
    if declared.len() != decl.n_states {
        out.push(format!(
            "model {id}: {} variables are declared as states (.state(k)) but N_STATES is {}",
            declared.len(),
            decl.n_states
        ));
    }
    if let Err(msg) = Layout::new(&decl.vars) {
        out.push(format!("model {id}: {msg}"));
    }
    for name in declared {
        let generated = Layout::derivative_name(name);
        if decl.vars.iter().any(|v| v.name == generated) {
            out.push(format!(
                "variable {generated:?}: the name is reserved for the derivative of state {name:?}"
            ));
        }
    }
    if u32::try_from(decl.vars.len() + decl.n_states).is_err() {
        out.push(format!(
            "model {id}: too many variables for 32-bit value references"
        ));
    }
}

fn model_info<M>(decl: &Decl<M>, out: &mut Vec<String>) {
    let info = &decl.info;
    let id = info.name;
    let valid_id = id
        .chars()
        .next()
        .is_some_and(|c| c == '_' || c.is_ascii_alphabetic())
        && id.chars().all(|c| c == '_' || c.is_ascii_alphanumeric());
    if !valid_id {
        out.push(format!(
            "model name {id:?}: must be a C identifier (it is the modelIdentifier and the \
             binary's file name)"
        ));
    }
    for (what, s) in [
        ("description", info.description),
        ("author", info.author),
        ("version", info.version),
    ] {
        text_ok(&format!("model {id}"), what, s, out);
    }
    let e = &info.default_experiment;
    let finite = [e.start_time, e.stop_time, e.tolerance, e.step_size]
        .iter()
        .all(|x| x.is_finite());
    if !finite || e.stop_time <= e.start_time || e.tolerance <= 0.0 || e.step_size <= 0.0 {
        out.push(format!(
            "model {id}: DefaultExperiment needs finite startTime < stopTime, tolerance > 0 and \
             stepSize > 0 (got {e:?})"
        ));
    }
    if let Some(h) = info.capabilities.fixed_internal_step_size {
        if !(h.is_finite() && h > 0.0) {
            out.push(format!(
                "model {id}: fixedInternalStepSize must be finite and > 0 (got {h})"
            ));
        }
    }
    if u32::try_from(decl.vars.len()).is_err() {
        out.push(format!(
            "model {id}: too many variables for 32-bit value references"
        ));
    }
}

fn text_ok(who: &str, what: &str, s: &str, out: &mut Vec<String>) {
    if s.chars().any(text::is_forbidden) {
        out.push(format!(
            "{who}: the {what} contains a control character XML cannot carry"
        ));
    }
}

/// Causality/variability/initial combinations of FMI 2.0, section 2.2.7.
fn combination<M>(who: &str, var: &Var<M>, out: &mut Vec<String>) {
    let (c, v) = (var.causality.as_xml(), var.variability.as_xml());
    if var.variability == Variability::Continuous && !matches!(var.access, Access::Real(_)) {
        out.push(format!(
            "{who}: a {} variable cannot be continuous (use discrete)",
            type_name(&var.access)
        ));
    }
    match allowed_initial(var.causality, var.variability) {
        None => out.push(format!(
            "{who}: causality=\"{c}\" with variability=\"{v}\" is not allowed by FMI 2.0"
        )),
        Some(allowed) => match var.initial {
            Some(initial) if allowed.is_empty() => out.push(format!(
                "{who}: an {c} must not declare initial (got initial=\"{}\")",
                initial.as_xml()
            )),
            Some(initial) if !allowed.contains(&initial) => {
                let names: Vec<&str> = allowed.iter().map(|i| i.as_xml()).collect();
                out.push(format!(
                    "{who}: initial=\"{}\" is not allowed with causality=\"{c}\" and \
                     variability=\"{v}\" (allowed: {})",
                    initial.as_xml(),
                    names.join(", ")
                ));
            }
            _ => {}
        },
    }
}

/// Unit, min, max and nominal: known, finite, consistent and fitting the type.
fn attributes<M>(who: &str, var: &Var<M>, out: &mut Vec<String>) {
    let is_real = matches!(var.access, Access::Real(_));
    if let Some(unit) = var.unit {
        if !is_real {
            out.push(format!(
                "{who}: only Real variables can have a unit (got {unit:?})"
            ));
        } else if units::lookup(unit).is_none() {
            out.push(format!(
                "{who}: unknown unit {unit:?} (add it to fmu::units::UNITS)"
            ));
        }
    }
    for (what, x) in [("min", var.min), ("max", var.max), ("nominal", var.nominal)] {
        let Some(x) = x else { continue };
        if !x.is_finite() {
            out.push(format!("{who}: {what} must be finite (got {x})"));
        }
        match var.access {
            Access::Boolean(_) => out.push(format!("{who}: a Boolean cannot have a {what}")),
            Access::Integer(_) | Access::Enumeration(..) if what == "nominal" => {
                out.push(format!("{who}: only Real variables can have a nominal"))
            }
            Access::Integer(_) | Access::Enumeration(..)
                if x.fract() != 0.0 || x.abs() > f64::from(i32::MAX) =>
            {
                out.push(format!(
                    "{who}: {what} of an integer variable must be a 32-bit integer (got {x})"
                ))
            }
            _ => {}
        }
    }
    if let (Some(min), Some(max)) = (var.min, var.max) {
        if min > max {
            out.push(format!("{who}: min ({min}) is greater than max ({max})"));
        }
    }
    if let Some(nominal) = var.nominal {
        if nominal <= 0.0 {
            out.push(format!("{who}: nominal must be positive (got {nominal})"));
        }
    }
}

/// The start value (from `M::default()`) must lie within min/max and be a valid item.
fn start_value<M>(who: &str, var: &Var<M>, value: Value, out: &mut Vec<String>) {
    if !has_start(var) {
        return;
    }
    let x = match value {
        Value::Real(x) => {
            if !x.is_finite() {
                out.push(format!("{who}: the start value must be finite (got {x})"));
                return;
            }
            x
        }
        Value::Integer(i) => f64::from(i),
        Value::Enumeration(i, ty) => {
            if !ty.contains(i) {
                out.push(format!(
                    "{who}: the start value {i} is not an item of enumeration {}",
                    ty.name
                ));
            }
            f64::from(i)
        }
        Value::Boolean(_) => return,
    };
    if var.min.is_some_and(|min| x < min) || var.max.is_some_and(|max| x > max) {
        out.push(format!(
            "{who}: the start value {x} is outside [{}, {}]",
            var.min.map_or("-inf".into(), |v| v.to_string()),
            var.max.map_or("inf".into(), |v| v.to_string())
        ));
    }
}

/// `depends_on` only on outputs, and only naming inputs of this model, each once.
fn dependencies<M>(who: &str, var: &Var<M>, decl: &Decl<M>, out: &mut Vec<String>) {
    let Some(inputs) = var.depends_on else { return };
    if var.causality != Causality::Output {
        out.push(format!(
            "{who}: only outputs can declare depends_on (this is a {})",
            var.causality.as_xml()
        ));
    }
    for (k, name) in inputs.iter().enumerate() {
        match decl.vars.iter().find(|v| v.name == *name) {
            None => out.push(format!(
                "{who}: depends_on names {name:?}, which is not declared"
            )),
            Some(v) if v.causality != Causality::Input => out.push(format!(
                "{who}: depends_on names {name:?}, which is a {}, not an input",
                v.causality.as_xml()
            )),
            Some(_) if inputs[..k].contains(name) => {
                out.push(format!("{who}: depends_on names {name:?} twice"))
            }
            Some(_) => {}
        }
    }
}

/// Each enumeration type: a unique type name, at least one item, unique item names and values.
fn enumerations<M>(decl: &Decl<M>, out: &mut Vec<String>) {
    let types = decl.enum_types();
    for ty in &types {
        let who = format!("enumeration {:?}", ty.name);
        if ty.name.is_empty() {
            out.push(format!("{who}: the type name is empty"));
        }
        if ty.items.is_empty() {
            out.push(format!("{who}: has no items"));
        }
        for (k, &(name, value, description)) in ty.items.iter().enumerate() {
            let earlier = &ty.items[..k];
            if name.is_empty() {
                out.push(format!("{who}: item {value} has an empty name"));
            }
            if earlier.iter().any(|&(n, _, _)| n == name) {
                out.push(format!("{who}: item name {name:?} is used twice"));
            }
            if earlier.iter().any(|&(_, v, _)| v == value) {
                out.push(format!("{who}: item value {value} is used twice"));
            }
            text_ok(&who, "item name", name, out);
            text_ok(&who, "item description", description, out);
        }
        text_ok(&who, "description", ty.description, out);
    }
    // Two different types under one name would make declaredType ambiguous.
    for var in &decl.vars {
        if let Access::Enumeration(_, ty) = var.access {
            if let Some(first) = types.iter().find(|t| t.name == ty.name) {
                if !std::ptr::eq(*first, ty) && (first.items != ty.items) {
                    out.push(format!(
                        "variable {:?}: its enumeration type {:?} differs from another type \
                         of the same name",
                        var.name, ty.name
                    ));
                }
            }
        }
    }
}

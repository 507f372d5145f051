//! From the raw FMI 2.0 structures to [`ModelDescription`]: the parts FMI 2.0 writes its own
//! way (type elements as children, aliases on one value reference, ModelStructure by 1-based
//! index), on top of [`super::convert`]'s shared conversions.

use std::collections::{HashMap, HashSet};

use super::convert::{
    R, ValueAttributes, VariableHead, bool_attr, causality_attr, check_derivatives,
    check_enumeration_start, check_no_start, check_outputs, check_unit, check_variability, common,
    declared_type, dependencies_kind, enumeration_items, f64_attr, i32_attr, initial_attr,
    name_and_reference, required, simple_type, u32_attr, variability_attr,
};
use super::raw2::{
    RawModelDescription2, RawScalarVariable, RawTypeAttributes, RawTypeDefinitions, RawUnknowns,
};
use super::{
    Causality, DescriptionError, FmiVersion, Initial, ModelDescription, ScalarVariable, SimpleType,
    Unit, Unknown, Value, Variability, VariableType,
};

/// Parses and checks an FMI 2.0 modelDescription.xml.
pub fn parse(xml: &str) -> Result<ModelDescription, DescriptionError> {
    let raw: RawModelDescription2 = quick_xml::de::from_str(xml).map_err(|e| {
        DescriptionError::Xml(format!("not a valid FMI 2.0 model description: {e}"))
    })?;
    convert(raw).map_err(DescriptionError::Inconsistent)
}

fn convert(raw: RawModelDescription2) -> R<ModelDescription> {
    let mut d = common(&raw, FmiVersion::Fmi2)?;
    d.number_of_event_indicators = u32_attr(
        &raw.number_of_event_indicators,
        "numberOfEventIndicators",
        "<fmiModelDescription>",
    )?
    .unwrap_or(0);
    d.types = simple_types(raw.type_definitions.as_ref(), &d.units)?;

    let raw_vars = raw
        .model_variables
        .as_ref()
        .map(|v| v.variables.as_slice())
        .unwrap_or(&[]);
    let mut variables = Vec::with_capacity(raw_vars.len());
    for (i, rv) in raw_vars.iter().enumerate() {
        variables.push(scalar_variable(i, rv, &d.types, &d.units)?);
    }
    d.by_name = check_names_and_references(&variables)?;
    for v in &variables {
        if let Some(k) = v.derivative {
            if k >= variables.len() {
                return Err(format!(
                    "variable '{}' has derivative=\"{}\" but there are only {} variables",
                    v.name,
                    k + 1,
                    variables.len()
                ));
            }
        }
    }

    let structure = raw.model_structure.as_ref();
    d.outputs = unknowns(
        structure.and_then(|s| s.outputs.as_ref()),
        "Outputs",
        &variables,
    )?;
    d.derivatives = unknowns(
        structure.and_then(|s| s.derivatives.as_ref()),
        "Derivatives",
        &variables,
    )?;
    d.initial_unknowns = unknowns(
        structure.and_then(|s| s.initial_unknowns.as_ref()),
        "InitialUnknowns",
        &variables,
    )?;
    check_outputs(&d.outputs, &variables, FmiVersion::Fmi2)?;
    check_derivatives(&d.derivatives, &variables, "Derivatives")?;
    d.variables = variables;
    Ok(d)
}

/// The single type element of a SimpleType or ScalarVariable.
fn type_element<'a>(
    owner: &str,
    real: &'a Option<RawTypeAttributes>,
    integer: &'a Option<RawTypeAttributes>,
    boolean: &'a Option<RawTypeAttributes>,
    string: &'a Option<RawTypeAttributes>,
    enumeration: &'a Option<RawTypeAttributes>,
) -> R<(VariableType, &'a RawTypeAttributes)> {
    let present: Vec<(VariableType, &RawTypeAttributes)> = [
        (VariableType::Real, real),
        (VariableType::Integer, integer),
        (VariableType::Boolean, boolean),
        (VariableType::String, string),
        (VariableType::Enumeration, enumeration),
    ]
    .into_iter()
    .filter_map(|(t, a)| a.as_ref().map(|a| (t, a)))
    .collect();
    match present.as_slice() {
        [one] => Ok(*one),
        [] => Err(format!(
            "{owner} has no type element (Real, Integer, Boolean, String or Enumeration)"
        )),
        _ => Err(format!("{owner} has more than one type element")),
    }
}

fn simple_types(defs: Option<&RawTypeDefinitions>, units: &[Unit]) -> R<Vec<SimpleType>> {
    let mut out: Vec<SimpleType> = Vec::new();
    for t in defs.map(|d| d.simple_types.as_slice()).unwrap_or(&[]) {
        let name = required(&t.name, "name", "<SimpleType>")?;
        let owner = format!("SimpleType '{name}'");
        if out.iter().any(|o| o.name == name) {
            return Err(format!("{owner} is defined twice in TypeDefinitions"));
        }
        let (ty, a) = type_element(
            &owner,
            &t.real,
            &t.integer,
            &t.boolean,
            &t.string,
            &t.enumeration,
        )?;
        check_unit(&a.unit, units, &owner)?;
        let items = if ty == VariableType::Enumeration {
            enumeration_items(&a.items, &owner, |v, o| i32_attr(v, "value", o))?
        } else {
            Vec::new()
        };
        out.push(simple_type(
            name,
            &t.description,
            ty,
            &value_attributes(a),
            items,
            &owner,
        )?);
    }
    Ok(out)
}

fn scalar_variable(
    position: usize,
    rv: &RawScalarVariable,
    types: &[SimpleType],
    units: &[Unit],
) -> R<ScalarVariable> {
    let (name, owner, value_reference) = name_and_reference(
        &rv.name,
        &rv.value_reference,
        &format!("ScalarVariable number {}", position + 1),
    )?;
    let causality = causality_attr(&rv.causality, &owner, false)?;
    let variability = variability_attr(&rv.variability, &owner)?.unwrap_or(Variability::Continuous);
    let initial = initial_attr(&rv.initial, &owner)?;
    let (ty, a) = type_element(
        &owner,
        &rv.real,
        &rv.integer,
        &rv.boolean,
        &rv.string,
        &rv.enumeration,
    )?;

    let declared = declared_type(
        &a.declared_type,
        ty,
        ty == VariableType::Enumeration,
        types.iter().map(|s| (s.ty, s)),
        &owner,
    )?;

    let start = match (&a.start, ty) {
        (None, _) => None,
        (Some(s), VariableType::Real) => {
            f64_attr(&Some(s.clone()), "start", &owner)?.map(Value::Real)
        }
        (Some(s), VariableType::Integer | VariableType::Enumeration) => {
            i32_attr(&Some(s.clone()), "start", &owner)?.map(Value::Integer)
        }
        (Some(s), VariableType::Boolean) => {
            bool_attr(&Some(s.clone()), "start", &owner)?.map(Value::Boolean)
        }
        (Some(s), VariableType::String) => Some(Value::String(s.clone())),
    };
    check_enumeration_start(
        start.as_ref(),
        declared,
        ty == VariableType::Enumeration,
        &owner,
    )?;

    let numeric = !matches!(ty, VariableType::Boolean | VariableType::String);
    let derivative = match numeric {
        true => u32_attr(&a.derivative, "derivative", &owner)?,
        false => None,
    };
    if derivative == Some(0) {
        return Err(format!(
            "{owner} has derivative=\"0\" (indices are 1-based)"
        ));
    }
    let has_start = start.is_some();
    let head = VariableHead {
        name,
        value_reference,
        description: rv.description.clone(),
        causality,
        variability,
        initial,
    };
    let mut variable = super::convert::scalar_variable(
        head,
        ty,
        &a.declared_type,
        declared,
        &value_attributes(a),
        start,
        units,
    )?;
    variable.derivative = derivative.map(|k| k as usize - 1);
    check_causality_rules(&owner, causality, variability, initial, ty, has_start)?;
    Ok(variable)
}

/// The value attributes of an FMI 2.0 type element.
fn value_attributes(a: &RawTypeAttributes) -> ValueAttributes<'_> {
    ValueAttributes {
        quantity: &a.quantity,
        unit: &a.unit,
        display_unit: &a.display_unit,
        min: &a.min,
        max: &a.max,
        nominal: &a.nominal,
    }
}

/// The combinations of causality, variability, initial and start that FMI 2.0 allows.
fn check_causality_rules(
    owner: &str,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    ty: VariableType,
    has_start: bool,
) -> R<()> {
    use Causality as C;
    use Variability as V;
    check_variability(
        owner,
        causality,
        variability,
        FmiVersion::Fmi2,
        (ty == VariableType::Real, &ty, "Real"),
    )?;
    match causality {
        C::Input | C::Independent if initial.is_some() => {
            return Err(format!(
                "{owner} has causality=\"{causality}\" and must not have an initial attribute"
            ));
        }
        C::Parameter if initial.is_some_and(|i| i != Initial::Exact) => {
            return Err(format!(
                "{owner} is a parameter and must have initial=\"exact\""
            ));
        }
        _ => {}
    }
    let needs_start = matches!(causality, C::Parameter | C::Input)
        || variability == V::Constant
        || matches!(initial, Some(Initial::Exact | Initial::Approx));
    if needs_start && !has_start {
        return Err(format!(
            "{owner} (causality=\"{causality}\", variability=\"{variability}\") needs a start value"
        ));
    }
    check_no_start(owner, causality, initial, has_start)
}

/// Unique names; unique value references per base type, except for FMI 2.0 aliases (several
/// variables on one value reference) of which at most one may carry a start value.
fn check_names_and_references(variables: &[ScalarVariable]) -> R<HashMap<String, usize>> {
    let mut by_name = HashMap::with_capacity(variables.len());
    let mut by_reference: HashMap<(super::BaseType, u32), usize> = HashMap::new();
    for (i, v) in variables.iter().enumerate() {
        if by_name.insert(v.name.clone(), i).is_some() {
            return Err(format!("variable name '{}' is used twice", v.name));
        }
        let key = (v.ty.base(), v.value_reference);
        if let Some(&j) = by_reference.get(&key) {
            let other = &variables[j];
            let writable =
                |x: &ScalarVariable| matches!(x.causality, Causality::Input | Causality::Parameter);
            if (other.start.is_some() && v.start.is_some()) || writable(other) || writable(v) {
                return Err(format!(
                    "duplicate valueReference {} for {:?} variables '{}' and '{}' (aliases may not both have a start value nor be inputs or parameters)",
                    v.value_reference, key.0, other.name, v.name
                ));
            }
        } else {
            by_reference.insert(key, i);
        }
    }
    Ok(by_name)
}

fn unknowns(
    list: Option<&RawUnknowns>,
    section: &str,
    variables: &[ScalarVariable],
) -> R<Vec<Unknown>> {
    let n = variables.len();
    let mut out: Vec<Unknown> = Vec::new();
    let mut seen = HashSet::new();
    for (k, u) in list
        .map(|l| l.unknowns.as_slice())
        .unwrap_or(&[])
        .iter()
        .enumerate()
    {
        let owner = format!("ModelStructure/{section}/Unknown number {}", k + 1);
        let index = u32_attr(&u.index, "index", &owner)?
            .ok_or_else(|| format!("{owner} has no index attribute"))? as usize;
        if index == 0 || index > n {
            return Err(format!(
                "{owner} has index=\"{index}\" out of range 1..={n} (indices are 1-based positions in ModelVariables)"
            ));
        }
        if !seen.insert(index) {
            return Err(format!(
                "{owner}: index {index} is listed twice in {section}"
            ));
        }
        let dependencies = match &u.dependencies {
            None => None,
            Some(text) => {
                let mut deps = Vec::new();
                for d in text.split_whitespace() {
                    let d: usize = d.parse().map_err(|_| {
                        format!("{owner} has a dependency '{d}' that is not an index")
                    })?;
                    if d == 0 || d > n {
                        return Err(format!("{owner} has dependency {d} out of range 1..={n}"));
                    }
                    deps.push(d - 1);
                }
                Some(deps)
            }
        };
        let dependencies_kind = dependencies_kind(
            &u.dependencies_kind,
            dependencies.as_ref().map(Vec::len),
            FmiVersion::Fmi2,
            &owner,
        )?;
        out.push(Unknown {
            variable: index - 1,
            dependencies,
            dependencies_kind,
        });
    }
    Ok(out)
}

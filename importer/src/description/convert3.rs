//! From the raw FMI 3.0 structures to [`ModelDescription`], checking the rules of the standard
//! on the way. Value references, not positions, identify variables in FMI 3.0 (in `derivative`
//! and in ModelStructure); they are turned into positions in `variables` so that callers see
//! FMI 2.0 and FMI 3.0 descriptions alike.

use std::collections::{HashMap, HashSet};

use super::convert::{
    R, ValueAttributes, VariableHead, bool_attr, causality_attr, check_derivatives,
    check_enumeration_start, check_no_start, check_outputs, check_unit, check_variability, common,
    declared_type, dependencies_kind, enumeration_items, f64_attr, initial_attr,
    name_and_reference, parse_attr, required, simple_type, u32_attr, variability_attr,
};
use super::raw3::{
    RawModelDescription3, RawType3, RawTypeDefinition3, RawUnknown3, RawVar3, RawVariable3,
};
use super::{
    Causality, DescriptionError, Fmi3Type, FmiVersion, Initial, ModelDescription, ScalarVariable,
    SimpleType, Unit, Unknown, Value, Variability, VariableType,
};

/// Parses and checks an FMI 3.0 modelDescription.xml.
pub fn parse(xml: &str) -> Result<ModelDescription, DescriptionError> {
    let raw: RawModelDescription3 = quick_xml::de::from_str(xml).map_err(|e| {
        if xml.contains("<ScalarVariable") {
            DescriptionError::Inconsistent(
                "fmiVersion=\"3.0\" but ModelVariables holds FMI 2.0 <ScalarVariable> elements"
                    .into(),
            )
        } else {
            DescriptionError::Xml(format!("not a valid FMI 3.0 model description: {e}"))
        }
    })?;
    convert(raw).map_err(DescriptionError::Inconsistent)
}

/// The exact type of a variable element, `None` for the kinds the safe API cannot hold.
fn variable_kind(v: &RawVariable3) -> (Option<Fmi3Type>, &'static str, &RawVar3) {
    use Fmi3Type as T;
    match v {
        RawVariable3::Float32(r) => (Some(T::Float32), "Float32", r),
        RawVariable3::Float64(r) => (Some(T::Float64), "Float64", r),
        RawVariable3::Int8(r) => (Some(T::Int8), "Int8", r),
        RawVariable3::UInt8(r) => (Some(T::UInt8), "UInt8", r),
        RawVariable3::Int16(r) => (Some(T::Int16), "Int16", r),
        RawVariable3::UInt16(r) => (Some(T::UInt16), "UInt16", r),
        RawVariable3::Int32(r) => (Some(T::Int32), "Int32", r),
        RawVariable3::UInt32(r) => (Some(T::UInt32), "UInt32", r),
        RawVariable3::Int64(r) => (Some(T::Int64), "Int64", r),
        RawVariable3::UInt64(r) => (Some(T::UInt64), "UInt64", r),
        RawVariable3::Boolean(r) => (Some(T::Boolean), "Boolean", r),
        RawVariable3::String(r) => (Some(T::String), "String", r),
        RawVariable3::Enumeration(r) => (Some(T::Enumeration), "Enumeration", r),
        RawVariable3::Binary(r) => (None, "Binary", r),
        RawVariable3::Clock(r) => (None, "Clock", r),
    }
}

fn type_kind(t: &RawTypeDefinition3) -> (Option<Fmi3Type>, &RawType3) {
    use Fmi3Type as T;
    match t {
        RawTypeDefinition3::Float32Type(r) => (Some(T::Float32), r),
        RawTypeDefinition3::Float64Type(r) => (Some(T::Float64), r),
        RawTypeDefinition3::Int8Type(r) => (Some(T::Int8), r),
        RawTypeDefinition3::UInt8Type(r) => (Some(T::UInt8), r),
        RawTypeDefinition3::Int16Type(r) => (Some(T::Int16), r),
        RawTypeDefinition3::UInt16Type(r) => (Some(T::UInt16), r),
        RawTypeDefinition3::Int32Type(r) => (Some(T::Int32), r),
        RawTypeDefinition3::UInt32Type(r) => (Some(T::UInt32), r),
        RawTypeDefinition3::Int64Type(r) => (Some(T::Int64), r),
        RawTypeDefinition3::UInt64Type(r) => (Some(T::UInt64), r),
        RawTypeDefinition3::BooleanType(r) => (Some(T::Boolean), r),
        RawTypeDefinition3::StringType(r) => (Some(T::String), r),
        RawTypeDefinition3::EnumerationType(r) => (Some(T::Enumeration), r),
        RawTypeDefinition3::BinaryType(r) | RawTypeDefinition3::ClockType(r) => (None, r),
    }
}

fn is_float(t: Fmi3Type) -> bool {
    matches!(t, Fmi3Type::Float32 | Fmi3Type::Float64)
}

/// The inclusive value range of an integer type.
fn integer_range(t: Fmi3Type) -> Option<(i128, i128)> {
    Some(match t {
        Fmi3Type::Int8 => (i8::MIN.into(), i8::MAX.into()),
        Fmi3Type::UInt8 => (0, u8::MAX.into()),
        Fmi3Type::Int16 => (i16::MIN.into(), i16::MAX.into()),
        Fmi3Type::UInt16 => (0, u16::MAX.into()),
        Fmi3Type::Int32 => (i32::MIN.into(), i32::MAX.into()),
        Fmi3Type::UInt32 => (0, u32::MAX.into()),
        Fmi3Type::Int64 | Fmi3Type::Enumeration => (i64::MIN.into(), i64::MAX.into()),
        Fmi3Type::UInt64 => (0, u64::MAX.into()),
        _ => return None,
    })
}

fn convert(raw: RawModelDescription3) -> R<ModelDescription> {
    let mut d = common(&raw, FmiVersion::Fmi3)?;
    let units = &d.units;
    let typed = type_definitions(&raw, units)?;

    // Variables, their aliases, and the value references of those left out.
    let raw_vars = raw
        .model_variables
        .as_ref()
        .map(|v| v.variables.as_slice())
        .unwrap_or(&[]);
    let mut variables: Vec<ScalarVariable> = Vec::with_capacity(raw_vars.len());
    let mut derivative_refs: Vec<(usize, u32)> = Vec::new();
    let mut by_vr: HashMap<u32, usize> = HashMap::new();
    let mut skipped_vrs: HashSet<u32> = HashSet::new();
    let mut skipped_variables = Vec::new();
    for (position, rv) in raw_vars.iter().enumerate() {
        let (kind, element, r) = variable_kind(rv);
        let (name, owner, vr) = name_and_reference(
            &r.name,
            &r.value_reference,
            &format!("{element} variable number {}", position + 1),
        )?;
        if let Some(&j) = by_vr.get(&vr) {
            return Err(format!(
                "duplicate valueReference {vr} for variables '{}' and '{name}' (FMI 3.0 value references are unique across all types)",
                variables[j].name
            ));
        }
        if skipped_vrs.contains(&vr) {
            return Err(format!(
                "duplicate valueReference {vr}: '{name}' and an earlier variable"
            ));
        }
        let kind = match kind {
            Some(k) if r.dimensions.is_empty() => k,
            Some(_) => {
                skipped_vrs.insert(vr);
                skipped_variables.push(format!("{name} (array)"));
                continue;
            }
            None => {
                skipped_vrs.insert(vr);
                skipped_variables.push(format!("{name} ({element})"));
                continue;
            }
        };
        let (var, derivative) = variable(&owner, name, vr, kind, r, &typed, units)?;
        let index = variables.len();
        by_vr.insert(vr, index);
        if let Some(d) = derivative {
            derivative_refs.push((index, d));
        }
        let aliases = r
            .aliases
            .iter()
            .map(|alias| {
                let mut a = var.clone();
                a.name = required(&alias.name, "name", &format!("an Alias of {owner}"))?;
                a.alias_of = Some(var.name.clone());
                if alias.description.is_some() {
                    a.description = alias.description.clone();
                }
                if alias.display_unit.is_some() {
                    a.display_unit = alias.display_unit.clone();
                }
                Ok(a)
            })
            .collect::<R<Vec<_>>>()?;
        variables.push(var);
        variables.extend(aliases);
    }
    let by_name = unique_names(&variables)?;
    for (index, vr) in derivative_refs {
        if skipped_vrs.contains(&vr) {
            continue;
        }
        let state = *by_vr.get(&vr).ok_or_else(|| {
            format!(
                "variable '{}' has derivative=\"{vr}\" but no variable has that valueReference",
                variables[index].name
            )
        })?;
        let derivative_name = variables[index].name.clone();
        for v in variables.iter_mut() {
            if v.name == derivative_name || v.alias_of.as_deref() == Some(derivative_name.as_str())
            {
                v.derivative = Some(state);
            }
        }
    }
    check_independent(&variables)?;

    let structure = raw.model_structure.as_ref();
    let section = |list: Option<&Vec<RawUnknown3>>, name: &str| {
        unknowns(
            list.map(Vec::as_slice).unwrap_or(&[]),
            name,
            &by_vr,
            &skipped_vrs,
        )
    };
    let outputs = section(structure.map(|s| &s.outputs), "Output")?;
    let derivatives = section(
        structure.map(|s| &s.derivatives),
        "ContinuousStateDerivative",
    )?;
    section(structure.map(|s| &s.clocked_states), "ClockedState")?;
    let initial_unknowns = section(structure.map(|s| &s.initial_unknowns), "InitialUnknown")?;
    let event_indicators = section(structure.map(|s| &s.event_indicators), "EventIndicator")?;
    check_outputs(&outputs, &variables, FmiVersion::Fmi3)?;
    check_derivatives(&derivatives, &variables, "ContinuousStateDerivative")?;

    d.number_of_event_indicators = u32::try_from(event_indicators.len()).unwrap_or(u32::MAX);
    d.types = typed.into_iter().map(|(_, t)| t).collect();
    d.variables = variables;
    d.outputs = outputs;
    d.derivatives = derivatives;
    d.initial_unknowns = initial_unknowns;
    d.event_indicators = event_indicators;
    d.skipped_variables = skipped_variables;
    d.by_name = by_name;
    Ok(d)
}

/// TypeDefinitions as SimpleTypes, each with its exact FMI 3.0 type (Binary and Clock types
/// are left out with the variables that use them).
fn type_definitions(raw: &RawModelDescription3, units: &[Unit]) -> R<Vec<(Fmi3Type, SimpleType)>> {
    let mut out: Vec<(Fmi3Type, SimpleType)> = Vec::new();
    let mut names = HashSet::new();
    let defs = raw
        .type_definitions
        .as_ref()
        .map(|d| d.types.as_slice())
        .unwrap_or(&[]);
    for def in defs {
        let (kind, t) = type_kind(def);
        let name = required(&t.name, "name", "a type definition")?;
        let owner = format!("type definition '{name}'");
        if !names.insert(name.clone()) {
            return Err(format!("{owner} is defined twice in TypeDefinitions"));
        }
        let Some(kind) = kind else {
            continue;
        };
        check_unit(&t.unit, units, &owner)?;
        let items = if kind == Fmi3Type::Enumeration {
            enumeration_items(&t.items, &owner, |v, o| {
                let value: Option<i64> = parse_attr(v, "value", o, "an integer")?;
                value
                    .map(|value| {
                        i32::try_from(value).map_err(|_| {
                            format!("{o} has value {value}, outside the range this importer supports (32 bits)")
                        })
                    })
                    .transpose()
            })?
        } else {
            Vec::new()
        };
        let attributes = ValueAttributes {
            quantity: &t.quantity,
            unit: &t.unit,
            display_unit: &t.display_unit,
            min: &t.min,
            max: &t.max,
            nominal: &t.nominal,
        };
        let st = simple_type(
            name,
            &t.description,
            kind.family(),
            &attributes,
            items,
            &owner,
        )?;
        out.push((kind, st));
    }
    Ok(out)
}

/// Parses a start value of an integer type, checking the type's range. Values that do not fit
/// the safe API's `i32` are left out (`None`).
fn integer_start(text: &str, kind: Fmi3Type, owner: &str) -> R<Option<Value>> {
    let v: i128 = text
        .trim()
        .parse()
        .map_err(|_| format!("attribute start=\"{text}\" of {owner} is not an integer"))?;
    if let Some((lo, hi)) = integer_range(kind) {
        if v < lo || v > hi {
            return Err(format!(
                "{owner} has start=\"{text}\" outside the range of {kind} [{lo}, {hi}]"
            ));
        }
    }
    Ok(i32::try_from(v).ok().map(Value::Integer))
}

/// One scalar variable; also returns the value reference its `derivative` attribute names.
fn variable(
    owner: &str,
    name: String,
    value_reference: u32,
    kind: Fmi3Type,
    r: &RawVar3,
    types: &[(Fmi3Type, SimpleType)],
    units: &[Unit],
) -> R<(ScalarVariable, Option<u32>)> {
    let causality = causality_attr(&r.causality, owner, true)?;
    let variability = variability_attr(&r.variability, owner)?
        // FMI 3.0: continuous for floating-point variables, discrete for all others.
        .unwrap_or(if is_float(kind) {
            Variability::Continuous
        } else {
            Variability::Discrete
        });
    let initial = initial_attr(&r.initial, owner)?;
    let declared = declared_type(
        &r.declared_type,
        kind,
        kind == Fmi3Type::Enumeration,
        types.iter().map(|(k, s)| (*k, s)),
        owner,
    )?;
    let start_text = match kind {
        // String starts are <Start value="..."/> children (an attribute is tolerated).
        Fmi3Type::String => r
            .starts
            .first()
            .and_then(|s| s.value.clone())
            .or_else(|| r.start.clone()),
        _ => r.start.clone(),
    };
    let start = match (&start_text, kind) {
        (None, _) => None,
        (Some(s), Fmi3Type::Float32 | Fmi3Type::Float64) => {
            f64_attr(&Some(s.clone()), "start", owner)?.map(Value::Real)
        }
        (Some(s), Fmi3Type::Boolean) => {
            bool_attr(&Some(s.clone()), "start", owner)?.map(Value::Boolean)
        }
        (Some(s), Fmi3Type::String) => Some(Value::String(s.clone())),
        (Some(s), _) => integer_start(s, kind, owner)?,
    };
    check_enumeration_start(
        start.as_ref(),
        declared,
        kind == Fmi3Type::Enumeration,
        owner,
    )?;
    let derivative = if is_float(kind) {
        u32_attr(&r.derivative, "derivative", owner)?
    } else {
        None
    };
    let has_start = start.is_some();
    let head = VariableHead {
        name,
        value_reference,
        description: r.description.clone(),
        causality,
        variability,
        initial,
    };
    let attributes = ValueAttributes {
        quantity: &r.quantity,
        unit: &r.unit,
        display_unit: &r.display_unit,
        min: &r.min,
        max: &r.max,
        nominal: &r.nominal,
    };
    let mut variable = super::convert::scalar_variable(
        head,
        kind.family(),
        &r.declared_type,
        declared,
        &attributes,
        start,
        units,
    )?;
    variable.fmi3_type = Some(kind);
    check_causality_rules(owner, causality, variability, initial, kind, has_start)?;
    Ok((variable, derivative))
}

/// The combinations of causality, variability, initial and start that FMI 3.0 allows.
fn check_causality_rules(
    owner: &str,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    kind: Fmi3Type,
    has_start: bool,
) -> R<()> {
    use Causality as C;
    use Variability as V;
    check_variability(
        owner,
        causality,
        variability,
        FmiVersion::Fmi3,
        (is_float(kind), &kind, "Float32 and Float64"),
    )?;
    match causality {
        C::Independent if initial.is_some() => {
            return Err(format!(
                "{owner} is the independent variable and must not have an initial attribute"
            ));
        }
        C::Parameter | C::StructuralParameter | C::Input
            if initial.is_some_and(|i| i != Initial::Exact) =>
        {
            return Err(format!(
                "{owner} has causality=\"{causality}\" and must have initial=\"exact\" (or none)"
            ));
        }
        C::CalculatedParameter if initial == Some(Initial::Exact) => {
            return Err(format!(
                "{owner} is a calculatedParameter and must not have initial=\"exact\""
            ));
        }
        _ => {}
    }
    let needs_start = matches!(causality, C::Parameter | C::StructuralParameter | C::Input)
        || variability == V::Constant
        || matches!(initial, Some(Initial::Exact | Initial::Approx));
    // Integer starts beyond 32 bits are parsed and range-checked but not kept, so only
    // types whose values always fit can be held to this rule.
    let start_always_kept = !matches!(
        kind,
        Fmi3Type::UInt32 | Fmi3Type::Int64 | Fmi3Type::UInt64 | Fmi3Type::Enumeration
    );
    if needs_start && !has_start && start_always_kept {
        return Err(format!(
            "{owner} (causality=\"{causality}\", variability=\"{variability}\") needs a start value"
        ));
    }
    check_no_start(owner, causality, initial, has_start)
}

/// FMI 3.0 requires exactly one independent variable, a floating-point one.
fn check_independent(variables: &[ScalarVariable]) -> R<()> {
    let independent: Vec<&ScalarVariable> = variables
        .iter()
        .filter(|v| v.causality == Causality::Independent && v.alias_of.is_none())
        .collect();
    match independent.as_slice() {
        [v] if v.ty == VariableType::Real => Ok(()),
        [v] => Err(format!(
            "the independent variable '{}' must be Float32 or Float64",
            v.name
        )),
        [] => Err(
            "ModelVariables has no variable with causality=\"independent\" (FMI 3.0 requires one, e.g. time)"
                .into(),
        ),
        more => Err(format!(
            "{} variables have causality=\"independent\"; FMI 3.0 allows one",
            more.len()
        )),
    }
}

fn unique_names(variables: &[ScalarVariable]) -> R<HashMap<String, usize>> {
    let mut by_name = HashMap::with_capacity(variables.len());
    for (i, v) in variables.iter().enumerate() {
        if by_name.insert(v.name.clone(), i).is_some() {
            return Err(format!("variable name '{}' is used twice", v.name));
        }
    }
    Ok(by_name)
}

/// ModelStructure entries with value references turned into positions in `variables`; entries
/// and dependencies naming a skipped variable are dropped.
fn unknowns(
    list: &[RawUnknown3],
    section: &str,
    by_vr: &HashMap<u32, usize>,
    skipped: &HashSet<u32>,
) -> R<Vec<Unknown>> {
    let position = |vr: u32, owner: &str| -> R<usize> {
        by_vr
            .get(&vr)
            .copied()
            .ok_or_else(|| format!("{owner} names valueReference {vr}, which no variable has"))
    };
    let mut out: Vec<Unknown> = Vec::new();
    let mut seen = HashSet::new();
    for (k, u) in list.iter().enumerate() {
        let owner = format!("ModelStructure/{section} number {}", k + 1);
        let vr = u32_attr(&u.value_reference, "valueReference", &owner)?
            .ok_or_else(|| format!("{owner} has no valueReference attribute"))?;
        if !seen.insert(vr) {
            return Err(format!(
                "{owner}: valueReference {vr} is listed twice in {section}"
            ));
        }
        if skipped.contains(&vr) {
            continue;
        }
        let variable = position(vr, &owner)?;
        let deps: Option<Vec<u32>> = match &u.dependencies {
            None => None,
            Some(text) => Some(
                text.split_whitespace()
                    .map(|d| {
                        d.parse::<u32>().map_err(|_| {
                            format!("{owner} has a dependency '{d}' that is not a value reference")
                        })
                    })
                    .collect::<R<_>>()?,
            ),
        };
        let kinds = dependencies_kind(
            &u.dependencies_kind,
            deps.as_ref().map(Vec::len),
            FmiVersion::Fmi3,
            &owner,
        )?;
        let (dependencies, dependencies_kind) = match deps {
            None => (None, None),
            Some(deps) => {
                let mut positions = Vec::new();
                let mut kept_kinds = Vec::new();
                for (j, d) in deps.iter().enumerate() {
                    if skipped.contains(d) {
                        continue;
                    }
                    positions.push(position(*d, &owner)?);
                    if let Some(k) = &kinds {
                        kept_kinds.push(k[j]);
                    }
                }
                (Some(positions), kinds.map(|_| kept_kinds))
            }
        };
        out.push(Unknown {
            variable,
            dependencies,
            dependencies_kind,
        });
    }
    Ok(out)
}

//! From the raw XML structures to [`ModelDescription`], checking every rule on the way.

use std::collections::{HashMap, HashSet};
use std::fmt;

use super::raw::{self, RawScalarVariable, RawTypeAttributes, RawUnknowns};
use super::{
    BaseUnit, Causality, CoSimulation, DefaultExperiment, DependencyKind, DisplayUnit,
    EnumerationItem, Initial, LogCategory, ModelDescription, ScalarVariable, SimpleType, Unit,
    Unknown, Value, Variability, VariableType,
};

/// Why a model description was rejected.
#[derive(Debug, Clone, PartialEq)]
pub enum DescriptionError {
    /// Not well-formed XML, or a structure the FMI 2.0 schema does not have.
    Xml(String),
    /// Well-formed, but breaks a rule of the standard or contradicts itself.
    Inconsistent(String),
}

impl fmt::Display for DescriptionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DescriptionError::Xml(m) | DescriptionError::Inconsistent(m) => f.write_str(m),
        }
    }
}

pub(super) type R<T> = Result<T, String>;

pub(super) fn parse_attr<T: std::str::FromStr>(
    value: &Option<String>,
    attr: &str,
    owner: &str,
    expected: &str,
) -> R<Option<T>> {
    match value {
        None => Ok(None),
        Some(text) => text
            .trim()
            .parse::<T>()
            .map(Some)
            .map_err(|_| format!("attribute {attr}=\"{text}\" of {owner} is not {expected}")),
    }
}

pub(super) fn f64_attr(v: &Option<String>, attr: &str, owner: &str) -> R<Option<f64>> {
    parse_attr(v, attr, owner, "a number")
}
pub(super) fn i32_attr(v: &Option<String>, attr: &str, owner: &str) -> R<Option<i32>> {
    parse_attr(v, attr, owner, "an integer")
}
pub(super) fn u32_attr(v: &Option<String>, attr: &str, owner: &str) -> R<Option<u32>> {
    parse_attr(v, attr, owner, "a non-negative integer")
}

pub(super) fn bool_attr(v: &Option<String>, attr: &str, owner: &str) -> R<Option<bool>> {
    match v.as_deref().map(str::trim) {
        None => Ok(None),
        Some("true") | Some("1") => Ok(Some(true)),
        Some("false") | Some("0") => Ok(Some(false)),
        Some(text) => Err(format!(
            "attribute {attr}=\"{text}\" of {owner} is not a Boolean (true or false)"
        )),
    }
}

pub(super) fn required(v: &Option<String>, attr: &str, owner: &str) -> R<String> {
    match v {
        Some(s) if !s.is_empty() => Ok(s.clone()),
        _ => Err(format!("{owner} has no {attr} attribute")),
    }
}

pub(super) fn enum_attr<T: Copy>(
    v: &Option<String>,
    attr: &str,
    owner: &str,
    options: &[(&str, T)],
) -> R<Option<T>> {
    let Some(text) = v.as_deref() else {
        return Ok(None);
    };
    options
        .iter()
        .find(|(name, _)| *name == text)
        .map(|(_, value)| Some(*value))
        .ok_or_else(|| {
            let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
            format!(
                "attribute {attr}=\"{text}\" of {owner} is not one of: {}",
                names.join(", ")
            )
        })
}

/// `variableNamingConvention`, "flat" when absent.
pub(super) fn naming_convention(v: &Option<String>) -> R<String> {
    match v.as_deref() {
        None => Ok("flat".to_string()),
        Some(s @ ("flat" | "structured")) => Ok(s.to_string()),
        Some(other) => Err(format!(
            "variableNamingConvention=\"{other}\" is neither flat nor structured"
        )),
    }
}

/// The modelIdentifier of `<ModelExchange>`, which must have one if present.
pub(super) fn model_exchange_identifier(me: Option<&raw::RawInterface>) -> R<Option<String>> {
    me.map(|me| required(&me.model_identifier, "modelIdentifier", "<ModelExchange>"))
        .transpose()
}

/// `causality`, local when absent; `structural` admits FMI 3.0's structuralParameter.
pub(super) fn causality_attr(v: &Option<String>, owner: &str, structural: bool) -> R<Causality> {
    let all = [
        ("parameter", Causality::Parameter),
        ("calculatedParameter", Causality::CalculatedParameter),
        ("structuralParameter", Causality::StructuralParameter),
        ("input", Causality::Input),
        ("output", Causality::Output),
        ("local", Causality::Local),
        ("independent", Causality::Independent),
    ];
    let options: Vec<(&str, Causality)> = all
        .into_iter()
        .filter(|(_, c)| structural || *c != Causality::StructuralParameter)
        .collect();
    Ok(enum_attr(v, "causality", owner, &options)?.unwrap_or(Causality::Local))
}

/// `variability`; the default depends on the version and the type.
pub(super) fn variability_attr(v: &Option<String>, owner: &str) -> R<Option<Variability>> {
    enum_attr(
        v,
        "variability",
        owner,
        &[
            ("constant", Variability::Constant),
            ("fixed", Variability::Fixed),
            ("tunable", Variability::Tunable),
            ("discrete", Variability::Discrete),
            ("continuous", Variability::Continuous),
        ],
    )
}

pub(super) fn initial_attr(v: &Option<String>, owner: &str) -> R<Option<Initial>> {
    enum_attr(
        v,
        "initial",
        owner,
        &[
            ("exact", Initial::Exact),
            ("approx", Initial::Approx),
            ("calculated", Initial::Calculated),
        ],
    )
}

/// The start value of an enumeration must be one of its declared type's items.
pub(super) fn check_enumeration_start(
    start: Option<&Value>,
    declared: Option<&SimpleType>,
    is_enumeration: bool,
    owner: &str,
) -> R<()> {
    if let (Some(Value::Integer(v)), Some(st)) = (start, declared) {
        if is_enumeration && !st.items.iter().any(|i| i.value == *v) {
            return Err(format!(
                "{owner} has start=\"{v}\" which is no item of enumeration '{}'",
                st.name
            ));
        }
    }
    Ok(())
}

/// The rules on start values both versions share: none for a calculated variable nor for the
/// independent one.
pub(super) fn check_no_start(
    owner: &str,
    causality: Causality,
    initial: Option<Initial>,
    has_start: bool,
) -> R<()> {
    if initial == Some(Initial::Calculated) && has_start {
        return Err(format!(
            "{owner} has initial=\"calculated\" and must not have a start value"
        ));
    }
    if causality == Causality::Independent && has_start {
        return Err(format!(
            "{owner} is the independent variable and must not have a start value"
        ));
    }
    Ok(())
}

/// Parses and checks a modelDescription.xml.
pub fn parse(xml: &str) -> Result<ModelDescription, DescriptionError> {
    let raw: raw::RawModelDescription = quick_xml::de::from_str(xml).map_err(|e| {
        DescriptionError::Xml(format!("not a valid FMI 2.0 model description: {e}"))
    })?;
    convert(raw).map_err(DescriptionError::Inconsistent)
}

fn convert(raw: raw::RawModelDescription) -> R<ModelDescription> {
    let root = "<fmiModelDescription>";
    let fmi_version = required(&raw.fmi_version, "fmiVersion", root)?;
    if !fmi_version.starts_with("2.") {
        return Err(format!(
            "fmiVersion=\"{fmi_version}\": this importer reads FMI 2.0 model descriptions"
        ));
    }
    let model_name = required(&raw.model_name, "modelName", root)?;
    let guid = required(&raw.guid, "guid", root)?;
    let variable_naming_convention = naming_convention(&raw.variable_naming_convention)?;
    let number_of_event_indicators = u32_attr(
        &raw.number_of_event_indicators,
        "numberOfEventIndicators",
        root,
    )?
    .unwrap_or(0);

    let co_simulation = raw.co_simulation.as_ref().map(co_simulation).transpose()?;
    let model_exchange_identifier = model_exchange_identifier(raw.model_exchange.as_ref())?;

    let units = units(raw.unit_definitions.as_ref())?;
    let types = simple_types(raw.type_definitions.as_ref(), &units)?;
    let log_categories = log_categories(raw.log_categories.as_ref())?;
    let default_experiment = default_experiment(raw.default_experiment.as_ref())?;

    let raw_vars = raw
        .model_variables
        .as_ref()
        .map(|v| v.variables.as_slice())
        .unwrap_or(&[]);
    let mut variables = Vec::with_capacity(raw_vars.len());
    for (i, rv) in raw_vars.iter().enumerate() {
        variables.push(scalar_variable(i, rv, &types, &units)?);
    }
    let by_name = check_names_and_references(&variables)?;
    for v in &variables {
        if let Some(d) = v.derivative {
            if d >= variables.len() {
                return Err(format!(
                    "variable '{}' has derivative=\"{}\" but there are only {} variables",
                    v.name,
                    d + 1,
                    variables.len()
                ));
            }
        }
    }

    let structure = raw.model_structure.as_ref();
    let outputs = unknowns(
        structure.and_then(|s| s.outputs.as_ref()),
        "Outputs",
        &variables,
    )?;
    let derivatives = unknowns(
        structure.and_then(|s| s.derivatives.as_ref()),
        "Derivatives",
        &variables,
    )?;
    let initial_unknowns = unknowns(
        structure.and_then(|s| s.initial_unknowns.as_ref()),
        "InitialUnknowns",
        &variables,
    )?;
    check_outputs(&outputs, &variables)?;
    for d in &derivatives {
        let v = &variables[d.variable];
        if v.derivative.is_none() {
            return Err(format!(
                "ModelStructure/Derivatives lists variable '{}' which has no derivative attribute",
                v.name
            ));
        }
    }

    Ok(ModelDescription {
        fmi_version,
        fmi: super::FmiVersion::Fmi2,
        model_name,
        guid,
        description: raw.description,
        author: raw.author,
        version: raw.version,
        copyright: raw.copyright,
        license: raw.license,
        generation_tool: raw.generation_tool,
        generation_date_and_time: raw.generation_date_and_time,
        variable_naming_convention,
        number_of_event_indicators,
        co_simulation,
        model_exchange_identifier,
        units,
        types,
        log_categories,
        default_experiment,
        variables,
        outputs,
        derivatives,
        initial_unknowns,
        event_indicators: Vec::new(),
        skipped_variables: Vec::new(),
        by_name,
    })
}

fn co_simulation(cs: &raw::RawInterface) -> R<CoSimulation> {
    let owner = "<CoSimulation>";
    let model_identifier = required(&cs.model_identifier, "modelIdentifier", owner)?;
    check_model_identifier(&model_identifier)?;
    let flag = |v: &Option<String>, attr: &str| -> R<bool> {
        Ok(bool_attr(v, attr, owner)?.unwrap_or(false))
    };
    Ok(CoSimulation {
        model_identifier,
        needs_execution_tool: flag(&cs.needs_execution_tool, "needsExecutionTool")?,
        can_handle_variable_communication_step_size: flag(
            &cs.can_handle_variable_communication_step_size,
            "canHandleVariableCommunicationStepSize",
        )?,
        can_interpolate_inputs: flag(&cs.can_interpolate_inputs, "canInterpolateInputs")?,
        max_output_derivative_order: u32_attr(
            &cs.max_output_derivative_order,
            "maxOutputDerivativeOrder",
            owner,
        )?
        .unwrap_or(0),
        can_run_asynchronuously: flag(&cs.can_run_asynchronuously, "canRunAsynchronuously")?,
        can_be_instantiated_only_once_per_process: flag(
            &cs.can_be_instantiated_only_once_per_process,
            "canBeInstantiatedOnlyOncePerProcess",
        )?,
        can_not_use_memory_management_functions: flag(
            &cs.can_not_use_memory_management_functions,
            "canNotUseMemoryManagementFunctions",
        )?,
        can_get_and_set_fmu_state: flag(&cs.can_get_and_set_fmu_state, "canGetAndSetFMUstate")?,
        can_serialize_fmu_state: flag(&cs.can_serialize_fmu_state, "canSerializeFMUstate")?,
        provides_directional_derivative: flag(
            &cs.provides_directional_derivative,
            "providesDirectionalDerivative",
        )?,
        provides_adjoint_derivatives: false,
        has_event_mode: false,
        might_return_early_from_do_step: false,
        can_return_early_after_intermediate_update: false,
        provides_intermediate_update: false,
        provides_evaluate_discrete_states: false,
        fixed_internal_step_size: None,
    })
}

/// The modelIdentifier names the binary and (FMI 2.0) the function prefix: a C identifier.
pub(super) fn check_model_identifier(model_identifier: &str) -> R<()> {
    let valid_identifier = model_identifier
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !model_identifier.starts_with(|c: char| c.is_ascii_digit());
    if !valid_identifier {
        return Err(format!(
            "modelIdentifier=\"{model_identifier}\" is not a valid C identifier (it names the binary and the function prefix)"
        ));
    }
    Ok(())
}

pub(super) fn units(defs: Option<&raw::RawUnitDefinitions>) -> R<Vec<Unit>> {
    let mut out: Vec<Unit> = Vec::new();
    for u in defs.map(|d| d.units.as_slice()).unwrap_or(&[]) {
        let name = required(&u.name, "name", "<Unit>")?;
        if out.iter().any(|o| o.name == name) {
            return Err(format!("unit '{name}' is defined twice in UnitDefinitions"));
        }
        let owner = format!("BaseUnit of unit '{name}'");
        let base_unit = match &u.base_unit {
            None => None,
            Some(b) => {
                let exp = |v: &Option<String>, a: &str| -> R<i32> {
                    Ok(i32_attr(v, a, &owner)?.unwrap_or(0))
                };
                Some(BaseUnit {
                    kg: exp(&b.kg, "kg")?,
                    m: exp(&b.m, "m")?,
                    s: exp(&b.s, "s")?,
                    a: exp(&b.a, "A")?,
                    k: exp(&b.k, "K")?,
                    mol: exp(&b.mol, "mol")?,
                    cd: exp(&b.cd, "cd")?,
                    rad: exp(&b.rad, "rad")?,
                    factor: f64_attr(&b.factor, "factor", &owner)?.unwrap_or(1.0),
                    offset: f64_attr(&b.offset, "offset", &owner)?.unwrap_or(0.0),
                })
            }
        };
        let mut display_units = Vec::new();
        for d in &u.display_units {
            let owner = format!("a DisplayUnit of unit '{name}'");
            display_units.push(DisplayUnit {
                name: required(&d.name, "name", &owner)?,
                factor: f64_attr(&d.factor, "factor", &owner)?.unwrap_or(1.0),
                offset: f64_attr(&d.offset, "offset", &owner)?.unwrap_or(0.0),
            });
        }
        out.push(Unit {
            name,
            base_unit,
            display_units,
        });
    }
    Ok(out)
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

pub(super) fn check_unit(unit: &Option<String>, units: &[Unit], owner: &str) -> R<()> {
    if let Some(u) = unit {
        if !units.iter().any(|d| &d.name == u) {
            return Err(format!(
                "{owner} uses unit '{u}' which is not defined in UnitDefinitions"
            ));
        }
    }
    Ok(())
}

fn simple_types(defs: Option<&raw::RawTypeDefinitions>, units: &[Unit]) -> R<Vec<SimpleType>> {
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
        let mut items: Vec<EnumerationItem> = Vec::new();
        if ty == VariableType::Enumeration {
            for item in &a.items {
                let iname = required(&item.name, "name", &format!("an Item of {owner}"))?;
                let iowner = format!("Item '{iname}' of {owner}");
                let value = i32_attr(&item.value, "value", &iowner)?
                    .ok_or_else(|| format!("{iowner} has no value attribute"))?;
                if items.iter().any(|i| i.name == iname || i.value == value) {
                    return Err(format!(
                        "{iowner}: item name or value {value} is used twice"
                    ));
                }
                items.push(EnumerationItem {
                    name: iname,
                    value,
                    description: item.description.clone(),
                });
            }
            if items.is_empty() {
                return Err(format!("{owner} is an Enumeration without items"));
            }
        }
        let min = f64_attr(&a.min, "min", &owner)?;
        let max = f64_attr(&a.max, "max", &owner)?;
        check_range(min, max, None, &owner)?;
        out.push(SimpleType {
            name,
            description: t.description.clone(),
            ty,
            quantity: a.quantity.clone(),
            unit: a.unit.clone(),
            display_unit: a.display_unit.clone(),
            min,
            max,
            nominal: f64_attr(&a.nominal, "nominal", &owner)?,
            items,
        });
    }
    Ok(out)
}

pub(super) fn check_range(
    min: Option<f64>,
    max: Option<f64>,
    start: Option<f64>,
    owner: &str,
) -> R<()> {
    if let (Some(lo), Some(hi)) = (min, max) {
        if lo > hi {
            return Err(format!("{owner} has min={lo:?} greater than max={hi:?}"));
        }
    }
    if let Some(s) = start {
        if min.is_some_and(|lo| s < lo) || max.is_some_and(|hi| s > hi) {
            return Err(format!(
                "{owner} has start={s:?} outside [min, max] = [{}, {}]",
                min.map_or("-inf".into(), |v| format!("{v:?}")),
                max.map_or("inf".into(), |v| format!("{v:?}"))
            ));
        }
    }
    Ok(())
}

pub(super) fn log_categories(defs: Option<&raw::RawLogCategories>) -> R<Vec<LogCategory>> {
    let mut out: Vec<LogCategory> = Vec::new();
    for c in defs.map(|d| d.categories.as_slice()).unwrap_or(&[]) {
        let name = required(&c.name, "name", "<Category>")?;
        if out.iter().any(|o| o.name == name) {
            return Err(format!("log category '{name}' is listed twice"));
        }
        out.push(LogCategory {
            name,
            description: c.description.clone(),
        });
    }
    Ok(out)
}

pub(super) fn default_experiment(d: Option<&raw::RawDefaultExperiment>) -> R<DefaultExperiment> {
    let Some(d) = d else {
        return Ok(DefaultExperiment::default());
    };
    let owner = "<DefaultExperiment>";
    let e = DefaultExperiment {
        start_time: f64_attr(&d.start_time, "startTime", owner)?,
        stop_time: f64_attr(&d.stop_time, "stopTime", owner)?,
        tolerance: f64_attr(&d.tolerance, "tolerance", owner)?,
        step_size: f64_attr(&d.step_size, "stepSize", owner)?,
    };
    if e.step_size.is_some_and(|h| h <= 0.0 || !h.is_finite()) {
        return Err(format!(
            "{owner} has a stepSize that is not a positive number"
        ));
    }
    if e.tolerance.is_some_and(|t| t <= 0.0 || !t.is_finite()) {
        return Err(format!(
            "{owner} has a tolerance that is not a positive number"
        ));
    }
    if let (Some(t0), Some(t1)) = (e.start_time, e.stop_time) {
        if t1 < t0 {
            return Err(format!(
                "{owner} has stopTime={t1:?} before startTime={t0:?}"
            ));
        }
    }
    Ok(e)
}

fn scalar_variable(
    position: usize,
    rv: &RawScalarVariable,
    types: &[SimpleType],
    units: &[Unit],
) -> R<ScalarVariable> {
    let name = required(
        &rv.name,
        "name",
        &format!("ScalarVariable number {}", position + 1),
    )?;
    let owner = format!("variable '{name}'");
    let value_reference = u32_attr(&rv.value_reference, "valueReference", &owner)?
        .ok_or_else(|| format!("{owner} has no valueReference attribute"))?;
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

    let declared = match &a.declared_type {
        None if ty == VariableType::Enumeration => {
            return Err(format!("{owner} is an Enumeration without declaredType"));
        }
        None => None,
        Some(t) => {
            let st = types.iter().find(|s| &s.name == t).ok_or_else(|| {
                format!("{owner} has declaredType=\"{t}\" which is not in TypeDefinitions")
            })?;
            if st.ty != ty {
                return Err(format!(
                    "{owner} is {ty} but its declaredType '{t}' is {}",
                    st.ty
                ));
            }
            Some(st)
        }
    };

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

    let (min, max, nominal, unit, derivative) = match ty {
        VariableType::Real | VariableType::Integer | VariableType::Enumeration => {
            let min = f64_attr(&a.min, "min", &owner)?.or(declared.and_then(|d| d.min));
            let max = f64_attr(&a.max, "max", &owner)?.or(declared.and_then(|d| d.max));
            let nominal =
                f64_attr(&a.nominal, "nominal", &owner)?.or(declared.and_then(|d| d.nominal));
            let unit = a.unit.clone().or(declared.and_then(|d| d.unit.clone()));
            let derivative = match u32_attr(&a.derivative, "derivative", &owner)? {
                Some(0) => {
                    return Err(format!(
                        "{owner} has derivative=\"0\" (indices are 1-based)"
                    ));
                }
                Some(d) => Some(d as usize - 1),
                None => None,
            };
            (min, max, nominal, unit, derivative)
        }
        VariableType::Boolean | VariableType::String => (None, None, None, None, None),
    };
    check_unit(&a.unit, units, &owner)?;
    check_range(min, max, start.as_ref().and_then(Value::as_f64), &owner)?;

    check_causality_rules(&owner, causality, variability, initial, ty, start.is_some())?;

    Ok(ScalarVariable {
        name,
        value_reference,
        description: rv.description.clone(),
        causality,
        variability,
        initial,
        ty,
        declared_type: a.declared_type.clone(),
        start,
        quantity: a
            .quantity
            .clone()
            .or(declared.and_then(|d| d.quantity.clone())),
        unit,
        display_unit: a
            .display_unit
            .clone()
            .or(declared.and_then(|d| d.display_unit.clone())),
        min,
        max,
        nominal,
        derivative,
        fmi3_type: None,
        alias_of: None,
    })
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
    if variability == V::Continuous && ty != VariableType::Real {
        return Err(format!(
            "{owner} is {ty} with variability=\"continuous\" (only Real variables can be continuous)"
        ));
    }
    let allowed = match causality {
        C::Parameter | C::CalculatedParameter => matches!(variability, V::Fixed | V::Tunable),
        // Not an FMI 2.0 causality; the parser never produces it for FMI 2.0.
        C::StructuralParameter => false,
        C::Input => matches!(variability, V::Discrete | V::Continuous),
        C::Independent => variability == V::Continuous,
        C::Output => !matches!(variability, V::Fixed | V::Tunable),
        C::Local => true,
    };
    if !allowed {
        return Err(format!(
            "{owner} combines causality=\"{causality}\" with variability=\"{variability}\", which FMI 2.0 does not allow"
        ));
    }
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
        let dependencies_kind = match &u.dependencies_kind {
            None => None,
            Some(text) => {
                let mut kinds = Vec::new();
                for word in text.split_whitespace() {
                    kinds.push(match word {
                        "dependent" => DependencyKind::Dependent,
                        "constant" => DependencyKind::Constant,
                        "fixed" => DependencyKind::Fixed,
                        "tunable" => DependencyKind::Tunable,
                        "discrete" => DependencyKind::Discrete,
                        other => {
                            return Err(format!(
                                "{owner} has an unknown dependenciesKind '{other}'"
                            ));
                        }
                    });
                }
                let n_deps = dependencies.as_ref().map_or(0, Vec::len);
                if dependencies.is_none() || kinds.len() != n_deps {
                    return Err(format!(
                        "{owner} has {} dependenciesKind entries for {n_deps} dependencies",
                        kinds.len()
                    ));
                }
                Some(kinds)
            }
        };
        out.push(Unknown {
            variable: index - 1,
            dependencies,
            dependencies_kind,
        });
    }
    Ok(out)
}

/// ModelStructure/Outputs must list exactly the variables with causality="output".
pub(super) fn check_outputs(outputs: &[Unknown], variables: &[ScalarVariable]) -> R<()> {
    for u in outputs {
        let v = &variables[u.variable];
        if v.causality != Causality::Output {
            return Err(format!(
                "ModelStructure/Outputs lists index {} ('{}'), which has causality=\"{}\", not output",
                u.variable + 1,
                v.name,
                v.causality
            ));
        }
    }
    for (i, v) in variables.iter().enumerate() {
        if v.causality == Causality::Output && !outputs.iter().any(|u| u.variable == i) {
            return Err(format!(
                "output '{}' (index {}) is missing from ModelStructure/Outputs",
                v.name,
                i + 1
            ));
        }
    }
    Ok(())
}

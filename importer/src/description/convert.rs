//! From the raw XML structures to [`ModelDescription`], checking every rule on the way: the
//! attribute readers and the conversions both versions share. [`super::convert2`] and
//! [`super::convert3`] convert what each version writes its own way.

use std::collections::HashMap;
use std::fmt;

use super::raw::{self, Attr, RawItem, RawModelDescription};
use super::{
    BaseUnit, Causality, CoSimulation, DefaultExperiment, DependencyKind, DisplayUnit,
    EnumerationItem, FmiVersion, Initial, LogCategory, ModelDescription, ScalarVariable,
    SimpleType, Unit, Unknown, Value, Variability,
};

/// Why a model description was rejected.
#[derive(Debug, Clone, PartialEq)]
pub enum DescriptionError {
    /// Not well-formed XML, or a structure the version's schema does not have.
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

/// ModelStructure's outputs must list exactly the variables with causality="output" (FMI 3.0
/// aliases share the entry of the variable they alias). Messages name a variable as the
/// version's ModelStructure does: FMI 2.0 by 1-based index, FMI 3.0 by value reference.
pub(super) fn check_outputs(
    outputs: &[Unknown],
    variables: &[ScalarVariable],
    fmi: FmiVersion,
) -> R<()> {
    let section = match fmi {
        FmiVersion::Fmi2 => "Outputs",
        FmiVersion::Fmi3 => "Output",
    };
    let id = |i: usize| match fmi {
        FmiVersion::Fmi2 => format!("index {}", i + 1),
        FmiVersion::Fmi3 => format!("valueReference {}", variables[i].value_reference),
    };
    for u in outputs {
        let v = &variables[u.variable];
        if v.causality != Causality::Output {
            return Err(format!(
                "ModelStructure/{section} lists {} ('{}'), which has causality=\"{}\", not output",
                id(u.variable),
                v.name,
                v.causality
            ));
        }
    }
    for (i, v) in variables.iter().enumerate() {
        if v.causality == Causality::Output
            && v.alias_of.is_none()
            && !outputs.iter().any(|u| u.variable == i)
        {
            return Err(format!(
                "output '{}' ({}) is missing from ModelStructure/{section}",
                v.name,
                id(i)
            ));
        }
    }
    Ok(())
}

/// Every unknown ModelStructure lists as a derivative (in `section`) must be one.
pub(super) fn check_derivatives(
    derivatives: &[Unknown],
    variables: &[ScalarVariable],
    section: &str,
) -> R<()> {
    for d in derivatives {
        let v = &variables[d.variable];
        if v.derivative.is_none() {
            return Err(format!(
                "ModelStructure/{section} lists variable '{}' which has no derivative attribute",
                v.name
            ));
        }
    }
    Ok(())
}

/// `dependenciesKind`, one word per dependency (`dependencies`: their count, `None` when the
/// attribute is absent); "independent" is FMI 3.0 only.
pub(super) fn dependencies_kind(
    text: &Attr,
    dependencies: Option<usize>,
    fmi: FmiVersion,
    owner: &str,
) -> R<Option<Vec<DependencyKind>>> {
    let Some(text) = text else {
        return Ok(None);
    };
    let mut kinds = Vec::new();
    for word in text.split_whitespace() {
        kinds.push(match word {
            "independent" if fmi == FmiVersion::Fmi3 => DependencyKind::Independent,
            "dependent" => DependencyKind::Dependent,
            "constant" => DependencyKind::Constant,
            "fixed" => DependencyKind::Fixed,
            "tunable" => DependencyKind::Tunable,
            "discrete" => DependencyKind::Discrete,
            other => return Err(format!("{owner} has an unknown dependenciesKind '{other}'")),
        });
    }
    let n_deps = dependencies.unwrap_or(0);
    if dependencies.is_none() || kinds.len() != n_deps {
        return Err(format!(
            "{owner} has {} dependenciesKind entries for {n_deps} dependencies",
            kinds.len()
        ));
    }
    Ok(Some(kinds))
}

/// The root's attributes and the children both versions write alike, in the order they stand;
/// the parts each version writes its own way are left empty for its converter to fill.
pub(super) fn common<T, V, S>(
    raw: &RawModelDescription<T, V, S>,
    fmi: FmiVersion,
) -> R<ModelDescription> {
    let root = "<fmiModelDescription>";
    let fmi_version = required(&raw.fmi_version, "fmiVersion", root)?;
    if fmi == FmiVersion::Fmi2 && !fmi_version.starts_with("2.") {
        return Err(format!(
            "fmiVersion=\"{fmi_version}\": this importer reads FMI 2.0 model descriptions"
        ));
    }
    let model_name = required(&raw.model_name, "modelName", root)?;
    let guid = match fmi {
        FmiVersion::Fmi2 => required(&raw.guid, "guid", root)?,
        FmiVersion::Fmi3 => required(&raw.instantiation_token, "instantiationToken", root)?,
    };
    let variable_naming_convention = naming_convention(&raw.variable_naming_convention)?;
    let co_simulation = raw
        .co_simulation
        .as_ref()
        .map(|cs| co_simulation(cs, fmi))
        .transpose()?;
    let model_exchange_identifier = model_exchange_identifier(raw.model_exchange.as_ref())?;
    let units = units(raw.unit_definitions.as_ref())?;
    let log_categories = log_categories(raw.log_categories.as_ref())?;
    let default_experiment = default_experiment(raw.default_experiment.as_ref())?;
    Ok(ModelDescription {
        fmi_version,
        fmi,
        model_name,
        guid,
        description: raw.description.clone(),
        author: raw.author.clone(),
        version: raw.version.clone(),
        copyright: raw.copyright.clone(),
        license: raw.license.clone(),
        generation_tool: raw.generation_tool.clone(),
        generation_date_and_time: raw.generation_date_and_time.clone(),
        variable_naming_convention,
        number_of_event_indicators: 0,
        co_simulation,
        model_exchange_identifier,
        units,
        types: Vec::new(),
        log_categories,
        default_experiment,
        variables: Vec::new(),
        outputs: Vec::new(),
        derivatives: Vec::new(),
        initial_unknowns: Vec::new(),
        event_indicators: Vec::new(),
        skipped_variables: Vec::new(),
        by_name: HashMap::new(),
    })
}

/// `<CoSimulation>`, reading the attributes of the version `fmi` (the other version's are
/// ignored, and the capabilities only it has are false).
fn co_simulation(cs: &raw::RawInterface, fmi: FmiVersion) -> R<CoSimulation> {
    let owner = "<CoSimulation>";
    let model_identifier = required(&cs.model_identifier, "modelIdentifier", owner)?;
    check_model_identifier(&model_identifier)?;
    let fmi2 = fmi == FmiVersion::Fmi2;
    let flag =
        |v: &Attr, attr: &str| -> R<bool> { Ok(bool_attr(v, attr, owner)?.unwrap_or(false)) };
    // A capability of one version only.
    let only = |version: bool, v: &Attr, attr: &str| -> R<bool> {
        if version { flag(v, attr) } else { Ok(false) }
    };
    let fixed_internal_step_size = match fmi {
        FmiVersion::Fmi2 => None,
        FmiVersion::Fmi3 => f64_attr(&cs.fixed_internal_step_size, "fixedInternalStepSize", owner)?,
    };
    if fixed_internal_step_size.is_some_and(|h| h <= 0.0 || !h.is_finite()) {
        return Err(format!(
            "{owner} has a fixedInternalStepSize that is not a positive number"
        ));
    }
    // The same capabilities, spelled differently.
    let (get_and_set, serialize, directional) = match fmi {
        FmiVersion::Fmi2 => (
            flag(&cs.can_get_and_set_fmu_state_2, "canGetAndSetFMUstate")?,
            flag(&cs.can_serialize_fmu_state_2, "canSerializeFMUstate")?,
            flag(
                &cs.provides_directional_derivative,
                "providesDirectionalDerivative",
            )?,
        ),
        FmiVersion::Fmi3 => (
            flag(&cs.can_get_and_set_fmu_state_3, "canGetAndSetFMUState")?,
            flag(&cs.can_serialize_fmu_state_3, "canSerializeFMUState")?,
            flag(
                &cs.provides_directional_derivatives,
                "providesDirectionalDerivatives",
            )?,
        ),
    };
    let fmi3 = !fmi2;
    Ok(CoSimulation {
        model_identifier,
        needs_execution_tool: flag(&cs.needs_execution_tool, "needsExecutionTool")?,
        can_handle_variable_communication_step_size: flag(
            &cs.can_handle_variable_communication_step_size,
            "canHandleVariableCommunicationStepSize",
        )?,
        // FMI 3.0 expresses input interpolation through recommendedIntermediateInputSmoothness.
        can_interpolate_inputs: only(fmi2, &cs.can_interpolate_inputs, "canInterpolateInputs")?,
        max_output_derivative_order: u32_attr(
            &cs.max_output_derivative_order,
            "maxOutputDerivativeOrder",
            owner,
        )?
        .unwrap_or(0),
        can_run_asynchronuously: only(fmi2, &cs.can_run_asynchronuously, "canRunAsynchronuously")?,
        can_be_instantiated_only_once_per_process: flag(
            &cs.can_be_instantiated_only_once_per_process,
            "canBeInstantiatedOnlyOncePerProcess",
        )?,
        can_not_use_memory_management_functions: only(
            fmi2,
            &cs.can_not_use_memory_management_functions,
            "canNotUseMemoryManagementFunctions",
        )?,
        can_get_and_set_fmu_state: get_and_set,
        can_serialize_fmu_state: serialize,
        provides_directional_derivative: directional,
        provides_adjoint_derivatives: only(
            fmi3,
            &cs.provides_adjoint_derivatives,
            "providesAdjointDerivatives",
        )?,
        has_event_mode: only(fmi3, &cs.has_event_mode, "hasEventMode")?,
        might_return_early_from_do_step: only(
            fmi3,
            &cs.might_return_early_from_do_step,
            "mightReturnEarlyFromDoStep",
        )?,
        can_return_early_after_intermediate_update: only(
            fmi3,
            &cs.can_return_early_after_intermediate_update,
            "canReturnEarlyAfterIntermediateUpdate",
        )?,
        provides_intermediate_update: only(
            fmi3,
            &cs.provides_intermediate_update,
            "providesIntermediateUpdate",
        )?,
        provides_evaluate_discrete_states: only(
            fmi3,
            &cs.provides_evaluate_discrete_states,
            "providesEvaluateDiscreteStates",
        )?,
        fixed_internal_step_size,
    })
}

/// The causality/variability combinations a version allows (FMI 3.0 adds structuralParameter,
/// like a parameter; FMI 2.0 has none), and continuous variability for floating-point types
/// only (`float`; `ty` and `floats` name the type and those types in the message).
pub(super) fn check_variability(
    owner: &str,
    causality: Causality,
    variability: Variability,
    fmi: FmiVersion,
    (float, ty, floats): (bool, &dyn fmt::Display, &str),
) -> R<()> {
    use Causality as C;
    use Variability as V;
    if variability == V::Continuous && !float {
        return Err(format!(
            "{owner} is {ty} with variability=\"continuous\" (only {floats} variables can be continuous)"
        ));
    }
    let allowed = match causality {
        C::Parameter | C::CalculatedParameter => matches!(variability, V::Fixed | V::Tunable),
        C::StructuralParameter => {
            fmi == FmiVersion::Fmi3 && matches!(variability, V::Fixed | V::Tunable)
        }
        C::Input => matches!(variability, V::Discrete | V::Continuous),
        C::Independent => variability == V::Continuous,
        C::Output => !matches!(variability, V::Fixed | V::Tunable),
        C::Local => true,
    };
    if !allowed {
        return Err(format!(
            "{owner} combines causality=\"{causality}\" with variability=\"{variability}\", which FMI {fmi} does not allow"
        ));
    }
    Ok(())
}

/// The items of an enumeration type; `value` reads an item's value attribute (the range
/// allowed depends on the version).
pub(super) fn enumeration_items(
    raw: &[RawItem],
    owner: &str,
    value: impl Fn(&Attr, &str) -> R<Option<i32>>,
) -> R<Vec<EnumerationItem>> {
    let mut items: Vec<EnumerationItem> = Vec::new();
    for item in raw {
        let iname = required(&item.name, "name", &format!("an Item of {owner}"))?;
        let iowner = format!("Item '{iname}' of {owner}");
        let value = value(&item.value, &iowner)?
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
    Ok(items)
}

/// What a type definition or a variable says about its values, as written: FMI 2.0 on the
/// type element, FMI 3.0 on the variable or type element itself.
pub(super) struct ValueAttributes<'a> {
    pub quantity: &'a Attr,
    pub unit: &'a Attr,
    pub display_unit: &'a Attr,
    pub min: &'a Attr,
    pub max: &'a Attr,
    pub nominal: &'a Attr,
}

/// A type definition of either version (`items` for enumerations, else empty).
pub(super) fn simple_type(
    name: String,
    description: &Attr,
    ty: super::VariableType,
    a: &ValueAttributes,
    items: Vec<EnumerationItem>,
    owner: &str,
) -> R<SimpleType> {
    let min = f64_attr(a.min, "min", owner)?;
    let max = f64_attr(a.max, "max", owner)?;
    check_range(min, max, None, owner)?;
    Ok(SimpleType {
        name,
        description: description.clone(),
        ty,
        quantity: a.quantity.clone(),
        unit: a.unit.clone(),
        display_unit: a.display_unit.clone(),
        min,
        max,
        nominal: f64_attr(a.nominal, "nominal", owner)?,
        items,
    })
}

/// The type definition a variable's `declaredType` names, which must exist and be of the
/// variable's own type `kind` (an enumeration must have one).
pub(super) fn declared_type<'a, K: PartialEq + fmt::Display>(
    declared: &Attr,
    kind: K,
    is_enumeration: bool,
    mut types: impl Iterator<Item = (K, &'a SimpleType)>,
    owner: &str,
) -> R<Option<&'a SimpleType>> {
    match declared {
        None if is_enumeration => Err(format!("{owner} is an Enumeration without declaredType")),
        None => Ok(None),
        Some(t) => {
            let (tk, st) = types.find(|(_, s)| &s.name == t).ok_or_else(|| {
                format!("{owner} has declaredType=\"{t}\" which is not in TypeDefinitions")
            })?;
            if tk != kind {
                return Err(format!(
                    "{owner} is {kind} but its declaredType '{t}' is {tk}"
                ));
            }
            Ok(Some(st))
        }
    }
}

/// A variable's name (`unnamed`: how messages call it without one), how messages call it
/// (`owner`), and its value reference, which it must have.
pub(super) fn name_and_reference(
    name: &Attr,
    value_reference: &Attr,
    unnamed: &str,
) -> R<(String, String, u32)> {
    let name = required(name, "name", unnamed)?;
    let owner = format!("variable '{name}'");
    let vr = u32_attr(value_reference, "valueReference", &owner)?
        .ok_or_else(|| format!("{owner} has no valueReference attribute"))?;
    Ok((name, owner, vr))
}

/// The attributes of a variable both versions have, read before its type-specific ones.
pub(super) struct VariableHead {
    pub name: String,
    pub value_reference: u32,
    pub description: Attr,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
}

/// A variable from its head, its value attributes (its own, else its declared type's; min,
/// max, nominal and unit for numeric types only) and its start value, checking the unit and
/// the range.
pub(super) fn scalar_variable(
    head: VariableHead,
    ty: super::VariableType,
    declared_type: &Attr,
    declared: Option<&SimpleType>,
    a: &ValueAttributes,
    start: Option<Value>,
    units: &[Unit],
) -> R<ScalarVariable> {
    let owner = format!("variable '{}'", head.name);
    let numeric = !matches!(
        ty,
        super::VariableType::Boolean | super::VariableType::String
    );
    let (min, max, nominal, unit) = if numeric {
        (
            f64_attr(a.min, "min", &owner)?.or(declared.and_then(|d| d.min)),
            f64_attr(a.max, "max", &owner)?.or(declared.and_then(|d| d.max)),
            f64_attr(a.nominal, "nominal", &owner)?.or(declared.and_then(|d| d.nominal)),
            a.unit.clone().or(declared.and_then(|d| d.unit.clone())),
        )
    } else {
        (None, None, None, None)
    };
    check_unit(a.unit, units, &owner)?;
    check_range(min, max, start.as_ref().and_then(Value::as_f64), &owner)?;
    Ok(ScalarVariable {
        name: head.name,
        value_reference: head.value_reference,
        description: head.description,
        causality: head.causality,
        variability: head.variability,
        initial: head.initial,
        ty,
        declared_type: declared_type.clone(),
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
        derivative: None,
        fmi3_type: None,
        alias_of: None,
    })
}

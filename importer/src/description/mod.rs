//! modelDescription.xml of an FMI 2.0 or FMI 3.0 FMU as typed structures.
//!
//! Both versions map onto the same [`ModelDescription`], so that callers see names, value
//! references, causality, types, units and dependencies alike; the FMI 3.0 specifics (the exact
//! numeric type, the Co-Simulation event and early-return flags, event indicators) are extra
//! fields. [`ModelDescription::parse`] reads the XML (quick-xml + serde into [`raw2`] or [`raw3`],
//! chosen by the root's `fmiVersion`) and then checks it:
//! every attribute value has the right form, names and value references are consistent, type and
//! unit references resolve, ModelStructure indices are in range. An FMU that fails here would fail
//! later in a less understandable way, so the error names the element and attribute at fault.

mod convert;
mod convert2;
mod convert3;
mod raw;
mod raw2;
mod raw3;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests3;
mod version;

use std::collections::HashMap;
use std::fmt;

pub use convert::DescriptionError;

pub use fmi_common::{Causality, Initial, Variability};

/// The type element of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VariableType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

/// The FMI function family a variable is read and written with; value references are unique
/// within one base type (enumerations use the Integer functions).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

impl VariableType {
    pub fn base(self) -> BaseType {
        match self {
            VariableType::Real => BaseType::Real,
            VariableType::Integer | VariableType::Enumeration => BaseType::Integer,
            VariableType::Boolean => BaseType::Boolean,
            VariableType::String => BaseType::String,
        }
    }
}

/// The exact type element of an FMI 3.0 variable. [`ScalarVariable::ty`] holds the FMI 2.0
/// family it is read and written with: Float32/Float64 as Real, the integer types as Integer
/// (values outside the `i32` range are an error at run time), Enumeration (an Int64 in FMI 3.0)
/// as Enumeration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Fmi3Type {
    Float32,
    Float64,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Enumeration,
}

impl Fmi3Type {
    /// The FMI 2.0 family the safe API reads and writes this type with.
    pub fn family(self) -> VariableType {
        match self {
            Fmi3Type::Float32 | Fmi3Type::Float64 => VariableType::Real,
            Fmi3Type::Int8
            | Fmi3Type::UInt8
            | Fmi3Type::Int16
            | Fmi3Type::UInt16
            | Fmi3Type::Int32
            | Fmi3Type::UInt32
            | Fmi3Type::Int64
            | Fmi3Type::UInt64 => VariableType::Integer,
            Fmi3Type::Boolean => VariableType::Boolean,
            Fmi3Type::String => VariableType::String,
            Fmi3Type::Enumeration => VariableType::Enumeration,
        }
    }
}

/// Which major version of the standard a description (and its FMU) follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    Fmi2,
    Fmi3,
}

fmi_common::display_as_xml!(VariableType { Real => "Real", Integer => "Integer", Boolean => "Boolean",
    String => "String", Enumeration => "Enumeration" });
fmi_common::display_as_xml!(Fmi3Type { Float32 => "Float32", Float64 => "Float64", Int8 => "Int8",
    UInt8 => "UInt8", Int16 => "Int16", UInt16 => "UInt16", Int32 => "Int32", UInt32 => "UInt32",
    Int64 => "Int64", UInt64 => "UInt64", Boolean => "Boolean", String => "String",
    Enumeration => "Enumeration" });
fmi_common::display_as_xml!(FmiVersion { Fmi2 => "2.0", Fmi3 => "3.0" });

/// A value of any FMI 2.0 base type.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Value {
    /// The value as a number (Booleans 0/1); `None` for strings.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Real(v) => Some(*v),
            Value::Integer(v) => Some(f64::from(*v)),
            Value::Boolean(b) => Some(if *b { 1.0 } else { 0.0 }),
            Value::String(_) => None,
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            // Debug formatting of f64 is the shortest text that reads back to the same number.
            Value::Real(v) => write!(f, "{v:?}"),
            Value::Integer(v) => write!(f, "{v}"),
            Value::Boolean(v) => write!(f, "{v}"),
            Value::String(v) => write!(f, "{v}"),
        }
    }
}

/// `<CoSimulation>` capabilities.
#[derive(Debug, Clone, PartialEq)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_run_asynchronuously: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
    /// FMI 3.0 only (false for FMI 2.0): `providesAdjointDerivatives`.
    pub provides_adjoint_derivatives: bool,
    /// FMI 3.0 only: the FMU supports Event Mode in Co-Simulation (`hasEventMode`).
    pub has_event_mode: bool,
    /// FMI 3.0 only: fmi3DoStep may stop before the end of the step (`mightReturnEarlyFromDoStep`).
    pub might_return_early_from_do_step: bool,
    /// FMI 3.0 only: `canReturnEarlyAfterIntermediateUpdate`.
    pub can_return_early_after_intermediate_update: bool,
    /// FMI 3.0 only: the FMU calls the intermediate-update callback (`providesIntermediateUpdate`).
    pub provides_intermediate_update: bool,
    /// FMI 3.0 only: `providesEvaluateDiscreteStates`.
    pub provides_evaluate_discrete_states: bool,
    /// FMI 3.0 only: `fixedInternalStepSize`.
    pub fixed_internal_step_size: Option<f64>,
}

/// Exponents of the SI base units plus factor and offset (`value_SI = factor * value + offset`).
#[derive(Debug, Clone, PartialEq)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub k: i32,
    pub mol: i32,
    pub cd: i32,
    pub rad: i32,
    pub factor: f64,
    pub offset: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct DisplayUnit {
    pub name: String,
    pub factor: f64,
    pub offset: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    pub name: String,
    pub base_unit: Option<BaseUnit>,
    pub display_units: Vec<DisplayUnit>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct EnumerationItem {
    pub name: String,
    pub value: i32,
    pub description: Option<String>,
}

/// The defaults a `<SimpleType>` gives its variables.
#[derive(Debug, Clone, PartialEq)]
pub struct SimpleType {
    pub name: String,
    pub description: Option<String>,
    pub ty: VariableType,
    pub quantity: Option<String>,
    pub unit: Option<String>,
    pub display_unit: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
    /// Enumerations only.
    pub items: Vec<EnumerationItem>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct LogCategory {
    pub name: String,
    pub description: Option<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// One `<ScalarVariable>`, with the attributes inherited from its declared type filled in.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub causality: Causality,
    pub variability: Variability,
    /// As written; `None` when the attribute is absent.
    pub initial: Option<Initial>,
    pub ty: VariableType,
    pub declared_type: Option<String>,
    pub start: Option<Value>,
    pub quantity: Option<String>,
    pub unit: Option<String>,
    pub display_unit: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
    /// Real only: position (0-based) in `variables` of the state this variable is the
    /// derivative of (FMI 2.0: the XML's 1-based `derivative` attribute minus one; FMI 3.0: the
    /// variable with the value reference the attribute gives).
    pub derivative: Option<usize>,
    /// FMI 3.0 only: the exact type element (`ty` is its family).
    pub fmi3_type: Option<Fmi3Type>,
    /// FMI 3.0 only: the name of the variable this one is an `<Alias>` of.
    pub alias_of: Option<String>,
}

/// How an unknown depends on a known (`dependenciesKind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DependencyKind {
    /// FMI 3.0 only: depends on the independent variable (time).
    Independent,
    Dependent,
    Constant,
    Fixed,
    Tunable,
    Discrete,
}

/// An `<Unknown>` of ModelStructure. Indices are converted to 0-based positions in
/// `variables`, so `description.variables[u.variable]` is the unknown.
#[derive(Debug, Clone, PartialEq)]
pub struct Unknown {
    pub variable: usize,
    /// `None`: attribute absent, i.e. may depend on every known; `Some(vec![])`: on none.
    pub dependencies: Option<Vec<usize>>,
    pub dependencies_kind: Option<Vec<DependencyKind>>,
}

/// The whole model description.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub fmi_version: String,
    /// The major version `fmi_version` names.
    pub fmi: FmiVersion,
    pub model_name: String,
    /// FMI 2.0 `guid`; for FMI 3.0 the `instantiationToken`, which plays the same role.
    pub guid: String,
    pub description: Option<String>,
    pub author: Option<String>,
    pub version: Option<String>,
    pub copyright: Option<String>,
    pub license: Option<String>,
    pub generation_tool: Option<String>,
    pub generation_date_and_time: Option<String>,
    pub variable_naming_convention: String,
    pub number_of_event_indicators: u32,
    pub co_simulation: Option<CoSimulation>,
    /// modelIdentifier of `<ModelExchange>`, if the FMU provides it.
    pub model_exchange_identifier: Option<String>,
    pub units: Vec<Unit>,
    pub types: Vec<SimpleType>,
    pub log_categories: Vec<LogCategory>,
    pub default_experiment: DefaultExperiment,
    pub variables: Vec<ScalarVariable>,
    pub outputs: Vec<Unknown>,
    pub derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
    /// FMI 3.0 only: ModelStructure/EventIndicator (their count is `number_of_event_indicators`).
    pub event_indicators: Vec<Unknown>,
    /// FMI 3.0 variables the safe API cannot read or write and that are therefore not in
    /// `variables` (arrays, Binary, Clock), as "name (reason)". Dependencies on them are dropped.
    pub skipped_variables: Vec<String>,
    by_name: HashMap<String, usize>,
}

impl ModelDescription {
    /// Parses and checks the text of a modelDescription.xml of either version.
    pub fn parse(xml: &str) -> Result<ModelDescription, DescriptionError> {
        match version::detect(xml)? {
            version::Detected::Fmi3 => convert3::parse(xml),
            version::Detected::Other => convert2::parse(xml),
        }
    }

    /// Position of the variable called `name` in `variables`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.index_of(name).map(|i| &self.variables[i])
    }

    /// Variables with `causality="output"`, in declaration order (FMI 3.0 aliases left out:
    /// they name the same value as the variable they alias).
    pub fn output_variables(&self) -> impl Iterator<Item = &ScalarVariable> {
        self.variables
            .iter()
            .filter(|v| v.causality == Causality::Output && v.alias_of.is_none())
    }

    pub fn simple_type(&self, name: &str) -> Option<&SimpleType> {
        self.types.iter().find(|t| t.name == name)
    }

    /// Parses `text` as a value for `var`: numbers for Real/Integer, `true`/`false`/`1`/`0` for
    /// Boolean, an item name or its number for Enumeration.
    pub fn parse_value(&self, var: &ScalarVariable, text: &str) -> Result<Value, String> {
        let text = text.trim();
        let bad = |what: &str| format!("'{text}' is not {what} (variable '{}')", var.name);
        match var.ty {
            VariableType::Real => text
                .parse::<f64>()
                .map(Value::Real)
                .map_err(|_| bad("a Real number")),
            VariableType::Integer => text
                .parse::<i32>()
                .map(Value::Integer)
                .map_err(|_| bad("an Integer")),
            VariableType::Boolean => match text {
                "true" | "1" => Ok(Value::Boolean(true)),
                "false" | "0" => Ok(Value::Boolean(false)),
                _ => Err(bad("a Boolean (true, false, 1, 0)")),
            },
            VariableType::String => Ok(Value::String(text.to_string())),
            VariableType::Enumeration => {
                let items = var
                    .declared_type
                    .as_deref()
                    .and_then(|t| self.simple_type(t))
                    .map(|t| t.items.as_slice())
                    .unwrap_or(&[]);
                if let Some(item) = items.iter().find(|i| i.name == text) {
                    return Ok(Value::Integer(item.value));
                }
                match text.parse::<i32>() {
                    Ok(v) if items.iter().any(|i| i.value == v) => Ok(Value::Integer(v)),
                    _ => {
                        let names: Vec<String> = items
                            .iter()
                            .map(|i| format!("{}={}", i.name, i.value))
                            .collect();
                        Err(format!(
                            "'{text}' is not an item of enumeration variable '{}' (items: {})",
                            var.name,
                            names.join(", ")
                        ))
                    }
                }
            }
        }
    }
}

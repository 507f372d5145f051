//! The FMI 3.0 XML as written (fmi3ModelDescription.xsd): serde structures with every attribute
//! kept as text, like [`super::raw`] for FMI 2.0. Units, log categories and the default
//! experiment have the same form in both versions and reuse the FMI 2.0 structures.

use serde::Deserialize;

use super::raw::{
    RawDefaultExperiment, RawInterface, RawItem, RawLogCategories, RawUnitDefinitions,
};

type Attr = Option<String>;

#[derive(Debug, Deserialize)]
pub struct RawModelDescription3 {
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: Attr,
    #[serde(rename = "@modelName")]
    pub model_name: Attr,
    #[serde(rename = "@instantiationToken")]
    pub instantiation_token: Attr,
    #[serde(rename = "@description")]
    pub description: Attr,
    #[serde(rename = "@author")]
    pub author: Attr,
    #[serde(rename = "@version")]
    pub version: Attr,
    #[serde(rename = "@copyright")]
    pub copyright: Attr,
    #[serde(rename = "@license")]
    pub license: Attr,
    #[serde(rename = "@generationTool")]
    pub generation_tool: Attr,
    #[serde(rename = "@generationDateAndTime")]
    pub generation_date_and_time: Attr,
    #[serde(rename = "@variableNamingConvention")]
    pub variable_naming_convention: Attr,
    /// Only its modelIdentifier is used.
    #[serde(rename = "ModelExchange")]
    pub model_exchange: Option<RawInterface>,
    #[serde(rename = "CoSimulation")]
    pub co_simulation: Option<RawCoSimulation3>,
    #[serde(rename = "UnitDefinitions")]
    pub unit_definitions: Option<RawUnitDefinitions>,
    #[serde(rename = "TypeDefinitions")]
    pub type_definitions: Option<RawTypeDefinitions3>,
    #[serde(rename = "LogCategories")]
    pub log_categories: Option<RawLogCategories>,
    #[serde(rename = "DefaultExperiment")]
    pub default_experiment: Option<RawDefaultExperiment>,
    #[serde(rename = "ModelVariables")]
    pub model_variables: Option<RawModelVariables3>,
    #[serde(rename = "ModelStructure")]
    pub model_structure: Option<RawModelStructure3>,
}

#[derive(Debug, Deserialize)]
pub struct RawCoSimulation3 {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: Attr,
    #[serde(rename = "@needsExecutionTool")]
    pub needs_execution_tool: Attr,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    pub can_be_instantiated_only_once_per_process: Attr,
    #[serde(rename = "@canGetAndSetFMUState")]
    pub can_get_and_set_fmu_state: Attr,
    #[serde(rename = "@canSerializeFMUState")]
    pub can_serialize_fmu_state: Attr,
    #[serde(rename = "@providesDirectionalDerivatives")]
    pub provides_directional_derivatives: Attr,
    #[serde(rename = "@providesAdjointDerivatives")]
    pub provides_adjoint_derivatives: Attr,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    pub can_handle_variable_communication_step_size: Attr,
    #[serde(rename = "@fixedInternalStepSize")]
    pub fixed_internal_step_size: Attr,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    pub max_output_derivative_order: Attr,
    #[serde(rename = "@providesIntermediateUpdate")]
    pub provides_intermediate_update: Attr,
    #[serde(rename = "@mightReturnEarlyFromDoStep")]
    pub might_return_early_from_do_step: Attr,
    #[serde(rename = "@canReturnEarlyAfterIntermediateUpdate")]
    pub can_return_early_after_intermediate_update: Attr,
    #[serde(rename = "@hasEventMode")]
    pub has_event_mode: Attr,
    #[serde(rename = "@providesEvaluateDiscreteStates")]
    pub provides_evaluate_discrete_states: Attr,
}

#[derive(Debug, Deserialize)]
pub struct RawTypeDefinitions3 {
    #[serde(rename = "$value", default)]
    pub types: Vec<RawTypeDefinition3>,
}

/// One `<Float64Type>`, `<EnumerationType>`, ...; the element name is the variant.
#[allow(clippy::enum_variant_names)] // the names are the schema's element names
#[derive(Debug, Deserialize)]
pub enum RawTypeDefinition3 {
    Float32Type(RawType3),
    Float64Type(RawType3),
    Int8Type(RawType3),
    UInt8Type(RawType3),
    Int16Type(RawType3),
    UInt16Type(RawType3),
    Int32Type(RawType3),
    UInt32Type(RawType3),
    Int64Type(RawType3),
    UInt64Type(RawType3),
    BooleanType(RawType3),
    StringType(RawType3),
    BinaryType(RawType3),
    EnumerationType(RawType3),
    ClockType(RawType3),
}

#[derive(Debug, Deserialize)]
pub struct RawType3 {
    #[serde(rename = "@name")]
    pub name: Attr,
    #[serde(rename = "@description")]
    pub description: Attr,
    #[serde(rename = "@quantity")]
    pub quantity: Attr,
    #[serde(rename = "@unit")]
    pub unit: Attr,
    #[serde(rename = "@displayUnit")]
    pub display_unit: Attr,
    #[serde(rename = "@min")]
    pub min: Attr,
    #[serde(rename = "@max")]
    pub max: Attr,
    #[serde(rename = "@nominal")]
    pub nominal: Attr,
    #[serde(rename = "Item", default)]
    pub items: Vec<RawItem>,
}

#[derive(Debug, Deserialize)]
pub struct RawModelVariables3 {
    #[serde(rename = "$value", default)]
    pub variables: Vec<RawVariable3>,
}

/// One variable; the element name is its type.
#[derive(Debug, Deserialize)]
pub enum RawVariable3 {
    Float32(RawVar3),
    Float64(RawVar3),
    Int8(RawVar3),
    UInt8(RawVar3),
    Int16(RawVar3),
    UInt16(RawVar3),
    Int32(RawVar3),
    UInt32(RawVar3),
    Int64(RawVar3),
    UInt64(RawVar3),
    Boolean(RawVar3),
    String(RawVar3),
    Binary(RawVar3),
    Enumeration(RawVar3),
    Clock(RawVar3),
}

#[derive(Debug, Deserialize)]
pub struct RawVar3 {
    #[serde(rename = "@name")]
    pub name: Attr,
    #[serde(rename = "@valueReference")]
    pub value_reference: Attr,
    #[serde(rename = "@description")]
    pub description: Attr,
    #[serde(rename = "@causality")]
    pub causality: Attr,
    #[serde(rename = "@variability")]
    pub variability: Attr,
    #[serde(rename = "@initial")]
    pub initial: Attr,
    #[serde(rename = "@declaredType")]
    pub declared_type: Attr,
    #[serde(rename = "@quantity")]
    pub quantity: Attr,
    #[serde(rename = "@unit")]
    pub unit: Attr,
    #[serde(rename = "@displayUnit")]
    pub display_unit: Attr,
    #[serde(rename = "@min")]
    pub min: Attr,
    #[serde(rename = "@max")]
    pub max: Attr,
    #[serde(rename = "@nominal")]
    pub nominal: Attr,
    #[serde(rename = "@start")]
    pub start: Attr,
    /// Value reference of the state this variable is the derivative of.
    #[serde(rename = "@derivative")]
    pub derivative: Attr,
    /// Arrays have one or more dimensions.
    #[serde(rename = "Dimension", default)]
    pub dimensions: Vec<RawIgnored>,
    #[serde(rename = "Alias", default)]
    pub aliases: Vec<RawAlias>,
    /// String and Binary start values are child elements.
    #[serde(rename = "Start", default)]
    pub starts: Vec<RawStart>,
}

/// An element whose content is not needed, only its presence.
#[derive(Debug, Deserialize)]
pub struct RawIgnored {}

#[derive(Debug, Deserialize)]
pub struct RawAlias {
    #[serde(rename = "@name")]
    pub name: Attr,
    #[serde(rename = "@description")]
    pub description: Attr,
    #[serde(rename = "@displayUnit")]
    pub display_unit: Attr,
}

#[derive(Debug, Deserialize)]
pub struct RawStart {
    #[serde(rename = "@value")]
    pub value: Attr,
}

#[derive(Debug, Deserialize)]
pub struct RawModelStructure3 {
    #[serde(rename = "Output", default)]
    pub outputs: Vec<RawUnknown3>,
    #[serde(rename = "ContinuousStateDerivative", default)]
    pub derivatives: Vec<RawUnknown3>,
    #[serde(rename = "ClockedState", default)]
    pub clocked_states: Vec<RawUnknown3>,
    #[serde(rename = "InitialUnknown", default)]
    pub initial_unknowns: Vec<RawUnknown3>,
    #[serde(rename = "EventIndicator", default)]
    pub event_indicators: Vec<RawUnknown3>,
}

#[derive(Debug, Deserialize)]
pub struct RawUnknown3 {
    #[serde(rename = "@valueReference")]
    pub value_reference: Attr,
    #[serde(rename = "@dependencies")]
    pub dependencies: Attr,
    #[serde(rename = "@dependenciesKind")]
    pub dependencies_kind: Attr,
}

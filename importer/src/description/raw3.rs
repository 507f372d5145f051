//! The FMI 3.0 XML as written (fmi3ModelDescription.xsd), where it differs from FMI 2.0: type
//! definitions and variables whose element name is the type, arrays, aliases, and
//! ModelStructure by value references.

use serde::Deserialize;

use super::raw::{RawItem, RawModelDescription, raw_element};

pub type RawModelDescription3 =
    RawModelDescription<RawTypeDefinitions3, RawModelVariables3, RawModelStructure3>;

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

raw_element! {
    pub struct RawType3 {
        attributes: [
            name = "@name", description = "@description", quantity = "@quantity", unit = "@unit",
            display_unit = "@displayUnit", min = "@min", max = "@max", nominal = "@nominal",
        ],
        #[serde(rename = "Item", default)]
        pub items: Vec<RawItem>,
    }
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

raw_element! {
    /// A variable element; `derivative` is the value reference of the state this variable is
    /// the derivative of.
    pub struct RawVar3 {
        attributes: [
            name = "@name", value_reference = "@valueReference", description = "@description",
            causality = "@causality", variability = "@variability", initial = "@initial",
            declared_type = "@declaredType", quantity = "@quantity", unit = "@unit",
            display_unit = "@displayUnit", min = "@min", max = "@max", nominal = "@nominal",
            start = "@start", derivative = "@derivative",
        ],
        /// Arrays have one or more dimensions.
        #[serde(rename = "Dimension", default)]
        pub dimensions: Vec<RawIgnored>,
        #[serde(rename = "Alias", default)]
        pub aliases: Vec<RawAlias>,
        /// String and Binary start values are child elements.
        #[serde(rename = "Start", default)]
        pub starts: Vec<RawStart>,
    }
}

/// An element whose content is not needed, only its presence.
#[derive(Debug, Deserialize)]
pub struct RawIgnored {}

raw_element! {
    pub struct RawAlias {
        attributes: [name = "@name", description = "@description", display_unit = "@displayUnit"],
    }
}

raw_element! {
    pub struct RawStart {
        attributes: [value = "@value"],
    }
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

raw_element! {
    pub struct RawUnknown3 {
        attributes: [
            value_reference = "@valueReference", dependencies = "@dependencies",
            dependencies_kind = "@dependenciesKind",
        ],
    }
}

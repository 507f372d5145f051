//! The FMI 2.0 XML as written (fmi2ModelDescription.xsd), where it differs from FMI 3.0: type
//! definitions and variables with one child element naming the type, ModelStructure by
//! 1-based indices.

use serde::Deserialize;

use super::raw::{RawItem, RawModelDescription, raw_element};

pub type RawModelDescription2 =
    RawModelDescription<RawTypeDefinitions, RawModelVariables, RawModelStructure>;

raw_element! {
    pub struct RawTypeDefinitions {
        attributes: [],
        #[serde(rename = "SimpleType", default)]
        pub simple_types: Vec<RawSimpleType>,
    }
}

raw_element! {
    pub struct RawSimpleType {
        attributes: [name = "@name", description = "@description"],
        #[serde(rename = "Real")]
        pub real: Option<RawTypeAttributes>,
        #[serde(rename = "Integer")]
        pub integer: Option<RawTypeAttributes>,
        #[serde(rename = "Boolean")]
        pub boolean: Option<RawTypeAttributes>,
        #[serde(rename = "String")]
        pub string: Option<RawTypeAttributes>,
        #[serde(rename = "Enumeration")]
        pub enumeration: Option<RawTypeAttributes>,
    }
}

raw_element! {
    /// The attributes of a type element, shared by SimpleType children and ScalarVariable
    /// children.
    pub struct RawTypeAttributes {
        attributes: [
            declared_type = "@declaredType", quantity = "@quantity", unit = "@unit",
            display_unit = "@displayUnit", min = "@min", max = "@max", nominal = "@nominal",
            start = "@start", derivative = "@derivative",
        ],
        #[serde(rename = "Item", default)]
        pub items: Vec<RawItem>,
    }
}

raw_element! {
    pub struct RawModelVariables {
        attributes: [],
        #[serde(rename = "ScalarVariable", default)]
        pub variables: Vec<RawScalarVariable>,
    }
}

raw_element! {
    pub struct RawScalarVariable {
        attributes: [
            name = "@name", value_reference = "@valueReference", description = "@description",
            causality = "@causality", variability = "@variability", initial = "@initial",
        ],
        #[serde(rename = "Real")]
        pub real: Option<RawTypeAttributes>,
        #[serde(rename = "Integer")]
        pub integer: Option<RawTypeAttributes>,
        #[serde(rename = "Boolean")]
        pub boolean: Option<RawTypeAttributes>,
        #[serde(rename = "String")]
        pub string: Option<RawTypeAttributes>,
        #[serde(rename = "Enumeration")]
        pub enumeration: Option<RawTypeAttributes>,
    }
}

raw_element! {
    pub struct RawModelStructure {
        attributes: [],
        #[serde(rename = "Outputs")]
        pub outputs: Option<RawUnknowns>,
        #[serde(rename = "Derivatives")]
        pub derivatives: Option<RawUnknowns>,
        #[serde(rename = "InitialUnknowns")]
        pub initial_unknowns: Option<RawUnknowns>,
    }
}

raw_element! {
    pub struct RawUnknowns {
        attributes: [],
        #[serde(rename = "Unknown", default)]
        pub unknowns: Vec<RawUnknown>,
    }
}

raw_element! {
    pub struct RawUnknown {
        attributes: [
            index = "@index", dependencies = "@dependencies",
            dependencies_kind = "@dependenciesKind",
        ],
    }
}

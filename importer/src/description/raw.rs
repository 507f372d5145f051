//! The XML as written: serde structures for the elements FMI 2.0 and FMI 3.0 write alike, every
//! attribute kept as text so that the conversion can report a bad value with the attribute and
//! element it is in. [`super::raw2`] and [`super::raw3`] hold what each version writes its own
//! way; the root is generic over those parts.

use serde::Deserialize;

pub type Attr = Option<String>;

/// Declares a raw element: its XML attributes as text fields (one `field = "@xmlName"` each,
/// written as a compact table) and then its child elements as ordinary serde fields.
macro_rules! raw_element {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            attributes: [$($field:ident = $xml:literal),* $(,)?],
            $($(#[$child_meta:meta])* pub $child:ident: $child_ty:ty,)*
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Deserialize)]
        pub struct $name {
            $(#[serde(rename = $xml)] pub $field: $crate::description::raw::Attr,)*
            $($(#[$child_meta])* pub $child: $child_ty,)*
        }
    };
}
pub(super) use raw_element;

/// `<fmiModelDescription>`: the attributes of both versions (each version's parser requires
/// its own of `guid` / `instantiationToken`), the common children, and the children whose
/// form depends on the version as type parameters.
#[derive(Debug, Deserialize)]
pub struct RawModelDescription<Types, Variables, Structure> {
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: Attr,
    #[serde(rename = "@modelName")]
    pub model_name: Attr,
    /// FMI 2.0.
    #[serde(rename = "@guid")]
    pub guid: Attr,
    /// FMI 3.0.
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
    /// FMI 2.0 (FMI 3.0 lists the indicators in ModelStructure).
    #[serde(rename = "@numberOfEventIndicators")]
    pub number_of_event_indicators: Attr,
    #[serde(rename = "ModelExchange")]
    pub model_exchange: Option<RawInterface>,
    #[serde(rename = "CoSimulation")]
    pub co_simulation: Option<RawInterface>,
    #[serde(rename = "UnitDefinitions")]
    pub unit_definitions: Option<RawUnitDefinitions>,
    #[serde(rename = "TypeDefinitions")]
    pub type_definitions: Option<Types>,
    #[serde(rename = "LogCategories")]
    pub log_categories: Option<RawLogCategories>,
    #[serde(rename = "DefaultExperiment")]
    pub default_experiment: Option<RawDefaultExperiment>,
    #[serde(rename = "ModelVariables")]
    pub model_variables: Option<Variables>,
    #[serde(rename = "ModelStructure")]
    pub model_structure: Option<Structure>,
}

raw_element! {
    /// `<ModelExchange>` or `<CoSimulation>` of either version: the attributes of both (the
    /// conversion reads those of the description's version). Of `<ModelExchange>` only the
    /// modelIdentifier is used.
    pub struct RawInterface {
        attributes: [
            model_identifier = "@modelIdentifier", needs_execution_tool = "@needsExecutionTool",
            can_handle_variable_communication_step_size = "@canHandleVariableCommunicationStepSize",
            max_output_derivative_order = "@maxOutputDerivativeOrder",
            can_be_instantiated_only_once_per_process = "@canBeInstantiatedOnlyOncePerProcess",
            // FMI 2.0 only
            can_interpolate_inputs = "@canInterpolateInputs",
            can_run_asynchronuously = "@canRunAsynchronuously",
            can_not_use_memory_management_functions = "@canNotUseMemoryManagementFunctions",
            can_get_and_set_fmu_state_2 = "@canGetAndSetFMUstate",
            can_serialize_fmu_state_2 = "@canSerializeFMUstate",
            provides_directional_derivative = "@providesDirectionalDerivative",
            // FMI 3.0 only
            can_get_and_set_fmu_state_3 = "@canGetAndSetFMUState",
            can_serialize_fmu_state_3 = "@canSerializeFMUState",
            provides_directional_derivatives = "@providesDirectionalDerivatives",
            provides_adjoint_derivatives = "@providesAdjointDerivatives",
            fixed_internal_step_size = "@fixedInternalStepSize",
            provides_intermediate_update = "@providesIntermediateUpdate",
            might_return_early_from_do_step = "@mightReturnEarlyFromDoStep",
            can_return_early_after_intermediate_update = "@canReturnEarlyAfterIntermediateUpdate",
            has_event_mode = "@hasEventMode",
            provides_evaluate_discrete_states = "@providesEvaluateDiscreteStates",
        ],
    }
}

raw_element! {
    pub struct RawUnitDefinitions {
        attributes: [],
        #[serde(rename = "Unit", default)]
        pub units: Vec<RawUnit>,
    }
}

raw_element! {
    pub struct RawUnit {
        attributes: [name = "@name"],
        #[serde(rename = "BaseUnit")]
        pub base_unit: Option<RawBaseUnit>,
        #[serde(rename = "DisplayUnit", default)]
        pub display_units: Vec<RawDisplayUnit>,
    }
}

raw_element! {
    pub struct RawBaseUnit {
        attributes: [
            kg = "@kg", m = "@m", s = "@s", a = "@A", k = "@K", mol = "@mol", cd = "@cd",
            rad = "@rad", factor = "@factor", offset = "@offset",
        ],
    }
}

raw_element! {
    pub struct RawDisplayUnit {
        attributes: [name = "@name", factor = "@factor", offset = "@offset"],
    }
}

raw_element! {
    /// An `<Item>` of an enumeration type.
    pub struct RawItem {
        attributes: [name = "@name", value = "@value", description = "@description"],
    }
}

raw_element! {
    pub struct RawLogCategories {
        attributes: [],
        #[serde(rename = "Category", default)]
        pub categories: Vec<RawCategory>,
    }
}

raw_element! {
    pub struct RawCategory {
        attributes: [name = "@name", description = "@description"],
    }
}

raw_element! {
    pub struct RawDefaultExperiment {
        attributes: [
            start_time = "@startTime", stop_time = "@stopTime", tolerance = "@tolerance",
            step_size = "@stepSize",
        ],
    }
}

//! modelDescription.xml (stub; being written).
use crate::model::Model;

/// The instantiation token (GUID), a hash of the description's content.
pub fn token<M: Model>() -> String {
    format!("{{{}}}", M::INFO.name)
}

/// Checks the declarations for consistency (unique names, known units, dependencies).
pub fn check<M: Model>() -> Result<(), String> {
    Ok(())
}

/// The complete FMI 2.0 modelDescription.xml.
pub fn fmi2_xml<M: Model>() -> Result<String, String> {
    Err("description not available".into())
}

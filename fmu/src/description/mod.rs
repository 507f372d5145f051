//! modelDescription.xml (FMI 2.0), the instantiation token and the declaration check, all
//! derived from a model's one declaration ([`Model::INFO`], [`Model::variables`], and the start
//! values of `M::default()`).
//!
//! The token is a hash of the rendered description without its `guid` and
//! `generationDateAndTime`, so the same declarations always give the same token, and any change
//! of a variable, a unit, a start value or a capability gives a new one.

mod check;
pub mod date;
mod hash;
pub mod names;
pub mod text;
pub mod values;
mod writer;
mod xml;
mod xml3;

pub use xml3::{Fmi3Vars, Phase, type_name3};

#[cfg(test)]
pub(crate) mod test_model;
#[cfg(test)]
pub(crate) mod tests;

use crate::model::{EnumType, Model, ModelInfo, Var};
use crate::units;

/// The generating tool, written to `generationTool`.
pub const GENERATION_TOOL: &str = concat!("elastic-fmu ", env!("CARGO_PKG_VERSION"));

/// A model's declaration as data: what the description, the token, the check and the
/// documentation are computed from. `defaults` supplies the start values.
pub(crate) struct Decl<M> {
    pub info: ModelInfo,
    pub vars: Vec<Var<M>>,
    pub defaults: M,
    pub n_event_indicators: usize,
    /// [`Model::N_STATES`], which the check compares with the variables declared as states.
    pub n_states: usize,
}

impl<M: Model> Decl<M> {
    pub fn of() -> Self {
        Decl {
            info: M::INFO,
            vars: M::variables(),
            defaults: M::default(),
            n_event_indicators: M::N_EVENT_INDICATORS,
            n_states: M::N_STATES,
        }
    }
}

impl<M> Decl<M> {
    /// The enumeration types used, each once, in order of first use.
    pub fn enum_types(&self) -> Vec<&'static EnumType> {
        let mut out: Vec<&'static EnumType> = Vec::new();
        for var in &self.vars {
            if let Some(ty) = values::enum_type(&var.access) {
                if !out.iter().any(|t| t.name == ty.name) {
                    out.push(ty);
                }
            }
        }
        out
    }

    /// The unit symbols used, each once, in order of first use.
    pub fn unit_symbols(&self) -> Vec<&'static str> {
        let mut out: Vec<&'static str> = Vec::new();
        for unit in self.vars.iter().filter_map(|v| v.unit) {
            if !out.contains(&unit) {
                out.push(unit);
            }
        }
        out
    }

    /// The units used (known ones only; the check reports the others), each once, in order of
    /// first use: what the description's `<UnitDefinitions>` and the documentation list.
    pub fn units(&self) -> Vec<&'static units::Unit> {
        self.unit_symbols()
            .into_iter()
            .filter_map(units::lookup)
            .collect()
    }

    /// 1-based indices of the variables declared as states, in state order (a numbering with
    /// gaps or repeats, which the check reports, still gives each such variable once).
    pub fn state_indices(&self) -> Vec<usize> {
        let mut states: Vec<(usize, usize)> = self
            .vars
            .iter()
            .enumerate()
            .filter_map(|(i, v)| v.state.map(|k| (k, i + 1)))
            .collect();
        states.sort_unstable();
        states.into_iter().map(|(_, i)| i).collect()
    }

    /// 1-based index in ModelVariables of the variable called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.vars.iter().position(|v| v.name == name).map(|i| i + 1)
    }
}

/// The instantiation token (`guid`): a GUID-formatted hash of the description's content.
pub fn token<M: Model>() -> String {
    token_of(&Decl::<M>::of())
}

pub(crate) fn token_of<M: Clone>(decl: &Decl<M>) -> String {
    hash::guid(xml::render(decl, None, None).as_bytes())
}

/// Checks the declarations for consistency; the error lists every problem, one per line, each
/// naming the variable.
pub fn check<M: Model>() -> Result<(), String> {
    let problems = check::problems(&Decl::<M>::of());
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "the declarations of model {} are inconsistent:\n{}",
            M::INFO.name,
            problems.join("\n")
        ))
    }
}

/// The complete FMI 2.0 modelDescription.xml (after [`check`]).
pub fn fmi2_xml<M: Model>() -> Result<String, String> {
    fmi2_xml_at::<M>(date::generation_time()?)
}

/// [`fmi2_xml`] with `generationDateAndTime` at `unix_secs` (the packager stamps the zip
/// entries with the same time).
pub(crate) fn fmi2_xml_at<M: Model>(unix_secs: i64) -> Result<String, String> {
    check::<M>()?;
    let decl = Decl::<M>::of();
    let date = date::Civil::from_unix(unix_secs).iso8601();
    Ok(xml::render(&decl, Some(&token_of(&decl)), Some(&date)))
}

/// [`check`] and [`token`] together, computed once per model type and process: instantiating
/// an FMU should not render and hash its whole description every time (parameter sweeps
/// instantiate thousands of times).
pub fn checked_token<M: Model>() -> Result<String, String> {
    use std::any::TypeId;
    use std::collections::BTreeMap;
    use std::sync::{Mutex, OnceLock};
    // Ordered, not hashed: no thread-local hash keys on the instantiation path (`crate::ffi`).
    type Cache = Mutex<BTreeMap<TypeId, Result<String, String>>>;
    static CACHE: OnceLock<Cache> = OnceLock::new();
    let cache = CACHE.get_or_init(Cache::default);
    let key = TypeId::of::<M>();
    if let Some(hit) = cache.lock().ok().and_then(|c| c.get(&key).cloned()) {
        return hit;
    }
    let value = check::<M>().map(|()| token::<M>());
    if let Ok(mut c) = cache.lock() {
        c.insert(key, value.clone());
    }
    value
}

/// Where the FMI 3.0-only variables (time, event indicators) of model `M` sit among the value
/// references.
pub fn fmi3_vars<M: Model>() -> Result<Fmi3Vars, String> {
    Fmi3Vars::new(&M::variables(), M::N_EVENT_INDICATORS)
}

/// The complete FMI 3.0 modelDescription.xml (after [`check`]); its `instantiationToken` is
/// the FMI 2.0 `guid`, so both descriptions name the same build of the declarations.
pub fn fmi3_xml<M: Model>() -> Result<String, String> {
    fmi3_xml_at::<M>(date::generation_time()?)
}

/// [`fmi3_xml`] with `generationDateAndTime` at `unix_secs`.
pub(crate) fn fmi3_xml_at<M: Model>(unix_secs: i64) -> Result<String, String> {
    check::<M>()?;
    let decl = Decl::<M>::of();
    let v3 = Fmi3Vars::new(&decl.vars, decl.n_event_indicators)?;
    let date = date::Civil::from_unix(unix_secs).iso8601();
    Ok(xml3::render(&decl, &v3, &token_of(&decl), &date))
}

/// The dependencies of the unknown `vr` of model `M` in `phase`, as the FMI 3.0 description
/// states them: `None` if `vr` is no unknown of that phase; else the value references and
/// whether the description lists them (`false`: the attribute is omitted, so the unknown may
/// depend on every known, which is the list returned).
pub fn fmi3_dependencies<M: Model>(vr: u32, phase: Phase) -> Option<(Vec<u32>, bool)> {
    let decl = Decl::<M>::of();
    let v3 = Fmi3Vars::new(&decl.vars, decl.n_event_indicators).ok()?;
    xml3::dependencies(&decl, &v3, vr, phase)
}

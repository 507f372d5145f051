//! A [`SystemFile`] written as an SSP 1.0 package: `SystemStructure.ssd` and, under
//! `resources/`, copies of its FMUs and CSV input files.
//!
//! Each component declares its outputs and the inputs the system drives (connected or fed from
//! a CSV file) as connectors; its parameters become an inline parameter set with the types of
//! the FMU's variables (Enumerations by item name). Reals are written in round-trip precision,
//! so the package runs bit for bit as the TOML.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use quick_xml::escape::escape;

use super::annotation::{self, Settings};
use super::ssv::{Typed, write_parameter_set};
use super::{NS_SSC, NS_SSD, NS_SSV, double_text};
use crate::cosim::SystemFile;
use crate::cosim::system::{InputSpec, split_port, value_text};
use crate::import::{Causality, Fmu, ModelDescription, Value, VariableType};

/// Writes `system` as the SSP package `out`.
pub fn write_ssp(system: &SystemFile, out: &Path) -> Result<(), String> {
    let name = out
        .file_stem()
        .map_or("system".into(), |s| s.to_string_lossy().into_owned());
    let mut resources = Resources::default();
    let mut descriptions: Vec<(String, ModelDescription)> = Vec::new();
    for f in &system.fmus {
        let src = system.resolve(&f.path);
        let fmu = Fmu::open(&src).map_err(|e| format!("{}: {e}", f.name))?;
        descriptions.push((resources.add(&src, &f.name), fmu.description().clone()));
    }
    let inputs: Vec<InputSpec> = system
        .inputs
        .iter()
        .map(|i| {
            let (component, _) = split_port(&i.to)?;
            Ok(InputSpec {
                csv: PathBuf::from(resources.add(&system.resolve(&i.csv), component)),
                ..i.clone()
            })
        })
        .collect::<Result<_, String>>()?;
    let driven: Vec<&str> = system
        .connections
        .iter()
        .map(|c| c.to.as_str())
        .chain(system.inputs.iter().map(|i| i.to.as_str()))
        .collect();

    let mut ssd = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssd:SystemStructureDescription xmlns:ssc=\"{NS_SSC}\" xmlns:ssd=\"{NS_SSD}\" xmlns:ssv=\"{NS_SSV}\" version=\"1.0\" name=\"{n}\" generationTool=\"elastic-fmu harness {v}\">\n  <ssd:System name=\"{n}\">\n    <ssd:Elements>\n",
        n = escape(name.as_str()),
        v = env!("CARGO_PKG_VERSION"),
    );
    for (f, (source, d)) in system.fmus.iter().zip(&descriptions) {
        component(&mut ssd, f, source, d, &driven)?;
    }
    ssd.push_str("    </ssd:Elements>\n");
    if !system.connections.is_empty() {
        ssd.push_str("    <ssd:Connections>\n");
        for c in &system.connections {
            let (a, x) = split_port(&c.from)?;
            let (b, y) = split_port(&c.to)?;
            let _ = writeln!(
                ssd,
                "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>",
                escape(a),
                escape(x),
                escape(b),
                escape(y)
            );
        }
        ssd.push_str("    </ssd:Connections>\n");
    }
    ssd.push_str("  </ssd:System>\n");
    let e = &system.experiment;
    let _ = writeln!(
        ssd,
        "  <ssd:DefaultExperiment startTime=\"{}\" stopTime=\"{}\">",
        double_text(e.start.unwrap_or(0.0)),
        double_text(e.stop)
    );
    let settings = Settings {
        step: Some(e.step),
        tolerance: e.tolerance,
        algorithm: e.algorithm,
        events: system
            .fmus
            .iter()
            .flat_map(|f| f.events.iter().map(|o| (f.name.clone(), o.clone())))
            .collect(),
        inputs,
        record: system.record.clone(),
    };
    ssd.push_str(&annotation::write(&settings, 4));
    ssd.push_str("  </ssd:DefaultExperiment>\n</ssd:SystemStructureDescription>\n");

    let mut files: Vec<(String, Vec<u8>)> = vec![("SystemStructure.ssd".into(), ssd.into_bytes())];
    for (entry, src) in &resources.entries {
        let bytes =
            std::fs::read(src).map_err(|e| format!("cannot read {}: {e}", src.display()))?;
        files.push((entry.clone(), bytes));
    }
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let refs: Vec<(&str, &[u8])> = files
        .iter()
        .map(|(n, b)| (n.as_str(), b.as_slice()))
        .collect();
    crate::c_fmu::write_zip(out, &refs)
}

/// Files copied into the package, by the path they came from.
#[derive(Default)]
struct Resources {
    /// (entry in the package, source file)
    entries: Vec<(String, PathBuf)>,
}

impl Resources {
    /// The package entry for `src`: `resources/<file name>`, prefixed with `owner` if another
    /// file of that name is there already.
    fn add(&mut self, src: &Path, owner: &str) -> String {
        if let Some((e, _)) = self.entries.iter().find(|(_, p)| p == src) {
            return e.clone();
        }
        let file = src
            .file_name()
            .map_or("file".into(), |f| f.to_string_lossy().into_owned());
        let mut entry = format!("resources/{file}");
        while self.entries.iter().any(|(e, _)| *e == entry) {
            entry = format!("resources/{owner}_{}", &entry["resources/".len()..]);
        }
        self.entries.push((entry.clone(), src.to_path_buf()));
        entry
    }
}

/// One `<ssd:Component>`.
fn component(
    ssd: &mut String,
    f: &crate::cosim::system::FmuSpec,
    source: &str,
    d: &ModelDescription,
    driven: &[&str],
) -> Result<(), String> {
    let _ = writeln!(
        ssd,
        "      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"{}\" implementation=\"CoSimulation\">",
        escape(f.name.as_str()),
        escape(source)
    );
    let prefix = format!("{}.", f.name);
    let connectors: Vec<_> = d
        .variables
        .iter()
        .filter(|v| v.ty != VariableType::String)
        .filter(|v| match v.causality {
            Causality::Output => true,
            Causality::Input => driven.contains(&format!("{prefix}{}", v.name).as_str()),
            _ => false,
        })
        .collect();
    for port in driven.iter().filter_map(|p| p.strip_prefix(&prefix)) {
        if !connectors.iter().any(|v| v.name == port) {
            return Err(format!(
                "'{}{port}' is driven but is not an input of {}",
                prefix, d.model_name
            ));
        }
    }
    if !connectors.is_empty() {
        ssd.push_str("        <ssd:Connectors>\n");
        for v in connectors {
            let kind = if v.causality == Causality::Input {
                "input"
            } else {
                "output"
            };
            let ty = match v.ty {
                VariableType::Real => "<ssc:Real/>",
                VariableType::Integer => "<ssc:Integer/>",
                VariableType::Boolean => "<ssc:Boolean/>",
                // An ssc:Enumeration would need the SSD's own enumeration definitions.
                VariableType::Enumeration | VariableType::String => "",
            };
            let _ = writeln!(
                ssd,
                "          <ssd:Connector name=\"{}\" kind=\"{kind}\">{ty}</ssd:Connector>",
                escape(v.name.as_str())
            );
        }
        ssd.push_str("        </ssd:Connectors>\n");
    }
    if !f.parameters.is_empty() {
        let values = typed_parameters(&f.name, &f.parameters, d)?;
        ssd.push_str(
            "        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            <ssd:ParameterValues>\n",
        );
        ssd.push_str(&write_parameter_set(
            &format!("{}.parameters", f.name),
            &values,
            14,
        ));
        ssd.push_str(
            "            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n        </ssd:ParameterBindings>\n",
        );
    }
    ssd.push_str("      </ssd:Component>\n");
    Ok(())
}

/// The TOML parameters with the types of the FMU's variables.
fn typed_parameters(
    instance: &str,
    parameters: &BTreeMap<String, toml::Value>,
    d: &ModelDescription,
) -> Result<Vec<(String, Typed)>, String> {
    let mut out = Vec::new();
    for (name, value) in parameters {
        let v = d.variable(name).ok_or_else(|| {
            format!(
                "{instance}.{name}: model {} has no such variable",
                d.model_name
            )
        })?;
        let text = value_text(name, value)?;
        let parsed = d
            .parse_value(v, &text)
            .map_err(|e| format!("{instance}.{name}: {e}"))?;
        let typed = match (parsed, v.ty) {
            (Value::Integer(i), VariableType::Enumeration) => {
                let item = v
                    .declared_type
                    .as_deref()
                    .and_then(|t| d.simple_type(t))
                    .and_then(|t| t.items.iter().find(|x| x.value == i));
                match item {
                    Some(item) => Typed::Enumeration(item.name.clone()),
                    None => Typed::Integer(i.into()),
                }
            }
            (Value::Real(x), _) => Typed::Real(x),
            (Value::Integer(i), _) => Typed::Integer(i.into()),
            (Value::Boolean(b), _) => Typed::Boolean(b),
            (Value::String(s), _) => Typed::String(s),
        };
        out.push((name.clone(), typed));
    }
    Ok(out)
}

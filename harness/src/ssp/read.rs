//! An SSD (alone or in a `.ssp`) read into the [`SystemFile`] the master runs.
//!
//! Supported: one system of FMU components (Co-Simulation), their connectors, connections from
//! an output to an input, parameter bindings (inline `ssv:ParameterSet`s and `.ssv` files, with
//! `prefix`, on the components and on the system with `component.variable` names; later
//! bindings and system bindings take precedence), the DefaultExperiment and this harness's
//! annotation ([`super::annotation`]). Anything that would change the results and is not
//! supported (nested systems, transformations, parameter mappings, connections to the system's
//! own connectors) is an error rather than ignored.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::xml::{self, Element};
use super::{Loaded, NS_SSD, NS_SSV, Overrides, annotation, ssv};
use crate::cosim::SystemFile;
use crate::cosim::system::{ConnectionSpec, Experiment, FmuSpec};
use crate::import::ImportError;
use crate::import::archive::ExtractedDir;

const FMU_TYPE: &str = "application/x-fmu-sharedlibrary";
const PARAMETER_SET_TYPE: &str = "application/x-ssp-parameter-set";

/// Reads a `.ssp` package: unpacked into a temporary directory that lives as long as the system.
pub fn read_ssp(path: &Path, overrides: Overrides) -> Result<Loaded, String> {
    let dir = ExtractedDir::unpack_archive(path, "SSP package").map_err(|e| match e {
        ImportError::Archive { path, message } => {
            format!(
                "{} is not a valid SSP package (zip): {message}",
                path.display()
            )
        }
        other => other.to_string(),
    })?;
    let ssd = dir.path().join("SystemStructure.ssd");
    let text = std::fs::read_to_string(&ssd).map_err(|e| {
        format!(
            "{}: cannot read SystemStructure.ssd at the package's root: {e}",
            path.display()
        )
    })?;
    let mut loaded =
        parse_ssd(&text, dir.path(), overrides).map_err(|e| format!("{}: {e}", path.display()))?;
    loaded.system.unpacked = Some(Arc::new(dir));
    Ok(loaded)
}

/// Reads a bare `.ssd`; the FMUs and parameter files it names are relative to its directory.
pub fn read_ssd(path: &Path, overrides: Overrides) -> Result<Loaded, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let base = path.parent().unwrap_or(Path::new("."));
    parse_ssd(&text, base, overrides).map_err(|e| format!("{}: {e}", path.display()))
}

/// One component as the connections see it.
struct Component<'a> {
    element: &'a Element,
    name: &'a str,
    /// (name, kind) of each declared connector.
    connectors: Vec<(&'a str, &'a str)>,
}

impl Component<'_> {
    fn kind(&self, connector: &str) -> Option<&str> {
        self.connectors
            .iter()
            .find(|(n, _)| *n == connector)
            .map(|(_, k)| *k)
    }
}

/// Parses SSD text; relative paths are resolved against `base_dir`.
pub fn parse_ssd(text: &str, base_dir: &Path, overrides: Overrides) -> Result<Loaded, String> {
    let root = xml::parse(text)?;
    if !root.is(NS_SSD, "SystemStructureDescription") {
        return Err(format!(
            "the root element <{}> (namespace {}) is not an SSP 1.0 SystemStructureDescription ({NS_SSD})",
            root.name,
            root.namespace.as_deref().unwrap_or("none")
        ));
    }
    let version = root.required("version")?;
    if !version.starts_with("1.") {
        return Err(format!("SSD version {version}: only SSP 1.0 is read"));
    }
    let system = root
        .child(NS_SSD, "System")
        .ok_or_else(|| format!("{} has no <System>", root.describe()))?;
    let mut warnings = Vec::new();

    let components = components(system)?;
    let connections = connections(system, &components)?;

    let experiment_el = root.child(NS_SSD, "DefaultExperiment");
    let settings = annotation::read(experiment_el.and_then(|d| d.child(NS_SSD, "Annotations")))?
        .unwrap_or_default();
    let time = |attr: &str| -> Result<Option<f64>, String> {
        experiment_el
            .and_then(|d| d.attr(attr).map(|t| (d, t)))
            .map(|(d, t)| {
                super::parse_double(t)
                    .ok_or_else(|| format!("{}: {attr} = '{t}' is not a number", d.describe()))
            })
            .transpose()
    };
    let start = time("startTime")?;
    let stop = overrides
        .stop
        .or(time("stopTime")?)
        .ok_or("no stop time: the SSD has no DefaultExperiment stopTime (give --stop)")?;
    let step = overrides.step.or(settings.step).ok_or_else(|| {
        format!(
            "no communication step: the SSD has no {} annotation with a step (give --step)",
            super::ANNOTATION_TYPE
        )
    })?;

    let mut fmus = Vec::new();
    for c in &components {
        let mut parameters = BTreeMap::new();
        for (name, value) in bindings(c.element, base_dir)? {
            parameters.insert(name, value);
        }
        fmus.push(FmuSpec {
            name: c.name.to_string(),
            path: resource_path(c.element)?,
            parameters,
            events: Vec::new(),
        });
    }
    // System bindings name `component.variable` and take precedence over the components'.
    for (name, value) in bindings(system, base_dir)? {
        let target = name
            .split_once('.')
            .and_then(|(c, v)| fmus.iter_mut().find(|f| f.name == c).map(|f| (f, v)));
        match target {
            Some((f, v)) => {
                f.parameters.insert(v.to_string(), value);
            }
            None => warnings.push(format!(
                "system parameter '{name}' names no component; ignored"
            )),
        }
    }
    for (component, output) in &settings.events {
        let f = fmus
            .iter_mut()
            .find(|f| &f.name == component)
            .ok_or_else(|| {
                format!("the {} annotation names an unknown component '{component}' for event output '{output}'", super::ANNOTATION_TYPE)
            })?;
        f.events.push(output.clone());
    }
    for i in &settings.inputs {
        let (component, _) = i.to.split_once('.').unwrap_or((&i.to, ""));
        if !components.iter().any(|c| c.name == component) {
            return Err(format!(
                "the {} annotation feeds '{}' from {}: no component '{component}'",
                super::ANNOTATION_TYPE,
                i.to,
                i.csv.display()
            ));
        }
    }
    for c in &components {
        for (name, kind) in &c.connectors {
            let port = format!("{}.{name}", c.name);
            if *kind == "input"
                && !connections.iter().any(|k| k.to == port)
                && !settings.inputs.iter().any(|i| i.to == port)
            {
                warnings.push(format!(
                    "input '{port}' is not connected; it keeps its start value"
                ));
            }
        }
    }
    let system = SystemFile {
        experiment: Experiment {
            start,
            stop,
            step,
            tolerance: settings.tolerance,
            algorithm: settings.algorithm,
        },
        fmus,
        connections,
        inputs: settings.inputs,
        record: settings.record,
        base_dir: base_dir.to_path_buf(),
        unpacked: None,
    };
    Ok(Loaded { system, warnings })
}

/// The FMU components of `system`, checked.
fn components(system: &Element) -> Result<Vec<Component<'_>>, String> {
    let mut out: Vec<Component> = Vec::new();
    let elements = system
        .child(NS_SSD, "Elements")
        .map_or(&[][..], |e| &e.children);
    for el in elements {
        if !el.is(NS_SSD, "Component") {
            return Err(format!(
                "{}: only FMU components are supported in a system (no nested systems or signal dictionaries)",
                el.describe()
            ));
        }
        let name = el.required("name")?;
        if name.is_empty() || name.contains('.') {
            return Err(format!(
                "{}: component names must be non-empty without '.'",
                el.describe()
            ));
        }
        if out.iter().any(|c| c.name == name) {
            return Err(format!(
                "{}: a second component named '{name}'",
                el.describe()
            ));
        }
        let ty = el.attr("type").unwrap_or(FMU_TYPE);
        if ty != FMU_TYPE {
            return Err(format!(
                "{}: type '{ty}' is not an FMU ({FMU_TYPE})",
                el.describe()
            ));
        }
        if el.attr("implementation") == Some("ModelExchange") {
            return Err(format!(
                "{}: implementation ModelExchange: the harness co-simulates (CoSimulation or any)",
                el.describe()
            ));
        }
        let mut connectors = Vec::new();
        for k in el
            .child(NS_SSD, "Connectors")
            .map(|c| c.children(NS_SSD, "Connector").collect::<Vec<_>>())
            .unwrap_or_default()
        {
            let n = k.required("name")?;
            if connectors.iter().any(|(m, _)| *m == n) {
                return Err(format!(
                    "{}: component '{name}' declares connector '{n}' twice",
                    k.describe()
                ));
            }
            connectors.push((n, k.required("kind")?));
        }
        out.push(Component {
            element: el,
            name,
            connectors,
        });
    }
    if out.is_empty() {
        return Err(format!("{} has no components", system.describe()));
    }
    Ok(out)
}

/// The connections of `system` as `from` output, `to` input, checked against the components.
fn connections(system: &Element, components: &[Component]) -> Result<Vec<ConnectionSpec>, String> {
    let mut out = Vec::new();
    let Some(list) = system.child(NS_SSD, "Connections") else {
        return Ok(out);
    };
    for c in list.children(NS_SSD, "Connection") {
        let what = format!("<Connection> (line {})", c.line);
        if let Some(t) = c
            .children
            .iter()
            .find(|x| !x.is(NS_SSD, "ConnectionGeometry") && !x.is(NS_SSD, "Annotations"))
        {
            return Err(format!(
                "{what}: <{}> is not supported (connections copy values unchanged)",
                t.name
            ));
        }
        let start = endpoint(c, &what, components, "startElement", "startConnector")?;
        let end = endpoint(c, &what, components, "endElement", "endConnector")?;
        let (from, to) = match (start.1, end.1) {
            ("output", "input") => (start.0, end.0),
            ("input", "output") => (end.0, start.0),
            (a, b) => {
                return Err(format!(
                    "{what} connects {a} '{}' to {b} '{}': a connection joins an output to an input",
                    start.0, end.0
                ));
            }
        };
        out.push(ConnectionSpec { from, to });
    }
    Ok(out)
}

/// `component.connector` and the connector's kind at one end of a connection.
fn endpoint<'a>(
    c: &Element,
    what: &str,
    components: &'a [Component],
    element_attr: &str,
    connector_attr: &str,
) -> Result<(String, &'a str), String> {
    let connector = c.required(connector_attr)?;
    let Some(element) = c.attr(element_attr) else {
        return Err(format!(
            "{what}: {connector_attr} '{connector}' is a connector of the system itself; only connections between components are supported"
        ));
    };
    let comp = components
        .iter()
        .find(|k| k.name == element)
        .ok_or_else(|| {
            format!("{what}: {element_attr} '{element}' is not a component of the system")
        })?;
    let kind = comp.kind(connector).ok_or_else(|| {
        format!("{what}: component '{element}' has no connector '{connector}' ({connector_attr})")
    })?;
    Ok((format!("{element}.{connector}"), kind))
}

/// The component's FMU as a path relative to the SSD (a relative URI).
fn resource_path(el: &Element) -> Result<PathBuf, String> {
    let source = el.required("source")?;
    let scheme = source
        .split_once(':')
        .is_some_and(|(s, _)| !s.is_empty() && !s.contains('/'));
    if scheme {
        return Err(format!(
            "{}: source '{source}' is not a relative URI (an FMU inside the package or next to the SSD)",
            el.describe()
        ));
    }
    Ok(PathBuf::from(source))
}

/// The parameter values bound to `el` (a component or the system), in binding order.
fn bindings(el: &Element, base_dir: &Path) -> Result<Vec<(String, toml::Value)>, String> {
    let mut out = Vec::new();
    let Some(list) = el.child(NS_SSD, "ParameterBindings") else {
        return Ok(out);
    };
    for b in list.children(NS_SSD, "ParameterBinding") {
        let what = format!("<ParameterBinding> (line {}) of {}", b.line, el.describe());
        let ty = b.attr("type").unwrap_or(PARAMETER_SET_TYPE);
        if ty != PARAMETER_SET_TYPE {
            return Err(format!("{what}: type '{ty}' is not {PARAMETER_SET_TYPE}"));
        }
        if b.child(NS_SSD, "ParameterMapping").is_some() {
            return Err(format!("{what}: parameter mappings are not supported"));
        }
        if b.attr("sourceBase") == Some("component") {
            return Err(format!(
                "{what}: sourceBase=\"component\" (a parameter file inside the FMU) is not supported"
            ));
        }
        let inline = b
            .child(NS_SSD, "ParameterValues")
            .and_then(|v| v.child(NS_SSV, "ParameterSet"));
        let values = match (b.attr("source"), inline) {
            (Some(_), Some(_)) => {
                return Err(format!("{what}: both a source and inline ParameterValues"));
            }
            (Some(source), None) => {
                let path = base_dir.join(source);
                let text = std::fs::read_to_string(&path)
                    .map_err(|e| format!("{what}: cannot read {source}: {e}"))?;
                xml::parse(&text)
                    .and_then(|set| ssv::parameters(&set))
                    .map_err(|e| format!("{source}: {e}"))?
            }
            (None, Some(set)) => ssv::parameters(set)?,
            (None, None) => Vec::new(),
        };
        let prefix = b.attr("prefix").unwrap_or("");
        out.extend(values.into_iter().map(|(n, v)| (format!("{prefix}{n}"), v)));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::super::{NS_SSC, NS_SSV};
    use super::*;

    /// An SSD with components `a` (input u, output y) and `b` (input u, output y, parameter k),
    /// the given extra elements, connections and annotation body.
    fn ssd(elements: &str, connections: &str, master: &str) -> String {
        format!(
            r#"<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="{NS_SSD}" xmlns:ssc="{NS_SSC}" xmlns:ssv="{NS_SSV}" version="1.0" name="s">
  <ssd:System name="s">
    <ssd:Elements>
      <ssd:Component name="a" source="resources/A.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="p">
                <ssv:Parameters>
                  <ssv:Parameter name="k"><ssv:Real value="2.5"/></ssv:Parameter>
                  <ssv:Parameter name="n"><ssv:Integer value="3"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="b" source="resources/B.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"/>
          <ssd:Connector name="y" kind="output"/>
          <ssd:Connector name="k" kind="parameter"/>
        </ssd:Connectors>
      </ssd:Component>
      {elements}
    </ssd:Elements>
    <ssd:Connections>
      {connections}
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0.5" stopTime="2.0">
    <ssd:Annotations>
      <ssc:Annotation type="org.other.tool"><x:y xmlns:x="urn:x" step="99"/></ssc:Annotation>
      <ssc:Annotation type="org.elastic-fmu.cosim">
        <c:Master xmlns:c="urn:org.elastic-fmu:cosim" step="0.125" tolerance="1e-9" algorithm="gauss-seidel">{master}</c:Master>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>"#
        )
    }

    const A_TO_B: &str =
        r#"<ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>"#;

    fn parse(text: &str) -> Result<Loaded, String> {
        parse_ssd(text, Path::new("/pkg"), Overrides::default())
    }

    #[test]
    fn a_system_reads_into_the_master_s_system() {
        let l = parse(&ssd(
            "",
            A_TO_B,
            r#"<c:Event component="b" output="y"/><c:Record><c:Variable name="b.y"/></c:Record>"#,
        ))
        .unwrap();
        let s = &l.system;
        assert_eq!(s.experiment.start, Some(0.5));
        assert_eq!(s.experiment.stop, 2.0);
        assert_eq!(s.experiment.step, 0.125);
        assert_eq!(s.experiment.tolerance, Some(1e-9));
        assert_eq!(s.experiment.algorithm, crate::cosim::Algorithm::GaussSeidel);
        assert_eq!(s.fmus.len(), 2);
        assert_eq!(
            s.resolve(&s.fmus[0].path),
            Path::new("/pkg/resources/A.fmu")
        );
        assert_eq!(s.fmus[0].parameters["k"].as_float(), Some(2.5));
        assert_eq!(s.fmus[0].parameters["n"].as_integer(), Some(3));
        assert_eq!(s.fmus[1].events, ["y"]);
        assert_eq!(s.connections.len(), 1);
        assert_eq!(
            (s.connections[0].from.as_str(), s.connections[0].to.as_str()),
            ("a.y", "b.u")
        );
        assert_eq!(s.record.as_deref(), Some(&["b.y".to_string()][..]));
        // a.u is declared but nothing drives it.
        assert_eq!(l.warnings.len(), 1, "{:?}", l.warnings);
        assert!(l.warnings[0].contains("'a.u'") && l.warnings[0].contains("start value"));
    }

    /// The system with the one connection `a.x -> b.y` (element.connector on each side).
    fn connected(from: &str, to: &str) -> Result<Loaded, String> {
        let (a, x) = from.split_once('.').unwrap();
        let (b, y) = to.split_once('.').unwrap();
        let c = format!(
            r#"<ssd:Connection startElement="{a}" startConnector="{x}" endElement="{b}" endConnector="{y}"/>"#
        );
        parse(&ssd("", &c, ""))
    }

    #[test]
    fn a_connection_written_input_first_is_read_output_to_input() {
        let l = connected("b.u", "a.y").unwrap();
        let c = &l.system.connections[0];
        assert_eq!((c.from.as_str(), c.to.as_str()), ("a.y", "b.u"));
    }

    #[test]
    fn an_unknown_component_or_connector_is_named() {
        let e = connected("c.y", "b.u").unwrap_err();
        assert!(e.contains("startElement 'c' is not a component"), "{e}");
        assert!(e.contains("line"), "{e}");
        let e = connected("a.y", "b.v").unwrap_err();
        assert!(
            e.contains("component 'b' has no connector 'v' (endConnector)"),
            "{e}"
        );
    }

    #[test]
    fn output_to_output_and_parameter_connections_are_rejected() {
        let e = connected("a.y", "b.y").unwrap_err();
        assert!(e.contains("connects output 'a.y' to output 'b.y'"), "{e}");
        let e = connected("a.y", "b.k").unwrap_err();
        assert!(e.contains("to parameter 'b.k'"), "{e}");
    }

    #[test]
    fn what_would_change_the_results_unseen_is_an_error() {
        let transformed = r#"<ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"><ssc:LinearTransformation factor="2"/></ssd:Connection>"#;
        assert!(
            parse(&ssd("", transformed, ""))
                .unwrap_err()
                .contains("LinearTransformation")
        );
        let nested = r#"<ssd:System name="inner"/>"#;
        let e = parse(&ssd(nested, A_TO_B, "")).unwrap_err();
        assert!(e.contains("name=\"inner\"") && e.contains("nested"), "{e}");
        let to_system = r#"<ssd:Connection startConnector="x" endElement="b" endConnector="u"/>"#;
        assert!(
            parse(&ssd("", to_system, ""))
                .unwrap_err()
                .contains("system itself")
        );
        let twice = r#"<ssd:Component name="a" source="resources/A.fmu"/>"#;
        assert!(
            parse(&ssd(twice, A_TO_B, ""))
                .unwrap_err()
                .contains("second component")
        );
        let me = r#"<ssd:Component name="m" source="m.fmu" implementation="ModelExchange"/>"#;
        assert!(
            parse(&ssd(me, A_TO_B, ""))
                .unwrap_err()
                .contains("ModelExchange")
        );
        let remote = r#"<ssd:Component name="r" source="https://example.org/r.fmu"/>"#;
        assert!(
            parse(&ssd(remote, A_TO_B, ""))
                .unwrap_err()
                .contains("relative URI")
        );
    }

    #[test]
    fn the_step_comes_from_the_annotation_or_the_command_line() {
        let text = ssd("", A_TO_B, "").replace(r#" step="0.125""#, "");
        let e = parse(&text).unwrap_err();
        assert!(
            e.contains("no communication step") && e.contains("--step"),
            "{e}"
        );
        let over = Overrides {
            step: Some(0.25),
            stop: Some(3.0),
        };
        let s = parse_ssd(&text, Path::new("."), over).unwrap().system;
        assert_eq!((s.experiment.step, s.experiment.stop), (0.25, 3.0));
        let bad = ssd("", A_TO_B, "").replace("gauss-seidel", "newton");
        assert!(parse(&bad).unwrap_err().contains("'newton'"));
    }

    #[test]
    fn ssp_2_and_other_documents_are_refused() {
        let v2 = ssd("", A_TO_B, "").replace(
            "SSP1/SystemStructureDescription",
            "SSP2/SystemStructureDescription",
        );
        assert!(parse(&v2).unwrap_err().contains("SSP 1.0"));
        assert!(
            parse("<fmiModelDescription/>")
                .unwrap_err()
                .contains("fmiModelDescription")
        );
    }

    #[test]
    fn ssv_files_prefixes_and_system_bindings_apply_in_precedence_order() {
        let dir = std::env::temp_dir().join(format!("harness-ssp-read-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("params")).unwrap();
        std::fs::write(
            dir.join("params/b.ssv"),
            format!(
                r#"<ssv:ParameterSet xmlns:ssv="{NS_SSV}" version="1.0" name="b"><ssv:Parameters>
                <ssv:Parameter name="k"><ssv:Real value="7"/></ssv:Parameter>
                <ssv:Parameter name="on"><ssv:Boolean value="false"/></ssv:Parameter>
                <ssv:Parameter name="mode"><ssv:Enumeration value="fast"/></ssv:Parameter>
                </ssv:Parameters></ssv:ParameterSet>"#
            ),
        )
        .unwrap();
        // The system binds b's file with prefix "b." and then overrides a.k inline; a's own
        // binding (k = 2.5) is lower in the hierarchy and loses.
        let system_bindings = r#"<ssd:ParameterBindings>
              <ssd:ParameterBinding source="params/b.ssv" prefix="b."/>
              <ssd:ParameterBinding><ssd:ParameterValues>
                <ssv:ParameterSet version="1.0" name="s"><ssv:Parameters>
                  <ssv:Parameter name="a.k"><ssv:Real value="4.5"/></ssv:Parameter>
                  <ssv:Parameter name="nobody.k"><ssv:Real value="1"/></ssv:Parameter>
                </ssv:Parameters></ssv:ParameterSet>
              </ssd:ParameterValues></ssd:ParameterBinding>
            </ssd:ParameterBindings>
            <ssd:Elements>"#;
        let text = ssd("", A_TO_B, "").replacen("<ssd:Elements>", system_bindings, 1);
        let l = parse_ssd(&text, &dir, Overrides::default()).unwrap();
        let (a, b) = (&l.system.fmus[0].parameters, &l.system.fmus[1].parameters);
        assert_eq!(a["k"].as_float(), Some(4.5));
        assert_eq!(a["n"].as_integer(), Some(3));
        assert_eq!(b["k"].as_float(), Some(7.0));
        assert_eq!(b["on"].as_bool(), Some(false));
        assert_eq!(b["mode"].as_str(), Some("fast"));
        assert!(
            l.warnings.iter().any(|w| w.contains("'nobody.k'")),
            "{:?}",
            l.warnings
        );
        let missing = text.replace("params/b.ssv", "params/none.ssv");
        let e = parse_ssd(&missing, &dir, Overrides::default()).unwrap_err();
        assert!(e.contains("params/none.ssv"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

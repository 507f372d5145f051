//! The harness's vendor annotation of an SSD ([`ANNOTATION_TYPE`]), in the DefaultExperiment:
//! what the master needs beyond SSP 1.0's start and stop times.
//!
//! ```xml
//! <ssc:Annotation type="org.elastic-fmu.cosim">
//!   <cosim:Master xmlns:cosim="urn:org.elastic-fmu:cosim" step="0.01" tolerance="1e-9" algorithm="jacobi">
//!     <cosim:Event component="excitation" output="nextSwitchTime"/>
//!     <cosim:Input component="joint" connector="load" source="resources/load.csv" column="load" interpolation="hold"/>
//!     <cosim:Record><cosim:Variable name="joint.q"/></cosim:Record>
//!   </cosim:Master>
//! </ssc:Annotation>
//! ```

use std::fmt::Write as _;
use std::path::PathBuf;

use quick_xml::escape::escape;

use super::xml::Element;
use super::{ANNOTATION_TYPE, NS_COSIM, NS_SSC, double_text, parse_double};
use crate::cosim::Algorithm;
use crate::cosim::system::{InputSpec, Interpolation};

/// The master's settings as the annotation holds them.
#[derive(Debug, Clone, Default)]
pub struct Settings {
    pub step: Option<f64>,
    pub tolerance: Option<f64>,
    pub algorithm: Algorithm,
    /// (component, output) pairs announcing event instants.
    pub events: Vec<(String, String)>,
    /// CSV inputs; `csv` is relative to the SSD.
    pub inputs: Vec<InputSpec>,
    pub record: Option<Vec<String>>,
}

/// The settings in `annotations` (an `ssd:Annotations` element), if it has this harness's.
pub fn read(annotations: Option<&Element>) -> Result<Option<Settings>, String> {
    let Some(ours) = annotations.and_then(|a| {
        a.children(NS_SSC, "Annotation")
            .find(|x| x.attr("type") == Some(ANNOTATION_TYPE))
    }) else {
        return Ok(None);
    };
    let master = ours.child(NS_COSIM, "Master").ok_or_else(|| {
        format!(
            "the {ANNOTATION_TYPE} annotation (line {}) has no <Master> in {NS_COSIM}",
            ours.line
        )
    })?;
    let number = |attr: &str| -> Result<Option<f64>, String> {
        master
            .attr(attr)
            .map(|t| {
                parse_double(t)
                    .ok_or_else(|| format!("{}: {attr} = '{t}' is not a number", master.describe()))
            })
            .transpose()
    };
    let algorithm = match master.attr("algorithm") {
        None => Algorithm::default(),
        Some(a) => Algorithm::from_name(a).ok_or_else(|| {
            format!(
                "{}: algorithm '{a}' is neither 'jacobi' nor 'gauss-seidel'",
                master.describe()
            )
        })?,
    };
    let mut settings = Settings {
        step: number("step")?,
        tolerance: number("tolerance")?,
        algorithm,
        ..Settings::default()
    };
    for e in master.children(NS_COSIM, "Event") {
        settings.events.push((
            e.required("component")?.into(),
            e.required("output")?.into(),
        ));
    }
    for i in master.children(NS_COSIM, "Input") {
        let interpolation = match i.attr("interpolation") {
            None => Interpolation::default(),
            Some(t) => Interpolation::from_name(t).ok_or_else(|| {
                format!(
                    "{}: interpolation '{t}' is neither 'linear' nor 'hold'",
                    i.describe()
                )
            })?,
        };
        settings.inputs.push(InputSpec {
            to: format!("{}.{}", i.required("component")?, i.required("connector")?),
            csv: PathBuf::from(i.required("source")?),
            column: i.attr("column").map(str::to_string),
            interpolation,
        });
    }
    if let Some(r) = master.child(NS_COSIM, "Record") {
        let mut names = Vec::new();
        for v in r.children(NS_COSIM, "Variable") {
            names.push(v.required("name")?.to_string());
        }
        settings.record = Some(names);
    }
    Ok(Some(settings))
}

/// The `ssd:Annotations` element holding `settings` (CSV paths as written into the package),
/// indented by `indent` spaces.
pub fn write(settings: &Settings, indent: usize) -> String {
    let pad = " ".repeat(indent);
    let mut s = format!(
        "{pad}<ssd:Annotations>\n{pad}  <ssc:Annotation type=\"{ANNOTATION_TYPE}\">\n{pad}    <cosim:Master xmlns:cosim=\"{NS_COSIM}\""
    );
    if let Some(h) = settings.step {
        let _ = write!(s, " step=\"{}\"", double_text(h));
    }
    if let Some(t) = settings.tolerance {
        let _ = write!(s, " tolerance=\"{}\"", double_text(t));
    }
    let _ = writeln!(s, " algorithm=\"{}\">", settings.algorithm.name());
    let inner = format!("{pad}      ");
    for (c, o) in &settings.events {
        let _ = writeln!(
            s,
            "{inner}<cosim:Event component=\"{}\" output=\"{}\"/>",
            escape(c.as_str()),
            escape(o.as_str())
        );
    }
    for spec in &settings.inputs {
        let (component, connector) = spec.to.split_once('.').unwrap_or((&spec.to, ""));
        let _ = write!(
            s,
            "{inner}<cosim:Input component=\"{}\" connector=\"{}\" source=\"{}\"",
            escape(component),
            escape(connector),
            escape(spec.csv.to_string_lossy())
        );
        if let Some(col) = &spec.column {
            let _ = write!(s, " column=\"{}\"", escape(col.as_str()));
        }
        let _ = writeln!(s, " interpolation=\"{}\"/>", spec.interpolation.name());
    }
    if let Some(record) = &settings.record {
        let _ = writeln!(s, "{inner}<cosim:Record>");
        for v in record {
            let _ = writeln!(
                s,
                "{inner}  <cosim:Variable name=\"{}\"/>",
                escape(v.as_str())
            );
        }
        let _ = writeln!(s, "{inner}</cosim:Record>");
    }
    let _ = write!(
        s,
        "{pad}    </cosim:Master>\n{pad}  </ssc:Annotation>\n{pad}</ssd:Annotations>\n"
    );
    s
}

//! The indenting XML writer both modelDescription.xml versions are rendered with, and the
//! elements FMI 2.0 and 3.0 write alike (units, log categories, default experiment, enumeration
//! items).
//!
//! A small writer rather than serde: the element order, the attribute order and the number
//! formats are then exactly what the schema and a human reader expect, and rendering cannot
//! fail (so the token can be computed from it anywhere).

use super::values::real;
use super::{Decl, GENERATION_TOOL, names, text::escape};
use crate::log::Category;
use crate::model::ModelInfo;

/// An element's attributes in the order they are written.
#[derive(Default)]
pub(super) struct Attrs(Vec<(&'static str, String)>);

impl Attrs {
    pub fn set(mut self, key: &'static str, value: impl ToString) -> Self {
        self.0.push((key, value.to_string()));
        self
    }
    pub fn opt(self, key: &'static str, value: Option<impl ToString>) -> Self {
        match value {
            Some(v) => self.set(key, v),
            None => self,
        }
    }
    /// Sets `key` unless `value` is empty (optional text attributes).
    pub fn text(self, key: &'static str, value: &str) -> Self {
        self.opt(key, (!value.is_empty()).then_some(value))
    }
}

/// Lines longer than this put each attribute on its own line.
const WRAP: usize = 100;

/// One element per line, attributes in the given order, two spaces per level.
pub(super) struct Writer {
    out: String,
    depth: usize,
}

impl Writer {
    /// A document with its XML declaration.
    pub fn new() -> Self {
        Writer {
            out: String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"),
            depth: 0,
        }
    }
    pub fn finish(self) -> String {
        self.out
    }
    fn tag(&mut self, name: &str, attrs: &Attrs, close: &str) {
        let indent = "  ".repeat(self.depth);
        let one_line: String = attrs
            .0
            .iter()
            .map(|(k, v)| format!(" {k}=\"{}\"", escape(v)))
            .collect();
        if indent.len() + name.len() + one_line.len() + 3 <= WRAP || attrs.0.len() < 2 {
            self.out += &format!("{indent}<{name}{one_line}{close}\n");
        } else {
            self.out += &format!("{indent}<{name}");
            for (k, v) in &attrs.0 {
                self.out += &format!("\n{indent}    {k}=\"{}\"", escape(v));
            }
            self.out += &format!("{close}\n");
        }
    }
    pub fn open(&mut self, name: &str, attrs: Attrs) {
        self.tag(name, &attrs, ">");
        self.depth += 1;
    }
    pub fn empty(&mut self, name: &str, attrs: Attrs) {
        self.tag(name, &attrs, "/>");
    }
    pub fn close(&mut self, name: &str) {
        self.depth = self.depth.saturating_sub(1);
        self.out += &format!("{}</{name}>\n", "  ".repeat(self.depth));
    }
    pub fn comment(&mut self, text: &str) {
        // "--" is not allowed inside a comment.
        let text = escape(text).replace("--", "- -");
        self.out += &format!("{}<!-- {text} -->\n", "  ".repeat(self.depth));
    }
}

/// The attributes of `<fmiModelDescription>` both versions write, in schema order; `token` is
/// the attribute of the instantiation token (`guid` in FMI 2.0) and its value, left out with
/// `date` when `None` (the form the token is hashed from).
pub(super) fn root_attrs<M>(
    decl: &Decl<M>,
    fmi_version: &str,
    token: (&'static str, Option<&str>),
    date: Option<&str>,
) -> Attrs {
    let info = &decl.info;
    Attrs::default()
        .set("fmiVersion", fmi_version)
        .set("modelName", info.name)
        .opt(token.0, token.1)
        .text("description", info.description)
        .text("author", info.author)
        .text("version", info.version)
        .set("generationTool", GENERATION_TOOL)
        .opt("generationDateAndTime", date)
        .set(
            "variableNamingConvention",
            names::convention(decl.vars.iter().map(|v| v.name)),
        )
}

/// `<UnitDefinitions>` of the units the variables use (none: no element).
pub(super) fn unit_definitions<M>(w: &mut Writer, decl: &Decl<M>) {
    let used = decl.units();
    if used.is_empty() {
        return;
    }
    w.open("UnitDefinitions", Attrs::default());
    for unit in used {
        w.open("Unit", Attrs::default().set("name", unit.symbol));
        let mut base = Attrs::default();
        for (key, exponent) in unit.exponents() {
            if exponent != 0 {
                base = base.set(key, exponent);
            }
        }
        if unit.factor != 1.0 {
            base = base.set("factor", real(unit.factor));
        }
        w.empty("BaseUnit", base);
        w.close("Unit");
    }
    w.close("UnitDefinitions");
}

/// `<TypeDefinitions>` with each enumeration type the declarations use, its `<Item>`s inside
/// `elements` (FMI 2.0 `SimpleType` and `Enumeration`, FMI 3.0 `EnumerationType`), the outer
/// one named and described.
pub(super) fn type_definitions<M>(w: &mut Writer, decl: &Decl<M>, elements: &[&'static str]) {
    let types = decl.enum_types();
    if types.is_empty() {
        return;
    }
    w.open("TypeDefinitions", Attrs::default());
    for ty in types {
        for (i, &element) in elements.iter().enumerate() {
            let attrs = if i == 0 {
                Attrs::default()
                    .set("name", ty.name)
                    .text("description", ty.description)
            } else {
                Attrs::default()
            };
            w.open(element, attrs);
        }
        for &(name, value, description) in ty.items {
            w.empty(
                "Item",
                Attrs::default()
                    .set("name", name)
                    .set("value", value)
                    .text("description", description),
            );
        }
        for &element in elements.iter().rev() {
            w.close(element);
        }
    }
    w.close("TypeDefinitions");
}

pub(super) fn log_categories(w: &mut Writer) {
    w.open("LogCategories", Attrs::default());
    for c in Category::ALL {
        w.empty(
            "Category",
            Attrs::default()
                .set("name", c.name())
                .set("description", c.description()),
        );
    }
    w.close("LogCategories");
}

pub(super) fn default_experiment(w: &mut Writer, info: &ModelInfo) {
    let e = &info.default_experiment;
    w.empty(
        "DefaultExperiment",
        Attrs::default()
            .set("startTime", real(e.start_time))
            .set("stopTime", real(e.stop_time))
            .set("tolerance", real(e.tolerance))
            .set("stepSize", real(e.step_size)),
    );
}

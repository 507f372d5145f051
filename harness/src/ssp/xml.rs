//! A small element tree of an SSP file (SSD or SSV): elements by namespace and local name, so
//! that any prefix an exporter chose reads the same, with the line of each element for error
//! messages. Text content is dropped: SSP carries everything in attributes.

use quick_xml::events::{BytesStart, Event};
use quick_xml::name::ResolveResult;
use quick_xml::reader::NsReader;

/// One element with its attributes (unqualified names) and child elements.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    pub namespace: Option<String>,
    pub name: String,
    pub attributes: Vec<(String, String)>,
    pub children: Vec<Element>,
    /// 1-based line of the start tag.
    pub line: usize,
}

impl Element {
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    /// The attribute, or an error naming the element and its line.
    pub fn required(&self, name: &str) -> Result<&str, String> {
        self.attr(name)
            .ok_or_else(|| format!("{} has no '{name}' attribute", self.describe()))
    }

    /// Children named `name` in namespace `ns`.
    pub fn children<'a>(&'a self, ns: &'a str, name: &'a str) -> impl Iterator<Item = &'a Element> {
        self.children.iter().filter(move |c| c.is(ns, name))
    }

    pub fn child<'a>(&'a self, ns: &'a str, name: &'a str) -> Option<&'a Element> {
        self.children(ns, name).next()
    }

    pub fn is(&self, ns: &str, name: &str) -> bool {
        self.name == name && self.namespace.as_deref() == Some(ns)
    }

    /// `<Name name="...">` (line N), as error messages name an element.
    pub fn describe(&self) -> String {
        match self.attr("name") {
            Some(n) => format!("<{} name=\"{n}\"> (line {})", self.name, self.line),
            None => format!("<{}> (line {})", self.name, self.line),
        }
    }
}

/// Parses `xml` into its root element.
pub fn parse(xml: &str) -> Result<Element, String> {
    let mut reader = NsReader::from_str(xml);
    let mut stack: Vec<Element> = Vec::new();
    let line_at = |pos: u64| {
        let end = usize::try_from(pos).unwrap_or(usize::MAX).min(xml.len());
        xml.as_bytes()[..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    };
    loop {
        let pos = reader.buffer_position();
        let (ns, event) = reader
            .read_resolved_event()
            .map_err(|e| format!("XML error near line {}: {e}", line_at(pos)))?;
        let namespace = match ns {
            ResolveResult::Bound(n) => Some(n.0.to_string()),
            ResolveResult::Unbound => None,
            ResolveResult::Unknown(p) => {
                return Err(format!(
                    "line {}: namespace prefix '{}' is not declared",
                    line_at(pos),
                    p
                ));
            }
        };
        match event {
            Event::Start(e) => {
                stack.push(element(&e, namespace, line_at(pos))?);
            }
            Event::Empty(e) => {
                let el = element(&e, namespace, line_at(pos))?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(el),
                    None => return Ok(el),
                }
            }
            Event::End(_) => {
                let Some(done) = stack.pop() else {
                    return Err(format!("line {}: unmatched end tag", line_at(pos)));
                };
                match stack.last_mut() {
                    Some(parent) => parent.children.push(done),
                    None => return Ok(done),
                }
            }
            Event::Eof => return Err("the document has no root element".into()),
            _ => {}
        }
    }
}

fn element(e: &BytesStart, namespace: Option<String>, line: usize) -> Result<Element, String> {
    let name = e.local_name().as_ref().to_string();
    let mut attributes = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|x| format!("line {line}: <{name}>: {x}"))?;
        if a.key.as_namespace_binding().is_some() || a.key.prefix().is_some() {
            continue;
        }
        let value = a
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .map_err(|x| format!("line {line}: <{name}>: {x}"))?;
        attributes.push((a.key.local_name().as_ref().to_string(), value.into_owned()));
    }
    Ok(Element {
        namespace,
        name,
        attributes,
        children: Vec::new(),
        line,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefixes_resolve_to_namespaces_and_lines_are_counted() {
        let root = parse(
            "<?xml version=\"1.0\"?>\n<a:R xmlns:a=\"urn:a\" xmlns=\"urn:d\">\n  <C x=\"1 &amp; 2\"/>\n  <a:D name=\"n\"></a:D>\n</a:R>",
        )
        .unwrap();
        assert!(root.is("urn:a", "R"));
        assert_eq!(root.line, 2);
        let c = root.child("urn:d", "C").unwrap();
        assert_eq!(c.attr("x"), Some("1 & 2"));
        assert_eq!(c.line, 3);
        let d = root.child("urn:a", "D").unwrap();
        assert_eq!(d.describe(), "<D name=\"n\"> (line 4)");
        assert!(root.child("urn:d", "D").is_none());
        assert!(d.required("value").unwrap_err().contains("line 4"));
    }

    #[test]
    fn malformed_documents_are_errors() {
        assert!(parse("<a><b></a>").is_err());
        assert!(parse("<p:a/>").unwrap_err().contains("'p'"));
        assert!(parse("").is_err());
    }
}

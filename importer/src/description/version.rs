//! Which standard a modelDescription.xml follows, read from the root element's `fmiVersion`
//! before the whole document is deserialized (the two schemas differ too much for one set of
//! serde structures).

use quick_xml::events::Event;

use super::DescriptionError;

/// The parser to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Detected {
    /// `fmiVersion` starts with "3.".
    Fmi3,
    /// Anything else: the FMI 2.0 parser reads it and reports a version it cannot read.
    Other,
}

/// Looks at the first element only; the rest of the document is checked by the full parse.
pub fn detect(xml: &str) -> Result<Detected, DescriptionError> {
    let mut reader = quick_xml::Reader::from_str(xml);
    loop {
        match reader.read_event() {
            Ok(Event::Start(e) | Event::Empty(e)) => {
                let version = e
                    .try_get_attribute("fmiVersion")
                    .map_err(|err| {
                        DescriptionError::Xml(format!(
                            "attributes of the root element cannot be read: {err}"
                        ))
                    })?
                    .map(|a| a.value.trim().to_string());
                return Ok(match version {
                    Some(v) if v.starts_with("3.") => Detected::Fmi3,
                    _ => Detected::Other,
                });
            }
            Ok(Event::Eof) => {
                return Err(DescriptionError::Xml(
                    "not a valid FMI model description: no root element".into(),
                ));
            }
            Ok(_) => {}
            Err(err) => {
                return Err(DescriptionError::Xml(format!(
                    "not a valid FMI model description: {err}"
                )));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_root_version() {
        let fmi3 = r#"<?xml version="1.0"?><!-- c --><fmiModelDescription fmiVersion="3.0" modelName="m"/>"#;
        assert_eq!(detect(fmi3).unwrap(), Detected::Fmi3);
        let fmi2 = r#"<fmiModelDescription fmiVersion="2.0"><x/></fmiModelDescription>"#;
        assert_eq!(detect(fmi2).unwrap(), Detected::Other);
        assert_eq!(detect("<fmiModelDescription/>").unwrap(), Detected::Other);
        assert!(matches!(detect(""), Err(DescriptionError::Xml(_))));
        assert!(matches!(
            detect(r#"<fmiModelDescription fmiVersion="3.0 x="1">"#),
            Err(DescriptionError::Xml(_))
        ));
    }
}

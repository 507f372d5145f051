//! Parameter sets (`ssv:ParameterSet`), inline in an SSD or in a `.ssv` file: read into the
//! values a TOML `parameters` table holds, and written from them.

use std::fmt::Write as _;

use quick_xml::escape::escape;

use super::xml::Element;
use super::{NS_SSV, double_text, parse_double};

/// The parameters of `set` (an `ssv:ParameterSet`) in document order, each as the value a TOML
/// parameter table holds: Reals as floats, Integers as integers, Booleans, Strings and
/// Enumeration items (by name) as strings.
pub fn parameters(set: &Element) -> Result<Vec<(String, toml::Value)>, String> {
    if !set.is(NS_SSV, "ParameterSet") {
        return Err(format!(
            "{} is not an ssv:ParameterSet of SSP 1.0",
            set.describe()
        ));
    }
    let mut out = Vec::new();
    let Some(list) = set.child(NS_SSV, "Parameters") else {
        return Ok(out);
    };
    for p in list.children(NS_SSV, "Parameter") {
        let name = p.required("name")?;
        let typed = p
            .children
            .iter()
            .find(|c| c.namespace.as_deref() == Some(NS_SSV))
            .ok_or_else(|| format!("{} has no value element", p.describe()))?;
        let text = typed.required("value")?;
        let bad = |what: &str| {
            format!(
                "{}: '{text}' is not {what} (line {})",
                p.describe(),
                typed.line
            )
        };
        let value = match typed.name.as_str() {
            "Real" => toml::Value::Float(parse_double(text).ok_or_else(|| bad("an xs:double"))?),
            "Integer" => toml::Value::Integer(
                text.trim()
                    .parse::<i32>()
                    .map_err(|_| bad("an xs:int"))?
                    .into(),
            ),
            "Boolean" => toml::Value::Boolean(match text.trim() {
                "true" | "1" => true,
                "false" | "0" => false,
                _ => return Err(bad("an xs:boolean")),
            }),
            "String" | "Enumeration" => toml::Value::String(text.to_string()),
            other => {
                return Err(format!(
                    "{}: {other} values are not supported",
                    p.describe()
                ));
            }
        };
        out.push((name.to_string(), value));
    }
    Ok(out)
}

/// One typed parameter value of a written parameter set.
#[derive(Debug, Clone, PartialEq)]
pub enum Typed {
    Real(f64),
    Integer(i64),
    Boolean(bool),
    String(String),
    /// An item name.
    Enumeration(String),
}

/// An `ssv:ParameterSet` element (the `ssv` prefix bound by an enclosing element), indented by
/// `indent` spaces.
pub fn write_parameter_set(name: &str, values: &[(String, Typed)], indent: usize) -> String {
    let pad = " ".repeat(indent);
    let mut s = format!(
        "{pad}<ssv:ParameterSet version=\"1.0\" name=\"{}\">\n{pad}  <ssv:Parameters>\n",
        escape(name)
    );
    for (n, v) in values {
        let (ty, text) = match v {
            Typed::Real(x) => ("Real", double_text(*x)),
            Typed::Integer(i) => ("Integer", i.to_string()),
            Typed::Boolean(b) => ("Boolean", b.to_string()),
            Typed::String(t) => ("String", t.clone()),
            Typed::Enumeration(t) => ("Enumeration", t.clone()),
        };
        let _ = writeln!(
            s,
            "{pad}    <ssv:Parameter name=\"{}\"><ssv:{ty} value=\"{}\"/></ssv:Parameter>",
            escape(n.as_str()),
            escape(text.as_str())
        );
    }
    let _ = write!(s, "{pad}  </ssv:Parameters>\n{pad}</ssv:ParameterSet>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::super::xml;
    use super::*;

    fn set(body: &str) -> Element {
        xml::parse(&format!(
            "<ssv:ParameterSet xmlns:ssv=\"{NS_SSV}\" version=\"1.0\" name=\"p\">{body}</ssv:ParameterSet>"
        ))
        .unwrap()
    }

    #[test]
    fn written_sets_read_back_to_the_same_values() {
        let values = vec![
            ("k".to_string(), Typed::Real(1.0 / 3.0)),
            ("n".to_string(), Typed::Integer(-4)),
            ("on".to_string(), Typed::Boolean(false)),
            ("label".to_string(), Typed::String("a<b & \"c\"".into())),
            ("source".to_string(), Typed::Enumeration("velocity".into())),
        ];
        let text = write_parameter_set("ps", &values, 0).replace(
            "<ssv:ParameterSet ",
            &format!("<ssv:ParameterSet xmlns:ssv=\"{NS_SSV}\" "),
        );
        let got = parameters(&xml::parse(&text).unwrap()).unwrap();
        assert_eq!(
            got[0].1.as_float().unwrap().to_bits(),
            (1.0f64 / 3.0).to_bits()
        );
        assert_eq!(got[1].1.as_integer(), Some(-4));
        assert_eq!(got[2].1.as_bool(), Some(false));
        assert_eq!(got[3].1.as_str(), Some("a<b & \"c\""));
        assert_eq!(got[4].1.as_str(), Some("velocity"));
        assert_eq!(got.len(), 5);
    }

    #[test]
    fn booleans_take_the_four_xs_boolean_spellings_and_bad_values_name_the_parameter() {
        let s = set(
            "<ssv:Parameters><ssv:Parameter name=\"a\"><ssv:Boolean value=\"0\"/></ssv:Parameter>\
             <ssv:Parameter name=\"b\"><ssv:Boolean value=\"1\"/></ssv:Parameter></ssv:Parameters>",
        );
        let got = parameters(&s).unwrap();
        assert_eq!(got[0].1.as_bool(), Some(false));
        assert_eq!(got[1].1.as_bool(), Some(true));
        let s = set(
            "<ssv:Parameters><ssv:Parameter name=\"k\"><ssv:Real value=\"fast\"/></ssv:Parameter></ssv:Parameters>",
        );
        let e = parameters(&s).unwrap_err();
        assert!(e.contains("name=\"k\"") && e.contains("'fast'"), "{e}");
        let s = set(
            "<ssv:Parameters><ssv:Parameter name=\"on\"><ssv:Boolean value=\"False\"/></ssv:Parameter></ssv:Parameters>",
        );
        assert!(parameters(&s).unwrap_err().contains("xs:boolean"));
    }
}

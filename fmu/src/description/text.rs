//! Escaping text for XML attribute values and HTML.

/// Escapes `s` for a double-quoted XML (or HTML) attribute value or element text.
///
/// Tab, line feed and carriage return become character references so that attribute-value
/// normalization keeps them; other control characters, which XML 1.0 forbids even as
/// references, become U+FFFD (the declaration check reports them before this matters).
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\t' => out.push_str("&#9;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            c if is_forbidden(c) => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

/// Characters XML 1.0 does not allow in a document at all.
pub fn is_forbidden(c: char) -> bool {
    matches!(c, '\u{0}'..='\u{8}' | '\u{B}' | '\u{C}' | '\u{E}'..='\u{1F}' | '\u{FFFE}' | '\u{FFFF}')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup_and_whitespace() {
        assert_eq!(
            escape("a<b & \"c\" 'd'>\n\t"),
            "a&lt;b &amp; &quot;c&quot; 'd'&gt;&#10;&#9;"
        );
        assert_eq!(escape("x\u{1}y"), "x\u{FFFD}y");
        assert_eq!(escape("Ω ≤ 5 N·m"), "Ω ≤ 5 N·m");
    }
}

//! Variable names and FMI 2.0's naming conventions (section 2.2.9).
//!
//! `structured` names follow a small grammar (`a.b[1,2].c`, quoted `'x y'`, `der(x)`);
//! `flat` names are any text without carriage return, line feed or tab.

/// `"structured"` if every name is valid under that convention and at least one uses its
/// structure (`.` or `[`); `"flat"` otherwise.
pub fn convention<'a>(names: impl IntoIterator<Item = &'a str> + Clone) -> &'static str {
    let all_structured = names.clone().into_iter().all(is_structured);
    let any_uses_structure = names
        .into_iter()
        .any(|n| n.contains('.') || n.contains('[') || n.starts_with("der("));
    if all_structured && any_uses_structure {
        "structured"
    } else {
        "flat"
    }
}

/// Whether `name` is allowed under the `flat` convention.
pub fn is_flat(name: &str) -> bool {
    !name.is_empty() && !name.contains(['\r', '\n', '\t'])
}

/// Whether `name` matches the `structured` grammar:
/// `name := identifier | "der(" identifier ["," unsignedInteger] ")"`.
pub fn is_structured(name: &str) -> bool {
    let mut p = Parser {
        s: name.as_bytes(),
        i: 0,
    };
    let ok = if name.starts_with("der(") {
        p.i = 4;
        p.identifier() && (!p.eat(b',') || p.unsigned()) && p.eat(b')')
    } else {
        p.identifier()
    };
    ok && p.i == p.s.len()
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
}

impl Parser<'_> {
    fn peek(&self) -> Option<u8> {
        self.s.get(self.i).copied()
    }

    fn eat(&mut self, c: u8) -> bool {
        if self.peek() == Some(c) {
            self.i += 1;
            true
        } else {
            false
        }
    }

    /// `identifier := b-name [arrayIndices] {"." b-name [arrayIndices]}`
    fn identifier(&mut self) -> bool {
        loop {
            if !self.b_name() {
                return false;
            }
            if self.peek() == Some(b'[') && !self.array_indices() {
                return false;
            }
            if !self.eat(b'.') {
                return true;
            }
        }
    }

    /// `b-name := nondigit {digit | nondigit} | q-name`
    fn b_name(&mut self) -> bool {
        match self.peek() {
            Some(b'\'') => self.q_name(),
            Some(c) if c == b'_' || c.is_ascii_alphabetic() => {
                while matches!(self.peek(), Some(c) if c == b'_' || c.is_ascii_alphanumeric()) {
                    self.i += 1;
                }
                true
            }
            _ => false,
        }
    }

    /// `q-name := "'" (q-char | escape) {q-char | escape} "'"`
    fn q_name(&mut self) -> bool {
        const Q_PUNCT: &[u8] = b"!#$%&()*+,-./:;<>=?@[]^{}|~ ";
        const ESCAPES: &[u8] = b"'\"?\\abfnrtv";
        self.i += 1;
        let start = self.i;
        loop {
            match self.peek() {
                Some(b'\'') => {
                    self.i += 1;
                    return self.i - 1 > start;
                }
                Some(b'\\') => {
                    self.i += 1;
                    match self.peek() {
                        Some(c) if ESCAPES.contains(&c) => self.i += 1,
                        _ => return false,
                    }
                }
                Some(c) if c == b'_' || c.is_ascii_alphanumeric() || Q_PUNCT.contains(&c) => {
                    self.i += 1
                }
                _ => return false,
            }
        }
    }

    /// `arrayIndices := "[" unsignedInteger {"," unsignedInteger} "]"`
    fn array_indices(&mut self) -> bool {
        self.eat(b'[') && self.unsigned() && {
            while self.eat(b',') {
                if !self.unsigned() {
                    return false;
                }
            }
            self.eat(b']')
        }
    }

    fn unsigned(&mut self) -> bool {
        let start = self.i;
        while matches!(self.peek(), Some(c) if c.is_ascii_digit()) {
            self.i += 1;
        }
        self.i > start
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn structured_grammar() {
        for ok in [
            "x",
            "_x1",
            "spring.k",
            "arm.link[1].mass",
            "a[1,2]",
            "der(x)",
            "der(body.v,2)",
            "'x y'",
            "a.'b\\'c'.d",
        ] {
            assert!(is_structured(ok), "{ok}");
        }
        for bad in [
            "", "1x", "a..b", "a.", ".a", "a[]", "a[1", "a[x]", "der(x", "der()", "x y", "''",
            "a-b", "der(x,)", "'a\\q'",
        ] {
            assert!(!is_structured(bad), "{bad}");
        }
    }

    #[test]
    fn flat_names() {
        assert!(is_flat("x y (m)"));
        assert!(!is_flat("a\nb"));
        assert!(!is_flat(""));
    }

    #[test]
    fn convention_choice() {
        assert_eq!(convention(["m_l", "k"]), "flat");
        assert_eq!(convention(["spring.k", "m"]), "structured");
        assert_eq!(convention(["spring.k", "load mass"]), "flat");
    }
}

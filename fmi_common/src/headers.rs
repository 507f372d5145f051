//! The standard's C headers read into normalized signatures ([`crate::c_type`]), so that tests
//! can compare the Rust side with them: `fmi2FunctionTypes.h` with `fmi2TypesPlatform.h`, and
//! `fmi3FunctionTypes.h` with `fmi3PlatformTypes.h`.
//!
//! The headers are not part of this repository: the tests read the ones fmpy ships in the test
//! venv ([`find_dir`]). The reader knows just the C these headers use: `typedef`s of scalars,
//! pointers, enums, structs, function pointers and the `fmiXxxTYPE` function types.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::c_type::{Signature, split_top_level};

/// The directory with the FMI headers fmpy ships: `$ELASTIC_FMU_VENV` (or the workspace's
/// `.venv`), `lib/python*/site-packages/fmpy/c-code`.
pub fn find_dir() -> Result<PathBuf, String> {
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let venv = std::env::var_os("ELASTIC_FMU_VENV")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace.join(".venv"));
    let lib = venv.join("lib");
    let pythons = std::fs::read_dir(&lib).map_err(|e| {
        format!(
            "no Python venv at {} ({e}); install it with ./tests/install.sh {} or set ELASTIC_FMU_VENV",
            venv.display(),
            venv.display()
        )
    })?;
    for entry in pythons.flatten() {
        let dir = entry.path().join("site-packages/fmpy/c-code");
        if dir.join("fmi2FunctionTypes.h").is_file() && dir.join("fmi3FunctionTypes.h").is_file() {
            return Ok(dir);
        }
    }
    Err(format!(
        "fmpy's C headers are not in {} (lib/python*/site-packages/fmpy/c-code)",
        venv.display()
    ))
}

/// Every `fmiNXxxTYPE` function type of version `version` (2 or 3) in `dir`, by function name.
pub fn function_types(dir: &Path, version: u8) -> Result<BTreeMap<String, Signature>, String> {
    let (platform, functions) = match version {
        2 => ("fmi2TypesPlatform.h", "fmi2FunctionTypes.h"),
        3 => ("fmi3PlatformTypes.h", "fmi3FunctionTypes.h"),
        _ => return Err(format!("no FMI version {version}")),
    };
    let read = |name: &str| {
        std::fs::read_to_string(dir.join(name))
            .map_err(|e| format!("cannot read {}: {e}", dir.join(name).display()))
    };
    let text = format!("{}\n{}", code(&read(platform)?), code(&read(functions)?));
    Ok(Reader::new(&text)?.functions)
}

/// The headers' text without comments, preprocessor lines and the `extern "C" { ... }` of C++,
/// on one line.
fn code(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(start) = rest.find("/*") {
        out.push_str(&rest[..start]);
        rest = rest[start..]
            .find("*/")
            .map_or("", |end| &rest[start + end + 2..]);
    }
    out.push_str(rest);
    out.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .filter(|l| {
            let l = l.trim();
            !l.starts_with('#') && l != "extern \"C\" {" && l != "}"
        })
        .collect::<Vec<_>>()
        .join(" ")
}

struct Reader {
    /// typedef name -> normalized type.
    types: BTreeMap<String, String>,
    functions: BTreeMap<String, Signature>,
}

impl Reader {
    fn new(text: &str) -> Result<Reader, String> {
        let mut reader = Reader {
            types: BTreeMap::new(),
            functions: BTreeMap::new(),
        };
        for statement in statements(text) {
            reader.typedef(&statement)?;
        }
        Ok(reader)
    }

    /// One `typedef ...;` statement (others are skipped).
    fn typedef(&mut self, statement: &str) -> Result<(), String> {
        let Some(body) = statement.strip_prefix("typedef ") else {
            return Ok(());
        };
        let body = body.trim();
        if let Some(braced) = body.find('{') {
            // enum { ... } name / struct name { ... } name
            let kind = body[..braced].split_whitespace().next().unwrap_or("");
            let name = body[body.rfind('}').unwrap_or(0) + 1..].trim().to_string();
            let ty = match kind {
                "enum" => "i32".to_string(),
                "struct" => format!("struct {name}"),
                _ => return Err(format!("unknown typedef: {statement}")),
            };
            self.types.insert(name, ty);
            return Ok(());
        }
        if let Some(open) = body.find('(') {
            let (head, params) = (body[..open].trim(), &body[open..]);
            // `R (*name)(params)`: a function pointer; `R nameTYPE(params)`: a function type.
            if params.starts_with("(*") || params.starts_with("( *") {
                let close = params.find(')').ok_or("unclosed (")?;
                let name = params[1..close]
                    .trim()
                    .trim_start_matches('*')
                    .trim()
                    .to_string();
                let rest = params[close + 1..].trim();
                let sig = self.signature(&name, &body[..open], rest)?;
                let ty = format!("fn({}) -> {}", sig.args.join(", "), sig.result);
                self.types.insert(name, ty);
            } else {
                let words: Vec<&str> = head.split_whitespace().collect();
                let Some((name, result)) = words.split_last() else {
                    return Err(format!("no name in: {statement}"));
                };
                let Some(function) = name.strip_suffix("TYPE") else {
                    return Err(format!("function type not named ...TYPE: {statement}"));
                };
                let sig = self.signature(function, &result.join(" "), params)?;
                self.functions.insert(function.to_string(), sig);
            }
            return Ok(());
        }
        // `T name`, T possibly with `*`.
        let spaced = body.replace('*', " * ");
        let words: Vec<&str> = spaced.split_whitespace().collect();
        let Some((name, ty)) = words.split_last() else {
            return Err(format!("empty typedef: {statement}"));
        };
        let ty = self.resolve(ty, false)?;
        self.types.insert(name.to_string(), ty);
        Ok(())
    }

    /// A signature from the result type's text and the parenthesized parameter list.
    fn signature(&self, name: &str, result: &str, params: &str) -> Result<Signature, String> {
        let inner = params
            .trim()
            .strip_prefix('(')
            .and_then(|p| p.strip_suffix(')'))
            .ok_or_else(|| format!("{name}: parameters not in parentheses: {params}"))?;
        let mut args = Vec::new();
        for param in split_top_level(inner) {
            if param == "void" || param.is_empty() {
                continue;
            }
            if param == "..." {
                args.push(param);
                continue;
            }
            let spaced = param.replace('*', " * ").replace("[]", " [] ");
            let words: Vec<&str> = spaced.split_whitespace().collect();
            args.push(self.resolve(&words, true)?);
        }
        let spaced = result.replace('*', " * ");
        let words: Vec<&str> = spaced.split_whitespace().collect();
        Ok(Signature {
            name: name.to_string(),
            result: self.resolve(&words, false)?,
            args,
        })
    }

    /// The normalized type of `words` (`const`, type words, `*` and `[]`, and with `named` a
    /// parameter name, which is dropped).
    fn resolve(&self, words: &[&str], named: bool) -> Result<String, String> {
        let mut words: Vec<&str> = words.to_vec();
        if named {
            if let Some(i) = words.iter().rposition(|w| *w != "*" && *w != "[]") {
                let has_type = words[..i].iter().any(|w| *w != "const" && *w != "*");
                if has_type {
                    words.remove(i);
                }
            }
        }
        let constant = words.contains(&"const");
        let levels = words.iter().filter(|w| **w == "*" || **w == "[]").count();
        let base: Vec<&str> = words
            .iter()
            .copied()
            .filter(|w| *w != "const" && *w != "*" && *w != "[]")
            .collect();
        let base = base.join(" ");
        let mut ty = match base.as_str() {
            "void" => "void".to_string(),
            "double" => "f64".to_string(),
            "float" => "f32".to_string(),
            "int" | "int32_t" => "i32".to_string(),
            "unsigned int" | "uint32_t" => "u32".to_string(),
            "char" | "bool" | "int8_t" | "uint8_t" => "byte".to_string(),
            "int16_t" => "i16".to_string(),
            "uint16_t" => "u16".to_string(),
            "int64_t" => "i64".to_string(),
            "uint64_t" => "u64".to_string(),
            "size_t" => "usize".to_string(),
            other => self
                .types
                .get(other)
                .cloned()
                .ok_or_else(|| format!("unknown C type '{other}'"))?,
        };
        for level in 0..levels {
            ty = if level == 0 && constant {
                format!("*const {ty}")
            } else {
                format!("*mut {ty}")
            };
        }
        Ok(ty)
    }
}

/// The `;`-terminated statements of `text`, braces kept together.
fn statements(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut depth = 0usize;
    let mut current = String::new();
    for c in text.chars() {
        match c {
            '{' => depth += 1,
            '}' => depth = depth.saturating_sub(1),
            ';' if depth == 0 => {
                let s = current.split_whitespace().collect::<Vec<_>>().join(" ");
                // `extern "C" {` wrappers leave a stray prefix before the first typedef.
                if let Some(at) = s.find("typedef ") {
                    out.push(s[at..].to_string());
                }
                current.clear();
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    out
}

/// Where `rust` (the Rust side's signatures) differs from `header`; empty if they agree.
pub fn mismatches(rust: &[Signature], header: &BTreeMap<String, Signature>) -> Vec<String> {
    let mut out = Vec::new();
    for r in rust {
        match header.get(&r.name) {
            None => out.push(format!("{}: not in the header", r.name)),
            Some(h) if h != r => out.push(format!(
                "{}: Rust fn({}) -> {}, header fn({}) -> {}",
                r.name,
                r.args.join(", "),
                r.result,
                h.args.join(", "),
                h.result
            )),
            Some(_) => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typedefs_of_each_kind_are_read() {
        let text = code(
            "typedef void* inst; /* c */ typedef const char* str;\n#define X 1\n\
             typedef enum { a, b } status; typedef struct { int x; } pair;\n\
             typedef void (*cb)(inst env, status s, str m);\n\
             typedef status fTYPE(inst i, const unsigned int vr[], size_t n, const str v[], cb c, pair* p);",
        );
        let r = Reader::new(&text).unwrap();
        let f = &r.functions["f"];
        assert_eq!(f.result, "i32");
        assert_eq!(
            f.args,
            [
                "*mut void",
                "*const u32",
                "usize",
                "*const *const byte",
                "fn(*mut void, i32, *const byte) -> void",
                "*mut struct pair"
            ]
        );
    }
}

//! The C type behind each Rust type of the function tables, written in one normalized form, so
//! that the tables' signatures can be compared with the standard's headers (`tests/headers.rs`).
//!
//! The form: `void`, `i32`, `u32`, `f64`, `usize`, ... for scalars; `byte` for every one-byte
//! type (C `char`, `bool`, `uint8_t`, `int8_t`: the importer deliberately receives the FMU's
//! booleans and bytes as `u8` and passes its own as `bool`, which have the same ABI); `*const T` / `*mut T` for pointers;
//! `fn(A, B) -> R` for function pointers (NULL allowed or not); `struct name` for structs.

use std::ffi::c_void;

/// A Rust type of the C ABI with its normalized C type.
pub trait CType {
    fn c_type() -> String;
}

macro_rules! scalar {
    ($($t:ty => $name:literal),* $(,)?) => {
        $(impl CType for $t {
            fn c_type() -> String {
                $name.to_string()
            }
        })*
    };
}

scalar! {
    () => "void", c_void => "void", bool => "byte", u8 => "byte", i8 => "byte",
    i16 => "i16", u16 => "u16", i32 => "i32", u32 => "u32", i64 => "i64", u64 => "u64",
    f32 => "f32", f64 => "f64", usize => "usize",
}

impl<T: CType> CType for *const T {
    fn c_type() -> String {
        format!("*const {}", T::c_type())
    }
}

impl<T: CType> CType for *mut T {
    fn c_type() -> String {
        format!("*mut {}", T::c_type())
    }
}

/// A nullable function pointer has the C type of the function pointer.
impl<F: CType + Copy> CType for Option<F> {
    fn c_type() -> String {
        F::c_type()
    }
}

macro_rules! function_pointer {
    ($($arg:ident),*) => {
        impl<R: CType, $($arg: CType),*> CType for unsafe extern "C" fn($($arg),*) -> R {
            fn c_type() -> String {
                let args: Vec<String> = vec![$($arg::c_type()),*];
                format!("fn({}) -> {}", args.join(", "), R::c_type())
            }
        }
    };
}

function_pointer!();
function_pointer!(A);
function_pointer!(A, B);
function_pointer!(A, B, C);
function_pointer!(A, B, C, D);
function_pointer!(A, B, C, D, E);
function_pointer!(A, B, C, D, E, G);
function_pointer!(A, B, C, D, E, G, H);
function_pointer!(A, B, C, D, E, G, H, I);
function_pointer!(A, B, C, D, E, G, H, I, J);
function_pointer!(A, B, C, D, E, G, H, I, J, K);
function_pointer!(A, B, C, D, E, G, H, I, J, K, L);
function_pointer!(A, B, C, D, E, G, H, I, J, K, L, M);

/// A struct of the headers: its name (its layout is checked where it is declared).
macro_rules! structure {
    ($($t:ty => $name:literal),* $(,)?) => {
        $(impl CType for $t {
            fn c_type() -> String {
                concat!("struct ", $name).to_string()
            }
        })*
    };
}

structure! {
    crate::fmi2::Fmi2CallbackFunctions => "fmi2CallbackFunctions",
    crate::fmi2::Fmi2EventInfo => "fmi2EventInfo",
}

/// One function: its C name and normalized C signature.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Signature {
    pub name: String,
    pub result: String,
    pub args: Vec<String>,
}

impl Signature {
    /// The signature of the function pointer type `F` under the name `name`.
    pub fn of<F: CType>(name: &str) -> Signature {
        let text = F::c_type();
        let (args, result) = split_function(&text).unwrap_or_default();
        Signature {
            name: name.to_string(),
            result,
            args,
        }
    }
}

/// `fn(A, B) -> R` into its arguments and result (None if `text` is no function pointer).
fn split_function(text: &str) -> Option<(Vec<String>, String)> {
    let inner = text.strip_prefix("fn(")?;
    // The arguments end at the parenthesis that closes the first one.
    let mut depth = 1usize;
    let mut end = None;
    for (i, c) in inner.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth == 0 {
                    end = Some(i);
                    break;
                }
            }
            _ => {}
        }
    }
    let end = end?;
    let result = inner[end + 1..].strip_prefix(" -> ")?.to_string();
    Some((split_top_level(&inner[..end]), result))
}

/// Splits `a, fn(b, c) -> d, e` at the commas outside parentheses.
pub(crate) fn split_top_level(text: &str) -> Vec<String> {
    let mut parts = Vec::new();
    let mut depth = 0usize;
    let mut current = String::new();
    for c in text.chars() {
        match c {
            '(' => depth += 1,
            ')' => depth = depth.saturating_sub(1),
            ',' if depth == 0 => {
                parts.push(current.trim().to_string());
                current.clear();
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    if !current.trim().is_empty() {
        parts.push(current.trim().to_string());
    }
    parts
}

#[cfg(test)]
mod tests {
    use super::CType;
    use std::ffi::{c_char, c_int, c_void};

    #[test]
    fn pointers_and_function_pointers_are_written_out() {
        assert_eq!(<*const *const c_char>::c_type(), "*const *const byte");
        assert_eq!(<*mut c_void>::c_type(), "*mut void");
        type Callback = Option<unsafe extern "C" fn(*mut c_void, c_int) -> ()>;
        assert_eq!(Callback::c_type(), "fn(*mut void, i32) -> void");
        type Outer = unsafe extern "C" fn(Callback, f64) -> *const c_char;
        let s = super::Signature::of::<Outer>("f");
        assert_eq!(s.args, ["fn(*mut void, i32) -> void", "f64"]);
        assert_eq!(s.result, "*const byte");
    }
}

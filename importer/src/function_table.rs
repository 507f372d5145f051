//! The tables of C functions resolved from an FMU's shared library (Co-Simulation and Model
//! Exchange, each version), generated from one list each so that all resolve every symbol, report
//! the missing ones and state their C signatures the same way.

/// Declares `Functions` (one typed pointer per entry), `REQUIRED_FUNCTIONS` (their names),
/// `Functions::resolve` and `Functions::signatures`.
macro_rules! function_table {
    ($header:literal, $what:literal; $( $field:ident = $symbol:literal : fn($($arg:ty),*) $(-> $ret:ty)? ;)*) => {
        #[doc = concat!(
            "The ", $what, " functions of ", $header, ", resolved once when the binary is \
             loaded. All are resolved, also those the safe API does not wrap, so that a \
             non-conforming binary is reported at load time."
        )]
        #[allow(dead_code)]
        #[derive(Clone, Copy)]
        pub struct Functions {
            $(pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }

        /// Names of the functions in [`Functions`], in the header's order.
        #[allow(dead_code)] // the Model Exchange tables' names are read by tests only
        pub const REQUIRED_FUNCTIONS: &[&str] = &[$($symbol),*];

        impl Functions {
            /// Resolves every function; `Err` lists the names that are missing.
            ///
            /// # Safety
            #[doc = concat!(
                "`library` must follow ", $header, ": each symbol found is taken to have the \
                 signature of the standard's header."
            )]
            pub unsafe fn resolve(library: &libloading::Library) -> Result<Functions, Vec<String>> {
                let mut missing = Vec::new();
                $(
                    // SAFETY: the caller guarantees the library follows the header, so the
                    // symbol (if present) has exactly this signature.
                    let $field = unsafe {
                        library.get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(
                            concat!($symbol, "\0").as_bytes(),
                        )
                    }
                    .ok()
                    .map(|s| *s);
                    if $field.is_none() {
                        missing.push($symbol.to_string());
                    }
                )*
                match ($($field,)*) {
                    ($(Some($field),)*) => Ok(Functions { $($field,)* }),
                    _ => Err(missing),
                }
            }

            /// The C signature of every function, as the Rust declaration above has it.
            pub fn signatures() -> Vec<fmi_common::c_type::Signature> {
                use fmi_common::c_type::CType;
                vec![$(fmi_common::c_type::Signature {
                    name: $symbol.to_string(),
                    result: <function_table!(@result $($ret)?)>::c_type(),
                    args: vec![$(<$arg>::c_type()),*],
                }),*]
            }

            /// The functions whose signature is the same in FMI 2.0 and 3.0.
            pub(crate) fn shared(&self) -> crate::handle::SharedFunctions {
                crate::handle::SharedFunctions {
                    free_instance: self.free_instance,
                    get_fmu_state: self.get_fmu_state,
                    set_fmu_state: self.set_fmu_state,
                    free_fmu_state: self.free_fmu_state,
                    serialized_fmu_state_size: self.serialized_fmu_state_size,
                    serialize_fmu_state: self.serialize_fmu_state,
                    deserialize_fmu_state: self.deserialize_fmu_state,
                }
            }
        }
    };
    (@result) => { () };
    (@result $ret:ty) => { $ret };
}

pub(crate) use function_table;

/// Which of `names` the library does not export.
pub fn missing_symbols(library: &libloading::Library, names: &[&str]) -> Vec<String> {
    names
        .iter()
        .filter(|name| {
            let symbol = format!("{name}\0");
            // SAFETY: the symbol is only looked up, never called, so its type does not matter.
            unsafe { library.get::<*const std::ffi::c_void>(symbol.as_bytes()) }.is_err()
        })
        .map(|n| n.to_string())
        .collect()
}

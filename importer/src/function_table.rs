//! The tables of C functions resolved from an FMU's shared library, generated from one list each
//! so that all resolve every symbol, report the missing ones and state their C signatures the
//! same way. Each version has a table of the functions every FMU exports and one table per
//! interface (Co-Simulation, Model Exchange) that `extends` it, as fmi_common's lists do.

/// Declares `Functions` (one typed pointer per entry), `REQUIRED_FUNCTIONS` and `NAMES` (their
/// names, as a list and by field), `Functions::resolve` and `Functions::signatures`. With `extends common;` the table also holds
/// the table of module `common` (field `common`, reached through `Deref`), resolved with it.
macro_rules! function_table {
    ($header:literal, $what:literal; extends $($common:ident)::+; $( $field:ident = $symbol:literal : fn($($arg:ty),*) $(-> $ret:ty)? ;)*) => {
        #[doc = concat!(
            "The common and ", $what, " functions of ", $header, ", resolved once when the \
             binary is loaded. All are resolved, also those the safe API does not wrap, so that \
             a non-conforming binary is reported at load time."
        )]
        #[allow(dead_code)]
        #[derive(Clone, Copy)]
        pub struct Functions {
            pub common: $($common)::+::Functions,
            $(pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }

        impl std::ops::Deref for Functions {
            type Target = $($common)::+::Functions;
            fn deref(&self) -> &Self::Target {
                &self.common
            }
        }

        /// The C name of each function of [`Functions`], for messages.
        #[allow(dead_code)]
        pub struct Names {
            pub common: $($common)::+::Names,
            $(pub $field: &'static str,)*
        }

        #[allow(dead_code)]
        pub const NAMES: Names = Names { common: $($common)::+::NAMES, $($field: $symbol,)* };

        impl std::ops::Deref for Names {
            type Target = $($common)::+::Names;
            fn deref(&self) -> &Self::Target {
                &self.common
            }
        }

        /// Names of the functions in [`Functions`]: the common ones, then the interface's.
        #[allow(dead_code)] // the Model Exchange tables' names are read by tests only
        pub const REQUIRED_FUNCTIONS: &[&str] = &fmi_common::concat::<
            { $($common)::+::REQUIRED_FUNCTIONS.len() + [$($symbol),*].len() },
        >(&[$($common)::+::REQUIRED_FUNCTIONS, &[$($symbol),*]]);

        impl Functions {
            /// Resolves every function; `Err` lists the names that are missing.
            ///
            /// # Safety
            #[doc = concat!(
                "`library` must follow ", $header, ": each symbol found is taken to have the \
                 signature of the standard's header."
            )]
            pub unsafe fn resolve(library: &libloading::Library) -> Result<Functions, Vec<String>> {
                // SAFETY: the caller's guarantee, passed on.
                let common = unsafe { $($common)::+::Functions::resolve(library) };
                let mut missing = common.as_ref().err().cloned().unwrap_or_default();
                function_table!(@resolve library, missing; $($field = $symbol: fn($($arg),*) $(-> $ret)?;)*);
                match (common, $($field,)*) {
                    (Ok(common), $(Some($field),)*) => Ok(Functions { common, $($field,)* }),
                    _ => Err(missing),
                }
            }

            /// The C signature of every function, as the Rust declarations have it.
            pub fn signatures() -> Vec<fmi_common::c_type::Signature> {
                let mut all = $($common)::+::Functions::signatures();
                all.extend(function_table!(@signatures $($symbol: fn($($arg),*) $(-> $ret)?;)*));
                all
            }
        }
    };
    ($header:literal, $what:literal; $( $field:ident = $symbol:literal : fn($($arg:ty),*) $(-> $ret:ty)? ;)*) => {
        #[doc = concat!(
            "The ", $what, " functions of ", $header, ", resolved as part of an interface's table."
        )]
        #[allow(dead_code)]
        #[derive(Clone, Copy)]
        pub struct Functions {
            $(pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }

        /// Names of the functions in [`Functions`], in the header's order.
        pub const REQUIRED_FUNCTIONS: &[&str] = &[$($symbol),*];

        /// The C name of each function of [`Functions`], for messages.
        #[allow(dead_code)]
        pub struct Names {
            $(pub $field: &'static str,)*
        }

        #[allow(dead_code)]
        pub const NAMES: Names = Names { $($field: $symbol,)* };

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
                function_table!(@resolve library, missing; $($field = $symbol: fn($($arg),*) $(-> $ret)?;)*);
                match ($($field,)*) {
                    ($(Some($field),)*) => Ok(Functions { $($field,)* }),
                    _ => Err(missing),
                }
            }

            /// The C signature of every function, as the Rust declaration above has it.
            pub fn signatures() -> Vec<fmi_common::c_type::Signature> {
                function_table!(@signatures $($symbol: fn($($arg),*) $(-> $ret)?;)*)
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
    (@resolve $library:ident, $missing:ident; $( $field:ident = $symbol:literal : fn($($arg:ty),*) $(-> $ret:ty)? ;)*) => {
        $(
            // SAFETY: the caller guarantees the library follows the header, so the symbol (if
            // present) has exactly this signature.
            let $field = unsafe {
                $library.get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(
                    concat!($symbol, "\0").as_bytes(),
                )
            }
            .ok()
            .map(|s| *s);
            if $field.is_none() {
                $missing.push($symbol.to_string());
            }
        )*
    };
    (@signatures $( $symbol:literal : fn($($arg:ty),*) $(-> $ret:ty)? ;)*) => {{
        use fmi_common::c_type::CType;
        vec![$(fmi_common::c_type::Signature {
            name: $symbol.to_string(),
            result: <function_table!(@result $($ret)?)>::c_type(),
            args: vec![$(<$arg>::c_type()),*],
        }),*]
    }};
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

//! The attributes of a model variable as the standard enumerates them.

/// FMI causality of a variable (FMI 2.0 and 3.0 together).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    /// FMI 3.0 only: a parameter that may change the structure (e.g. array sizes).
    StructuralParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// FMI variability of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI `initial` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// `as_xml` (the attribute value as the XML writes it) and `Display` for an enum of the standard.
#[macro_export]
macro_rules! display_as_xml {
    ($ty:ty { $($variant:ident => $text:literal),* $(,)? }) => {
        impl $ty {
            /// The attribute value as written in the XML.
            pub fn as_xml(self) -> &'static str {
                match self { $(<$ty>::$variant => $text),* }
            }
        }
        impl ::std::fmt::Display for $ty {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.as_xml())
            }
        }
    };
}
crate::display_as_xml!(Causality { Parameter => "parameter", CalculatedParameter => "calculatedParameter",
    StructuralParameter => "structuralParameter",
    Input => "input", Output => "output", Local => "local", Independent => "independent" });
crate::display_as_xml!(Variability { Constant => "constant", Fixed => "fixed", Tunable => "tunable",
    Discrete => "discrete", Continuous => "continuous" });
crate::display_as_xml!(Initial { Exact => "exact", Approx => "approx", Calculated => "calculated" });

//! Enumerations stated once: the Rust enum a model computes with and the FMU's enumeration type
//! it declares come from one table, so an item's number is written in one place.

/// Declares a Rust enum and the [`EnumType`](crate::EnumType) of its FMU items:
///
/// ```ignore
/// fmu::enumeration! {
///     /// The `phase` output.
///     pub enum Phase: PHASE = ("Thrower.Phase", "Phase of the throw") {
///         Push = 1 => ("push", "The motor pushes"),
///         Released = 2 => ("released", "The load flies freely"),
///     }
/// }
/// ```
///
/// gives `enum Phase { Push = 1, Released = 2 }` with `value()`, `from_value()` and `ALL`, and
/// `static PHASE: EnumType` whose items are `("push", 1, ...)`, `("released", 2, ...)`.
#[macro_export]
macro_rules! enumeration {
    (
        $(#[$attr:meta])*
        $vis:vis enum $name:ident : $ty:ident = ($type_name:expr, $type_description:expr) {
            $( $(#[$vattr:meta])* $variant:ident = $value:literal => ($item:expr, $description:expr) ),+ $(,)?
        }
    ) => {
        $(#[$attr])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        $vis enum $name {
            $( $(#[$vattr])* $variant = $value, )+
        }

        impl $name {
            /// Every item, in declaration order.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];
            /// The item's value in the FMU.
            pub const fn value(self) -> i32 {
                self as i32
            }
            /// The item of an FMU value, if there is one.
            pub fn from_value(v: i32) -> Option<Self> {
                Self::ALL.iter().copied().find(|e| e.value() == v)
            }
        }

        $vis static $ty: $crate::EnumType = $crate::EnumType {
            name: $type_name,
            description: $type_description,
            items: &[ $( ($item, $name::$variant as i32, $description) ),+ ],
        };
    };
}

#[cfg(test)]
mod tests {
    crate::enumeration! {
        enum Light: LIGHT = ("Light", "A traffic light") {
            Red = 1 => ("red", "Stop"),
            Green = 4 => ("green", "Go"),
        }
    }

    #[test]
    fn the_enum_and_the_items_share_their_numbers() {
        assert_eq!(LIGHT.name, "Light");
        assert_eq!(LIGHT.description, "A traffic light");
        assert_eq!(LIGHT.items, &[("red", 1, "Stop"), ("green", 4, "Go")]);
        assert_eq!(Light::Green.value(), 4);
        assert_eq!(Light::from_value(1), Some(Light::Red));
        assert_eq!(Light::from_value(2), None);
        assert_eq!(Light::ALL, &[Light::Red, Light::Green]);
    }
}

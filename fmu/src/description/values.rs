//! What the description says about one variable: its FMI names, its effective `initial`, whether
//! it carries a start value and what that value is. Shared by the XML and the HTML documentation,
//! so both always agree.

use crate::model::{Access, Causality, EnumType, Initial, Var, Variability};

/// The `initial` values FMI 2.0 (section 2.2.7) allows for a causality/variability pair, the
/// default first; `None` if the pair itself is not allowed. An empty list means `initial` must
/// not be given (inputs).
pub fn allowed_initial(c: Causality, v: Variability) -> Option<&'static [Initial]> {
    use Causality as C;
    use Initial::{Approx, Calculated, Exact};
    use Variability as V;
    match (c, v) {
        (C::Parameter, V::Fixed | V::Tunable) => Some(&[Exact]),
        (C::CalculatedParameter | C::Local, V::Fixed | V::Tunable) => Some(&[Calculated, Approx]),
        (C::Input, V::Discrete | V::Continuous) => Some(&[]),
        (C::Output | C::Local, V::Constant) => Some(&[Exact]),
        (C::Output | C::Local, V::Discrete | V::Continuous) => Some(&[Calculated, Exact, Approx]),
        _ => None,
    }
}

/// The declared `initial`, or the standard's default for the variable's causality and variability.
pub fn effective_initial<M>(var: &Var<M>) -> Option<Initial> {
    var.initial.or_else(|| {
        allowed_initial(var.causality, var.variability).and_then(|list| list.first().copied())
    })
}

/// Whether FMI 2.0 requires a start value (initial exact/approx, inputs, constants); start is
/// not allowed in every other case (initial calculated).
pub fn has_start<M>(var: &Var<M>) -> bool {
    var.causality == Causality::Input
        || var.variability == Variability::Constant
        || matches!(
            effective_initial(var),
            Some(Initial::Exact | Initial::Approx)
        )
}

/// A variable's value as read through its accessor.
#[derive(Debug, Clone, Copy)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    Enumeration(i32, &'static EnumType),
}

impl Value {
    /// Reads the variable's current value from `model`.
    pub fn read<M>(access: &Access<M>, model: &mut M) -> Value {
        match access {
            Access::Real(f) => Value::Real(*f(model)),
            Access::Integer(f) => Value::Integer(*f(model)),
            Access::Boolean(f) => Value::Boolean(*f(model)),
            Access::Enumeration(f, ty) => Value::Enumeration(*f(model), ty),
        }
    }

    /// The value as an XML attribute (`xs:double`, `xs:int`, `xs:boolean`).
    pub fn xml(&self) -> String {
        match *self {
            Value::Real(x) => real(x),
            Value::Integer(i) | Value::Enumeration(i, _) => i.to_string(),
            Value::Boolean(b) => b.to_string(),
        }
    }
}

/// The FMI element name of the variable's type.
pub fn type_name<M>(access: &Access<M>) -> &'static str {
    match access {
        Access::Real(_) => "Real",
        Access::Integer(_) => "Integer",
        Access::Boolean(_) => "Boolean",
        Access::Enumeration(..) => "Enumeration",
    }
}

/// The enumeration type of the variable, if it has one.
pub fn enum_type<M>(access: &Access<M>) -> Option<&'static EnumType> {
    match access {
        Access::Enumeration(_, ty) => Some(ty),
        _ => None,
    }
}

/// An `f64` as `xs:double` that parses back to the same bits: Rust's shortest round-trip
/// form, always with a decimal point or an exponent (`5.0`, `0.1`, `1e-10`, `1e300`).
pub fn real(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "INF".into() } else { "-INF".into() }
    } else {
        format!("{x:?}")
    }
}

/// A bound (min/max) written for an Integer or Enumeration variable, which declares it as `f64`.
pub fn integer_bound(x: f64) -> String {
    if x.fract() == 0.0 && x.abs() <= f64::from(i32::MAX) {
        format!("{x:.0}")
    } else {
        real(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reals_round_trip_and_look_like_doubles() {
        for x in [
            5.0,
            0.1,
            1e-10,
            -2.5e-300,
            1e300,
            123456789.125,
            f64::MIN_POSITIVE,
            f64::MAX,
            -0.0,
            1.0 / 3.0,
        ] {
            let s = real(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
            assert!(s.contains('.') || s.contains('e'), "{s}");
        }
        assert_eq!(real(5.0), "5.0");
        assert_eq!(real(1e-10), "1e-10");
        assert_eq!(real(f64::INFINITY), "INF");
    }

    #[test]
    fn integer_bounds() {
        assert_eq!(integer_bound(3.0), "3");
        assert_eq!(integer_bound(-7.0), "-7");
        assert_eq!(integer_bound(0.5), "0.5");
    }

    #[test]
    fn initial_table() {
        use Causality as C;
        use Variability as V;
        assert_eq!(
            allowed_initial(C::Parameter, V::Fixed),
            Some(&[Initial::Exact][..])
        );
        assert_eq!(allowed_initial(C::Parameter, V::Continuous), None);
        assert_eq!(allowed_initial(C::Input, V::Fixed), None);
        assert_eq!(allowed_initial(C::Input, V::Continuous), Some(&[][..]));
        assert_eq!(allowed_initial(C::CalculatedParameter, V::Discrete), None);
        assert_eq!(allowed_initial(C::Output, V::Fixed), None);
        assert_eq!(
            allowed_initial(C::Local, V::Tunable).and_then(|l| l.first().copied()),
            Some(Initial::Calculated)
        );
    }
}

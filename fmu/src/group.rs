//! Variables stated once, and groups of them that several models share.
//!
//! [`group!`](crate::group) declares a struct whose fields are the variables, each with its start
//! value and its declaration on one line; it generates the struct, its `Default` and its
//! [`Group`] impl. A model embeds a group as a field and lists the group's variables among its
//! own with [`Group::variables`] and a [`Lens`] to that field: the arm's geometry is declared in
//! one place and used by every FMU of the arm, with one description each.
//!
//! Value accessors stay plain function pointers ([`crate::Access`]): a lens is a type, not a
//! value, so the accessor `|m| &mut L::get(m).field` captures nothing.

use crate::Var;
use std::collections::{BTreeMap, BTreeSet};
use std::marker::PhantomData;
use std::sync::{Mutex, OnceLock};

/// Where a value of type `T` lives inside a value of type `M`.
pub trait Lens<M, T> {
    fn get(m: &mut M) -> &mut T;
}

/// The value itself: a model's own group list uses it.
pub struct Id;

impl<M> Lens<M, M> for Id {
    fn get(m: &mut M) -> &mut M {
        m
    }
}

/// `A` then `B`: a group nested in a group.
pub struct Then<A, B, Mid>(PhantomData<(A, B, Mid)>);

impl<M, Mid: 'static, T, A: Lens<M, Mid>, B: Lens<Mid, T>> Lens<M, T> for Then<A, B, Mid> {
    fn get(m: &mut M) -> &mut T {
        B::get(A::get(m))
    }
}

/// A set of declared variables stored in one struct.
pub trait Group: Sized {
    /// The declarations, reaching the group inside `M` through `L`, in field order.
    fn variables<M, L: Lens<M, Self>>() -> Vec<Var<M>>;
}

/// Declares a struct whose fields are variables (or embedded groups, or plain state), with
/// their start values and declarations stated once:
///
/// ```ignore
/// fmu::group! {
///     #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
///     pub struct Links {
///         pub l1: f64 = 0.4 => parameter("l1", "Length of link 1").unit("m").min(0.0),
///         pub arm: Other = Other::default() => group,
///         pub cache: Vec<f64> = Vec::new(),
///     }
/// }
/// ```
///
/// A `=> ctor(name, description)` field is declared with `Var::ctor` and the chained
/// modifiers of [`Var`]; an array field declares its elements, `=> [0] ctor(...); [1] ctor(...)`;
/// `=> group` lists an embedded [`Group`]'s variables in place, `=> group("p.")` with the
/// prefix `p.` on their names; a field
/// without `=>` is stored and defaulted but not declared. Outer attributes (derives, doc
/// comments, `#[serde(skip)]`) pass through.
#[macro_export]
macro_rules! group {
    (
        $(#[$attr:meta])*
        $vis:vis struct $name:ident {
            $(
                $(#[$fattr:meta])*
                $fvis:vis $field:ident : $ty:ty = $start:expr
                $(=> $(
                    $([$idx:literal])?
                    $ctor:ident $( ( $($arg:expr),* $(,)? ) $( . $modifier:ident ( $($marg:expr),* ) )* )?
                );+ )?
            ),* $(,)?
        }
    ) => {
        $(#[$attr])*
        $vis struct $name {
            $( $(#[$fattr])* $fvis $field : $ty, )*
        }

        impl ::core::default::Default for $name {
            fn default() -> Self {
                $name { $( $field: $start, )* }
            }
        }

        impl $crate::group::Group for $name {
            #[allow(clippy::vec_init_then_push)]
            fn variables<M, L: $crate::group::Lens<M, Self>>() -> ::std::vec::Vec<$crate::Var<M>> {
                #[allow(unused_mut)]
                let mut vars = ::std::vec::Vec::new();
                $( $( $(
                    $crate::group!(@var vars, $name, M, L, $field [$($idx)?], $ty,
                        $ctor $( ( $($arg),* ) $( . $modifier ( $($marg),* ) )* )?);
                )+ )? )*
                vars
            }
        }
    };
    (@var $vars:ident, $name:ident, $m:ident, $l:ident, $field:ident [], $ty:ty,
        group ( $prefix:expr )) => {{
        $crate::lens!($name: Field => $field: $ty);
        $vars.extend($crate::group::prefixed(
            $prefix,
            <$ty as $crate::group::Group>::variables::<$m, $crate::group::Then<$l, Field, $name>>(),
        ));
    }};
    (@var $vars:ident, $name:ident, $m:ident, $l:ident, $field:ident [], $ty:ty, group) => {{
        $crate::lens!($name: Field => $field: $ty);
        $vars.extend(<$ty as $crate::group::Group>::variables::<
            $m,
            $crate::group::Then<$l, Field, $name>,
        >());
    }};
    (@var $vars:ident, $name:ident, $m:ident, $l:ident, $field:ident [$($idx:literal)?], $ty:ty,
        $ctor:ident ( $($arg:expr),* ) $( . $modifier:ident ( $($marg:expr),* ) )*) => {
        $vars.push(
            $crate::Var::$ctor($($arg,)* |m: &mut $m| &mut $l::get(m).$field $([$idx])?)
                $( . $modifier ( $($marg),* ) )*
        );
    };
}

/// Names the field of a struct where a group lives, for [`Group::variables`]:
/// `fmu::lens!(MyModel: LinksOf => links: Links)` declares the type `LinksOf`, a
/// [`Lens`] from `MyModel` to its field `links` of type `Links`.
#[macro_export]
macro_rules! lens {
    ($outer:ty : $( $lens:ident => $field:ident : $ty:ty ),+ $(,)?) => {
        $(
            struct $lens;
            impl $crate::group::Lens<$outer, $ty> for $lens {
                fn get(m: &mut $outer) -> &mut $ty {
                    &mut m.$field
                }
            }
        )+
    };
}

/// `vars` with `prefix` before each name and before the names their `depends_on` lists (a
/// group's outputs depend on the group's inputs, so a group's `depends_on` names only its own
/// variables): `=> group("arm2.")` embeds a second copy of a group. The names are interned, so each distinct name is allocated once per process however
/// many instances declare it.
pub fn prefixed<M>(prefix: &'static str, vars: Vec<Var<M>>) -> Vec<Var<M>> {
    vars.into_iter()
        .map(|mut v| {
            v.name = intern(&format!("{prefix}{}", v.name));
            v.depends_on = v.depends_on.map(|d| intern_list(prefix, d));
            v
        })
        .collect()
}

/// Ordered, not hashed: no thread-local hash keys (see `crate::ffi`).
type Interned = (
    BTreeSet<&'static str>,
    BTreeMap<Vec<&'static str>, &'static [&'static str]>,
);

fn interned() -> std::sync::MutexGuard<'static, Interned> {
    static NAMES: OnceLock<Mutex<Interned>> = OnceLock::new();
    NAMES
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn intern(name: &str) -> &'static str {
    let mut table = interned();
    if let Some(&known) = table.0.get(name) {
        return known;
    }
    let leaked: &'static str = Box::leak(name.to_owned().into_boxed_str());
    table.0.insert(leaked);
    leaked
}

fn intern_list(prefix: &str, names: &[&str]) -> &'static [&'static str] {
    let list: Vec<&'static str> = names
        .iter()
        .map(|n| intern(&format!("{prefix}{n}")))
        .collect();
    let mut table = interned();
    if let Some(&known) = table.1.get(&list) {
        return known;
    }
    let leaked: &'static [&'static str] = Box::leak(list.clone().into_boxed_slice());
    table.1.insert(list, leaked);
    leaked
}

/// A model's declarations from its [`group!`](crate::group) struct: the body of
/// [`crate::Model::variables`].
pub fn variables<M: Group>() -> Vec<Var<M>> {
    M::variables::<M, Id>()
}

#[cfg(test)]
mod tests {
    use crate::{Access, Causality, Var, Variability};

    crate::group! {
        #[derive(Debug, Clone, PartialEq)]
        pub struct Inner {
            pub a: f64 = 1.5 => parameter("a", "A length").unit("m").min(0.0),
            pub n: i32 = 3 => input("n", "A count"),
        }
    }

    crate::group! {
        #[derive(Debug, Clone, PartialEq)]
        pub struct Outer {
            pub first: bool = true => parameter("first", "A flag").tunable(),
            pub inner: Inner = Inner { a: 2.5, ..Inner::default() } => group,
            pub hidden: Vec<f64> = vec![7.0],
            pub y: f64 = -1.0 => output("y", "An output").depends_on(&["n"]),
            pub pair: [f64; 2] = [5.0, 6.0] => [1] local("p1", "Second"); [0] local("p0", "First"),
            pub copy: Inner = Inner::default() => group("c."),
        }
    }

    fn real(v: &Var<Outer>, m: &mut Outer) -> f64 {
        match v.access {
            Access::Real(f) => *f(m),
            _ => f64::NAN,
        }
    }

    #[test]
    fn fields_and_starts_come_from_the_one_table() {
        let m = Outer::default();
        assert_eq!(
            m,
            Outer {
                first: true,
                inner: Inner { a: 2.5, n: 3 },
                hidden: vec![7.0],
                y: -1.0,
                pair: [5.0, 6.0],
                copy: Inner { a: 1.5, n: 3 },
            }
        );
    }

    #[test]
    fn a_nested_group_lists_its_variables_in_place_and_reaches_its_fields() {
        let vars = super::variables::<Outer>();
        let names: Vec<_> = vars.iter().map(|v| v.name).collect();
        assert_eq!(names, ["first", "a", "n", "y", "p1", "p0", "c.a", "c.n"]);
        assert_eq!(vars[0].variability, Variability::Tunable);
        assert_eq!((vars[1].unit, vars[1].min), (Some("m"), Some(0.0)));
        assert_eq!(vars[1].description, "A length");
        assert_eq!(vars[2].causality, Causality::Input);
        assert_eq!(vars[2].variability, Variability::Discrete);
        assert_eq!(vars[3].depends_on, Some(&["n"][..]));
        let mut m = Outer::default();
        assert_eq!(real(&vars[1], &mut m), 2.5);
        if let Access::Real(f) = vars[1].access {
            *f(&mut m) = 4.0;
        }
        assert_eq!(m.inner.a, 4.0);
        if let Access::Integer(f) = vars[2].access {
            *f(&mut m) = 9;
        }
        assert_eq!(m.inner.n, 9);
        assert_eq!(real(&vars[3], &mut m), -1.0);
        assert_eq!((real(&vars[4], &mut m), real(&vars[5], &mut m)), (6.0, 5.0));
        if let Access::Real(f) = vars[6].access {
            *f(&mut m) = 8.0;
        }
        assert_eq!((m.copy.a, m.inner.a), (8.0, 4.0));
        assert_eq!(vars[6].description, "A length");
    }

    crate::group! {
        pub struct Feed {
            pub u: f64 = 0.0 => input("u", "In"),
            pub y: f64 = 0.0 => output("y", "Out").depends_on(&["u"]),
        }
    }

    crate::group! {
        pub struct Two {
            pub left: Feed = Feed::default() => group("l_"),
            pub right: Feed = Feed::default() => group("r_"),
        }
    }

    #[test]
    fn a_prefixed_group_renames_its_dependencies_too() {
        let first = super::variables::<Two>();
        let names: Vec<_> = first.iter().map(|v| v.name).collect();
        assert_eq!(names, ["l_u", "l_y", "r_u", "r_y"]);
        assert_eq!(first[1].depends_on, Some(&["l_u"][..]));
        assert_eq!(first[3].depends_on, Some(&["r_u"][..]));
        // A second declaration reuses the interned names.
        let again = super::variables::<Two>();
        assert!(std::ptr::eq(first[3].name, again[3].name));
    }
}

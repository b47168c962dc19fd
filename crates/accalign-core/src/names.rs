//! The names of the model choices, defined once: the spelling the command line, the Python
//! package and the output files use (conventions §7). Every choice type implements [`Named`];
//! its [`core::str::FromStr`] accepts the name in snake_case or kebab-case.
//!
//! # Examples
//!
//! ```
//! use accalign_core::gravity::GravityModel;
//! use accalign_core::names::Named;
//!
//! assert_eq!(GravityModel::PaperEq9Linear.name(), "paper_eq9");
//! assert_eq!("paper-eq8".parse::<GravityModel>(), Ok(GravityModel::PaperEq8));
//! let e = "eq7".parse::<GravityModel>().unwrap_err();
//! assert_eq!(e.to_string(), "unknown gravity model, expected one of 'closed_form', 'paper_eq8', 'paper_eq9'");
//! ```

use core::fmt;
use core::marker::PhantomData;

/// A closed set of named choices.
pub trait Named: Copy + PartialEq + 'static {
    /// What a choice is, for messages ("gravity model").
    const KIND: &'static str;
    /// Every choice, the default first.
    const ALL: &'static [Self];

    /// The choice's name, snake_case.
    fn name(self) -> &'static str;

    /// The choice named `s` (snake_case, or kebab-case as on the command line).
    fn from_name(s: &str) -> Result<Self, UnknownName<Self>> {
        Self::ALL
            .iter()
            .copied()
            .find(|c| same_name(c.name(), s))
            .ok_or(UnknownName(PhantomData))
    }
}

/// `name` equals `s` with `-` read as `_`.
fn same_name(name: &str, s: &str) -> bool {
    name.len() == s.len()
        && name
            .bytes()
            .zip(s.bytes())
            .all(|(a, b)| a == b || (a == b'_' && b == b'-'))
}

/// A name that is none of `T`'s; its message lists the valid ones.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct UnknownName<T>(PhantomData<T>);

impl<T: Named> fmt::Display for UnknownName<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown {}, expected one of ", T::KIND)?;
        for (i, c) in T::ALL.iter().enumerate() {
            let sep = if i == 0 { "" } else { ", " };
            write!(f, "{sep}'{}'", c.name())?;
        }
        Ok(())
    }
}

impl<T: Named> fmt::Debug for UnknownName<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

impl<T: Named> core::error::Error for UnknownName<T> {}

/// Implements [`Named`] and `FromStr` for an enum from `(variant, name)` pairs, the default
/// first (also for the choice types of the crates built on the core).
///
/// ```
/// #[derive(Clone, Copy, Debug, PartialEq)]
/// enum Axes { Frd, Flu }
/// accalign_core::named!(Axes, "axes", [(Frd, "frd"), (Flu, "flu")]);
///
/// use accalign_core::names::Named;
/// assert_eq!(Axes::ALL, &[Axes::Frd, Axes::Flu]);
/// assert_eq!("flu".parse::<Axes>(), Ok(Axes::Flu));
/// ```
#[macro_export]
macro_rules! named {
    ($ty:ty, $kind:literal, [$(($variant:ident, $name:literal)),+ $(,)?]) => {
        impl $crate::names::Named for $ty {
            const KIND: &'static str = $kind;
            const ALL: &'static [Self] = &[$(Self::$variant),+];

            fn name(self) -> &'static str {
                match self {
                    $(Self::$variant => $name),+
                }
            }
        }

        impl ::core::str::FromStr for $ty {
            type Err = $crate::names::UnknownName<Self>;

            fn from_str(s: &str) -> ::core::result::Result<Self, Self::Err> {
                <Self as $crate::names::Named>::from_name(s)
            }
        }
    };
}

//! Scalar float functions that work with `std` and without it (nalgebra's `libm` backend).

use nalgebra::{ComplexField, RealField};

macro_rules! unary {
    ($($name:ident),*) => {$(
        #[doc = concat!("`", stringify!($name), "(x)` for `f64`, in std and no_std builds.")]
        #[inline]
        pub fn $name(x: f64) -> f64 {
            <f64 as ComplexField>::$name(x)
        }
    )*};
}

unary!(
    sin, cos, tan, asin, acos, atan, sqrt, exp, ln, abs, floor, ceil
);

/// `atan2(y, x)` (rad) in (−π, π].
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    <f64 as RealField>::atan2(y, x)
}

/// `sqrt(x² + y²)` without undue overflow.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    <f64 as ComplexField>::hypot(x, y)
}

/// `x` raised to the power `p`.
#[inline]
pub fn powf(x: f64, p: f64) -> f64 {
    <f64 as ComplexField>::powf(x, p)
}

//! Scalar float functions that work with `std` and without it (nalgebra's `libm` backend), and
//! `sin`/`cos` of several values at once for SIMD registers ([`sin_cos_lanes`]).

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

/// Largest `|x|` (rad) that [`sin_cos_lanes`] takes: below 3π/4, so that the quadrant `k` is
/// −1, 0 or 1 (latitudes are within ±π/2).
pub const SIN_COS_LANES_MAX_RAD: f64 = 2.35;

/// `(sin x, cos x)` of `L` values at once, written without branches so that the compiler
/// evaluates the lanes in SIMD registers; `None` unless every `|x| ≤`
/// [`SIN_COS_LANES_MAX_RAD`] (NaN included), for the caller to take the scalar path.
///
/// The reduction and the polynomials are fdlibm's (`__rem_pio2` medium path in two rounds,
/// good to 118 bits; `__kernel_sin`, `__kernel_cos` on `|r| ≤ π/4`, polynomial error below
/// 2⁻⁵⁸), so each result is within 1 ulp of the true value, like the scalar `sin`/`cos` of
/// the platform; the two may round differently in the last bit (measured in the tests: at
/// most 1 ulp apart on 10⁶ random points, 6 % of which differ in the last bit of `sin` or
/// `cos`).
#[inline(always)]
pub fn sin_cos_lanes<const L: usize>(x: &[f64; L]) -> Option<([f64; L], [f64; L])> {
    let in_range = x
        .iter()
        .fold(true, |ok, &xi| ok & (abs(xi) <= SIN_COS_LANES_MAX_RAD));
    if !in_range {
        return None;
    }
    let (mut s, mut c) = ([0.0; L], [0.0; L]);
    for i in 0..L {
        (s[i], c[i]) = sin_cos_reduced(x[i]);
    }
    Some((s, c))
}

/// One lane of [`sin_cos_lanes`], `|x| < 3π/4`, branch-free.
#[inline(always)]
fn sin_cos_reduced(x: f64) -> (f64, f64) {
    // fdlibm's splitting of π/2 (e_rem_pio2.c), its bits as printed there.
    const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000); // first 33 bits of π/2
    const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000); // next 33 bits
    const PIO2_2T: f64 = f64::from_bits(0x3BA3_198A_2E03_7073); // π/2 − (PIO2_1 + PIO2_2)
    const TO_INT: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵², rounds to the nearest integer
    let k = (x * core::f64::consts::FRAC_2_PI + TO_INT) - TO_INT;
    let t = x - k * PIO2_1; // exact for k ∈ {−1, 0, 1} (Sterbenz)
    let w = k * PIO2_2;
    let r = t - w;
    let w = k * PIO2_2T - ((t - r) - w);
    let y0 = r - w;
    let y1 = (r - y0) - w;
    let (sr, cr) = (kernel_sin(y0, y1), kernel_cos(y0, y1));
    if k == 0.0 {
        (sr, cr)
    } else {
        (k * cr, -k * sr)
    }
}

/// fdlibm's `__kernel_sin(x, y, 1)` (k_sin.c, coefficients as printed there): `sin(x + y)`
/// for `|x| ≤ π/4`, `|y|` ≪ ulp(x).
#[inline(always)]
fn kernel_sin(x: f64, y: f64) -> f64 {
    const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
    const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
    const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
    const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
    const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
    const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// fdlibm's `__kernel_cos(x, y)` (k_cos.c, coefficients as printed there): `cos(x + y)`
/// for `|x| ≤ π/4`, `|y|` ≪ ulp(x).
#[inline(always)]
fn kernel_cos(x: f64, y: f64) -> f64 {
    const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
    const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
    const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
    const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
    const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
    const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Distance in units in the last place between two finite values of the same sign.
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} vs {b}");
        a.to_bits().abs_diff(b.to_bits())
    }

    #[test]
    fn lanes_are_within_one_ulp_of_the_platform_sin_cos() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let mut worst = (0, 0);
        let mut differ = 0;
        for _ in 0..125_000 {
            let x: [f64; 8] = core::array::from_fn(|_| {
                rng.random_range(-SIN_COS_LANES_MAX_RAD..=SIN_COS_LANES_MAX_RAD)
            });
            let (s, c) = sin_cos_lanes(&x).unwrap();
            for i in 0..8 {
                let (us, uc) = (ulps(s[i], x[i].sin()), ulps(c[i], x[i].cos()));
                differ += usize::from(us + uc > 0);
                worst = (worst.0.max(us), worst.1.max(uc));
            }
        }
        assert!(
            worst.0 <= 1 && worst.1 <= 1,
            "worst ulps (sin, cos) {worst:?}"
        );
        assert!(differ < 80_000, "{differ} of 10⁶ differ"); // 59 843 measured
    }

    #[test]
    fn lanes_at_the_edges_of_the_reduction() {
        use core::f64::consts::{FRAC_PI_2, FRAC_PI_4};
        let edges = [
            0.0,
            -0.0,
            1e-300,
            5e-324,
            -1e-9,
            FRAC_PI_4,
            f64::from_bits(FRAC_PI_4.to_bits() + 1),
            FRAC_PI_2,
            -FRAC_PI_2,
            f64::from_bits(FRAC_PI_2.to_bits() - 1),
            SIN_COS_LANES_MAX_RAD,
            -SIN_COS_LANES_MAX_RAD,
        ];
        for x in edges {
            let (s, c) = sin_cos_lanes(&[x]).unwrap();
            assert!(
                ulps(s[0], x.sin()) <= 1,
                "sin {x:e}: {} vs {}",
                s[0],
                x.sin()
            );
            assert!(
                ulps(c[0], x.cos()) <= 1,
                "cos {x:e}: {} vs {}",
                c[0],
                x.cos()
            );
        }
        assert_eq!(
            sin_cos_lanes(&[0.0, -0.0]).unwrap().0[1].to_bits(),
            (-0.0f64).to_bits()
        );
    }

    #[test]
    fn lanes_refuse_what_the_reduction_does_not_cover() {
        assert!(sin_cos_lanes(&[0.1, 2.36]).is_none());
        assert!(sin_cos_lanes(&[f64::NAN, 0.0]).is_none());
        assert!(sin_cos_lanes(&[f64::INFINITY]).is_none());
    }
}

//! Runtime choice of the widest SIMD instructions for the sample loops ([`widest`]), and the
//! one loop step written with explicit instructions ([`Isa::transpose3`]); the only `unsafe`
//! of the crate.
//!
//! A wheel is built for the baseline x86-64 (SSE2: two `f64` per register). On a CPU with
//! AVX2 the same loop, compiled a second time with AVX2 enabled, evaluates four per register:
//! the lanes kernel of `d_terms` (accalign-core `motion::lanes`) takes 7.3 ns per sample
//! instead of 14.2 ns on one core, in cache (the core bench's `d_exact_lanes_avx2` and
//! `d_exact_lanes`, AMD EPYC; BENCHMARKS.md).

#![allow(unsafe_code)]

use accalign_core::motion::lanes::LANES;

/// The instructions a loop given to [`widest`] is compiled for. A value with AVX2 is made
/// only on a CPU that has it, so that the loop may use AVX2 instructions where it holds one.
#[derive(Clone, Copy, Debug)]
pub struct Isa {
    avx2: bool,
}

impl Isa {
    /// The baseline of the build (SSE2 on x86-64), on any CPU.
    pub const BASELINE: Self = Self { avx2: false };

    /// The 3-vectors of [`LANES`] samples, `rows` (sample `l`'s at `3l .. 3l + 3`), by
    /// component into `lanes`: component `c` of sample `l` at `lanes[c][l]`.
    ///
    /// With AVX2, four samples take three 32-byte loads, six shuffles and three 32-byte
    /// stores instead of twelve 8-byte loads and stores: the compiler does not find the
    /// shuffles itself, and the 8-byte stores held `d_terms`'s gather at one store per cycle.
    #[inline(always)]
    pub fn transpose3(self, rows: &[f64; 3 * LANES], lanes: &mut [[f64; LANES]; 3]) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: an `Isa` with `avx2` is made only by `widest`, after checking the CPU.
            return unsafe { transpose3_avx(rows, lanes) };
        }
        for (c, lane) in lanes.iter_mut().enumerate() {
            for (l, v) in lane.iter_mut().enumerate() {
                *v = rows[3 * l + c];
            }
        }
    }
}

/// Asks the caches for the lines of `values` ahead of their use (to L2): a hint, without
/// effect on any result.
#[inline(always)]
pub fn prefetch(values: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    for line in values.chunks(8) {
        use core::arch::x86_64::{_MM_HINT_T1, _mm_prefetch};
        // SAFETY: a prefetch reads nothing into the program and never faults.
        unsafe { _mm_prefetch::<_MM_HINT_T1>(line.as_ptr().cast()) };
    }
}

/// [`Isa::transpose3`] with AVX: for each half of the samples, the three registers
/// `[x0 y0 z0 x1] [y1 z1 x2 y2] [z2 x3 y3 z3]` regrouped by 128-bit halves into
/// `[x0 y0 x2 y2] [z0 x1 z2 x3] [y1 z1 y3 z3]`, then interleaved into `[x0 x1 x2 x3]`,
/// `[y0 y1 y2 y3]`, `[z0 z1 z2 z3]`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
fn transpose3_avx(rows: &[f64; 3 * LANES], lanes: &mut [[f64; LANES]; 3]) {
    use core::arch::x86_64::{
        _mm256_loadu_pd, _mm256_permute2f128_pd, _mm256_shuffle_pd, _mm256_storeu_pd,
    };
    for half in 0..LANES / 4 {
        let src = rows[12 * half..12 * half + 12].as_ptr();
        // SAFETY: the three loads read `rows[12 half .. 12 half + 12]`, in bounds.
        let (a, b, c) = unsafe {
            (
                _mm256_loadu_pd(src),
                _mm256_loadu_pd(src.add(4)),
                _mm256_loadu_pd(src.add(8)),
            )
        };
        let m0 = _mm256_permute2f128_pd::<0x30>(a, b);
        let m1 = _mm256_permute2f128_pd::<0x21>(a, c);
        let m2 = _mm256_permute2f128_pd::<0x30>(b, c);
        let xyz = [
            _mm256_shuffle_pd::<0b1010>(m0, m1),
            _mm256_shuffle_pd::<0b0101>(m0, m2),
            _mm256_shuffle_pd::<0b1010>(m1, m2),
        ];
        for (lane, v) in lanes.iter_mut().zip(xyz) {
            let dst = lane[4 * half..4 * half + 4].as_mut_ptr();
            // SAFETY: the store writes `lane[4 half .. 4 half + 4]`, in bounds.
            unsafe { _mm256_storeu_pd(dst, v) };
        }
    }
}

/// `g(isa)`, compiled with AVX2 enabled when the CPU has it (checked once per call, a cached
/// CPUID bit), as it is otherwise; `isa` says which. Every function `g` calls must be inlined
/// into it for the wider instructions to reach it (`#[inline(always)]` on the kernel and its
/// helpers).
#[inline(always)]
pub fn widest<R>(g: impl FnOnce(Isa) -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: `with_avx2` only requires that the CPU has AVX2, checked just above.
        return unsafe { with_avx2(g) };
    }
    g(Isa::BASELINE)
}

/// `g(isa)` compiled with AVX2, `isa` saying so.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn with_avx2<R>(g: impl FnOnce(Isa) -> R) -> R {
    g(Isa { avx2: true })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transposition_is_the_same_with_every_isa() {
        let rows: [f64; 3 * LANES] = core::array::from_fn(|i| i as f64 + 0.5);
        let mut expected = [[0.0; LANES]; 3];
        for (l, row) in rows.chunks(3).enumerate() {
            for (c, v) in row.iter().enumerate() {
                expected[c][l] = *v;
            }
        }
        let mut baseline = [[f64::NAN; LANES]; 3];
        Isa::BASELINE.transpose3(&rows, &mut baseline);
        assert_eq!(baseline, expected);
        let mut widest_isa = [[f64::NAN; LANES]; 3];
        widest(|isa| isa.transpose3(&rows, &mut widest_isa));
        assert_eq!(widest_isa, expected);
    }
}

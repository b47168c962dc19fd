//! Runtime choice of the widest SIMD instructions for the sample loops ([`widest`]); the only
//! `unsafe` of the crate.
//!
//! A wheel is built for the baseline x86-64 (SSE2: two `f64` per register). On a CPU with
//! AVX2 the same loop, compiled a second time with AVX2 enabled, evaluates four per register:
//! the lanes kernel of `d_terms` (accalign-core `motion::lanes`) takes 7.3 ns per sample
//! instead of 14.2 ns on one core, in cache (the core bench's `d_exact_lanes_avx2` and
//! `d_exact_lanes`, AMD EPYC; BENCHMARKS.md).

#![allow(unsafe_code)]

/// `g()`, compiled with AVX2 enabled when the CPU has it (checked once per call, a cached
/// CPUID bit), as it is otherwise. Every function `g` calls must be inlined into it for the
/// wider instructions to reach it (`#[inline(always)]` on the kernel and its helpers).
#[inline(always)]
pub fn widest<R>(g: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: `with_avx2` only requires that the CPU has AVX2, checked just above.
        return unsafe { with_avx2(g) };
    }
    g()
}

/// `g()` compiled with AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn with_avx2<R>(g: impl FnOnce() -> R) -> R {
    g()
}

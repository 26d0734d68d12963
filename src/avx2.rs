//! Runs a loop compiled for AVX2 where the CPU has it.
//!
//! Why: the release build targets baseline x86-64 (SSE2, 4 f32 lanes), so the host loops of
//! the learner (tanh, the inference copy, the fused optimiser) vectorise 4 wide. Compiled for
//! AVX2 they run 8 wide: tanh over a `[64, 64]` activation takes 2.9 µs instead of 5.6 µs
//! (docs/benchmarks.md). The results are the same bits either way: these loops are
//! IEEE additions, multiplications, divisions, square roots and bit operations, which round
//! the same in every lane width, and Rust never fuses a multiply and an add on its own (FMA is
//! not enabled here).

/// `f()`, compiled with AVX2 if this CPU supports it, else as it is. Mark the closure
/// `#[inline(always)]` (and what it calls): only code inlined into the AVX2 function is
/// compiled for AVX2.
#[inline]
pub(crate) fn with_avx2<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        return unsafe { in_avx2(f) };
    }
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn in_avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}

//! Runtime CPU-feature dispatch for the hand-written dense kernels.
//!
//! The crate is built for the baseline x86-64 target (SSE2), so the column axpys and dots of
//! the Cholesky factorisation, the triangular solves and the Riccati vector passes run two
//! lanes wide. [`multiversion!`] compiles one body twice, once as is and once with AVX2
//! enabled, and picks the wide copy when the CPU has it (detected once, then a cached load).
//!
//! Invariant: both copies compute bit-identical results. Rust never contracts `a * b + c`
//! into a fused multiply-add and never reorders floating-point reductions, so enabling wider
//! vectors changes only how many lanes run at once, not the arithmetic.

/// Define a free function whose body is compiled for the baseline target and for AVX2, with
/// the AVX2 copy chosen at run time when available.
macro_rules! multiversion {
    ($(#[$m:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block) => {
        $(#[$m])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[inline(always)]
            fn body($($arg: $ty),*) $(-> $ret)? $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                fn wide($($arg: $ty),*) $(-> $ret)? {
                    body($($arg),*)
                }
                if std::is_x86_feature_detected!("avx2") {
                    // SAFETY: the running CPU supports AVX2, the only feature `wide` enables.
                    return unsafe { wide($($arg),*) };
                }
            }
            body($($arg),*)
        }
    };
}
pub(crate) use multiversion;

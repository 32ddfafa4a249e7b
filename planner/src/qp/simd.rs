//! Runtime CPU-feature dispatch for the hand-written dense kernels.
//!
//! The crate is built for the baseline x86-64 target (SSE2), so the column axpys and dots of
//! the Cholesky factorisation, the triangular solves and the Riccati vector passes run two
//! lanes wide. [`multiversion!`] compiles one body twice, once as is and once with AVX2
//! enabled, and picks the AVX2 copy when the CPU has it (detected once, then a cached load);
//! [`wide`] does the same for a closure. (An AVX-512F copy was measured: no gain beyond
//! noise, these passes are bound by memory traffic, so it is not built.)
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

/// Run `f` compiled for AVX2 when the CPU has it: the closure (and whatever the compiler
/// inlines into it, such as nalgebra's generic `gemv`) is instantiated inside a function with
/// AVX2 enabled. For methods, whose bodies cannot go through [`multiversion!`]; the body
/// should be `#[inline(always)]`.
#[inline(always)]
pub(crate) fn wide<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn run<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the running CPU supports AVX2, the only feature `run` enables.
            return unsafe { run(f) };
        }
    }
    f()
}

#[cfg(test)]
mod tests {
    use super::*;

    multiversion! {
    fn dot_axpy(a: f64, x: &[f64], y: &mut [f64]) -> f64 {
        for (yi, xi) in y.iter_mut().zip(x) {
            *yi += a * xi;
        }
        x.iter().zip(y.iter()).map(|(p, q)| p * q).sum()
    }
    }

    #[test]
    fn dispatched_copies_compute_the_same_bits_as_plain_code() {
        let x: Vec<f64> = (0..37).map(|i| (i as f64 * 0.7).sin() * 1e3).collect();
        let mut y1: Vec<f64> = (0..37).map(|i| (i as f64 * 1.3).cos() / 7.0).collect();
        let mut y2 = y1.clone();
        let d1 = dot_axpy(0.3, &x, &mut y1);
        for (yi, xi) in y2.iter_mut().zip(&x) {
            *yi += 0.3 * xi;
        }
        let d2: f64 = x.iter().zip(&y2).map(|(p, q)| p * q).sum();
        assert_eq!(d1.to_bits(), d2.to_bits());
        assert_eq!(y1, y2);
        let w = wide(|| x.iter().map(|v| v * 1.1).sum::<f64>());
        assert_eq!(
            w.to_bits(),
            x.iter().map(|v| v * 1.1).sum::<f64>().to_bits()
        );
    }
}

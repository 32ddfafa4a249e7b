//! Dense kernels for the stage blocks: GEMM on (possibly transposed) blocks, an in-place
//! Cholesky factorisation with dynamic regularisation, and triangular solves.
//!
//! Why not nalgebra's own routines: `Matrix::gemm_tr` does not reach matrixmultiply's SIMD
//! kernels, and `Cholesky::new` takes its matrix by value and fails on a tiny pivot instead of
//! regularising it. Everything here works in place on preallocated `DMatrix`/`DVector` storage.
//!
//! Invariants: matrices are nalgebra's column-major storage; no function allocates (the
//! matrixmultiply kernel itself uses a short-lived packing buffer per call).

use nalgebra::{DMatrix, DVector};

use super::simd::multiversion;

/// Whether an operand of [`gemm`] is used as stored or transposed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// Use the matrix as stored.
    N,
    /// Use its transpose.
    T,
}

fn shape(m: &DMatrix<f64>, op: Op) -> (usize, usize, isize, isize) {
    let (r, c) = m.shape();
    let ld = r as isize;
    match op {
        Op::N => (r, c, 1, ld),
        Op::T => (c, r, ld, 1),
    }
}

/// `c ← alpha · op(a) · op(b) + beta · c` for whole matrices.
///
/// Panics only on a dimension mismatch, which is a programming error inside this crate
/// (all shapes are fixed when the workspace is built).
pub fn gemm(
    alpha: f64,
    a: &DMatrix<f64>,
    opa: Op,
    b: &DMatrix<f64>,
    opb: Op,
    beta: f64,
    c: &mut DMatrix<f64>,
) {
    let (m, k, rsa, csa) = shape(a, opa);
    let (k2, n, rsb, csb) = shape(b, opb);
    assert_eq!(k, k2, "gemm: inner dimensions differ");
    assert_eq!(c.shape(), (m, n), "gemm: output shape differs");
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if beta == 0.0 {
            c.fill(0.0);
        } else {
            *c *= beta;
        }
        return;
    }
    let ldc = m as isize;
    // SAFETY: the three matrices are distinct borrows (c is &mut, so it cannot alias a or b);
    // the strides and dimensions describe exactly their column-major storage.
    unsafe {
        matrixmultiply::dgemm(
            m,
            k,
            n,
            alpha,
            a.as_ptr(),
            rsa,
            csa,
            b.as_ptr(),
            rsb,
            csb,
            beta,
            c.as_mut_ptr(),
            1,
            ldc,
        );
    }
}

/// Outcome of [`cholesky_in_place`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CholeskyReport {
    /// Pivots that were below the threshold and replaced by the regularisation value.
    pub regularized_pivots: usize,
    /// Whether a pivot was NaN or infinite (the factor is then unusable).
    pub non_finite: bool,
}

multiversion! {
/// Factor the symmetric matrix `a = L Lᵀ` in place (lower triangle; the strict upper triangle
/// is left untouched and never read).
///
/// Dynamic regularisation: a pivot `≤ eps` is replaced by `delta` (absolute values: the
/// stage Hessians mix O(1) cost entries with huge barrier and penalty weights, so a threshold
/// relative to the largest diagonal would wipe out legitimate small pivots). That keeps the
/// recursion going on PSD-only or slightly indefinite (rounding) blocks; iterative refinement
/// against the unregularised system then removes the perturbation's effect.
pub fn cholesky_in_place(a: &mut DMatrix<f64>, eps: f64, delta: f64) -> CholeskyReport {
    let n = a.nrows();
    debug_assert_eq!(a.ncols(), n);
    let mut report = CholeskyReport::default();
    let data = a.as_mut_slice();
    for j in 0..n {
        let mut pivot = data[j + j * n];
        if !pivot.is_finite() {
            report.non_finite = true;
            return report;
        }
        if pivot <= eps {
            pivot = delta;
            report.regularized_pivots += 1;
        }
        let ljj = pivot.sqrt();
        data[j + j * n] = ljj;
        let inv = 1.0 / ljj;
        for i in j + 1..n {
            data[i + j * n] *= inv;
        }
        // Trailing update of the lower triangle: a[k.., k] -= l[k, j] · l[k.., j].
        for k in j + 1..n {
            let lkj = data[k + j * n];
            if lkj == 0.0 {
                continue;
            }
            let (left, right) = data.split_at_mut(k * n);
            let colj = &left[j * n + k..j * n + n];
            let colk = &mut right[k..n];
            for (x, l) in colk.iter_mut().zip(colj) {
                *x -= lkj * l;
            }
        }
    }
    report
}
}

multiversion! {
/// Solve `X Lᵀ = B` in place (`b` becomes `X = B L⁻ᵀ`), `L` lower triangular from
/// [`cholesky_in_place`]. Column-oriented, so every inner loop is a contiguous axpy over a
/// column of `B` (this is `(L⁻¹ Bᵀ)ᵀ` without the strided row access).
pub fn solve_lower_t_right_in_place(l: &DMatrix<f64>, b: &mut DMatrix<f64>) {
    let n = l.nrows();
    debug_assert_eq!(b.ncols(), n);
    let m = b.nrows();
    let ls = l.as_slice();
    let bs = b.as_mut_slice();
    for p in 0..n {
        let inv = 1.0 / ls[p + p * n];
        let (left, right) = bs.split_at_mut((p + 1) * m);
        let colp = &mut left[p * m..];
        for v in colp.iter_mut() {
            *v *= inv;
        }
        for i in p + 1..n {
            let lip = ls[i + p * n];
            if lip == 0.0 {
                continue;
            }
            let coli = &mut right[(i - p - 1) * m..(i - p) * m];
            for (x, c) in coli.iter_mut().zip(colp.iter()) {
                *x -= lip * c;
            }
        }
    }
}
}

multiversion! {
fn forward_subst(ls: &[f64], n: usize, x: &mut [f64]) {
    for p in 0..n {
        let xp = x[p] / ls[p + p * n];
        x[p] = xp;
        if xp != 0.0 {
            let lcol = &ls[p * n + p + 1..(p + 1) * n];
            for (xi, l) in x[p + 1..n].iter_mut().zip(lcol) {
                *xi -= xp * l;
            }
        }
    }
}
}

/// Solve `L x = b` in place for a vector.
pub fn solve_lower_vec(l: &DMatrix<f64>, x: &mut DVector<f64>) {
    let n = l.nrows();
    forward_subst(l.as_slice(), n, x.as_mut_slice());
}

multiversion! {
/// Solve `Lᵀ x = b` in place for a vector.
pub fn solve_lower_t_vec(l: &DMatrix<f64>, x: &mut DVector<f64>) {
    let n = l.nrows();
    let ls = l.as_slice();
    let xs = x.as_mut_slice();
    for i in (0..n).rev() {
        let col = &ls[i * n + i + 1..(i + 1) * n];
        let mut acc = xs[i];
        for (l, xp) in col.iter().zip(&xs[i + 1..n]) {
            acc -= l * xp;
        }
        xs[i] = acc / ls[i + i * n];
    }
}
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd(n: usize) -> DMatrix<f64> {
        let m = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f64 / 11.0 - 0.4);
        &m * m.transpose() + DMatrix::identity(n, n)
    }

    #[test]
    fn gemm_matches_nalgebra_for_all_transpositions() {
        let a = DMatrix::from_fn(7, 9, |i, j| (i as f64) - 0.3 * j as f64);
        let b = DMatrix::from_fn(9, 8, |i, j| 0.5 * i as f64 + (j as f64).sin());
        let mut c = DMatrix::from_element(7, 8, 1.0);
        gemm(2.0, &a, Op::N, &b, Op::N, 0.5, &mut c);
        let want = &a * &b * 2.0 + DMatrix::from_element(7, 8, 0.5);
        assert!((c - want).amax() < 1e-12);
        let at = a.transpose();
        let bt = b.transpose();
        let mut c = DMatrix::zeros(7, 8);
        gemm(1.0, &at, Op::T, &bt, Op::T, 0.0, &mut c);
        assert!((c - &a * &b).amax() < 1e-12);
    }

    #[test]
    fn cholesky_and_solves_invert_an_spd_matrix() {
        let a = spd(9);
        let mut l = a.clone();
        let rep = cholesky_in_place(&mut l, 1e-13, 2e-7);
        assert_eq!(rep.regularized_pivots, 0);
        let lower = l.lower_triangle();
        assert!((&lower * lower.transpose() - &a).amax() < 1e-12);
        let b = DVector::from_fn(9, |i, _| i as f64 - 3.0);
        let mut x = b.clone();
        solve_lower_vec(&l, &mut x);
        solve_lower_t_vec(&l, &mut x);
        assert!((&a * &x - &b).amax() < 1e-10);
        let mut bm = DMatrix::from_fn(4, 9, |i, j| (i + j) as f64);
        let orig = bm.clone();
        solve_lower_t_right_in_place(&l, &mut bm);
        assert!((&bm * lower.transpose() - orig).amax() < 1e-10);
    }

    #[test]
    fn cholesky_regularises_a_singular_matrix() {
        let mut a = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        let rep = cholesky_in_place(&mut a, 1e-13, 2e-7);
        assert_eq!(rep.regularized_pivots, 1);
        assert!(a.iter().all(|v| v.is_finite()));
    }
}

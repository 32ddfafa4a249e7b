//! Dense kernels for the stage blocks: GEMM on (possibly transposed, strided) blocks, an
//! in-place panel Cholesky factorisation with dynamic regularisation, and triangular solves.
//!
//! Why not nalgebra's own routines: `Matrix::gemm_tr` does not reach matrixmultiply's SIMD
//! kernels, and `Cholesky::new` takes its matrix by value and fails on a tiny pivot instead of
//! regularising it. Everything here works in place on preallocated `DMatrix`/`DVector` storage.
//!
//! Invariants: matrices are nalgebra's column-major storage; no function allocates (the
//! matrixmultiply kernel itself uses a short-lived packing buffer per call).

use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut};

use super::simd::multiversion;

/// Whether an operand of [`gemm`] is used as stored or transposed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// Use the matrix as stored.
    N,
    /// Use its transpose.
    T,
}

/// A whole matrix as a view, for [`gemm`].
pub fn whole(m: &DMatrix<f64>) -> DMatrixView<'_, f64> {
    m.view((0, 0), m.shape())
}

/// A whole matrix as a mutable view, for [`gemm`].
pub fn whole_mut(m: &mut DMatrix<f64>) -> DMatrixViewMut<'_, f64> {
    let shape = m.shape();
    m.view_mut((0, 0), shape)
}

fn shape(m: &DMatrixView<f64>, op: Op) -> (usize, usize, isize, isize) {
    let (r, c) = m.shape();
    let (rs, cs) = m.strides();
    let (rs, cs) = (rs as isize, cs as isize);
    match op {
        Op::N => (r, c, rs, cs),
        Op::T => (c, r, cs, rs),
    }
}

/// `c ← alpha · op(a) · op(b) + beta · c` on (possibly strided) blocks.
///
/// Panics only on a dimension mismatch, which is a programming error inside this crate
/// (all shapes are fixed when the workspace is built).
pub fn gemm(
    alpha: f64,
    a: DMatrixView<f64>,
    opa: Op,
    b: DMatrixView<f64>,
    opb: Op,
    beta: f64,
    mut c: DMatrixViewMut<f64>,
) {
    let (m, k, rsa, csa) = shape(&a, opa);
    let (k2, n, rsb, csb) = shape(&b, opb);
    assert_eq!(k, k2, "gemm: inner dimensions differ");
    assert_eq!(c.shape(), (m, n), "gemm: output shape differs");
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if beta == 0.0 {
            c.fill(0.0);
        } else {
            c *= beta;
        }
        return;
    }
    let (rsc, csc) = c.strides();
    // SAFETY: `c` is a unique borrow, so it cannot alias `a` or `b`; the strides and
    // dimensions describe exactly the three views' storage.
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
            rsc as isize,
            csc as isize,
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

/// Columns per block of [`cholesky_panel_in_place`].
const CHOL_BLOCK: usize = 12;

/// Factor a panel in place: `a` is `(n + m) × n`, its top `n × n` block the symmetric
/// matrix `R` (lower triangle), its bottom `m × n` block a matrix `S`. Afterwards the top
/// block's lower triangle holds `L` with `R = L Lᵀ` and the bottom block `S L⁻ᵀ` — the
/// Cholesky factor and the triangular solve of one Riccati step fused. The strict upper
/// triangle is never read and may be overwritten.
///
/// Blocked (right-looking, [`CHOL_BLOCK`] columns at a time): each block is factored column
/// by column, then the trailing columns get one GEMM update, so most flops run in
/// matrixmultiply's kernels.
///
/// Dynamic regularisation: a pivot `≤ eps` is replaced by `delta` (absolute values: the
/// stage Hessians mix O(1) cost entries with huge barrier and penalty weights, so a threshold
/// relative to the largest diagonal would wipe out legitimate small pivots), and every pivot
/// is raised to at least `θ_j²/β²` (Gill–Murray–Wright: `θ_j` the largest entry below the
/// pivot, `β²` the largest diagonal entry), which bounds every entry of `L` by `β`. On a
/// positive semidefinite block the bound never binds; on a block that rounding left slightly
/// indefinite (stage matrices mixing weights from 1e-5 to 1e10 lose every digit of a small
/// pivot, which then comes out negative) it stops a regularised column from amplifying the
/// rest of the factor by `1/sqrt(delta)` per column until it overflows — the breakdown
/// behind most `NumericalError`s of the door's segment QPs. That keeps the
/// recursion going on PSD-only or slightly indefinite (rounding) blocks; iterative refinement
/// against the unregularised system then removes the perturbation's effect.
pub fn cholesky_panel_in_place(a: &mut DMatrix<f64>, eps: f64, delta: f64) -> CholeskyReport {
    let n = a.ncols();
    let ld = a.nrows();
    debug_assert!(ld >= n);
    let mut report = CholeskyReport::default();
    let beta2 = (0..n)
        .map(|j| a[(j, j)].abs())
        .fold(f64::MIN_POSITIVE, f64::max);
    let mut jb = 0;
    while jb < n {
        let je = (jb + CHOL_BLOCK).min(n);
        let rep = factor_columns(a.as_mut_slice(), ld, n, jb, je, eps, delta, beta2);
        report.regularized_pivots += rep.regularized_pivots;
        if rep.non_finite {
            report.non_finite = true;
            return report;
        }
        if je < n {
            // a[je.., je..n] -= L[je.., jb..je] · L[je..n, jb..je]ᵀ.
            let (done, mut rest) = a.columns_range_pair_mut(jb..je, je..n);
            let l = done.rows(je, ld - je);
            let lt = done.rows(je, n - je);
            gemm(-1.0, l, Op::N, lt, Op::T, 1.0, rest.rows_mut(je, ld - je));
        }
        jb = je;
    }
    report
}

multiversion! {
/// Unblocked Cholesky of the columns `jb..je` of a panel (column-major, leading dimension
/// `ld`), whose earlier columns have already been applied to them.
#[allow(clippy::too_many_arguments)]
fn factor_columns(
    data: &mut [f64],
    ld: usize,
    n: usize,
    jb: usize,
    je: usize,
    eps: f64,
    delta: f64,
    beta2: f64,
) -> CholeskyReport {
    let mut report = CholeskyReport::default();
    for j in jb..je {
        let mut pivot = data[j + j * ld];
        if !pivot.is_finite() {
            report.non_finite = true;
            return report;
        }
        // Largest entry below the pivot in the factored block (rows j+1..n).
        let theta = data[j * ld + j + 1..j * ld + n]
            .iter()
            .fold(0.0_f64, |a, v| a.max(v.abs()));
        // Gill–Murray–Wright bound: |l_kj| ≤ β with β² the largest diagonal entry. For a
        // positive semidefinite block this never binds (|a_kj|² ≤ a_jj·a_kk); for a block that
        // rounding left indefinite it stops the growth of the column.
        let gmw = theta * theta / beta2;
        if pivot <= eps || pivot < gmw {
            pivot = delta.max(gmw).max(pivot);
            report.regularized_pivots += 1;
        }
        let ljj = pivot.sqrt();
        data[j + j * ld] = ljj;
        let inv = 1.0 / ljj;
        for v in &mut data[j * ld + j + 1..(j + 1) * ld] {
            *v *= inv;
        }
        // Update of the block's later columns: a[k.., k] -= l[k, j] · l[k.., j].
        let (left, right) = data.split_at_mut((j + 1) * ld);
        let colj = &left[j * ld..];
        for k in j + 1..je {
            let lkj = colj[k];
            if lkj == 0.0 {
                continue;
            }
            let colk = &mut right[(k - j - 1) * ld + k..(k - j) * ld];
            for (x, l) in colk.iter_mut().zip(&colj[k..]) {
                *x -= lkj * l;
            }
        }
    }
    report
}
}

multiversion! {
/// `x ← L⁻¹ x` with `L` the top `n × n` lower triangle of column-major storage `ls` with
/// leading dimension `ld`.
pub fn forward_subst(ls: &[f64], ld: usize, n: usize, x: &mut [f64]) {
    for p in 0..n {
        let xp = x[p] / ls[p + p * ld];
        x[p] = xp;
        if xp != 0.0 {
            let lcol = &ls[p * ld + p + 1..p * ld + n];
            for (xi, l) in x[p + 1..n].iter_mut().zip(lcol) {
                *xi -= xp * l;
            }
        }
    }
}
}

multiversion! {
/// `x ← L⁻ᵀ x`, `L` as in [`forward_subst`].
pub fn backward_subst_t(ls: &[f64], ld: usize, n: usize, x: &mut [f64]) {
    for i in (0..n).rev() {
        let col = &ls[i * ld + i + 1..i * ld + n];
        let mut acc = x[i];
        for (l, xp) in col.iter().zip(&x[i + 1..n]) {
            acc -= l * xp;
        }
        x[i] = acc / ls[i + i * ld];
    }
}
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    fn spd(n: usize) -> DMatrix<f64> {
        let m = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f64 / 11.0 - 0.4);
        &m * m.transpose() + DMatrix::identity(n, n)
    }

    #[test]
    fn gemm_matches_nalgebra_for_all_transpositions() {
        let a = DMatrix::from_fn(7, 9, |i, j| (i as f64) - 0.3 * j as f64);
        let b = DMatrix::from_fn(9, 8, |i, j| 0.5 * i as f64 + (j as f64).sin());
        let mut c = DMatrix::from_element(7, 8, 1.0);
        gemm(
            2.0,
            whole(&a),
            Op::N,
            whole(&b),
            Op::N,
            0.5,
            whole_mut(&mut c),
        );
        let want = &a * &b * 2.0 + DMatrix::from_element(7, 8, 0.5);
        assert!((c - want).amax() < 1e-12);
        let at = a.transpose();
        let bt = b.transpose();
        let mut c = DMatrix::zeros(7, 8);
        gemm(
            1.0,
            whole(&at),
            Op::T,
            whole(&bt),
            Op::T,
            0.0,
            whole_mut(&mut c),
        );
        assert!((c - &a * &b).amax() < 1e-12);
        // Strided blocks: c[1..4, 2..5] += a[0..3, 1..4] · b[2..5, 0..3]ᵀ.
        let mut c = DMatrix::zeros(6, 7);
        let bt = b.transpose();
        gemm(
            1.0,
            a.view((0, 1), (3, 4)),
            Op::N,
            bt.view((0, 2), (3, 4)),
            Op::T,
            1.0,
            c.view_mut((1, 2), (3, 3)),
        );
        let want = a.view((0, 1), (3, 4)) * bt.view((0, 2), (3, 4)).transpose();
        assert!((c.view((1, 2), (3, 3)) - want).amax() < 1e-12);
        assert_eq!(c.view((0, 0), (1, 7)).amax(), 0.0);
    }

    #[test]
    fn cholesky_and_solves_invert_an_spd_matrix() {
        let a = spd(9);
        let mut l = a.clone();
        let rep = cholesky_panel_in_place(&mut l, 1e-13, 2e-7);
        assert_eq!(rep.regularized_pivots, 0);
        let lower = l.lower_triangle();
        assert!((&lower * lower.transpose() - &a).amax() < 1e-12);
        let b = DVector::from_fn(9, |i, _| i as f64 - 3.0);
        let mut x = b.clone();
        forward_subst(l.as_slice(), 9, 9, x.as_mut_slice());
        backward_subst_t(l.as_slice(), 9, 9, x.as_mut_slice());
        assert!((&a * &x - &b).amax() < 1e-10);
        // The panel form: [A; S] → [L; S L⁻ᵀ].
        let sm = DMatrix::from_fn(4, 9, |i, j| (i + j) as f64);
        let mut panel = DMatrix::zeros(13, 9);
        panel.view_mut((0, 0), (9, 9)).copy_from(&a);
        panel.view_mut((9, 0), (4, 9)).copy_from(&sm);
        let rep = cholesky_panel_in_place(&mut panel, 1e-13, 2e-7);
        assert_eq!(rep.regularized_pivots, 0);
        assert!((panel.view((0, 0), (9, 9)).lower_triangle() - &lower).amax() < 1e-12);
        let y = panel.view((9, 0), (4, 9)).into_owned();
        assert!((&y * lower.transpose() - sm).amax() < 1e-10);
    }

    #[test]
    fn blocked_panel_cholesky_matches_nalgebra() {
        // Several blocks (n = 30 > CHOL_BLOCK) and a bottom block, as in a Riccati step.
        let (n, m) = (30, 17);
        let a = spd(n);
        let sm = DMatrix::from_fn(m, n, |i, j| ((i * 5 + j * 2) % 7) as f64 - 3.0);
        let mut panel = DMatrix::zeros(n + m, n);
        panel.view_mut((0, 0), (n, n)).copy_from(&a);
        panel.view_mut((n, 0), (m, n)).copy_from(&sm);
        let rep = cholesky_panel_in_place(&mut panel, 1e-13, 2e-7);
        assert_eq!(rep, CholeskyReport::default());
        let want = nalgebra::Cholesky::new(a).expect("SPD").l();
        let l = panel.view((0, 0), (n, n)).lower_triangle();
        assert!((&l - &want).amax() < 1e-10);
        let y = panel.view((n, 0), (m, n)).into_owned();
        assert!((&y * want.transpose() - sm).amax() < 1e-9);
    }

    #[test]
    fn cholesky_regularises_a_singular_matrix() {
        let mut a = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        let rep = cholesky_panel_in_place(&mut a, 1e-13, 2e-7);
        assert_eq!(rep.regularized_pivots, 1);
        assert!(a.iter().all(|v| v.is_finite()));
    }
    #[test]
    fn cholesky_of_a_badly_scaled_indefinite_block_stays_finite_and_bounded() {
        // Eigenvalues from 3e7 down to −5e-5 (an OCP stage block that rounding left slightly
        // indefinite), in a rotated basis so that no pivot is small by itself.
        let n = 24;
        let q = {
            let m = DMatrix::from_fn(n, n, |i, j| {
                ((i * 7 + j * 13) % 11) as f64 - 5.0 + (i == j) as u8 as f64 * 3.0
            });
            m.qr().q()
        };
        let lambda = DVector::from_fn(n, |i, _| {
            if i == 0 {
                -5e-5
            } else if i < 4 {
                1e-9 * i as f64
            } else {
                3e7 * 10f64.powf(-(i as f64) / 4.0)
            }
        });
        let a = &q * DMatrix::from_diagonal(&lambda) * q.transpose();
        let beta2 = (0..n).map(|j| a[(j, j)]).fold(0.0_f64, f64::max);
        let mut l = a.clone();
        let rep = cholesky_panel_in_place(&mut l, 1e-13, 2e-7);
        assert!(!rep.non_finite && rep.regularized_pivots > 0, "{rep:?}");
        let lower = l.lower_triangle();
        for j in 0..n {
            for k in j + 1..n {
                assert!(
                    lower[(k, j)].abs() <= beta2.sqrt() * (1.0 + 1e-9),
                    "L[{k},{j}] = {}",
                    lower[(k, j)]
                );
            }
        }
    }
}

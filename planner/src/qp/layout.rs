//! Which constraint rows of an [`OcpQp`](super::OcpQp) the solvers actually carry.
//!
//! Both the structured IPM and the Clarabel reference build their constraints from this one
//! layout, so the two always solve the same problem:
//! - every finite side of a bound or inequality becomes one one-sided row `s = σ·(a·z) + t ≥ 0`
//!   (`σ = +1, t = -lb` for a lower side, `σ = -1, t = ub` for an upper side); infinite sides
//!   are absent;
//! - a row, equality or cone whose coefficients on the decision variables are all zero is a
//!   constant: it is checked once and dropped (on stage 0 that covers everything that only
//!   involves the fixed `x_0`). A violated constant makes the problem infeasible.
//!
//! Invariant: `z_k = [x_k; u_k]`, so a column index `< nx` is a state entry.

use super::problem::{OcpQp, Stage};

/// A one-sided box row `s = sign · z[col] + t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BoxRow {
    pub col: usize,
    pub sign: f64,
    pub t: f64,
}

/// A one-sided linear row `s = sign · (G[row] · z) + t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LinRow {
    pub row: usize,
    pub sign: f64,
    pub t: f64,
}

/// The rows one stage carries.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct StageLayout {
    pub nx: usize,
    pub nu: usize,
    pub eq_rows: Vec<usize>,
    pub box_rows: Vec<BoxRow>,
    pub lin_rows: Vec<LinRow>,
    pub cones: Vec<usize>,
    /// Offset of each carried cone in the stage's stacked cone vector; one extra entry at the end.
    pub cone_offsets: Vec<usize>,
}

impl StageLayout {
    pub fn n_orth(&self) -> usize {
        self.box_rows.len() + self.lin_rows.len()
    }
    pub fn n_cone_rows(&self) -> usize {
        *self.cone_offsets.last().unwrap_or(&0)
    }
    /// Whether two layouts need the same workspace sizes.
    pub fn same_sizes(&self, other: &StageLayout) -> bool {
        self.nx == other.nx
            && self.nu == other.nu
            && self.eq_rows.len() == other.eq_rows.len()
            && self.n_orth() == other.n_orth()
            && self.lin_rows.len() == other.lin_rows.len()
            && self.cone_offsets == other.cone_offsets
    }
}

/// A constant row that the fixed data violates: the problem is infeasible.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ConstantViolation {
    pub stage: usize,
    pub what: &'static str,
    pub row: usize,
    pub violation: f64,
}

/// The carried rows of every stage.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Layout {
    pub stages: Vec<StageLayout>,
}

impl Layout {
    /// Build the layout; `tol` is the relative tolerance for checking constant rows.
    pub fn build(qp: &OcpQp, tol: f64) -> Result<Layout, ConstantViolation> {
        let stages = qp
            .stages
            .iter()
            .enumerate()
            .map(|(k, st)| stage_layout(k, st, if k == 0 { Some(qp) } else { None }, tol))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Layout { stages })
    }

    pub fn same_sizes(&self, other: &Layout) -> bool {
        self.stages.len() == other.stages.len()
            && self
                .stages
                .iter()
                .zip(&other.stages)
                .all(|(a, b)| a.same_sizes(b))
    }
}

fn all_zero<'a>(it: impl IntoIterator<Item = &'a f64>) -> bool {
    it.into_iter().all(|v| *v == 0.0)
}

/// Value of the constant part of a row `cx·x0` (stage 0) or 0 (later stages, where a constant
/// row has no state coefficients either).
fn constant_part(cx_row: impl Iterator<Item = f64>, x0: Option<&OcpQp>) -> f64 {
    match x0 {
        Some(qp) => cx_row.zip(qp.x0.iter()).map(|(a, b)| a * b).sum(),
        None => 0.0,
    }
}

fn check(
    stage: usize,
    what: &'static str,
    row: usize,
    violation: f64,
    scale: f64,
    tol: f64,
) -> Result<(), ConstantViolation> {
    if violation > tol * scale.max(1.0) {
        Err(ConstantViolation {
            stage,
            what,
            row,
            violation,
        })
    } else {
        Ok(())
    }
}

fn stage_layout(
    k: usize,
    st: &Stage,
    first: Option<&OcpQp>,
    tol: f64,
) -> Result<StageLayout, ConstantViolation> {
    let nx = st.nx();
    let nu = st.nu();
    let x_is_var = first.is_none();
    let mut lay = StageLayout {
        nx,
        nu,
        ..Default::default()
    };

    for i in 0..st.eq.rhs.len() {
        let var_zero =
            all_zero(st.eq.cu.row(i).iter()) && (!x_is_var || all_zero(st.eq.cx.row(i).iter()));
        if var_zero {
            let v = constant_part(st.eq.cx.row(i).iter().copied(), first) - st.eq.rhs[i];
            check(k, "equality", i, v.abs(), st.eq.rhs[i].abs(), tol)?;
        } else {
            lay.eq_rows.push(i);
        }
    }

    let boxes = [
        (&st.x_bounds, 0usize, "x bound"),
        (&st.u_bounds, nx, "u bound"),
    ];
    for (b, off, what) in boxes {
        for (j, &i) in b.idx.iter().enumerate() {
            let sides = [(b.lb[j], 1.0), (b.ub[j], -1.0)];
            if off == 0 && !x_is_var {
                let v = first.map(|qp| qp.x0[i]).unwrap_or(0.0);
                for (bound, sign) in sides {
                    if bound.is_finite() {
                        check(k, what, j, -(sign * (v - bound)), bound.abs(), tol)?;
                    }
                }
                continue;
            }
            for (bound, sign) in sides {
                if bound.is_finite() {
                    lay.box_rows.push(BoxRow {
                        col: off + i,
                        sign,
                        t: -sign * bound,
                    });
                }
            }
        }
    }

    for i in 0..st.ineq.lb.len() {
        let var_zero =
            all_zero(st.ineq.gu.row(i).iter()) && (!x_is_var || all_zero(st.ineq.gx.row(i).iter()));
        let sides = [(st.ineq.lb[i], 1.0), (st.ineq.ub[i], -1.0)];
        if var_zero {
            let v = constant_part(st.ineq.gx.row(i).iter().copied(), first);
            for (bound, sign) in sides {
                if bound.is_finite() {
                    check(k, "inequality", i, -(sign * (v - bound)), bound.abs(), tol)?;
                }
            }
            continue;
        }
        for (bound, sign) in sides {
            if bound.is_finite() {
                lay.lin_rows.push(LinRow {
                    row: i,
                    sign,
                    t: -sign * bound,
                });
            }
        }
    }

    let mut off = 0;
    for (j, c) in st.cones.iter().enumerate() {
        let var_zero = all_zero(c.tu.iter()) && (!x_is_var || all_zero(c.tx.iter()));
        if var_zero {
            let w: Vec<f64> = (0..c.dim())
                .map(|r| constant_part(c.tx.row(r).iter().copied(), first) + c.t[r])
                .collect();
            let tail = w[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
            check(k, "cone", j, tail - w[0], tail.max(w[0].abs()), tol)?;
            continue;
        }
        lay.cone_offsets.push(off);
        lay.cones.push(j);
        off += c.dim();
    }
    lay.cone_offsets.push(off);
    Ok(lay)
}

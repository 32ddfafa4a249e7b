//! The long OCP's warm start (the path's segment trajectories end to end) and the way back
//! (the polished trajectory cut into the path's segments).
//!
//! Segment `k` contributes its nodes `0..N` (the last segment also its terminal node); node
//! `N` of segment `k` is node 0 of segment `k + 1` (the search started it there), so nothing is
//! dropped. A segment that did not carry the long OCP's object gets that object's coordinates
//! at its start, at rest, for every node (it stayed put in that segment).
//!
//! The search solves its segments on the coarse `search_time_step` grid and polishing runs on
//! the plan's finer `time_step` ([`regrid`]): each coarse interval's inputs are held over the
//! fine intervals inside it (averaged over one that straddles two) and its states
//! interpolated linearly between its nodes.
//! That warm start is close to feasible on the fine grid but not exactly (the fine RK2 steps
//! differ from the coarse one by `O(dt³)`, and the stance and sticking rows now also hold at
//! the fine nodes in between); polishing's second stage restores it segment by segment, and
//! when that fails the first stage's coarse-grid candidate is kept.

use locoman_model::nalgebra::DVector;

use crate::ocp::{Layout, SegmentResult, SqpStatus, Trajectory};
use crate::task::TaskSegment;

/// The long state of node `x` of `seg`: robot rows, then the carried object's rows.
fn long_state(
    seg: &TaskSegment,
    x: &DVector<f64>,
    object: Option<usize>,
    lay: &Layout,
    offsets: &[usize],
) -> DVector<f64> {
    let Some(i) = object else {
        return x.rows(0, lay.nx()).into_owned();
    };
    if seg.object == Some(i) {
        return x.clone();
    }
    let nr = lay.object_q();
    let mut out = DVector::zeros(lay.nx());
    out.rows_mut(0, nr).copy_from(&x.rows(0, nr));
    let o = offsets[i];
    out.rows_mut(nr, lay.no)
        .copy_from_slice(&seg.objects[o..o + lay.no]);
    out
}

/// The warm start: the segments' trajectories joined (see the module docs); `lay` is the long
/// OCP's layout (carrying `object`).
pub fn join(
    segs: &[&TaskSegment],
    object: Option<usize>,
    lay: &Layout,
    offsets: &[usize],
) -> Result<Trajectory, String> {
    let mut out = Trajectory {
        t: Vec::new(),
        x: Vec::new(),
        u: Vec::new(),
    };
    let dt = segs
        .first()
        .map(|s| s.structure.dt)
        .ok_or("there is no segment to join")?;
    for (k, seg) in segs.iter().enumerate() {
        let tr = &seg.result.trajectory;
        let n = tr.u.len();
        if tr.x.len() != n + 1 || n == 0 {
            return Err(format!(
                "segment {k} has {} states for {n} inputs",
                tr.x.len()
            ));
        }
        let upto = if k + 1 == segs.len() { n + 1 } else { n };
        for x in &tr.x[..upto] {
            out.x.push(long_state(seg, x, object, lay, offsets));
        }
        out.u.extend(tr.u.iter().cloned());
    }
    out.t = (0..out.x.len()).map(|k| k as f64 * dt).collect();
    Ok(out)
}

/// `tr`, on a grid of step `from`, carried onto the grid of step `dt` over the same span
/// (`round(n · from / dt)` intervals): each new node's state interpolated linearly between
/// the two old nodes around its time (an old node's state exactly where the grids share a
/// node), each new interval's input the time-weighted mean of the old inputs over it. Onto a
/// finer grid that holds each old interval's input over the new intervals inside it (the
/// refinement polishing starts its second stage from, see the module docs); onto a coarser
/// one it averages them (what a replan warm-starts the segment solves with). The grids need
/// not be whole multiples of each other.
pub fn regrid(tr: &Trajectory, from: f64, dt: f64) -> Trajectory {
    let n_from = tr.u.len();
    let span = n_from as f64 * from;
    let n = ((span / dt).round() as usize).max(1);
    if n_from == 0 || tr.x.len() != n_from + 1 {
        return tr.clone();
    }
    let snap = 1e-9;
    let x = (0..=n)
        .map(|k| {
            let s = (k as f64 * dt / from).clamp(0.0, n_from as f64);
            let i = (s.floor() as usize).min(n_from - 1);
            let f = s - i as f64;
            if f <= snap {
                tr.x[i].clone()
            } else if f >= 1.0 - snap {
                tr.x[i + 1].clone()
            } else {
                &tr.x[i] * (1.0 - f) + &tr.x[i + 1] * f
            }
        })
        .collect();
    let u = (0..n)
        .map(|k| {
            let (a, b) = (k as f64 * dt, ((k + 1) as f64 * dt).min(span));
            let first = ((a / from).floor() as usize).min(n_from - 1);
            let mut sum = DVector::zeros(tr.u[first].len());
            let mut weight = 0.0;
            for j in first..n_from {
                let (c, d) = (j as f64 * from, (j + 1) as f64 * from);
                if c >= b {
                    break;
                }
                let w = d.min(b) - c.max(a);
                if w > snap * dt {
                    sum.axpy(w, &tr.u[j], 1.0);
                    weight += w;
                }
            }
            if weight > 0.0 {
                sum / weight
            } else {
                tr.u[first].clone()
            }
        })
        .collect();
    Trajectory {
        t: (0..=n).map(|k| k as f64 * dt).collect(),
        x,
        u,
    }
}

/// `seg` back on the segment grid of step `dt` when polishing carried it onto the plan's
/// grid (its structure's `dt` differs), what a replan warm-starts the segment solves with
/// ([`regrid`]); a segment already on `dt` is returned as is.
pub fn coarsen_segment(seg: &TaskSegment, dt: f64) -> TaskSegment {
    if (seg.structure.dt - dt).abs() <= 1e-12 || seg.result.trajectory.u.is_empty() {
        return seg.clone();
    }
    let mut out = seg.clone();
    out.result.trajectory = regrid(&seg.result.trajectory, seg.structure.dt, dt);
    out.structure = super::schedule::on_grid(&seg.structure, dt);
    out
}

/// The polished `result` cut back into the path's segments: each keeps its mode and start
/// step, and its structure on the long OCP's grid (`dt`: the segment grid's, or the plan's
/// after [`regrid`]); its trajectory is its slice of the long one (states carrying the long
/// OCP's object), its start object coordinates are the long trajectory's there, and its
/// violation is the polished candidate's. Its status is `Converged`: polishing cuts only an
/// accepted candidate, which is feasible within the tolerance a converged segment
/// guarantees, even when an anytime budget stopped the long solve before it converged
/// (how it ended is [`PolishReport::stopped`](super::PolishReport::stopped)).
pub fn split(
    segs: &[&TaskSegment],
    object: Option<usize>,
    lay: &Layout,
    offsets: &[usize],
    result: &SegmentResult,
    dt: f64,
) -> Vec<TaskSegment> {
    let tr = &result.trajectory;
    let mut at = 0;
    segs.iter()
        .map(|seg| {
            let span = seg.result.trajectory.u.len() as f64 * seg.structure.dt;
            let n = (span / dt).round() as usize;
            let mut objects = seg.objects.clone();
            if let Some(i) = object {
                let o = offsets[i];
                objects[o..o + lay.no]
                    .copy_from_slice(&tr.x[at].as_slice()[lay.object_q()..lay.object_q() + lay.no]);
            }
            let mut r = seg.result.clone();
            r.trajectory = Trajectory {
                t: (0..=n).map(|k| k as f64 * dt).collect(),
                x: tr.x[at..=at + n].to_vec(),
                u: tr.u[at..at + n].to_vec(),
            };
            r.status = SqpStatus::Converged;
            r.message = None;
            r.violation = result.violation.clone();
            r.violation_norm = result.violation_norm;
            at += n;
            TaskSegment {
                start_step: seg.start_step,
                object,
                structure: super::schedule::on_grid(&seg.structure, dt),
                result: r,
                objects,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(a: &[f64]) -> DVector<f64> {
        DVector::from_column_slice(a)
    }

    fn close(a: &[f64], b: &[f64]) {
        assert_eq!(a.len(), b.len(), "{a:?} vs {b:?}");
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-12, "{a:?} vs {b:?}");
        }
    }

    fn coarse() -> Trajectory {
        Trajectory {
            t: vec![0.0, 0.1, 0.2],
            x: vec![v(&[0.0, 1.0]), v(&[3.0, 1.0]), v(&[3.0, 4.0])],
            u: vec![v(&[5.0]), v(&[7.0])],
        }
    }

    #[test]
    fn refining_holds_the_inputs_and_interpolates_the_states() {
        let coarse = coarse();
        let fine = regrid(&coarse, 0.1, 0.1 / 3.0);
        assert_eq!((fine.x.len(), fine.u.len(), fine.t.len()), (7, 6, 7));
        let u: Vec<f64> = fine.u.iter().map(|u| u[0]).collect();
        close(&u, &[5.0, 5.0, 5.0, 7.0, 7.0, 7.0]);
        let x0: Vec<f64> = fine.x.iter().map(|x| x[0]).collect();
        let x1: Vec<f64> = fine.x.iter().map(|x| x[1]).collect();
        close(&x0, &[0.0, 1.0, 2.0, 3.0, 3.0, 3.0, 3.0]);
        close(&x1, &[1.0, 1.0, 1.0, 1.0, 2.0, 3.0, 4.0]);
        assert!((fine.t[6] - 0.2).abs() < 1e-12);
        assert_eq!(regrid(&coarse, 0.1, 0.1), coarse);
        // Coarsening undoes it: shared nodes keep their states exactly.
        let back = regrid(&fine, 0.1 / 3.0, 0.1);
        assert_eq!(back.x, coarse.x);
        let u: Vec<f64> = back.u.iter().map(|u| u[0]).collect();
        close(&u, &[5.0, 7.0]);
        assert!((back.t[2] - 0.2).abs() < 1e-12);
    }

    #[test]
    fn grids_that_are_not_multiples_of_each_other_interpolate_and_average() {
        // 0.2 s in 2 steps of 0.1 s onto 5 steps of 0.04 s, and back.
        let coarse = coarse();
        let fine = regrid(&coarse, 0.1, 0.04);
        assert_eq!((fine.x.len(), fine.u.len()), (6, 5));
        let x0: Vec<f64> = fine.x.iter().map(|x| x[0]).collect();
        close(&x0, &[0.0, 1.2, 2.4, 3.0, 3.0, 3.0]);
        // [0.08, 0.12] straddles the coarse node at 0.1 s: half of each input.
        let u: Vec<f64> = fine.u.iter().map(|u| u[0]).collect();
        close(&u, &[5.0, 5.0, 6.0, 7.0, 7.0]);
        let back = regrid(&fine, 0.04, 0.1);
        let x0: Vec<f64> = back.x.iter().map(|x| x[0]).collect();
        // 0.1 s lies between the fine nodes at 0.08 s (2.4) and 0.12 s (3.0).
        close(&x0, &[0.0, 2.7, 3.0]);
        // [0, 0.1]: 0.08 s of 5 and 0.02 s of 6.
        let u: Vec<f64> = back.u.iter().map(|u| u[0]).collect();
        close(
            &u,
            &[
                (0.08 * 5.0 + 0.02 * 6.0) / 0.1,
                (0.02 * 6.0 + 0.08 * 7.0) / 0.1,
            ],
        );
    }
}

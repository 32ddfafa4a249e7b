//! The long OCP's warm start (the path's segment trajectories end to end) and the way back
//! (the polished trajectory cut into the path's segments).
//!
//! Segment `k` contributes its nodes `0..N` (the last segment also its terminal node); node
//! `N` of segment `k` is node 0 of segment `k + 1` (the search started it there), so nothing is
//! dropped. A segment that did not carry the long OCP's object gets that object's coordinates
//! at its start, at rest, for every node (it stayed put in that segment).
//!
//! The search solves its segments on the coarse `search_time_step` grid and polishing runs on
//! the plan's `time_step`, `r` times finer ([`refine`]): each coarse interval's inputs are
//! held over its `r` fine intervals and its states interpolated linearly between its nodes.
//! That warm start is close to feasible on the fine grid but not exactly (the fine RK2 steps
//! differ from the coarse one by `O(dt³)`, and the stance and sticking rows now also hold at
//! the fine nodes in between); polishing's second stage restores it segment by segment, and
//! when that fails the first stage's coarse-grid candidate is kept.

use locoman_model::nalgebra::DVector;

use crate::ocp::{Layout, OcpStructure, SegmentResult, SqpStatus, Trajectory};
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

/// `tr` on a grid `r` times finer (`dt` the fine step): see the module docs.
pub fn refine(tr: &Trajectory, r: usize, dt: f64) -> Trajectory {
    if r <= 1 {
        return tr.clone();
    }
    let n = tr.u.len();
    let mut x = Vec::with_capacity(n * r + 1);
    let mut u = Vec::with_capacity(n * r);
    for k in 0..n {
        for j in 0..r {
            let s = j as f64 / r as f64;
            x.push(&tr.x[k] * (1.0 - s) + &tr.x[k + 1] * s);
            u.push(tr.u[k].clone());
        }
    }
    if let Some(last) = tr.x.last() {
        x.push(last.clone());
    }
    Trajectory {
        t: (0..x.len()).map(|k| k as f64 * dt).collect(),
        x,
        u,
    }
}

/// `seg` back on the segment grid of step `dt` when polishing refined it (its structure's
/// `dt` is finer), what a replan warm-starts the segment solves with ([`coarsen`]); a segment
/// already on `dt` is returned as is.
pub fn coarsen_segment(seg: &TaskSegment, dt: f64) -> TaskSegment {
    let r = (dt / seg.structure.dt).round() as usize;
    let tr = &seg.result.trajectory;
    if r <= 1 || !tr.u.len().is_multiple_of(r) {
        return seg.clone();
    }
    let mut out = seg.clone();
    out.structure.dt = dt;
    out.result.trajectory = coarsen(tr, r, dt);
    out
}

/// `tr` on a grid `r` times coarser (`dt` the coarse step; `tr.u.len()` a multiple of `r`):
/// every `r`-th node and the mean input of each `r` fine intervals — the inverse of
/// [`refine`].
pub fn coarsen(tr: &Trajectory, r: usize, dt: f64) -> Trajectory {
    let n = tr.u.len() / r.max(1);
    let r = r.max(1);
    Trajectory {
        t: (0..=n).map(|k| k as f64 * dt).collect(),
        x: (0..=n).map(|k| tr.x[k * r].clone()).collect(),
        u: (0..n)
            .map(|k| {
                let sum = tr.u[k * r..(k + 1) * r]
                    .iter()
                    .fold(DVector::zeros(tr.u[k * r].len()), |a, u| a + u);
                sum / r as f64
            })
            .collect(),
    }
}

/// The polished `result` cut back into the path's segments: each keeps its mode and start
/// step, and its structure on the long OCP's grid (`dt`, `r` times the segment grid's
/// resolution, see [`refine`]); its trajectory is its slice of the long one (states carrying the long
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
    (factor, dt): (usize, f64),
) -> Vec<TaskSegment> {
    let tr = &result.trajectory;
    let mut at = 0;
    segs.iter()
        .map(|seg| {
            let n = seg.result.trajectory.u.len() * factor.max(1);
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
                structure: OcpStructure {
                    dt,
                    ..seg.structure.clone()
                },
                result: r,
                objects,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refining_holds_the_inputs_and_interpolates_the_states() {
        let v = |a: &[f64]| DVector::from_column_slice(a);
        let coarse = Trajectory {
            t: vec![0.0, 0.1, 0.2],
            x: vec![v(&[0.0, 1.0]), v(&[3.0, 1.0]), v(&[3.0, 4.0])],
            u: vec![v(&[5.0]), v(&[7.0])],
        };
        let fine = refine(&coarse, 3, 0.1 / 3.0);
        assert_eq!((fine.x.len(), fine.u.len(), fine.t.len()), (7, 6, 7));
        let u: Vec<f64> = fine.u.iter().map(|u| u[0]).collect();
        assert_eq!(u, [5.0, 5.0, 5.0, 7.0, 7.0, 7.0]);
        let x0: Vec<f64> = fine.x.iter().map(|x| x[0]).collect();
        let x1: Vec<f64> = fine.x.iter().map(|x| x[1]).collect();
        for (a, b) in x0.iter().zip([0.0, 1.0, 2.0, 3.0, 3.0, 3.0, 3.0]) {
            assert!((a - b).abs() < 1e-12, "{x0:?}");
        }
        for (a, b) in x1.iter().zip([1.0, 1.0, 1.0, 1.0, 2.0, 3.0, 4.0]) {
            assert!((a - b).abs() < 1e-12, "{x1:?}");
        }
        assert!((fine.t[6] - 0.2).abs() < 1e-12);
        assert_eq!(refine(&coarse, 1, 0.1), coarse);
        // Coarsening undoes it.
        let back = coarsen(&fine, 3, 0.1);
        assert_eq!((back.x, back.u), (coarse.x.clone(), coarse.u.clone()));
        assert!((back.t[2] - 0.2).abs() < 1e-12);
    }
}

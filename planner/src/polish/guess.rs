//! The long OCP's warm start (the path's segment trajectories end to end) and the way back
//! (the polished trajectory cut into the path's segments).
//!
//! Segment `k` contributes its nodes `0..N` (the last segment also its terminal node); node
//! `N` of segment `k` is node 0 of segment `k + 1` (the search started it there), so nothing is
//! dropped. A segment that did not carry the long OCP's object gets that object's coordinates
//! at its start, at rest, for every node (it stayed put in that segment).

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

/// The polished `result` cut back into the path's segments: each keeps its structure, start
/// step and mode; its trajectory is its slice of the long one (states carrying the long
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
) -> Vec<TaskSegment> {
    let tr = &result.trajectory;
    let mut at = 0;
    segs.iter()
        .map(|seg| {
            let n = seg.result.trajectory.u.len();
            let mut objects = seg.objects.clone();
            if let Some(i) = object {
                let o = offsets[i];
                objects[o..o + lay.no]
                    .copy_from_slice(&tr.x[at].as_slice()[lay.object_q()..lay.object_q() + lay.no]);
            }
            let mut r = seg.result.clone();
            r.trajectory = Trajectory {
                t: seg.result.trajectory.t.clone(),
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
                structure: seg.structure.clone(),
                result: r,
                objects,
            }
        })
        .collect()
}

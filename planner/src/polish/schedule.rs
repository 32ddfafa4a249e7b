//! The long-horizon OCP structure: the path's segment structures shifted in time and joined
//! into one structure over `N · T`, with the same contact schedule.
//!
//! Each segment's phases are in segment time (0 at its start); shifting them by the segment's
//! start and appending them gives one phase list per end effector. Where a phase continues
//! across a boundary (a stance, an object contact held over two segments, a swing whose whole
//! `[start, end]` spans the boundary) the two pieces have the same kind after the shift and are
//! merged into one phase, so the long OCP sees the contact as one phase, as it is physically.
//! An establishing phase is never merged with what precedes it (its kind differs), so the
//! switch stays where the search put it.
//!
//! The reference of the long OCP is the last segment's `r̃` (base and object): its stage
//! reference interpolates from the start to the path's final target over the whole horizon,
//! so polishing trades the segments' intermediate targets for the goal; and the plan ends at
//! rest (`OcpStructure::terminal_at_rest`: the terminal momentum pulled to zero, not to the
//! last segment's mean velocity).

use crate::ocp::{OcpStructure, Phase, PhaseKind};

/// `kind` with its times mapped by `f` (only a swing carries times).
fn retimed(kind: PhaseKind, f: impl Fn(f64) -> f64) -> PhaseKind {
    match kind {
        PhaseKind::Swing {
            liftoff_height,
            touchdown_height,
            start,
            end,
        } => PhaseKind::Swing {
            liftoff_height,
            touchdown_height,
            start: f(start),
            end: f(end),
        },
        other => other,
    }
}

/// `kind` moved `dt` seconds later.
fn shifted(kind: PhaseKind, dt: f64) -> PhaseKind {
    retimed(kind, |t| t + dt)
}

/// Whether two kinds are the same phase continued (swing times compared to a grid tolerance).
fn continues(a: &PhaseKind, b: &PhaseKind, tol: f64) -> bool {
    match (a, b) {
        (
            PhaseKind::Swing {
                liftoff_height: l0,
                touchdown_height: d0,
                start: s0,
                end: e0,
            },
            PhaseKind::Swing {
                liftoff_height: l1,
                touchdown_height: d1,
                start: s1,
                end: e1,
            },
        ) => l0 == l1 && d0 == d1 && (s0 - s1).abs() < tol && (e0 - e1).abs() < tol,
        _ => a == b,
    }
}

/// Joins `parts` (in path order) into one structure; `object_target` is the long OCP's object
/// reference (empty without an object). An error names what the segments disagree on (they
/// come from one problem, so this means a broken contract, not a search outcome).
pub fn join_structures(
    parts: &[&OcpStructure],
    object_target: Vec<f64>,
) -> Result<OcpStructure, String> {
    let (first, last) = match (parts.first(), parts.last()) {
        (Some(f), Some(l)) => (*f, *l),
        _ => return Err("there is no segment to join".into()),
    };
    let tol = 1e-6 * first.dt;
    for (i, s) in parts.iter().enumerate() {
        let same = (s.dt - first.dt).abs() < 1e-12
            && s.scheme == first.scheme
            && s.contacts.len() == first.contacts.len()
            && s.weights == first.weights
            && s.nominal_joints == first.nominal_joints
            && s.nominal_height == first.nominal_height
            && s.swing == first.swing
            && s.swing_gain == first.swing_gain
            && s.joint_limits == first.joint_limits
            && s.workspace == first.workspace;
        if !same {
            return Err(format!(
                "segment {i}'s OCP settings (grid, weights, posture, swing, limits or end effectors) differ from segment 0's"
            ));
        }
    }
    let mut contacts: Vec<Vec<Phase>> = vec![Vec::new(); first.contacts.len()];
    let mut t0 = 0.0;
    for s in parts {
        for (e, phases) in s.contacts.iter().enumerate() {
            let out = &mut contacts[e];
            for p in phases {
                let kind = shifted(p.kind, t0);
                let (a, b) = (p.t0 + t0, p.t1 + t0);
                match out.last_mut() {
                    Some(prev)
                        if (prev.t1 - a).abs() < tol && continues(&prev.kind, &kind, tol) =>
                    {
                        prev.t1 = b;
                    }
                    _ => out.push(Phase { t0: a, t1: b, kind }),
                }
            }
        }
        t0 += s.horizon;
    }
    // Snap the joined times to the grid, so round-off of the sums cannot move an event.
    let snap = |t: f64| (t / first.dt).round() * first.dt;
    for phases in &mut contacts {
        for p in phases.iter_mut() {
            p.t0 = snap(p.t0);
            p.t1 = snap(p.t1);
        }
    }
    let mut joined = last.clone();
    joined.horizon = snap(t0);
    joined.contacts = contacts;
    joined.object_target = object_target;
    joined.terminal_at_rest = true;
    Ok(joined)
}

/// `s` on the grid of step `dt` (polishing's second stage, on the plan's grid): every event
/// off the grid rounded to its nearest node (a swing's `[start, end]` with it), phases that
/// rounding empties dropped. With the default search grid, switches and liftoffs are already
/// on both grids, and a touchdown off the plan's grid rounds to where `time_step`'s own gait
/// puts it (the example trot's 0.28 s swings on 0.07 s end at 0.3 s on 0.05 s); with a
/// `search_time_step` the user wrote, it may round elsewhere.
pub fn on_grid(s: &OcpStructure, dt: f64) -> OcpStructure {
    // A time already on the grid (to round-off) is kept as it is: on-grid schedules pass
    // through unchanged, bit for bit.
    let snap = |t: f64| {
        let k = (t / dt).round();
        if (t / dt - k).abs() < 1e-6 { t } else { k * dt }
    };
    let contacts = s
        .contacts
        .iter()
        .map(|phases| {
            let mut out: Vec<Phase> = Vec::with_capacity(phases.len());
            for p in phases {
                let kind = retimed(p.kind, snap);
                let (t0, t1) = (snap(p.t0), snap(p.t1));
                if t1 > t0 + 0.5 * dt {
                    out.push(Phase { t0, t1, kind });
                }
            }
            out
        })
        .collect();
    OcpStructure {
        dt,
        horizon: snap(s.horizon),
        contacts,
        ..s.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ocp::Se2;

    fn stance() -> PhaseKind {
        PhaseKind::Stance {
            ground_height: 0.0,
            mu: 0.7,
        }
    }

    fn swing(start: f64, end: f64) -> PhaseKind {
        PhaseKind::Swing {
            liftoff_height: 0.0,
            touchdown_height: 0.0,
            start,
            end,
        }
    }

    fn structure(phases: Vec<Phase>, x: f64) -> OcpStructure {
        OcpStructure::new(
            1.0,
            0.1,
            vec![phases],
            vec![],
            0.5,
            Se2 {
                x,
                y: 0.0,
                yaw: 0.0,
            },
        )
    }

    fn ph(t0: f64, t1: f64, kind: PhaseKind) -> Phase {
        Phase { t0, t1, kind }
    }

    #[test]
    fn phases_that_continue_across_a_boundary_are_merged() {
        // A swing from 0.6 to 1.4 s split by the boundary at 1 s, then a stance.
        let a = structure(
            vec![ph(0.0, 0.6, stance()), ph(0.6, 1.0, swing(0.6, 1.4))],
            1.0,
        );
        let b = structure(
            vec![ph(0.0, 0.4, swing(-0.4, 0.4)), ph(0.4, 1.0, stance())],
            2.0,
        );
        let j = join_structures(&[&a, &b], vec![]).unwrap();
        // The joined OCP ends the plan: at rest, unlike a tree extension.
        assert!(j.terminal_at_rest && !a.terminal_at_rest && !b.terminal_at_rest);
        assert!((j.horizon - 2.0).abs() < 1e-12);
        assert_eq!(j.contacts[0].len(), 3);
        let s = j.contacts[0][1];
        assert!((s.t0 - 0.6).abs() < 1e-12 && (s.t1 - 1.4).abs() < 1e-12);
        assert!(continues(&s.kind, &swing(0.6, 1.4), 1e-9));
        assert_eq!(
            j.target.x, 2.0,
            "the last segment's reference is the long one's"
        );
    }

    #[test]
    fn an_establishing_phase_stays_separate() {
        let push = |establish| PhaseKind::Nonprehensile {
            affordance: 0,
            mu: 0.5,
            establish,
        };
        let a = structure(
            vec![ph(0.0, 0.5, PhaseKind::Free), ph(0.5, 1.0, push(true))],
            0.0,
        );
        let b = structure(vec![ph(0.0, 1.0, push(false))], 0.0);
        let c = structure(vec![ph(0.0, 1.0, push(false))], 0.0);
        let j = join_structures(&[&a, &b, &c], vec![0.3]).unwrap();
        let kinds: Vec<_> = j.contacts[0].iter().map(|p| (p.t0, p.t1, p.kind)).collect();
        assert_eq!(
            kinds,
            vec![
                (0.0, 0.5, PhaseKind::Free),
                (0.5, 1.0, push(true)),
                (1.0, 3.0, push(false))
            ]
        );
        assert_eq!(j.object_target, vec![0.3]);
    }

    #[test]
    fn a_schedule_off_the_finer_grid_is_rounded_onto_it() {
        // A 0.28 s swing searched on 0.07 s, carried onto 0.05 s: touchdown at 0.3 s.
        let mut s = structure(
            vec![ph(0.0, 0.28, swing(0.0, 0.28)), ph(0.28, 1.0, stance())],
            0.0,
        );
        s.dt = 0.07;
        let fine = on_grid(&s, 0.05);
        assert_eq!(fine.dt, 0.05);
        let p = &fine.contacts[0];
        assert_eq!(p.len(), 2);
        assert!((p[0].t1 - 0.3).abs() < 1e-12 && (p[1].t0 - 0.3).abs() < 1e-12);
        match p[0].kind {
            PhaseKind::Swing { end, .. } => assert!((end - 0.3).abs() < 1e-12),
            other => panic!("{other:?}"),
        }
        let on = |t: f64| ((t / 0.05) - (t / 0.05).round()).abs() < 1e-9;
        assert!(p.iter().all(|q| on(q.t0) && on(q.t1)), "{p:?}");
        // A phase shorter than half a fine step disappears.
        let s = structure(
            vec![
                ph(0.0, 0.7, stance()),
                ph(0.7, 0.71, swing(0.7, 0.71)),
                ph(0.71, 1.0, stance()),
            ],
            0.0,
        );
        let fine = on_grid(&s, 0.05);
        assert_eq!(fine.contacts[0].len(), 2);
    }

    #[test]
    fn segments_with_different_settings_are_refused() {
        let a = structure(vec![ph(0.0, 1.0, stance())], 0.0);
        let mut b = a.clone();
        b.nominal_height = 0.4;
        assert!(join_structures(&[&a, &b], vec![]).is_err());
        assert!(join_structures(&[], vec![]).is_err());
    }
}

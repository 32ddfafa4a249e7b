//! Long-horizon polishing (paper, Fig. 1B (ii)): after the search, one trajectory
//! optimisation over the whole schedule `N · T` with the search's contact schedule,
//! warm-started from the concatenated segments; only the continuous part changes.
//!
//! Pieces: [`schedule`] joins the segment structures into one (phases shifted and merged
//! where a contact continues across a boundary); [`guess`] concatenates the segment
//! trajectories into the warm start and cuts the polished trajectory back into segments, so
//! plan assembly reads a polished path exactly as it reads a searched one.
//!
//! The long OCP is solved by the same [`SegmentSolver`] as every segment, with the collision
//! rows of the whole path. It carries the one object any segment carried (over the segments
//! that did not carry it, that object starts at rest where they left it); a path whose
//! segments carry different objects is not polished, because the OCP state holds one object.
//!
//! Acceptance: the polished trajectory replaces the searched one only when the solve
//! converged within the feasibility tolerance, its cost is not above the warm start's cost in
//! the same long OCP, it does not penetrate the scene (the final guard every segment passes),
//! and it still ends in the goal region. Otherwise the searched plan is kept and
//! [`PolishReport::kept`] says why. The costs are those of the long OCP (its reference is the
//! path's final target), so "before" and "after" are comparable.

pub mod guess;
pub mod schedule;

use std::time::{Duration, Instant};

use locoman_compiler::ir::ProblemIr;
use locoman_model::KinematicsData;
use locoman_model::nalgebra::DVector;

use crate::ocp::{OcpStructure, SegmentResult, SegmentSolver, SqpSettings, SqpStatus};
use crate::search::{Edge, GoalRegion, ModeSolver};
use crate::task::avoidance::Avoidance;
use crate::task::collision::SceneCheck;
use crate::task::{OcpModeSolver, TaskSegment, TaskState};

/// The long OCP of a path, solved.
#[derive(Clone, Debug)]
pub struct LongSolve {
    /// The joined structure.
    pub structure: OcpStructure,
    /// The object the long OCP carried (task object index).
    pub object: Option<usize>,
    /// The solve (its trajectory spans the whole path).
    pub result: SegmentResult,
}

/// What polishing did.
#[derive(Clone, Debug)]
pub struct PolishReport {
    /// Cost of the concatenated segments in the long OCP (`None` when the long OCP could not
    /// be set up).
    pub cost_before: Option<f64>,
    /// Constraint violation (∞-norm) of the concatenated segments in the long OCP.
    pub violation_before: Option<f64>,
    /// Cost of the polished trajectory (`None` without a solve).
    pub cost_after: Option<f64>,
    /// The long solve, when it ran.
    pub solve: Option<LongSolve>,
    /// The polished path's segments, cut from the long trajectory, when polishing was kept.
    pub segments: Option<Vec<TaskSegment>>,
    /// Why the searched path was kept instead (`None` when the polished one is used).
    pub kept: Option<String>,
    /// Wall time of polishing.
    pub time: Duration,
}

impl PolishReport {
    fn unpolished(why: String, started: Instant) -> Self {
        PolishReport {
            cost_before: None,
            violation_before: None,
            cost_after: None,
            solve: None,
            segments: None,
            kept: Some(why),
            time: started.elapsed(),
        }
    }

    /// The path to assemble: the polished edges when polishing was kept, else the searched.
    pub fn edges(&self, path: &[&Edge<TaskSegment>]) -> Vec<Edge<TaskSegment>> {
        match &self.segments {
            Some(segs) => path
                .iter()
                .zip(segs)
                .map(|(e, s)| Edge {
                    segment: s.clone(),
                    ..(*e).clone()
                })
                .collect(),
            None => path.iter().map(|e| (*e).clone()).collect(),
        }
    }
}

/// The one object the segments carry; an error when they carry different ones.
fn carried_object(path: &[&Edge<TaskSegment>]) -> Result<Option<usize>, String> {
    let mut object = None;
    for (k, e) in path.iter().enumerate() {
        match (object, e.segment.object) {
            (Some(a), Some(b)) if a != b => {
                return Err(format!(
                    "segment {k} carries object {b} while an earlier one carries object {a}; the OCP state holds one object"
                ));
            }
            (None, Some(b)) => object = Some(b),
            _ => {}
        }
    }
    Ok(object)
}

/// Offsets of each object's coordinates in the flat object vector.
fn object_offsets(ir: &ProblemIr) -> Vec<usize> {
    let mut out = Vec::new();
    let mut k = 0;
    for om in ir.object_models() {
        out.push(k);
        k += om.nq();
    }
    out
}

/// End effectors that touch `object` anywhere along the path (their limbs are not paired
/// with it in the collision rows, as in each segment).
fn touching(ir: &ProblemIr, path: &[&Edge<TaskSegment>], object: Option<usize>) -> Vec<usize> {
    let owner: Vec<usize> = ir
        .data()
        .objects
        .iter()
        .enumerate()
        .flat_map(|(i, o)| o.affordances.iter().map(move |_| i))
        .collect();
    let n_ee = ir.data().robot.end_effectors.len();
    (0..n_ee)
        .filter(|&e| {
            path.iter().any(|edge| {
                [&edge.mode.from_contacts, &edge.mode.to_contacts]
                    .iter()
                    .any(|s| {
                        let c = s.slots()[e];
                        c > 0 && owner.get(usize::from(c) - 1).copied() == object
                    })
            })
        })
        .collect()
}

/// Polishes `path` (root first) of a search over `solver`'s OCP toward `goal`; never fails:
/// a path that cannot be polished is kept, with the reason in the report.
pub fn polish_path(
    ir: &ProblemIr,
    solver: &OcpModeSolver,
    path: &[&Edge<TaskSegment>],
    goal: &GoalRegion,
    sqp: &SqpSettings,
) -> PolishReport {
    let started = Instant::now();
    match polish(ir, solver, path, goal, sqp, started) {
        Ok(r) => r,
        Err(why) => PolishReport::unpolished(why, started),
    }
}

fn polish(
    ir: &ProblemIr,
    solver: &OcpModeSolver,
    path: &[&Edge<TaskSegment>],
    goal: &GoalRegion,
    sqp: &SqpSettings,
    started: Instant,
) -> Result<PolishReport, String> {
    if path.is_empty() {
        return Err("the plan has no segment (the start is in the goal)".into());
    }
    let object = carried_object(path)?;
    let offsets = object_offsets(ir);
    let model = solver.model_for(object);
    let lay = model.layout();
    let object_target = match object {
        Some(i) => path
            .iter()
            .rev()
            .find(|e| e.segment.object == Some(i))
            .map(|e| e.segment.structure.object_target.clone())
            .unwrap_or_default(),
        None => Vec::new(),
    };
    let parts: Vec<&OcpStructure> = path.iter().map(|e| &e.segment.structure).collect();
    let structure = schedule::join_structures(&parts, object_target)?;
    let segs: Vec<&TaskSegment> = path.iter().map(|e| &e.segment).collect();
    let warm = guess::join(&segs, object, lay, &offsets)?;
    let x0 = warm.x[0].clone();
    let start_objects = segs[0].objects.clone();
    let avoidance = Avoidance::new(ir, model.robot())?;
    let touching = touching(ir, path, object);
    let rows = avoidance
        .terms(model, object, &touching, &start_objects)
        .map_err(|e| format!("collision rows: {e}"))?;
    let mut long = SegmentSolver::with_collision(model, structure.clone(), sqp.clone(), rows)
        .map_err(|e| format!("the long OCP could not be built: {e}"))?;
    let (cost_before, _, violation_before) = long
        .evaluate(&x0, &warm)
        .map_err(|e| format!("the concatenated segments cannot be evaluated: {e}"))?;
    let result = long
        .solve(&x0, Some(&warm))
        .map_err(|e| format!("the long OCP failed: {e}"))?;
    let mut report = PolishReport {
        cost_before: Some(cost_before),
        violation_before: Some(violation_before),
        cost_after: Some(result.cost),
        solve: None,
        segments: None,
        kept: None,
        time: Duration::ZERO,
    };
    let verdict = accept(
        ir,
        solver,
        path,
        goal,
        sqp,
        object,
        &offsets,
        cost_before,
        &result,
    );
    match verdict {
        Ok(()) => {
            report.segments = Some(guess::split(&segs, object, lay, &offsets, &result));
        }
        Err(why) => report.kept = Some(why),
    }
    report.solve = Some(LongSolve {
        structure,
        object,
        result,
    });
    report.time = started.elapsed();
    Ok(report)
}

/// Whether the polished `result` may replace the path (see the module docs).
#[allow(clippy::too_many_arguments)]
fn accept(
    ir: &ProblemIr,
    solver: &OcpModeSolver,
    path: &[&Edge<TaskSegment>],
    goal: &GoalRegion,
    sqp: &SqpSettings,
    object: Option<usize>,
    offsets: &[usize],
    cost_before: f64,
    result: &SegmentResult,
) -> Result<(), String> {
    if result.status != SqpStatus::Converged {
        return Err(format!(
            "the long OCP did not converge ({:?}{})",
            result.status,
            result
                .message
                .as_ref()
                .map_or(String::new(), |m| format!(": {m}"))
        ));
    }
    if result.max_violation() > sqp.tol_feasibility {
        return Err(format!(
            "the polished trajectory violates a constraint by {:.2e}",
            result.max_violation()
        ));
    }
    // NaN costs fail this test too.
    if result
        .cost
        .partial_cmp(&cost_before)
        .is_none_or(|o| o.is_gt())
    {
        return Err(format!(
            "polishing raised the cost from {cost_before:.6} to {:.6}",
            result.cost
        ));
    }
    let model = solver.model_for(object);
    let lay = model.layout();
    let start_objects = &path[0].segment.objects;
    let scene = SceneCheck::new(ir, model.robot())?;
    if !scene.is_empty() {
        let touched = path.iter().any(|e| {
            e.mode
                .from_contacts
                .slots()
                .iter()
                .chain(e.mode.to_contacts.slots())
                .any(|&c| c > 0)
        });
        let skip = object.filter(|_| touched);
        let mut kin = KinematicsData::new(model.robot());
        let mut objects = start_objects.clone();
        for x in &result.trajectory.x {
            if let Some(i) = object {
                let o = offsets[i];
                objects[o..o + lay.no]
                    .copy_from_slice(&x.as_slice()[lay.object_q()..lay.object_q() + lay.no]);
            }
            let q = model.configuration(x.as_slice());
            if let Some(hit) = scene.penetration(model.robot(), &mut kin, &q, &objects, skip) {
                return Err(format!("the polished trajectory collides: {hit}"));
            }
        }
    }
    let last = result
        .trajectory
        .x
        .last()
        .ok_or("the long OCP returned an empty trajectory")?;
    let terminal = terminal_state(solver, path, object, offsets, last);
    if !solver.in_goal(&terminal, goal) {
        return Err("the polished trajectory ends outside the goal region".into());
    }
    Ok(())
}

/// The node state at the end of the polished trajectory.
fn terminal_state(
    solver: &OcpModeSolver,
    path: &[&Edge<TaskSegment>],
    object: Option<usize>,
    offsets: &[usize],
    x_end: &DVector<f64>,
) -> TaskState {
    let nx_robot = solver.model().layout().nx();
    let lay = solver.model_for(object).layout();
    let first = &path[0].segment;
    let mut objects = first.objects.clone();
    // Objects no segment carried stay where they started; the carried one is at its end.
    let mut velocities = vec![0.0; objects.len()];
    if let Some(i) = object {
        let o = offsets[i];
        objects[o..o + lay.no]
            .copy_from_slice(&x_end.as_slice()[lay.object_q()..lay.object_q() + lay.no]);
        velocities[o..o + lay.no]
            .copy_from_slice(&x_end.as_slice()[lay.object_v()..lay.object_v() + lay.no]);
    }
    let steps: usize = path.iter().map(|e| e.segment.structure.intervals()).sum();
    TaskState {
        x: x_end.rows(0, nx_robot).into_owned(),
        step: first.start_step + steps,
        objects,
        object_velocities: velocities,
    }
}

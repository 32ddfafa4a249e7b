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
//! rows of the whole path, on the search's grid (`stage`). When the plan's grid (`time_step`)
//! is finer, a second stage refines that candidate onto it and restores its feasibility
//! segment by segment (`restore_by_segments`); its result is judged as one trajectory in the
//! long OCP on the plan's grid, and stage 1's candidate is kept when it fails
//! (docs/planner.md, "Long-horizon polishing"). It carries the one object any segment carried (over the segments
//! that did not carry it, that object starts at rest where they left it); a path whose
//! segments carry different objects is not polished, because the OCP state holds one object.
//!
//! The first stage is anytime ([`settings`]): the warm start is already feasible, so the long solve
//! may stop at any iteration — at its SQP iteration budget, at its optional time budget
//! relative to the search's time, or once a feasible iterate stops lowering the cost — and its
//! best feasible iterate (lowest cost among those within the feasibility tolerance) is the
//! polished candidate. The solver's iterates are watched through
//! [`SegmentSolver::solve_observed`]; only the best one is copied (one trajectory), never the
//! long problem.
//!
//! Acceptance: the polished candidate replaces the searched trajectory only when it is
//! feasible within the feasibility tolerance, its cost is not above the warm start's cost in
//! the same long OCP, it does not penetrate the scene (the final guard every segment passes),
//! and it still ends in the goal region. Otherwise the searched plan is kept and
//! [`PolishReport::kept`] says why. The costs are those of the long OCP (its reference is the
//! path's final target), so "before" and "after" are comparable.

pub mod guess;
pub mod schedule;
pub mod settings;

pub use settings::PolishSettings;

use std::time::{Duration, Instant};

use locoman_compiler::ir::ProblemIr;
use locoman_model::KinematicsData;
use locoman_model::nalgebra::DVector;

use crate::ocp::{
    Iterate, OcpStructure, SegmentResult, SegmentSolver, SqpSettings, SqpStatus, TermKind,
    Trajectory,
};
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
    /// The long solve, when it ran: its result is the best feasible iterate when there was
    /// one (the polished candidate), else the solve's last iterate.
    pub solve: Option<LongSolve>,
    /// How the long solve ended (converged, a budget, a small cost decrease, or the
    /// solver's status); `None` when it did not run.
    pub stopped: Option<String>,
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
            stopped: None,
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

/// Polishes `path` (root first) of a search over `solver`'s OCP toward `goal`, within the
/// budget of `settings` (`search_time`, the search's wall time, scales its optional time
/// budget); never fails: a path that cannot be polished is kept, with the reason in the
/// report.
pub fn polish_path(
    ir: &ProblemIr,
    solver: &OcpModeSolver,
    path: &[&Edge<TaskSegment>],
    goal: &GoalRegion,
    sqp: &SqpSettings,
    settings: &PolishSettings,
    search_time: Duration,
) -> PolishReport {
    let started = Instant::now();
    let deadline = settings
        .time_budget(search_time)
        .and_then(|b| started.checked_add(b));
    let run = Run {
        sqp,
        settings,
        deadline,
        started,
    };
    match polish(ir, solver, path, goal, &run) {
        Ok(r) => r,
        Err(why) => PolishReport::unpolished(why, started),
    }
}

/// The settings of one polishing run.
struct Run<'a> {
    sqp: &'a SqpSettings,
    settings: &'a PolishSettings,
    deadline: Option<Instant>,
    started: Instant,
}

/// What the observer of the long solve keeps: the best feasible iterate and why it stopped
/// the solve.
struct Watch {
    tol: f64,
    min_decrease: f64,
    deadline: Option<Instant>,
    /// Cost of the last feasible point (the warm start's at first, ∞ when the warm start is
    /// not feasible).
    last_feasible: f64,
    /// The warm start's cost: an iterate costlier than it is never kept (acceptance would
    /// refuse it).
    warm_cost: f64,
    /// The best feasible iterate: (iteration, cost, violation, trajectory).
    best: Option<(usize, f64, f64, Trajectory)>,
    stopped: Option<String>,
}

impl Watch {
    /// Whether the solve goes on after iterate `it`.
    fn see(&mut self, it: &Iterate<'_>) -> bool {
        if it.max_violation <= self.tol && it.cost.is_finite() {
            let bar = self.best.as_ref().map_or(self.warm_cost, |b| b.1);
            if it.cost <= bar {
                self.best = Some((
                    it.iteration,
                    it.cost,
                    it.max_violation,
                    it.trajectory.clone(),
                ));
            }
            let decrease = self.last_feasible - it.cost;
            self.last_feasible = it.cost;
            if decrease < self.min_decrease * (1.0 + it.cost.abs()) {
                self.stopped = Some(format!(
                    "the cost fell by {decrease:.3e} at feasible iteration {}, below the minimum decrease",
                    it.iteration
                ));
                return false;
            }
        }
        if self.deadline.is_some_and(|d| Instant::now() >= d) {
            self.stopped = Some(format!(
                "the time budget ran out after iteration {}",
                it.iteration
            ));
            return false;
        }
        true
    }
}

fn polish(
    ir: &ProblemIr,
    solver: &OcpModeSolver,
    path: &[&Edge<TaskSegment>],
    goal: &GoalRegion,
    run: &Run<'_>,
) -> Result<PolishReport, String> {
    run.settings.validate()?;
    let started = run.started;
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
    let plan_dt = ir.data().planner.time_step;
    let segs: Vec<&TaskSegment> = path.iter().map(|e| &e.segment).collect();
    let searched = guess::join(&segs, object, lay, &offsets)?;
    let start_objects = segs[0].objects.clone();
    let avoidance = Avoidance::new(ir, model.robot())?;
    let touching = touching(ir, path, object);
    let rows = avoidance
        .terms(model, object, &touching, &start_objects)
        .map_err(|e| format!("collision rows: {e}"))?;
    let verdict = |s: &Stage| {
        accept(
            ir,
            solver,
            path,
            goal,
            run.sqp,
            object,
            &offsets,
            s.cost_before,
            &s.result,
        )
    };
    // Stage 1, on the search's grid: where the cost is polished.
    let coarse = stage(model, structure, rows.clone(), run, &searched, &searched)?;
    let coarse_verdict = verdict(&coarse);
    let out_of_time = run.deadline.is_some_and(|d| Instant::now() >= d);
    let (kept, verdict) = if (coarse.structure.dt - plan_dt).abs() <= 1e-12 {
        (coarse, coarse_verdict)
    } else if out_of_time {
        // The time budget bounds both stages: the plan stays on the search's grid.
        let mut c = coarse;
        c.stopped = format!(
            "{}; the time budget ran out before the plan's grid",
            c.stopped
        );
        (c, coarse_verdict)
    } else {
        // Stage 2, on the plan's grid, from stage 1's candidate when it is usable: restores
        // feasibility at the finer nodes (see `guess::regrid`).
        let fine_structure = schedule::on_grid(&coarse.structure, plan_dt);
        let dt = fine_structure.dt;
        let from = match coarse_verdict {
            Ok(()) => &coarse.result.trajectory,
            Err(_) => &searched,
        };
        let from_segments = guess::split(
            &segs,
            object,
            lay,
            &offsets,
            &SegmentResult {
                trajectory: from.clone(),
                ..coarse.result.clone()
            },
            coarse.structure.dt,
        );
        let fine = restore_by_segments(
            model,
            fine_structure,
            &rows,
            run,
            &guess::regrid(&searched, coarse.structure.dt, dt),
            &from_segments,
        )
        .and_then(|f| verdict(&f).map(|()| f));
        match (fine, coarse_verdict) {
            // The plan's grid when its candidate passes, else stage 1's when that passes.
            (Ok(f), _) => (f, Ok(())),
            (Err(why), Ok(())) => {
                let mut c = coarse;
                c.stopped = format!(
                    "{}; on the plan's grid: {why} (the search's grid is kept)",
                    c.stopped
                );
                (c, Ok(()))
            }
            (Err(why), Err(first)) => (coarse, Err(format!("{first}; on the plan's grid: {why}"))),
        }
    };
    let mut report = PolishReport {
        cost_before: Some(kept.cost_before),
        violation_before: Some(kept.violation_before),
        cost_after: Some(kept.result.cost),
        solve: None,
        stopped: Some(kept.stopped),
        segments: None,
        kept: None,
        time: Duration::ZERO,
    };
    match verdict {
        Ok(()) => {
            report.segments = Some(guess::split(
                &segs,
                object,
                lay,
                &offsets,
                &kept.result,
                kept.structure.dt,
            ));
        }
        Err(why) => report.kept = Some(why),
    }
    report.solve = Some(LongSolve {
        structure: kept.structure,
        object,
        result: kept.result,
    });
    report.time = started.elapsed();
    Ok(report)
}

/// Stage 2: the stage-1 candidate (cut into the path's segments, `from`) refined onto the
/// plan's grid and made feasible there segment by segment, each from where the one before
/// ended, by projection steps (`SqpSettings::restore_first`; a segment ends at its first
/// feasible iterate); then judged as one trajectory in the long OCP `structure`. Why not one
/// long solve: the refined start only needs restoring, and short QPs cost a third per stage
/// of the long one's (the valve, seed 1: 63–96 against 171 µs per stage and interior-point
/// iteration). A segment that is not restored fails the stage.
fn restore_by_segments(
    model: &crate::ocp::CentroidalModel,
    structure: OcpStructure,
    rows: &Option<crate::ocp::CollisionTerms>,
    run: &Run<'_>,
    searched: &Trajectory,
    from: &[TaskSegment],
) -> Result<Stage, String> {
    let sqp = SqpSettings {
        max_iter: run.settings.max_iterations,
        qp_tol_infeasible: run.settings.qp_tolerance,
        restore_first: true,
        ..run.sqp.clone()
    };
    let dt = structure.dt;
    let mut joined = Trajectory {
        t: Vec::new(),
        x: Vec::new(),
        u: Vec::new(),
    };
    let (mut iterations, mut qp_iterations) = (0, 0);
    let mut time = crate::ocp::TimeSplit::default();
    let mut x0 = searched.x[0].clone();
    for (k, seg) in from.iter().enumerate() {
        let fine = schedule::on_grid(&seg.structure, dt);
        let mut warm = guess::regrid(&seg.result.trajectory, seg.structure.dt, dt);
        warm.x[0].copy_from(&x0);
        let mut solver = SegmentSolver::with_collision(model, fine, sqp.clone(), rows.clone())
            .map_err(|e| format!("segment {k} on the plan's grid could not be built: {e}"))?;
        let r = solver
            .solve(&x0, Some(&warm))
            .map_err(|e| format!("segment {k} on the plan's grid failed: {e}"))?;
        iterations += r.iterations;
        qp_iterations += r.qp_iterations;
        time.model += r.time.model;
        time.qp += r.time.qp;
        time.line_search += r.time.line_search;
        time.total += r.time.total;
        if r.status != SqpStatus::Converged || r.max_violation() > run.sqp.tol_feasibility {
            return Err(format!(
                "segment {k} was not made feasible on the plan's grid ({:?}, violation {:.2e})",
                r.status,
                r.max_violation()
            ));
        }
        let n = r.trajectory.u.len();
        let upto = if k + 1 == from.len() { n + 1 } else { n };
        joined.x.extend(r.trajectory.x[..upto].iter().cloned());
        joined.u.extend(r.trajectory.u.iter().cloned());
        x0 = r.trajectory.x[n].clone();
    }
    joined.t = (0..joined.x.len()).map(|k| k as f64 * dt).collect();
    let mut long = SegmentSolver::with_collision(model, structure.clone(), sqp, rows.clone())
        .map_err(|e| format!("the long OCP could not be built: {e}"))?;
    let x_init = searched.x[0].clone();
    let (cost_before, _, violation_before) = long
        .evaluate(&x_init, searched)
        .map_err(|e| format!("the concatenated segments cannot be evaluated: {e}"))?;
    let (cost, g, violation) = long
        .evaluate(&x_init, &joined)
        .map_err(|e| format!("the restored trajectory cannot be evaluated: {e}"))?;
    let result = SegmentResult {
        status: SqpStatus::Converged,
        trajectory: joined,
        cost,
        merit: cost + run.sqp.merit_penalty * g,
        violation_norm: g,
        violation: TermKind::ALL.iter().map(|k| (*k, violation)).collect(),
        iterations,
        qp_iterations,
        time,
        history: Vec::new(),
        message: None,
    };
    Ok(Stage {
        structure,
        cost_before,
        violation_before,
        result,
        stopped: format!(
            "restored on the plan's grid segment by segment ({} segments, {iterations} SQP iterations)",
            from.len()
        ),
    })
}

/// One long solve of polishing and its candidate.
struct Stage {
    structure: OcpStructure,
    /// Cost and violation of the searched path in this long OCP (what the candidate must
    /// not exceed in cost).
    cost_before: f64,
    violation_before: f64,
    result: SegmentResult,
    stopped: String,
}

/// Solves the long OCP `structure` from `start`; `searched` is the searched path on the same
/// grid (its cost is the bar).
fn stage(
    model: &crate::ocp::CentroidalModel,
    structure: OcpStructure,
    rows: Option<crate::ocp::CollisionTerms>,
    run: &Run<'_>,
    searched: &Trajectory,
    start: &Trajectory,
) -> Result<Stage, String> {
    let sqp = run.sqp;
    let mut long_sqp = SqpSettings {
        max_iter: run.settings.max_iterations,
        qp_tol_infeasible: run.settings.qp_tolerance,
        ..sqp.clone()
    };
    let qp = &mut long_sqp.qp;
    let tol = run.settings.qp_tolerance;
    (qp.tol_feas, qp.tol_gap_abs, qp.tol_gap_rel) = (
        qp.tol_feas.max(tol),
        qp.tol_gap_abs.max(tol),
        qp.tol_gap_rel.max(tol),
    );
    let mut long = SegmentSolver::with_collision(model, structure.clone(), long_sqp, rows)
        .map_err(|e| format!("the long OCP could not be built: {e}"))?;
    let x0 = searched.x[0].clone();
    let (cost_before, _, violation_before) = long
        .evaluate(&x0, searched)
        .map_err(|e| format!("the concatenated segments cannot be evaluated: {e}"))?;
    // Stage 1 starts from the searched path itself: evaluated once.
    let (start_cost, start_violation) = if std::ptr::eq(start, searched) {
        (cost_before, violation_before)
    } else {
        let (c, _, v) = long
            .evaluate(&x0, start)
            .map_err(|e| format!("the warm start cannot be evaluated: {e}"))?;
        (c, v)
    };
    let mut watch = Watch {
        tol: sqp.tol_feasibility,
        min_decrease: run.settings.min_decrease,
        deadline: run.deadline,
        last_feasible: if start_violation <= sqp.tol_feasibility {
            start_cost
        } else {
            f64::INFINITY
        },
        warm_cost: cost_before,
        best: None,
        stopped: None,
    };
    let last = long
        .solve_observed(&x0, Some(start), &mut |it| watch.see(it))
        .map_err(|e| format!("the long OCP failed: {e}"))?;
    let stopped = watch.stopped.clone().unwrap_or_else(|| match last.status {
        SqpStatus::Converged => format!("converged after {} iterations", last.iterations),
        other => format!(
            "{other:?}{}",
            last.message
                .as_ref()
                .map_or(String::new(), |m| format!(": {m}"))
        ),
    });
    let tolerances = (sqp.tol_feasibility, sqp.merit_penalty);
    let result = candidate(&mut long, &x0, tolerances, last, watch.best.take());
    Ok(Stage {
        structure,
        cost_before,
        violation_before,
        result,
        stopped,
    })
}

/// The polished candidate: the solve's last iterate when it is feasible (within `tol`) and
/// not costlier than the best feasible iterate the observer kept (the observer does not see
/// the converged iterate), else that best iterate (its per-kind violations bounded by its
/// largest violation, its counters and times the whole solve's), else the last iterate.
fn candidate(
    long: &mut SegmentSolver<'_>,
    x0: &DVector<f64>,
    (tol, merit_penalty): (f64, f64),
    last: SegmentResult,
    best: Option<(usize, f64, f64, Trajectory)>,
) -> SegmentResult {
    let Some((_, cost, violation, trajectory)) = best else {
        return last;
    };
    if last.max_violation() <= tol && last.cost <= cost {
        return last;
    }
    let g = long
        .evaluate(x0, &trajectory)
        .map_or(f64::INFINITY, |(_, g, _)| g);
    SegmentResult {
        status: SqpStatus::IterationLimit,
        cost,
        merit: cost + merit_penalty * g,
        violation_norm: g,
        violation: TermKind::ALL.iter().map(|k| (*k, violation)).collect(),
        trajectory,
        ..last
    }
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
    if result.max_violation() > sqp.tol_feasibility {
        return Err(format!(
            "no feasible iterate of the long OCP ({:?}{}; the last violates a constraint by {:.2e})",
            result.status,
            result
                .message
                .as_ref()
                .map_or(String::new(), |m| format!(": {m}")),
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

#[cfg(test)]
mod tests {
    use super::*;

    fn trajectory(v: f64) -> Trajectory {
        Trajectory {
            t: vec![0.0, 0.1],
            x: vec![DVector::from_element(1, v); 2],
            u: vec![DVector::zeros(1)],
        }
    }

    fn watch(min_decrease: f64, deadline: Option<Instant>) -> Watch {
        Watch {
            tol: 1e-6,
            min_decrease,
            deadline,
            last_feasible: 10.0,
            warm_cost: 10.0,
            best: None,
            stopped: None,
        }
    }

    fn see(w: &mut Watch, iteration: usize, cost: f64, max_violation: f64) -> bool {
        let t = trajectory(cost);
        w.see(&Iterate {
            iteration,
            trajectory: &t,
            cost,
            max_violation,
        })
    }

    #[test]
    fn only_feasible_iterates_cheaper_than_the_warm_start_are_kept() {
        let mut w = watch(1e-3, None);
        assert!(see(&mut w, 1, 5.0, 0.3), "an infeasible iterate goes on");
        assert!(w.best.is_none(), "an infeasible iterate is never kept");
        assert!(see(&mut w, 2, 8.0, 1e-7));
        assert_eq!(w.best.as_ref().map(|b| (b.0, b.1)), Some((2, 8.0)));
        assert!(see(&mut w, 3, 7.0, 2e-2), "infeasible again");
        assert!(
            !see(&mut w, 4, 9.0, 1e-8),
            "a feasible iterate costlier than the previous one ends the solve"
        );
        assert_eq!(
            w.best.as_ref().map(|b| (b.0, b.1, b.3.x[0][0])),
            Some((2, 8.0, 8.0)),
            "the costlier feasible iterate does not replace the best"
        );
    }

    #[test]
    fn a_small_decrease_of_a_feasible_iterate_stops_the_solve() {
        let mut w = watch(1e-3, None);
        assert!(see(&mut w, 1, 6.0, 1e-7), "a 40 % decrease goes on");
        // 6 → 5.999: 1e-3 < 1e-3 · (1 + 5.999), so the next iteration is not worth it.
        assert!(!see(&mut w, 2, 5.999, 1e-7));
        assert!(w.stopped.as_deref().unwrap().contains("minimum decrease"));
        assert_eq!(w.best.as_ref().map(|b| b.0), Some(2));
    }

    #[test]
    fn a_passed_deadline_stops_after_the_iteration() {
        let mut w = watch(0.0, Some(Instant::now()));
        assert!(!see(&mut w, 1, 5.0, 0.3));
        assert!(w.stopped.as_deref().unwrap().contains("time budget"));
        assert!(w.best.is_none());
    }

    #[test]
    fn an_iterate_costlier_than_the_warm_start_is_never_kept() {
        // An infeasible warm start: the first feasible iterate is a decrease from ∞, so the
        // solve goes on, but acceptance would refuse a cost above the warm start's.
        let mut w = Watch {
            last_feasible: f64::INFINITY,
            ..watch(1e-3, None)
        };
        assert!(see(&mut w, 1, 50.0, 1e-7));
        assert!(w.best.is_none());
        assert!(see(&mut w, 2, 9.0, 1e-7));
        assert_eq!(w.best.as_ref().map(|b| b.1), Some(9.0));
    }
}

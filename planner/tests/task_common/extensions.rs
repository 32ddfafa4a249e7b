//! The examples' first extensions: the segment problems the search solves first from each
//! example's start state, one per action the rule table admits there (with the gate on the
//! start state), toward the goal-directed target at the centre of the goal region (components
//! the goal leaves free stay free), through the search's own reference generation.
//!
//! Shared by the segment bench and the task tests so both measure the same problems.

use locoman_compiler::ir::ProblemIr;
use locoman_compiler::{GateContext, RuleTable};
use locoman_planner::ocp::{SegmentResult, SqpSettings};
use locoman_planner::search::reference::reference;
use locoman_planner::search::{
    GoalRegion, Mode, ModeSolver, RefPoint, SegmentFailure, SegmentOutcome, SegmentRequest, Target,
};
use locoman_planner::task::{OcpModeSolver, TaskSegment, TaskState, goal_region, reference_space};

/// The example files and variants of the case set (`None`: the base task).
pub const EXAMPLES: &[(&str, Option<&str>)] = &[
    ("door.loco", Some("push_no_recoil")),
    ("valve.loco", None),
    ("obstacle.loco", None),
    ("dishwasher.loco", None),
    ("sliding_door.loco", None),
    ("walk.loco", None),
];

/// One example's first extensions.
pub struct FirstExtensions {
    /// `file` or `file:variant`.
    pub name: String,
    /// The mode solver of the task.
    pub solver: OcpModeSolver,
    /// Each admitted action's mode and reference.
    pub jobs: Vec<(Mode, RefPoint)>,
    /// The task's segment horizon.
    pub horizon: f64,
}

impl FirstExtensions {
    /// Solve job `i` from the start state, cold.
    pub fn solve(
        &self,
        i: usize,
    ) -> Result<SegmentOutcome<TaskState, TaskSegment>, SegmentFailure> {
        let (mode, reference) = &self.jobs[i];
        self.solver.solve(SegmentRequest {
            from: self.solver.start(),
            mode,
            reference,
            horizon: self.horizon,
            warm_start: None,
        })
    }

    /// The raw segment result of job `i` (any status), cold.
    pub fn solve_raw(&self, i: usize) -> Result<SegmentResult, SegmentFailure> {
        let (mode, reference) = &self.jobs[i];
        let request = SegmentRequest {
            from: self.solver.start(),
            mode,
            reference,
            horizon: self.horizon,
            warm_start: None,
        };
        self.solver.solve_segment(&request).map(|(_, _, r)| r)
    }

    /// A label of job `i`: the action, paper-style `(e, c)`.
    pub fn label(&self, i: usize) -> String {
        let (e, c) = self.jobs[i].0.action.to_paper();
        format!("{} ({e},{c})", self.name)
    }
}

/// The goal-directed sample at the centre of the goal region.
fn goal_centre(goal: &GoalRegion, dim: usize, n_objects: usize) -> Target {
    let mut point = RefPoint::new([0.0; 3], vec![0.0; n_objects]);
    let mut free = vec![true; dim];
    for (i, f) in free.iter_mut().enumerate() {
        if let Some(c) = goal.centre(i) {
            point.set(i, c);
            *f = false;
        }
    }
    Target { point, free }
}

/// The first extensions of one compiled example.
pub fn first_extensions(name: &str, ir: &ProblemIr, sqp: SqpSettings) -> FirstExtensions {
    let solver = OcpModeSolver::new(ir, sqp).unwrap_or_else(|e| panic!("{name}: {e}"));
    let table = RuleTable::build(ir.rules().clone());
    let space = reference_space(ir);
    let goal = goal_region(ir);
    let horizon = ir.data().planner.horizon;
    let reach = space.reach(horizon);
    let start = solver.start().clone();
    let point = solver.reference_point(&start);
    let target = goal_centre(&goal, space.dim(), space.n_objects());
    let gate = solver.gate(&start);
    let state = ir.start_state();
    let contacts = table.space();
    let from_contacts = contacts
        .state(state)
        .expect("the start state is in the space");
    let actions: Vec<_> = table
        .admitted_actions(state, None, gate.as_ref().map(|g| g as &dyn GateContext))
        .expect("the start state is in the table")
        .collect();
    let jobs = actions
        .into_iter()
        .map(|action| {
            let next = contacts.apply_index(state, action).expect("admitted");
            let to_contacts = contacts.state(next).expect("admitted");
            let driven = space.driven(&from_contacts, &to_contacts);
            let r = reference(&space, &reach, &point, &target, &driven);
            let mode = Mode {
                state,
                action,
                next,
                from_contacts: from_contacts.clone(),
                to_contacts,
            };
            (mode, r)
        })
        .collect();
    FirstExtensions {
        name: name.to_owned(),
        solver,
        jobs,
        horizon,
    }
}

//! The search loop: Algorithm 1 (alternating goal-directed and uniformly random extensions)
//! with ANA* node selection, and Algorithm 2 (GenerateSuccessors), solved in parallel.
//!
//! Determinism: every random draw happens on the calling thread, in loop order; the
//! successors of a node (of a batch of nodes, with `extension_batch` > 1) are solved in
//! parallel but collected and inserted in batch order, then action-index order; no decision reads a clock except the time budget. So a seed fixes the tree, whatever
//! the thread count, as long as the budget is not what stops the search.
//!
//! Choices where the paper is silent:
//! - Algorithm 1's goal-directed loop takes "the node last appended to T"; the text selects
//!   by ANA*, which is what is done here (before the first solution ANA* is greedy
//!   best-first, close to the pseudo-code's depth-first descent).
//! - A node is a goal when the solver's [`ModeSolver::in_goal`] says so; goal nodes have h = 0
//!   and are popped first, which records the solution (ANA*'s goal test on pop).
//! - H = N_segments · E_average with N_segments = ⌈continuous count⌉ ≥ 1 off the goal (a
//!   node outside the goal needs at least one more segment) and E_average floored at
//!   `min_edge_cost`.
//! - Random extension grows from the nearest *extendable* node with g < G (not a goal, not
//!   pruned, superseded or dominated).
//! - Goal-directed samples draw the object coordinates the goal leaves free uniformly over
//!   their bounds ([`FreeComponents::UniformObjects`](super::FreeComponents)): on the
//!   test model's door task (goal on the base only, door free) this cut the median number of
//!   extensions to a solution from 1519 to 19 over 12 seeds, because the goal-directed
//!   phase then also tries to move what blocks the way.
//! - Pruning: a new node is a duplicate when a live node with the same contact state lies
//!   within `duplicate_radius` (metric units: segments) with no higher g; a cheaper newcomer
//!   supersedes such nodes instead. It is dominated when a live same-state node within
//!   `dominance_radius` has no higher g and is no farther from the goal; a newcomer that
//!   dominates open nodes that way removes them from the open set.

use std::collections::HashMap;
use std::time::{Duration, Instant};

use locoman_compiler::{Action, GateContext, RuleTable, StateIndex, Step};
use rayon::prelude::*;

use super::SearchError;
use super::anastar::{AnaOpen, OpenEntry};
use super::control::{Progress, ProgressEvent, ProgressNode, SearchControl};
use super::reference::reference;
use super::result::{SearchResult, SearchStats, Solution, StopReason};
use super::sampling::{Sampler, Target};
use super::settings::{SearchSettings, StopRule};
use super::solver::{Mode, ModeSolver, SegmentFailure, SegmentOutcome, SegmentRequest};
use super::space::{GoalRegion, Metric, RefPoint, ReferenceSpace};
use super::tree::{Edge, Node, NodeId, NodeStatus, Tree};

/// One planning problem as the search sees it.
#[derive(Clone, Debug)]
pub struct SearchProblem<'a, S> {
    /// The compiled rule table (catalog, state space, rules).
    pub rules: &'a RuleTable,
    /// s_init.
    pub start_contacts: StateIndex,
    /// x_init.
    pub start: S,
    /// Bounds, speed limits and drivers of the reference space.
    pub space: ReferenceSpace,
    /// X_goal.
    pub goal: GoalRegion,
}

/// One step of an earlier solution, replayed by [`Planner::run_seeded`].
#[derive(Debug)]
pub struct SeedStep<'s, G> {
    /// The switching action a_k of the step.
    pub action: Action,
    /// The reference r̃ the step's segment tracked.
    pub reference: RefPoint,
    /// The step's solved segment, the warm start of its new solve (`None`: the solver's
    /// default guess).
    pub segment: Option<&'s G>,
}

/// A configured search over one problem with one segment solver.
pub struct Planner<'a, M: ModeSolver> {
    problem: SearchProblem<'a, M::State>,
    solver: &'a M,
    settings: SearchSettings,
    metric: Metric,
    reach: Vec<f64>,
    pool: Option<rayon::ThreadPool>,
}

impl<'a, M: ModeSolver> Planner<'a, M> {
    /// Validates the settings, the reference space, the goal and the start, and builds the
    /// thread pool.
    pub fn new(
        problem: SearchProblem<'a, M::State>,
        solver: &'a M,
        settings: SearchSettings,
    ) -> Result<Self, SearchError> {
        settings.validate()?;
        let catalog = problem.rules.rules().catalog();
        problem.space.validate(catalog.n_affordances())?;
        problem.goal.validate(&problem.space)?;
        let start_state = problem
            .rules
            .space()
            .state(problem.start_contacts)
            .map_err(SearchError::Rules)?;
        if let Some(v) = problem
            .rules
            .rules()
            .check_state(&start_state)
            .map_err(SearchError::Rules)?
        {
            return Err(SearchError::Start(
                problem.rules.rules().describe_violation(&v),
            ));
        }
        let point = solver.reference_point(&problem.start);
        if point.dim() != problem.space.dim() || !point.is_finite() {
            return Err(SearchError::Start(format!(
                "the start state's reference point {point:?} does not fit the {}-dimensional reference space",
                problem.space.dim()
            )));
        }
        let pool = match settings.threads {
            0 => None,
            n => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| SearchError::ThreadPool(e.to_string()))?,
            ),
        };
        Ok(Planner {
            metric: Metric::new(&problem.space, settings.horizon, settings.metric),
            reach: problem.space.reach(settings.horizon),
            problem,
            solver,
            settings,
            pool,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &SearchSettings {
        &self.settings
    }

    /// The metric used for nearest nodes and pruning.
    pub fn metric(&self) -> &Metric {
        &self.metric
    }

    /// Runs the search until a stop condition (see [`StopReason`]). Errors only when the
    /// solver breaks its contract or the rule table rejects a query (both bugs, not search
    /// outcomes); a search without a plan is an `Ok` result whose
    /// [`failure`](SearchResult::failure) says why.
    pub fn run(
        &self,
        control: SearchControl<'_>,
    ) -> Result<SearchResult<M::State, M::Segment>, SearchError> {
        self.run_seeded(control, &[])
    }

    /// [`Self::run`], seeded with an earlier solution: warm-started replanning (watch mode).
    ///
    /// Before the search proper, `seed` is replayed from the root: each step's action, when
    /// the rule table (with its gates) still admits it at the node reached so far, is solved
    /// toward the step's reference r̃ (absolute coordinates, clamped into the new bounds) with
    /// the step's segment as the warm start (the OCP solver moves it to the node's pose and
    /// uses it when its contact phases are those of the new segment), and its node is inserted
    /// as any successor (cost bound, duplicate and dominance pruning apply). The replay stops
    /// at the first step that is no longer admitted or fails to solve, and Algorithm 1 then
    /// runs as usual over the tree that holds the replayed nodes: when the earlier schedule
    /// still fits, its goal node is the first one ANA* pops and the search ends after one
    /// solve per step; when it fits only partly, the search grows from what still fits.
    /// [`SearchStats::replayed`] counts the replayed steps. Same seed, same problem and same
    /// `seed` steps give the same tree, as for [`Self::run`].
    pub fn run_seeded(
        &self,
        mut control: SearchControl<'_>,
        seed: &[SeedStep<'_, M::Segment>],
    ) -> Result<SearchResult<M::State, M::Segment>, SearchError> {
        let mut run = Run::new(self);
        run.stats.replayed = run.replay(seed, &mut control)?;
        let stop = run.search(&mut control)?;
        run.stats.elapsed = run.started.elapsed();
        let progress = run.progress(ProgressEvent::Finished, Duration::ZERO);
        control.report(&progress);
        Ok(SearchResult {
            stop,
            tree: run.tree,
            solutions: run.solutions,
            stats: run.stats,
            bound: run.bound,
        })
    }
}

/// The mutable state of one run.
struct Run<'p, 'a, M: ModeSolver> {
    planner: &'p Planner<'a, M>,
    tree: Tree<M::State, M::Segment>,
    open: AnaOpen,
    by_contacts: HashMap<StateIndex, Vec<NodeId>>,
    sampler: Sampler,
    g_best: f64,
    bound: f64,
    solutions: Vec<Solution>,
    stats: SearchStats,
    started: Instant,
    /// Nodes already sent in a progress report (ids below this).
    reported: usize,
}

/// One successor to solve.
struct Job {
    mode: Mode,
    reference: super::space::RefPoint,
}

/// What pruning decides about a new node.
enum Verdict {
    /// Drop it (duplicate or dominated).
    Drop { duplicate: bool },
    /// Keep it; these nodes are superseded, these open ones dominated.
    Keep {
        superseded: Vec<NodeId>,
        dominated: Vec<NodeId>,
    },
}

impl<'p, 'a, M: ModeSolver> Run<'p, 'a, M> {
    fn new(planner: &'p Planner<'a, M>) -> Self {
        let p = &planner.problem;
        let solver = planner.solver;
        let point = solver.reference_point(&p.start);
        let in_goal = solver.in_goal(&p.start, &p.goal);
        let root = Node {
            parent: None,
            contacts: p.start_contacts,
            prev: None,
            to_goal: p.goal.segments_to_goal(&point, &planner.reach),
            point,
            state: p.start.clone(),
            g: 0.0,
            depth: 0,
            in_goal,
            status: NodeStatus::Open,
        };
        let mut run = Run {
            planner,
            tree: Tree::new(root),
            open: AnaOpen::new(),
            by_contacts: HashMap::new(),
            sampler: Sampler::new(planner.settings.seed),
            g_best: f64::INFINITY,
            bound: f64::INFINITY,
            solutions: Vec::new(),
            stats: SearchStats::default(),
            started: Instant::now(),
            reported: 0,
        };
        let root = run.tree.root();
        run.by_contacts
            .entry(p.start_contacts)
            .or_default()
            .push(root);
        let entry = run.entry(root);
        run.open.insert(entry);
        run
    }

    /// Algorithm 1.
    fn search(&mut self, control: &mut SearchControl<'_>) -> Result<StopReason, SearchError> {
        let settings = &self.planner.settings;
        let mut stalled = 0usize;
        loop {
            if let Some(stop) = self.should_stop(control) {
                return Ok(stop);
            }
            let mut added = 0usize;
            // Goal-directed extension (every round unless `goal_bias` < 1). A skipped round
            // still records a goal node waiting in the open set, as its pop would.
            if self.sampler.chance(settings.goal_bias) {
                // Goal-directed extension.
                let target = self.sampler.goal_directed(
                    &self.planner.problem.goal,
                    &self.planner.problem.space,
                    settings.goal_sigma,
                    settings.goal_free,
                );
                self.stats.goal_samples += 1;
                let mut left = settings.goal_expansions;
                while left > 0 {
                    if let Some(stop) = self.should_stop(control) {
                        return Ok(stop);
                    }
                    // Pop a batch of nodes (ANA*'s order), stopping at a goal node or an
                    // empty open set; the batch's successors are solved in one parallel pass.
                    let mut batch = Vec::new();
                    let mut done = false;
                    while batch.len() < settings.extension_batch.min(left) {
                        let Some(n) = self.pop_open() else {
                            done = true;
                            break;
                        };
                        if self.tree.node(n).in_goal {
                            self.record_solution(n, control);
                            done = true;
                            break;
                        }
                        self.tree.node_mut(n).status = NodeStatus::Expanded;
                        batch.push(n);
                    }
                    if !batch.is_empty() {
                        left -= batch.len();
                        added += self.extend_batch(&batch, &target, control)?;
                    }
                    if done {
                        break;
                    }
                }
            } else if let Some(entry) = self.open.pop_goal() {
                self.record_solution(NodeId(entry.id), control);
            }
            // Uniformly random extension, until a node is added.
            for _ in 0..settings.random_attempts {
                if let Some(stop) = self.should_stop(control) {
                    return Ok(stop);
                }
                let target = self.sampler.uniform(&self.planner.problem.space);
                self.stats.uniform_samples += 1;
                let Some(n) =
                    self.tree
                        .nearest(&target.point, &self.planner.metric, None, self.g_best)
                else {
                    break;
                };
                let k = self.extend(n, &target, control)?;
                added += k;
                if k > 0 {
                    break;
                }
            }
            if added == 0 && self.open.is_empty() {
                stalled += 1;
                if stalled >= settings.max_stalled_rounds {
                    return Ok(StopReason::Exhausted);
                }
            } else {
                stalled = 0;
            }
        }
    }

    fn should_stop(&self, control: &SearchControl<'_>) -> Option<StopReason> {
        let s = &self.planner.settings;
        if control.cancel.is_cancelled() {
            return Some(StopReason::Cancelled);
        }
        if let Some(first) = self.solutions.first() {
            match s.stop {
                StopRule::FirstSolution => return Some(StopReason::FirstSolution),
                StopRule::Bound(b) if self.bound <= b => return Some(StopReason::BoundReached),
                StopRule::Improvement { relative }
                    if self.g_best <= (1.0 - relative) * first.cost =>
                {
                    return Some(StopReason::ImprovementReached);
                }
                _ => {}
            }
        }
        if self.stats.extensions >= s.max_extensions {
            return Some(StopReason::ExtensionLimit);
        }
        if self.started.elapsed() >= s.time_budget {
            return Some(StopReason::TimeBudget);
        }
        None
    }

    /// The common scale of h: E_average, floored.
    fn h_scale(&self) -> f64 {
        let floor = self.planner.settings.min_edge_cost;
        self.tree.mean_edge_cost().map_or(floor, |e| e.max(floor))
    }

    /// N_segments of a node: 0 in the goal, else ⌈count⌉ ≥ 1.
    fn h_units(node: &Node<M::State>) -> f64 {
        if node.in_goal {
            0.0
        } else {
            node.to_goal.ceil().max(1.0)
        }
    }

    fn entry(&self, id: NodeId) -> OpenEntry {
        let n = self.tree.node(id);
        OpenEntry {
            id: id.0,
            g: n.g,
            h_units: Self::h_units(n),
            tie: n.to_goal,
        }
    }

    /// ANA*'s selection; updates the bound and marks nodes pruned on the way.
    fn pop_open(&mut self) -> Option<NodeId> {
        let mut pruned = Vec::new();
        let weight = self
            .planner
            .settings
            .initial_weight
            .unwrap_or(f64::INFINITY);
        let popped = self
            .open
            .pop_best(self.g_best, self.h_scale(), weight, &mut pruned);
        self.mark_pruned(&pruned);
        let p = popped?;
        self.bound = self.bound.min(p.key);
        Some(NodeId(p.entry.id))
    }

    fn mark_pruned(&mut self, pruned: &[OpenEntry]) {
        for e in pruned {
            self.tree.node_mut(NodeId(e.id)).status = NodeStatus::Pruned;
            self.stats.pruned_by_bound += 1;
        }
    }

    fn record_solution(&mut self, n: NodeId, control: &mut SearchControl<'_>) {
        let node = self.tree.node_mut(n);
        node.status = NodeStatus::Goal;
        self.g_best = node.g;
        self.solutions.push(Solution {
            goal: n,
            cost: self.g_best,
            edges: self.tree.path_to(n),
            bound: self.bound,
            found_at: self.started.elapsed(),
            extensions: self.stats.extensions,
            tree_nodes: self.tree.nodes().len(),
        });
        let pruned = self.open.prune(self.g_best, self.h_scale());
        self.mark_pruned(&pruned);
        let progress = self.progress(ProgressEvent::Solution, Duration::ZERO);
        control.report(&progress);
    }

    /// Replays `steps` from the root (see [`Planner::run_seeded`]); returns how many were
    /// inserted.
    fn replay(
        &mut self,
        steps: &[SeedStep<'_, M::Segment>],
        control: &mut SearchControl<'_>,
    ) -> Result<u64, SearchError> {
        let planner = self.planner;
        let (problem, solver) = (&planner.problem, planner.solver);
        let space = problem.rules.space();
        let mut at = self.tree.root();
        let mut replayed = 0;
        for step in steps {
            if self.should_stop(control).is_some() || step.reference.dim() != problem.space.dim() {
                break;
            }
            let node = self.tree.node(at);
            let gate = solver.gate(&node.state);
            let admitted = problem
                .rules
                .admitted_actions(
                    node.contacts,
                    node.prev,
                    gate.as_ref().map(|g| g as &dyn GateContext),
                )
                .map_err(SearchError::Rules)?
                .any(|a| a == step.action);
            if !admitted {
                break;
            }
            let next = space
                .apply_index(node.contacts, step.action)
                .map_err(SearchError::Rules)?;
            let mut reference = step.reference.clone();
            problem.space.clamp(&mut reference);
            let job = Job {
                mode: Mode {
                    state: node.contacts,
                    action: step.action,
                    next,
                    from_contacts: space.state(node.contacts).map_err(SearchError::Rules)?,
                    to_contacts: space.state(next).map_err(SearchError::Rules)?,
                },
                reference,
            };
            let t = Instant::now();
            let result = solver.solve(SegmentRequest {
                from: &node.state,
                mode: &job.mode,
                reference: &job.reference,
                horizon: planner.settings.horizon,
                warm_start: step.segment,
            });
            let dt = t.elapsed();
            self.stats.segment_solves += 1;
            self.stats.solve_time += dt;
            let parent = Parent {
                id: at,
                g: node.g,
                depth: node.depth,
                contacts: node.contacts,
            };
            let outcome = match result {
                Ok(o) => o,
                Err(SegmentFailure { reason }) => {
                    self.stats.count_failure(&reason);
                    break;
                }
            };
            if !self.insert(parent, job, outcome, dt)? {
                break;
            }
            at = NodeId(self.tree.nodes().len() as u32 - 1);
            replayed += 1;
        }
        if !steps.is_empty() {
            let progress = self.progress(ProgressEvent::Extension, Duration::ZERO);
            control.report(&progress);
        }
        Ok(replayed)
    }

    /// Algorithm 2 for node `n` toward `target`; returns the number of nodes added.
    fn extend(
        &mut self,
        n: NodeId,
        target: &Target,
        control: &mut SearchControl<'_>,
    ) -> Result<usize, SearchError> {
        self.extend_batch(&[n], target, control)
    }

    /// The successor jobs of node `n` toward `target` (GenerateSuccessors: the admitted
    /// actions, gates included, in action-index order, each with its reference r̃).
    fn jobs(&self, n: NodeId, target: &Target) -> Result<Vec<Job>, SearchError> {
        let planner = self.planner;
        let (problem, solver) = (&planner.problem, planner.solver);
        let node = self.tree.node(n);
        let gate = solver.gate(&node.state);
        let space = problem.rules.space();
        let actions: Vec<Action> = problem
            .rules
            .admitted_actions(
                node.contacts,
                node.prev,
                gate.as_ref().map(|g| g as &dyn GateContext),
            )
            .map_err(SearchError::Rules)?
            .collect();
        let from_contacts = space.state(node.contacts).map_err(SearchError::Rules)?;
        let mut jobs = Vec::with_capacity(actions.len());
        for action in actions {
            let next = space
                .apply_index(node.contacts, action)
                .map_err(SearchError::Rules)?;
            let to_contacts = space.state(next).map_err(SearchError::Rules)?;
            let driven = problem.space.driven(&from_contacts, &to_contacts);
            let reference = reference(&problem.space, &planner.reach, &node.point, target, &driven);
            jobs.push(Job {
                mode: Mode {
                    state: node.contacts,
                    action,
                    next,
                    from_contacts: from_contacts.clone(),
                    to_contacts,
                },
                reference,
            });
        }
        Ok(jobs)
    }

    /// Algorithm 2 for each node of `nodes` toward `target`: every successor of the batch is
    /// solved in one parallel pass, then inserted node by node in batch order and action
    /// order, so the tree does not depend on the thread count. Returns the nodes added.
    fn extend_batch(
        &mut self,
        nodes: &[NodeId],
        target: &Target,
        control: &mut SearchControl<'_>,
    ) -> Result<usize, SearchError> {
        let t0 = Instant::now();
        let planner = self.planner;
        let solver = planner.solver;
        let mut jobs: Vec<(NodeId, Job)> = Vec::new();
        for &n in nodes {
            jobs.extend(self.jobs(n, target)?.into_iter().map(|j| (n, j)));
        }
        let horizon = planner.settings.horizon;
        let tree = &self.tree;
        let solve = |(n, job): &(NodeId, Job)| {
            let node = tree.node(*n);
            let t = Instant::now();
            let r = solver.solve(SegmentRequest {
                from: &node.state,
                mode: &job.mode,
                reference: &job.reference,
                horizon,
                warm_start: node.parent.map(|e| &tree.edge(e).segment),
            });
            (r, t.elapsed())
        };
        let results: Vec<_> = match &planner.pool {
            Some(pool) => pool.install(|| jobs.par_iter().map(solve).collect()),
            None => jobs.par_iter().map(solve).collect(),
        };
        let parents: Vec<Parent> = nodes
            .iter()
            .map(|&n| {
                let node = self.tree.node(n);
                Parent {
                    id: n,
                    g: node.g,
                    depth: node.depth,
                    contacts: node.contacts,
                }
            })
            .collect();
        let mut added = 0;
        for ((n, job), (result, dt)) in jobs.into_iter().zip(results) {
            self.stats.segment_solves += 1;
            self.stats.solve_time += dt;
            match result {
                Err(SegmentFailure { reason }) => self.stats.count_failure(&reason),
                Ok(outcome) => {
                    let parent = *parents
                        .iter()
                        .find(|p| p.id == n)
                        .expect("every job's node is in the batch");
                    added += usize::from(self.insert(parent, job, outcome, dt)?);
                }
            }
        }
        let dt = t0.elapsed();
        let each = dt / nodes.len().max(1) as u32;
        for _ in nodes {
            self.stats.extensions += 1;
            self.stats.extension_time += each;
            let progress = self.progress(ProgressEvent::Extension, each);
            control.report(&progress);
        }
        Ok(added)
    }

    /// Adds one solved successor unless the cost bound or pruning drops it.
    fn insert(
        &mut self,
        parent: Parent,
        job: Job,
        outcome: SegmentOutcome<M::State, M::Segment>,
        dt: Duration,
    ) -> Result<bool, SearchError> {
        let planner = self.planner;
        let (problem, solver, settings) = (&planner.problem, planner.solver, &planner.settings);
        let SegmentOutcome {
            terminal,
            merit,
            violation,
            segment,
        } = outcome;
        if !(merit.is_finite() && merit >= 0.0 && violation.is_finite() && violation >= 0.0) {
            return Err(SearchError::Solver(format!(
                "mode {:?} returned merit {merit} and violation {violation}; both must be finite and ≥ 0",
                job.mode.action
            )));
        }
        let point = solver.reference_point(&terminal);
        if point.dim() != problem.space.dim() || !point.is_finite() {
            return Err(SearchError::Solver(format!(
                "a terminal state's reference point {point:?} does not fit the {}-dimensional reference space",
                problem.space.dim()
            )));
        }
        let switch = if job.mode.action == Action::Keep {
            0.0
        } else {
            settings.switch_penalty
        };
        let cost = switch + merit;
        let g = parent.g + cost;
        if g >= self.g_best {
            self.stats.rejected_by_cost += 1;
            return Ok(false);
        }
        let in_goal = solver.in_goal(&terminal, &problem.goal);
        let to_goal = problem.goal.segments_to_goal(&point, &planner.reach);
        let contacts = job.mode.next;
        let (superseded, dominated) = match self.pruning(contacts, &point, g, to_goal) {
            Verdict::Drop { duplicate } => {
                if duplicate {
                    self.stats.duplicates += 1;
                } else {
                    self.stats.dominated += 1;
                }
                return Ok(false);
            }
            Verdict::Keep {
                superseded,
                dominated,
            } => (superseded, dominated),
        };
        for m in superseded {
            self.open.remove(m.0);
            self.tree.node_mut(m).status = NodeStatus::Superseded;
            self.stats.superseded += 1;
        }
        for m in dominated {
            self.open.remove(m.0);
            self.tree.node_mut(m).status = NodeStatus::Dominated;
            self.stats.dominated_open += 1;
        }
        let node = Node {
            parent: None,
            contacts,
            prev: Some(Step {
                from: parent.contacts,
                action: job.mode.action,
            }),
            state: terminal,
            point,
            g,
            depth: parent.depth + 1,
            to_goal,
            in_goal,
            status: NodeStatus::Open,
        };
        let edge = Edge {
            from: parent.id,
            to: parent.id,
            mode: job.mode,
            reference: job.reference,
            cost,
            merit,
            violation,
            segment,
            solve_time: dt,
        };
        let id = self.tree.add_child(node, edge);
        self.by_contacts.entry(contacts).or_default().push(id);
        let entry = self.entry(id);
        if entry.g + entry.h_units * self.h_scale() < self.g_best {
            self.open.insert(entry);
        } else {
            self.tree.node_mut(id).status = NodeStatus::Pruned;
            self.stats.pruned_by_bound += 1;
        }
        Ok(true)
    }

    /// Duplicate and dominance tests against the nodes with the same contact state.
    fn pruning(
        &self,
        contacts: StateIndex,
        point: &super::space::RefPoint,
        g: f64,
        to_goal: f64,
    ) -> Verdict {
        let s = &self.planner.settings;
        let Some(same) = self.by_contacts.get(&contacts) else {
            return Verdict::Keep {
                superseded: Vec::new(),
                dominated: Vec::new(),
            };
        };
        let live = || {
            same.iter().filter_map(|&m| {
                let node = self.tree.node(m);
                (!matches!(node.status, NodeStatus::Superseded | NodeStatus::Dominated))
                    .then(|| (m, node, self.planner.metric.distance(&node.point, point)))
            })
        };
        for (_, m, d) in live() {
            if d <= s.duplicate_radius && m.g <= g {
                return Verdict::Drop { duplicate: true };
            }
            if d <= s.dominance_radius && m.g <= g && m.to_goal <= to_goal {
                return Verdict::Drop { duplicate: false };
            }
        }
        let mut superseded = Vec::new();
        let mut dominated = Vec::new();
        for (id, m, d) in live() {
            if id == self.tree.root() {
                continue;
            }
            if d <= s.duplicate_radius {
                // Here m.g > g: the new node replaces it.
                superseded.push(id);
            } else if d <= s.dominance_radius
                && m.status == NodeStatus::Open
                && g <= m.g
                && to_goal <= m.to_goal
            {
                dominated.push(id);
            }
        }
        Verdict::Keep {
            superseded,
            dominated,
        }
    }

    /// A report; takes the nodes not yet reported.
    fn progress(&mut self, event: ProgressEvent, last: Duration) -> Progress {
        let new_nodes = self.unreported_nodes();
        Progress {
            event,
            extensions: self.stats.extensions,
            segment_solves: self.stats.segment_solves,
            nodes: self.tree.nodes().len(),
            edges: self.tree.edges().len(),
            open: self.open.len(),
            solutions: self.solutions.len(),
            best_cost: self.g_best,
            bound: self.bound,
            elapsed: self.started.elapsed(),
            last_extension: last,
            mean_extension: self.stats.mean_extension_time(),
            new_nodes,
        }
    }

    /// The nodes added since the last call, as the viewer sees them; marks them reported.
    fn unreported_nodes(&mut self) -> Vec<ProgressNode> {
        let nodes = &self.tree.nodes()[self.reported..];
        let out = nodes
            .iter()
            .enumerate()
            .map(|(k, n)| ProgressNode {
                id: self.reported + k,
                parent: n.parent.map(|e| self.tree.edge(e).from.index()),
                point: n.point.clone(),
                contacts: n.contacts,
                g: n.g,
                in_goal: n.in_goal,
            })
            .collect();
        self.reported = self.tree.nodes().len();
        out
    }
}

/// What [`Run::insert`] needs of the parent.
#[derive(Clone, Copy)]
struct Parent {
    id: NodeId,
    g: f64,
    depth: u32,
    contacts: StateIndex,
}

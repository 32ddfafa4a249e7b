//! The search on the kinematic planar test model: toy tasks that need a contact switch, rule
//! compliance of every edge, and failure reporting.

mod search_common;

use locoman_compiler::{Action, GateContext, Step, Verdict};
use locoman_planner::search::{
    ModeSolver, NodeStatus, Planner, SearchControl, SearchResult, SearchSettings, StopReason,
};
use search_common::*;

fn settings(seed: u64) -> SearchSettings {
    SearchSettings {
        seed,
        max_extensions: 4000,
        ..SearchSettings::default()
    }
}

fn plan(
    world: &PlanarTestModel,
    settings: SearchSettings,
) -> SearchResult<PlanarState, PlanarSegment> {
    Planner::new(world.problem(), world, settings)
        .unwrap()
        .run(SearchControl::new())
        .unwrap()
}

/// Every edge of the tree: its action was admitted by the rule table at the parent's
/// contact state, with the parent's previous step and the gate at the parent's state, and the
/// child's state is Γ(s, a).
fn assert_rules_respected(world: &PlanarTestModel, r: &SearchResult<PlanarState, PlanarSegment>) {
    let space = world.table.space();
    for edge in r.tree.edges() {
        let parent = r.tree.node(edge.from);
        let child = r.tree.node(edge.to);
        assert_eq!(edge.mode.state, parent.contacts);
        let gate = world.gate(&parent.state).unwrap();
        let v = world
            .table
            .admitted(
                parent.contacts,
                edge.mode.action,
                parent.prev,
                Some(&gate as &dyn GateContext),
            )
            .unwrap();
        assert_eq!(v, Verdict::Admitted, "edge {:?} not admitted", edge.mode);
        assert_eq!(
            space
                .apply_index(parent.contacts, edge.mode.action)
                .unwrap(),
            child.contacts
        );
        assert_eq!(
            child.prev,
            Some(Step {
                from: parent.contacts,
                action: edge.mode.action
            })
        );
        assert_eq!(child.depth, parent.depth + 1);
        assert!((child.g - (parent.g + edge.cost)).abs() < 1e-12);
    }
}

/// The path is connected from the root and its last node is in the goal.
fn assert_path_reaches_goal(world: &PlanarTestModel, r: &SearchResult<PlanarState, PlanarSegment>) {
    let best = r.best().expect("a solution");
    let path = r.path();
    assert_eq!(path.first().unwrap().from, r.tree.root());
    for pair in path.windows(2) {
        assert_eq!(pair[0].to, pair[1].from);
    }
    let goal = r.tree.node(best.goal);
    assert_eq!(path.last().unwrap().to, best.goal);
    assert!(
        world.goal.contains(&goal.point),
        "goal node {:?} outside the goal",
        goal.point
    );
    let cost: f64 = path.iter().map(|e| e.cost).sum();
    assert!((cost - best.cost).abs() < 1e-9);
    assert_eq!(goal.status, NodeStatus::Goal);
}

#[test]
fn door_needs_grasp_and_opening_before_passing() {
    let world = door_world(false);
    for seed in 0..5 {
        let r = plan(&world, settings(seed));
        assert_eq!(
            r.stop,
            StopReason::FirstSolution,
            "seed {seed}: {:?}",
            r.failure()
        );
        assert_path_reaches_goal(&world, &r);
        assert_rules_respected(&world, &r);
        let path = r.path();
        let grasp = path
            .iter()
            .position(|e| matches!(e.mode.action, Action::Establish(..)));
        let grasp =
            grasp.unwrap_or_else(|| panic!("seed {seed}: no contact switch in {:?}", r.modes()));
        // The base crosses the wall (x = 0) only after the door is open (≥ 1 rad).
        for e in &path {
            for k in e.segment.knots.windows(2) {
                if k[0].base[0] < 0.0 && k[1].base[0] >= 0.0 {
                    assert!(
                        k[0].objects[0] >= 1.0,
                        "seed {seed}: crossed with the door at {}",
                        k[0].objects[0]
                    );
                }
            }
        }
        // The door opened during a segment that held it after the grasp.
        let opened = path
            .iter()
            .position(|e| e.segment.knots.last().unwrap().objects[0] >= 1.0)
            .unwrap();
        assert!(opened > grasp, "seed {seed}");
        println!(
            "door seed {seed}: {} extensions, {} nodes, cost {:.3}, modes {:?}",
            r.stats.extensions,
            r.tree.nodes().len(),
            r.best().unwrap().cost,
            r.modes().iter().map(|m| m.action).collect::<Vec<_>>()
        );
    }
}

#[test]
fn door_with_push_panel_respects_rules() {
    let world = door_world(true);
    let r = plan(&world, settings(3));
    assert!(r.solved(), "{:?}", r.failure());
    assert_path_reaches_goal(&world, &r);
    assert_rules_respected(&world, &r);
    // The richer catalog lets feet push the panel: the tree explored foot contacts too, and
    // never put two feet on the door at once (min-locomoting-feet keeps 3 of 4 walking).
    let space = world.table.space();
    let mut foot_contacts = false;
    for n in r.tree.nodes() {
        let s = space.state(n.contacts).unwrap();
        let feet_on = s.slots()[..4].iter().filter(|&&c| c > 0).count();
        assert!(feet_on <= 1);
        foot_contacts |= feet_on == 1;
    }
    assert!(foot_contacts, "no foot contact was ever explored");
}

#[test]
fn valve_is_turned_with_the_arm() {
    let world = valve_world();
    for seed in 0..5 {
        let r = plan(&world, settings(seed));
        assert!(r.solved(), "seed {seed}: {:?}", r.failure());
        assert_path_reaches_goal(&world, &r);
        assert_rules_respected(&world, &r);
        let actions: Vec<Action> = r.modes().iter().map(|m| m.action).collect();
        assert!(
            actions.iter().any(|a| matches!(a, Action::Establish(..))),
            "seed {seed}: {actions:?}"
        );
    }
}

#[test]
fn unreachable_goal_fails_with_a_reason() {
    let world = locked_door_world();
    let r = plan(
        &world,
        SearchSettings {
            max_extensions: 300,
            ..settings(1)
        },
    );
    assert!(!r.solved());
    assert_eq!(r.stop, StopReason::ExtensionLimit);
    let f = r.failure().unwrap();
    assert_eq!(f.stop, StopReason::ExtensionLimit);
    assert!(
        f.message.contains("extension limit") && f.message.contains("300 extensions"),
        "{}",
        f.message
    );
    // No node ever got past the wall.
    assert!(r.tree.nodes().iter().all(|n| n.point.base[0] < 0.0));
    assert_rules_respected(&world, &r);
}

#[test]
fn start_in_goal_is_a_zero_edge_solution() {
    let mut world = valve_world();
    world.start.objects[0] = 1.6;
    let r = plan(&world, settings(0));
    let best = r.best().unwrap();
    assert_eq!((best.cost, best.edges.len()), (0.0, 0));
    assert_eq!(r.stats.extensions, 0);
}

#[test]
fn budget_mode_keeps_improving() {
    let world = valve_world();
    let r = plan(
        &world,
        SearchSettings {
            stop: locoman_planner::search::StopRule::Budget,
            max_extensions: 1500,
            ..settings(4)
        },
    );
    assert_eq!(r.stop, StopReason::ExtensionLimit);
    assert!(
        r.solutions.len() >= 2,
        "expected improvements, got {:?}",
        r.solutions.iter().map(|s| s.cost).collect::<Vec<_>>()
    );
    for w in r.solutions.windows(2) {
        assert!(w[1].cost < w[0].cost);
        assert!(w[1].bound <= w[0].bound);
    }
    // Nodes created after a solution are cheaper than it (Algorithm 2's g < G test).
    for s in &r.solutions {
        assert!(r.tree.nodes()[s.tree_nodes..].iter().all(|n| n.g < s.cost));
    }
    // Nothing left open could still beat the best solution by ANA*'s g + h test on insertion.
    let best = r.best().unwrap().cost;
    assert!(
        r.tree
            .nodes()
            .iter()
            .filter(|n| n.status == NodeStatus::Open)
            .all(|n| n.g < best)
    );
    assert_rules_respected(&world, &r);
}

#[test]
fn goal_bias_zero_explores_uniformly_and_still_records_goals() {
    let world = valve_world();
    let r = plan(
        &world,
        SearchSettings {
            goal_bias: 0.0,
            max_extensions: 20_000,
            ..settings(1)
        },
    );
    assert!(r.solved(), "{:?}", r.failure());
    assert_eq!(r.stats.goal_samples, 0);
    assert_path_reaches_goal(&world, &r);
    let half = plan(
        &world,
        SearchSettings {
            goal_bias: 0.5,
            ..settings(1)
        },
    );
    assert!(half.solved());
    assert!(half.stats.goal_samples > 0);
}

#[test]
fn initial_weight_solves_and_bounds_the_first_solution_by_it() {
    let world = door_world(false);
    for seed in 0..3 {
        let r = plan(
            &world,
            SearchSettings {
                initial_weight: Some(3.0),
                ..settings(seed)
            },
        );
        assert!(r.solved(), "seed {seed}: {:?}", r.failure());
        assert_path_reaches_goal(&world, &r);
        assert_rules_respected(&world, &r);
        assert_eq!(r.best().unwrap().bound, 3.0);
    }
}

/// Delegates to the test model but reports a NaN merit: a broken solver contract.
struct NanMerit(PlanarTestModel);

impl ModeSolver for NanMerit {
    type State = PlanarState;
    type Segment = PlanarSegment;
    fn reference_point(&self, x: &PlanarState) -> locoman_planner::search::RefPoint {
        self.0.reference_point(x)
    }
    fn gate(&self, x: &PlanarState) -> Option<locoman_planner::search::GatePositions> {
        self.0.gate(x)
    }
    fn solve(
        &self,
        request: locoman_planner::search::SegmentRequest<'_, PlanarState, PlanarSegment>,
    ) -> Result<
        locoman_planner::search::SegmentOutcome<PlanarState, PlanarSegment>,
        locoman_planner::search::SegmentFailure,
    > {
        self.0.solve(request).map(|mut o| {
            o.merit = f64::NAN;
            o
        })
    }
}

#[test]
fn broken_solver_contract_is_an_error_not_a_plan() {
    let bad = NanMerit(valve_world());
    let err = Planner::new(bad.0.problem(), &bad, settings(0))
        .unwrap()
        .run(SearchControl::new())
        .unwrap_err();
    assert!(
        matches!(&err, locoman_planner::search::SearchError::Solver(m) if m.contains("merit NaN")),
        "{err}"
    );
}

#[test]
fn malformed_problems_are_rejected_up_front() {
    use locoman_planner::search::SearchError;
    let world = valve_world();
    let mut p = world.problem();
    p.goal.objects.push(None);
    assert!(matches!(
        Planner::new(p, &world, settings(0)),
        Err(SearchError::Goal(_))
    ));
    let mut p = world.problem();
    p.start.objects.clear();
    assert!(matches!(
        Planner::new(p, &world, settings(0)),
        Err(SearchError::Start(_))
    ));
    let mut p = world.problem();
    p.space.max_base_speed = 0.0;
    assert!(matches!(
        Planner::new(p, &world, settings(0)),
        Err(SearchError::ReferenceSpace(_))
    ));
    let p = world.problem();
    let s = SearchSettings {
        horizon: -1.0,
        ..settings(0)
    };
    assert!(matches!(
        Planner::new(p, &world, s),
        Err(SearchError::Settings {
            field: "horizon",
            ..
        })
    ));
}

/// A solver for which every mode is infeasible.
struct AlwaysInfeasible(PlanarTestModel);

impl ModeSolver for AlwaysInfeasible {
    type State = PlanarState;
    type Segment = PlanarSegment;
    fn reference_point(&self, x: &PlanarState) -> locoman_planner::search::RefPoint {
        self.0.reference_point(x)
    }
    fn gate(&self, x: &PlanarState) -> Option<locoman_planner::search::GatePositions> {
        self.0.gate(x)
    }
    fn solve(
        &self,
        _: locoman_planner::search::SegmentRequest<'_, PlanarState, PlanarSegment>,
    ) -> Result<
        locoman_planner::search::SegmentOutcome<PlanarState, PlanarSegment>,
        locoman_planner::search::SegmentFailure,
    > {
        Err(locoman_planner::search::SegmentFailure::new(
            "QP infeasible",
        ))
    }
}

#[test]
fn a_tree_that_cannot_grow_stops_as_exhausted_with_the_failure_reasons() {
    let s = AlwaysInfeasible(valve_world());
    let settings = SearchSettings {
        max_stalled_rounds: 4,
        random_attempts: 3,
        ..settings(0)
    };
    let r = Planner::new(s.0.problem(), &s, settings)
        .unwrap()
        .run(SearchControl::new())
        .unwrap();
    assert_eq!(r.stop, StopReason::Exhausted);
    assert_eq!(r.tree.nodes().len(), 1);
    // The root's expansion, then 3 random attempts per round for 4 rounds.
    assert_eq!(r.stats.extensions, 1 + 4 * 3);
    assert_eq!(r.stats.failed_solves, r.stats.segment_solves);
    let f = r.failure().unwrap();
    assert!(
        f.message.contains("no tree node could be extended"),
        "{}",
        f.message
    );
    assert!(
        f.message
            .contains(&format!("QP infeasible ×{}", r.stats.segment_solves)),
        "{}",
        f.message
    );
}

#[test]
fn improvement_and_bound_targets_stop_the_search() {
    use locoman_planner::search::StopRule;
    let world = valve_world();
    let r = plan(
        &world,
        SearchSettings {
            stop: StopRule::Improvement { relative: 0.05 },
            max_extensions: 3000,
            ..settings(4)
        },
    );
    assert_eq!(r.stop, StopReason::ImprovementReached);
    let (first, best) = (r.solutions[0].cost, r.best().unwrap().cost);
    assert!(best <= 0.95 * first && r.solutions.len() >= 2);
    // The run before the target stops one solution earlier: the target was checked.
    let prior = &r.solutions[r.solutions.len() - 2];
    assert!(prior.cost > 0.95 * first);

    let r = plan(
        &world,
        SearchSettings {
            stop: StopRule::Bound(50.0),
            max_extensions: 3000,
            ..settings(2)
        },
    );
    assert_eq!(
        r.stop,
        StopReason::BoundReached,
        "bounds {:?}",
        r.solutions.iter().map(|s| s.bound).collect::<Vec<_>>()
    );
    assert!(r.bound <= 50.0 && r.bound <= r.best().unwrap().bound);
}

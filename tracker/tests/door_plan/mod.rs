//! The door push plan used by `tests/track_door.rs` and `benches/playback.rs`, planned at run
//! time: `examples/door.loco`, variant `push_no_recoil`, compiled through the real dsl and
//! compiler; two consecutive segments of the planner's mode solver, the second warm-started
//! from the first's terminal state as the search chains them (walk up to the door keeping the
//! contacts, then establish the gripper on the door's front surface and push it open).
#![allow(dead_code)]

use locoman_compiler::ir::{ProblemIr, compile_document};
use locoman_compiler::{Action, AffordanceId, EndEffectorId, RuleTable, StateIndex};
use locoman_dsl::{Document, SourceLoader};
use locoman_planner::plan::Plan;
use locoman_planner::search::{Edge, Mode, ModeSolver, NodeId, RefPoint, SegmentRequest};
use locoman_planner::task::OcpModeSolver;
use locoman_planner::task::assemble::{PlanMeta, assemble_plan};
use std::path::PathBuf;

struct Fs;

impl SourceLoader for Fs {
    fn load(&self, path: &str) -> Result<Vec<u8>, String> {
        std::fs::read(path).map_err(|e| e.to_string())
    }
}

fn compile() -> ProblemIr {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .join("examples/door.loco");
    let path = path.to_string_lossy().into_owned();
    let doc = Document::load(&path, &Fs).expect("the example loads");
    let c = compile_document(&doc, &Fs);
    assert!(!c.has_errors(), "{:#?}", c.diagnostics);
    c.variant(Some("push_no_recoil"))
        .and_then(|v| v.ir.clone())
        .expect("an IR for push_no_recoil")
}

fn mode(table: &RuleTable, state: StateIndex, action: Action) -> Mode {
    let space = table.space();
    let next = space.apply_index(state, action).expect("a valid action");
    Mode {
        state,
        action,
        next,
        from_contacts: space.state(state).unwrap(),
        to_contacts: space.state(next).unwrap(),
    }
}

/// Target door angle of the push, rad (about 11°; the planner's own door test asks the same).
pub const TARGET: f64 = 0.2;

/// The walk-up and push segments as one plan, and the IR.
pub fn plan_door_push() -> (ProblemIr, Plan) {
    {
        let ir = compile();
        let solver = OcpModeSolver::new(&ir, Default::default()).expect("the OCP sets up");
        let table = RuleTable::build(ir.rules().clone());
        let data = ir.data();
        let gripper = data
            .robot
            .end_effectors
            .iter()
            .position(|e| e.name == "gripper")
            .expect("a gripper");
        let front = data
            .objects
            .iter()
            .flat_map(|o| &o.affordances)
            .position(|a| a.name == "front")
            .expect("the door's front");
        let horizon = data.planner.horizon;
        let start = solver.start().clone();
        // Walk up to the door: the base 0.35 m ahead, the door left closed.
        let keep = mode(&table, ir.start_state(), Action::Keep);
        let near = RefPoint::new([0.35, 0.0, 0.0], vec![0.0]);
        let walk = solver
            .solve(SegmentRequest {
                from: &start,
                mode: &keep,
                reference: &near,
                horizon,
                warm_start: None,
            })
            .unwrap_or_else(|f| panic!("walking up to the door fails: {}", f.reason));
        // Establish the gripper on the front surface and push the door open, from there.
        let push = mode(
            &table,
            ir.start_state(),
            Action::Establish(EndEffectorId(gripper as u16), AffordanceId(front as u16)),
        );
        let here = solver.reference_point(&walk.terminal);
        let reference = RefPoint::new(here.base, vec![TARGET]);
        let out = solver
            .solve(SegmentRequest {
                from: &walk.terminal,
                mode: &push,
                reference: &reference,
                horizon,
                warm_start: None,
            })
            .unwrap_or_else(|f| panic!("the push segment fails: {}", f.reason));
        let edge = |m: &Mode,
                    r: &RefPoint,
                    o: &locoman_planner::search::SegmentOutcome<
            locoman_planner::task::TaskState,
            locoman_planner::task::TaskSegment,
        >| Edge {
            from: NodeId(0),
            to: NodeId(1),
            mode: m.clone(),
            reference: r.clone(),
            cost: o.merit,
            merit: o.merit,
            violation: o.violation,
            segment: o.segment.clone(),
            solve_time: std::time::Duration::ZERO,
        };
        let edges = [edge(&keep, &near, &walk), edge(&push, &reference, &out)];
        let meta = PlanMeta {
            task: "door.loco".into(),
            ..PlanMeta::default()
        };
        let plan = assemble_plan(&ir, &solver, &[&edges[0], &edges[1]], meta);
        (ir, plan)
    }
}

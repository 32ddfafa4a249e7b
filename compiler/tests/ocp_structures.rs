//! OCP problem structures as compiler data: hand-checked structures of a few modes (a trotting
//! stance mode, a gripper establishing a door surface, a grasp held, a grasp broken, a foot
//! leaving the gait to push, and landing after it), serde round trips, the pack's stored structures against the lazy
//! ones, and determinism.

#[path = "lower_common/mod.rs"]
mod common;
use common::*;
use locoman_compiler::contact::notation::{parse_action, parse_state};
use locoman_compiler::ir::ProblemIr;
use locoman_compiler::ocp::{
    ModeStructure, OcpDump, OcpProblem, OcpStructure, Phase, PhaseKind, Se2, StructureTable,
    admitted_pairs,
};
use locoman_compiler::pack::{Pack, PackError};
use locoman_compiler::{ContactState, RuleTable};

const EPS: f64 = 1e-9;

fn ir(path: &str, variant: Option<&str>) -> ProblemIr {
    let (doc, c) = compile(path);
    let v = c.variant(variant).expect("variant exists");
    v.ir.clone().unwrap_or_else(|| {
        panic!(
            "{path} {variant:?}:\n{}",
            render(&doc.sources, &v.diagnostics)
        )
    })
}

/// `ir` with its segments on the plan's grid (`search_time_step = time_step`, 0.05 s), the
/// grid the hand-checked phase times below are worked out on.
fn fine_ir(path: &str, variant: Option<&str>) -> ProblemIr {
    let mut data = ir(path, variant).data().clone();
    data.planner.search_time_step = data.planner.time_step;
    ProblemIr::from_data(data).expect("a valid IR")
}

/// The structure of `state` + `action` (task notation) from global step `start`.
fn mode(ir: &ProblemIr, start: usize, state: &str, action: &str) -> ModeStructure {
    let catalog = ir.rules().catalog();
    let from = parse_state(catalog, state).expect("state");
    let a = parse_action(catalog, action).expect("action");
    let to = ir.rules().space().apply(&from, a).expect("applies");
    OcpProblem::new(ir)
        .expect("OCP data")
        .mode(start, &from, &to)
        .expect("expressible")
}

fn ph(t0: f64, t1: f64, kind: PhaseKind) -> Phase {
    Phase { t0, t1, kind }
}

fn assert_phases(got: &[Phase], want: &[Phase], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: {got:?}");
    for (g, w) in got.iter().zip(want) {
        assert!(
            (g.t0 - w.t0).abs() < EPS && (g.t1 - w.t1).abs() < EPS,
            "{what}: {g:?} vs {w:?}"
        );
        match (g.kind, w.kind) {
            (
                PhaseKind::Swing {
                    start: a, end: b, ..
                },
                PhaseKind::Swing {
                    start: c, end: d, ..
                },
            ) => assert!((a - c).abs() < EPS && (b - d).abs() < EPS, "{what}"),
            (x, y) => assert_eq!(x, y, "{what}"),
        }
    }
}

// The door task: locobot (feet LF, RF, LH, RH with 0.03 m radius, then the gripper), ground at
// 0 m with friction 0.7, trot of period 0.7 s and duty factor 0.6 on the default grid
// (T = 1.4 s, dt = 0.05 s: 28 intervals, a 14-step cycle, 6-step swings — 0.28 s rounded — and
// LF/RH lifting off at step 0, RF/LH at step 7); the switch time is round(0.4 · 28) = 11 steps
// = 0.55 s. Door affordances in catalog order: handle (grasp, friction 0.8), front, back
// (surfaces, friction 0.5).
const STANCE: PhaseKind = PhaseKind::Stance {
    ground_height: 0.03,
    mu: 0.7,
};

fn swing(start: f64, end: f64) -> PhaseKind {
    PhaseKind::Swing {
        liftoff_height: 0.03,
        touchdown_height: 0.03,
        start,
        end,
    }
}

#[test]
fn a_trotting_stance_mode_follows_the_gait() {
    let ir = fine_ir("examples/door.loco", None);
    let m = mode(&ir, 0, "open", "keep");
    assert_eq!(m.contacts.len(), 5);
    let lf = [
        ph(0.0, 0.3, swing(0.0, 0.3)),
        ph(0.3, 0.7, STANCE),
        ph(0.7, 1.0, swing(0.7, 1.0)),
        ph(1.0, 1.4, STANCE),
    ];
    let rf = [
        ph(0.0, 0.35, STANCE),
        ph(0.35, 0.65, swing(0.35, 0.65)),
        ph(0.65, 1.05, STANCE),
        ph(1.05, 1.35, swing(1.05, 1.35)),
        ph(1.35, 1.4, STANCE),
    ];
    assert_phases(&m.contacts[0], &lf, "LF");
    assert_phases(&m.contacts[3], &lf, "RH");
    assert_phases(&m.contacts[1], &rf, "RF");
    assert_phases(&m.contacts[2], &rf, "LH");
    assert_phases(&m.contacts[4], &[ph(0.0, 1.4, PhaseKind::Free)], "gripper");
    assert_eq!((m.object, m.touching.as_slice()), (None, &[][..]));

    // A segment from global step 3 is half-way through LF's first swing.
    let later = mode(&ir, 3, "open", "keep");
    assert_phases(
        &later.contacts[0][..1],
        &[ph(0.0, 0.15, swing(-0.15, 0.15))],
        "LF",
    );
}

#[test]
fn a_gripper_establishing_the_door_surface_approaches_then_pushes() {
    let ir = fine_ir("examples/door.loco", None);
    let m = mode(&ir, 0, "open", "gripper=front");
    let pushing = PhaseKind::Nonprehensile {
        affordance: 1,
        mu: 0.5,
        establish: true,
    };
    assert_phases(
        &m.contacts[4],
        &[ph(0.0, 0.55, PhaseKind::Free), ph(0.55, 1.4, pushing)],
        "gripper",
    );
    // The gripper is an arm: the feet keep trotting.
    assert!(matches!(m.contacts[0][0].kind, PhaseKind::Swing { .. }));
    assert_eq!((m.object, m.touching.as_slice()), (Some(0), &[4][..]));
    let loads = m.loads();
    assert_eq!(loads.len(), 1);
    assert_eq!((loads[0].2.ee, loads[0].2.affordance), (4, 1));
}

#[test]
fn a_grasp_is_held_then_released() {
    let ir = fine_ir("examples/door.loco", None);
    let grasp = |establish| PhaseKind::Prehensile {
        affordance: 0,
        max_force: 150.0,
        max_torque: 20.0,
        establish,
    };
    let hold = mode(&ir, 0, "gripper=handle", "keep");
    assert_phases(&hold.contacts[4], &[ph(0.0, 1.4, grasp(false))], "hold");
    assert_eq!(hold.object, Some(0));
    let release = mode(&ir, 0, "gripper=handle", "gripper=open");
    assert_phases(
        &release.contacts[4],
        &[
            ph(0.0, 0.55, grasp(false)),
            ph(
                0.55,
                1.4,
                PhaseKind::Release {
                    affordance: 0,
                    clearance: 0.03,
                },
            ),
        ],
        "release",
    );
}

#[test]
fn a_foot_that_pushes_leaves_the_gait_and_the_others_stand() {
    let ir = fine_ir("examples/door.loco", None);
    let m = mode(&ir, 0, "open", "LF_FOOT=front");
    let pushing = |establish| PhaseKind::Nonprehensile {
        affordance: 1,
        mu: 0.5,
        establish,
    };
    // Stands for half the switch time (5 of 11 steps), approaches, pushes from the switch.
    assert_phases(
        &m.contacts[0],
        &[
            ph(0.0, 0.25, STANCE),
            ph(0.25, 0.55, PhaseKind::Free),
            ph(0.55, 1.4, pushing(true)),
        ],
        "LF establishing",
    );
    for e in 1..4 {
        assert_phases(&m.contacts[e], &[ph(0.0, 1.4, STANCE)], "standing foot");
    }
    assert_eq!(m.touching, vec![0]);

    // Breaking: pushes until the switch, releases for a quarter of the 17 steps left (4),
    // swings free to the middle of them (step 19) and lands: it ends the segment standing.
    let off = mode(&ir, 0, "LF_FOOT=front", "LF_FOOT=open");
    assert_phases(
        &off.contacts[0],
        &[
            ph(0.0, 0.55, pushing(false)),
            ph(
                0.55,
                0.75,
                PhaseKind::Release {
                    affordance: 1,
                    clearance: 0.03,
                },
            ),
            ph(0.75, 0.95, PhaseKind::Free),
            ph(0.95, 1.4, STANCE),
        ],
        "LF breaking",
    );
}

#[test]
fn the_full_structure_validates_against_its_layout_and_round_trips() {
    let ir = fine_ir("examples/door.loco", Some("push_recoil"));
    let p = OcpProblem::new(&ir).unwrap();
    let m = mode(&ir, 0, "open", "gripper=handle");
    let s = p.structure(
        &m,
        Se2 {
            x: 0.3,
            y: 0.0,
            yaw: 0.0,
        },
        vec![0.2],
    );
    s.validate(p.layout(m.object)).expect("valid");
    assert!(
        s.validate(p.layout(None)).is_err(),
        "a grasp needs the object"
    );
    let layout = p.layout(Some(0));
    assert_eq!((layout.n_x, layout.n_u), (12 + 18 + 2, 4 * 3 + 6 + 18));
    assert_eq!(p.grid().intervals, 28);
    assert_eq!(p.always_on.object_ranges.len(), 1);
    let c = &p.always_on.collision;
    assert_eq!(c.targets.len(), 3, "two walls and the door");
    // The gripper's links are not paired with the door it grasps.
    let all = c.pairs(Some(0), &[]).count();
    let grasping = c.pairs(Some(0), &m.touching).count();
    assert!(grasping < all, "{grasping} vs {all}");

    // MessagePack keeps every float exactly; JSON (serde_json's default parser) may round the
    // last digit, so it is checked for shape.
    let b = rmp_serde::to_vec(&s).unwrap();
    assert_eq!(rmp_serde::from_slice::<OcpStructure>(&b).unwrap(), s);
    let json: OcpStructure = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
    assert_eq!((json.contacts.len(), json.object_target), (5, vec![0.2]));
    let bytes = rmp_serde::to_vec(&p).unwrap();
    assert_eq!(rmp_serde::from_slice::<OcpProblem>(&bytes).unwrap(), p);
    let mb = rmp_serde::to_vec(&m).unwrap();
    assert_eq!(rmp_serde::from_slice::<ModeStructure>(&mb).unwrap(), m);
}

#[test]
fn the_structure_table_holds_every_admitted_pair_as_made_lazily() {
    for (path, variant) in [
        ("examples/door.loco", None),
        ("examples/valve.loco", Some("prehensile_low")),
        ("examples/obstacle.loco", Some("feet")),
    ] {
        let ir = ir(path, variant);
        let p = OcpProblem::new(&ir).unwrap();
        let table = RuleTable::build(ir.rules().clone());
        let st = StructureTable::build(&p, &table);
        let pairs = admitted_pairs(&table);
        assert_eq!(st.n_pairs as u64, table.admitted_pairs());
        assert_eq!(st.n_structures(), pairs.len() * st.segment_starts.len());
        let space = table.space();
        for (situation, &start) in st.segment_starts.iter().enumerate() {
            for (i, &(s, a)) in pairs.iter().enumerate() {
                let from: ContactState = space.state(s).unwrap();
                let to = space.apply(&from, a).unwrap();
                let stored = st.mode(&p, situation, i, &from, &to).expect("in range");
                assert_eq!(stored, p.mode(start, &from, &to), "{path} pair {i}");
            }
        }
        st.verify(&p, &table).expect("verifies");
        let again = StructureTable::build(&p, &table);
        assert_eq!(
            rmp_serde::to_vec(&again).unwrap(),
            rmp_serde::to_vec(&st).unwrap()
        );
    }
}

#[test]
fn packs_carry_the_structures_and_refuse_tampered_ones() {
    let (doc, c) = compile("examples/door.loco");
    let files: Vec<(String, Vec<u8>)> = doc
        .sources
        .files()
        .map(|(_, f)| (f.path.clone(), f.text.clone().into_bytes()))
        .collect();
    let pack = Pack::build(&c, &files).unwrap();
    for v in &pack.variants {
        let st = v
            .structures
            .as_ref()
            .expect("examples store their structures");
        assert_eq!(st.n_pairs as u64, v.table.admitted_pairs());
    }
    let summary = pack.summary();
    assert_eq!(summary.format_version, 4);
    assert_eq!(summary.variants[0].ocp_structures, 5473);
    assert!(summary.to_string().contains("OCP structures 5473 stored"));

    // Change one stored plan index and reseal: the loader's check catches it.
    let mut tampered = pack.clone();
    let st = tampered.variants[0].structures.as_mut().unwrap();
    let i = st.entries.iter().position(|&e| e > 1).unwrap();
    st.entries[i] = 1;
    let e = Pack::from_bytes(&tampered.to_bytes()).expect_err("refused");
    assert!(
        matches!(e, PackError::Inconsistent { ref reason, .. } if reason.contains("OCP")),
        "{e}"
    );
}

#[test]
fn the_dump_names_every_term() {
    let ir = fine_ir("examples/door.loco", None);
    let p = OcpProblem::new(&ir).unwrap();
    let catalog = ir.rules().catalog();
    let from = parse_state(catalog, "open").unwrap();
    let a = parse_action(catalog, "gripper=handle").unwrap();
    let text = OcpDump::new(&ir, p, &[(from, a)]).to_string();
    for needle in [
        "grid: 28 intervals of 0.05 s",
        "switch at node 11",
        "layout carrying `door`: n_x 32",
        "joint positions:",
        "object range: door.hinge",
        "collision: ",
        "mode (0 0 0 0 0) (5 1) → (0 0 0 0 1) from step 0",
        "object dynamics: `door` (state in x), driven by [gripper]",
        "gripper: [0.00, 0.55) free: zero wrench; [0.55, 1.40) establish",
        "LF_FOOT: [0.00, 0.30) swing",
    ] {
        assert!(text.contains(needle), "missing `{needle}` in:\n{text}");
    }
}

#[test]
fn segments_are_on_the_search_grid_and_the_plan_on_the_time_step() {
    // The dishwasher stands: its segments are on the default 0.1 s search grid.
    let dishwasher = ir("examples/dishwasher.loco", Some("open"));
    let planner = &dishwasher.data().planner;
    assert_eq!((planner.time_step, planner.search_time_step), (0.05, 0.1));
    let p = OcpProblem::new(&dishwasher).unwrap();
    assert_eq!((p.grid().intervals, p.grid().dt), (14, 0.1));
    // 0.4 of the horizon, on the coarse grid.
    assert_eq!(p.grid().switch_node, 6);
    // The door trots (0.7 s period, liftoffs 0.35 s apart, 0.28 s swings that 0.05 s rounds
    // to 0.3 s): a 0.1 s grid would move the second pair's liftoff; on 0.07 s every event,
    // rounded onto 0.05 s, is where 0.05 s puts it.
    let door = ir("examples/door.loco", None);
    assert_eq!(door.data().planner.search_time_step, 0.07);
    let g = *OcpProblem::new(&door).unwrap().grid();
    assert_eq!(g.intervals, 20);
    // Nodes 5, 10 and 15 are on the 0.05 s grid too; 10 (0.7 s) is the nearest to 40 %.
    assert_eq!(g.switch_node, 10);
}

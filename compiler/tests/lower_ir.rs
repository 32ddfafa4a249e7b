//! What the IR of an example holds: names resolved to the URDF, SI units, body frames, the start
//! configuration and the reach gate evaluated at x₀ through forward kinematics.

#[path = "lower_common/mod.rs"]
mod common;
use common::*;
use locoman_compiler::contact::notation::{parse_action, parse_state};
use locoman_compiler::ir::{AffordanceKindIr, ObjectKindIr, ProblemIr};
use locoman_compiler::{GateContext, RuleTable, Verdict};

fn door(variant: Option<&str>) -> ProblemIr {
    let (_, c) = compile("examples/door.loco");
    c.variant(variant)
        .and_then(|v| v.ir.clone())
        .expect("door lowers")
}

#[test]
fn names_bind_to_the_urdf_and_units_are_si() {
    let ir = door(None);
    let d = ir.data();
    let model = ir.robot_model();
    assert_eq!(d.robot.base_link, "base");
    let gripper = d
        .robot
        .end_effectors
        .iter()
        .find(|e| e.name == "gripper")
        .unwrap();
    assert_eq!(model.frames[gripper.frame_id].name, "gripper");
    // The arm's root is the first body below the base on the gripper's chain.
    let root = &model.frames[gripper.limb_root_frame];
    assert_eq!(model.bodies[root.body].parent, Some(0));
    assert!(root.name.starts_with("arm"), "{}", root.name);
    let lf = d
        .robot
        .end_effectors
        .iter()
        .find(|e| e.name == "LF_FOOT")
        .unwrap();
    assert_eq!(model.frames[lf.limb_root_frame].name, "LF_HIP");
    // The nominal posture's values as the dsl read them (SI), at the joints' model indices.
    let (doc, _) = compile("examples/door.loco");
    let problem = doc.lower(None, &FsLoader).problem;
    let written = problem.robot.as_ref().unwrap().posture("nominal").unwrap();
    let nominal = &d.robot.postures[d.start.posture];
    assert_eq!(nominal.name, "nominal");
    assert!(!written.joints.is_empty());
    for (name, value) in &written.joints {
        let j = model.joint_id(&name.value).unwrap();
        assert_eq!(nominal.joints[j], value.value, "{}", name.value);
    }
    assert_eq!(d.start.q.len(), model.nq());
    assert_eq!(
        d.start.q[2], written.base_height.value,
        "base height above the ground"
    );
    assert_eq!(&d.start.q[7..], &nominal.joints[..]);
    // Articulated object: the body frame sits at the hinge anchor; the handle is stored in it.
    let door = &d.objects[0];
    let ObjectKindIr::Articulated { anchor, range, .. } = &door.kind else {
        panic!()
    };
    assert_eq!(*anchor, [1.2, -0.45, 0.0]);
    assert!((range[1] - 100f64.to_radians()).abs() < 1e-12);
    let AffordanceKindIr::PrehensilePoint { position, .. } = &door.affordances[0].kind else {
        panic!()
    };
    assert!(
        (position[0] - (-0.07)).abs() < 1e-12 && (position[1] - (0.37 + 0.45)).abs() < 1e-12,
        "{position:?}"
    );
    // The surface `front` is the panel's -x face: centre 2 cm in front of the anchor's plane.
    let AffordanceKindIr::NonprehensileSurface {
        centre,
        normal,
        half_extents,
        ..
    } = &door.affordances[1].kind
    else {
        panic!()
    };
    assert!(
        (centre[0] + 0.02).abs() < 1e-12 && (normal[0] + 1.0).abs() < 1e-12,
        "{centre:?} {normal:?}"
    );
    assert_eq!(*half_extents, [0.45, 1.0]);
    // Rules: feet outside `manipulators` are disabled; min feet and undo from the file.
    let cfg = &d.rules.config;
    assert_eq!(
        cfg.disabled,
        vec!["LH_FOOT".to_string(), "RH_FOOT".to_string()]
    );
    assert_eq!(cfg.min_locomoting_feet, 3);
    assert_eq!(gripper.reach_radius, Some(1.2));
    assert_eq!(lf.reach_radius, Some(0.9));
}

#[test]
fn the_reach_gate_at_the_start_uses_forward_kinematics() {
    let ir = door(None);
    let gate = ir.start_gate();
    let table = RuleTable::build(ir.rules().clone());
    let cat = ir.rules().catalog();
    let open = ir.start_state();
    let d = |e: &str, c: &str| {
        let ee = cat.find_end_effector(e).unwrap();
        let af = cat.find_affordance(c).unwrap();
        let (a, b) = (gate.limb_root(ee), gate.affordance_position(af));
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    // The handle is at x = 1.13 m, 1 m high; the hips are about 0.35 m ahead of the base at
    // 0.52 m: more than the feet's 0.9 m; the shoulder is within the gripper's 1.2 m.
    assert!(d("LF_FOOT", "handle") > 0.9);
    assert!(d("gripper", "handle") < 1.2);
    let verdict = |a: &str| {
        table
            .admitted(open, parse_action(cat, a).unwrap(), None, Some(&gate))
            .unwrap()
    };
    assert_eq!(verdict("gripper=handle"), Verdict::Admitted);
    let Verdict::Pruned(v) = verdict("LF_FOOT=front") else {
        panic!("a foot cannot reach the door from the start")
    };
    assert_eq!(ir.rules().rule(v.rule).unwrap().name, "reach-gate");
    // Without the gate the same foot action is admitted by the table.
    assert_eq!(
        table
            .admitted(
                open,
                parse_action(cat, "LF_FOOT=front").unwrap(),
                None,
                None
            )
            .unwrap(),
        Verdict::Admitted
    );
    assert_eq!(
        ir.rules()
            .space()
            .index(&parse_state(cat, "open").unwrap())
            .unwrap(),
        open
    );
}

#[test]
fn lowering_is_deterministic_and_variants_differ_where_patched() {
    let a = door(Some("pull_recoil"));
    let b = door(Some("pull_recoil"));
    assert_eq!(a, b);
    let ObjectKindIr::Articulated { range, .. } = &a.data().objects[0].kind else {
        panic!()
    };
    assert_eq!(range[1], 0.0);
    assert_eq!(a.data().objects[0].dynamics.stiffness, 6.0);
    assert_ne!(a, door(None));
}

//! Every example is check-clean, and the variant names the planner benchmark maps Table 1 onto
//! exist with the intended differences.

mod common;
use common::*;
use locoman_dsl::ast::*;

#[test]
fn every_example_is_clean() {
    let files = example_files();
    assert!(files.len() >= 5, "examples missing: {files:?}");
    let mut report = String::new();
    for f in &files {
        let doc = load(f);
        let ds = doc.check(&FsLoader);
        report += &render(&doc.sources, &ds, "");
    }
    assert!(report.is_empty(), "{report}");
}

fn problem(file: &str, variant: Option<&str>) -> Problem {
    let doc = load(&examples_dir().join(file));
    let l = doc.lower(variant, &FsLoader);
    assert!(
        l.diagnostics.is_empty(),
        "{file} {variant:?}: {:#?}",
        l.diagnostics
    );
    l.problem
}

fn variant_names(file: &str) -> Vec<String> {
    load(&examples_dir().join(file))
        .variants()
        .into_iter()
        .map(|v| v.value)
        .collect()
}

#[test]
fn table_1_variant_names_exist() {
    assert_eq!(
        variant_names("dishwasher.loco"),
        ["open", "close", "open_no_limits"]
    );
    assert_eq!(
        variant_names("valve.loco"),
        ["nonprehensile", "prehensile_low", "prehensile_high"]
    );
    assert_eq!(variant_names("obstacle.loco"), ["arm", "feet", "small_box"]);
    assert_eq!(
        variant_names("door.loco"),
        ["push_recoil", "pull_recoil", "push_no_recoil"]
    );
    assert_eq!(variant_names("sliding_door.loco"), ["recoil"]);
}

fn joint(p: &Problem, object: &str) -> ObjectJoint {
    match &p.object(object).expect("object").kind {
        ObjectKind::Articulated(j) => j.clone(),
        ObjectKind::Planar(_) => panic!("{object} is planar"),
    }
}

#[test]
fn robot_block_is_shared_and_in_si() {
    let p = problem("door.loco", None);
    let r = p.robot.as_ref().expect("robot");
    assert_eq!(r.name.value, "locobot");
    assert!(
        r.urdf
            .value
            .ends_with("examples/robots/locobot/locobot.urdf"),
        "{}",
        r.urdf.value
    );
    assert_eq!(r.base_link.value, "base");
    let names: Vec<&str> = r
        .end_effectors
        .iter()
        .map(|e| e.name.value.as_str())
        .collect();
    assert_eq!(
        names,
        ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT", "gripper"]
    );
    let g = r.end_effector("gripper").unwrap();
    assert_eq!(
        (g.category.value, g.contact.value),
        (Category::Arm, ContactType::Prehensile)
    );
    let nominal = r.posture("nominal").unwrap();
    assert!((nominal.base_height.value - 0.525).abs() < 1e-12);
    let hfe = nominal
        .joints
        .iter()
        .find(|(n, _)| n.value == "LF_HFE")
        .unwrap()
        .1
        .value;
    assert!((hfe - 0.6).abs() < 1e-12);
    let t = p.task.as_ref().unwrap();
    assert!((t.planner.horizon.value - 1.4).abs() < 1e-12);
}

#[test]
fn dishwasher_variants() {
    let open = problem("dishwasher.loco", Some("open"));
    let close = problem("dishwasher.loco", Some("close"));
    let nolim = problem("dishwasher.loco", Some("open_no_limits"));
    let goal = |p: &Problem| p.task.as_ref().unwrap().goal.objects[0].range;
    assert!(goal(&open).hi < -1.3 && goal(&close).lo > -0.1);
    let start = |p: &Problem| {
        p.task.as_ref().unwrap().start.objects[0].coordinates[0]
            .1
            .value
    };
    assert!((start(&close) + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert_eq!(start(&open), 0.0);
    let r = nolim.robot.unwrap();
    assert!(!r.joint_limits.enabled.value && !r.self_collision.enabled.value);
    assert!(open.robot.unwrap().joint_limits.enabled.value);
    let d = &open.objects[0].dynamics;
    assert!(d.stiction.value > d.coulomb.value && d.stiction.tunable.is_some());
    assert!((open.objects[0].inertia.value - 15.0 * 0.49 / 3.0).abs() < 1e-9);
}

#[test]
fn valve_variants_differ_in_affordances() {
    let np = problem("valve.loco", Some("nonprehensile"));
    let low = problem("valve.loco", Some("prehensile_low"));
    let high = problem("valve.loco", Some("prehensile_high"));
    let affs = |p: &Problem| {
        p.objects[0]
            .affordances
            .iter()
            .map(|a| (a.name.value.clone(), a.is_prehensile()))
            .collect::<Vec<_>>()
    };
    assert_eq!(affs(&np), [("spoke".to_string(), false)]);
    assert_eq!(affs(&low), [("rim".to_string(), true)]);
    let h = affs(&high);
    assert_eq!(h.len(), 5);
    assert!(
        h.iter()
            .enumerate()
            .all(|(i, (n, pre))| *n == format!("rim[{i}]") && *pre)
    );
    assert!(joint(&high, "valve").anchor.value[2] > joint(&low, "valve").anchor.value[2] + 0.3);
    // Five points on the rim, 72 degrees apart, all at the rim radius from the axis.
    let centre = joint(&high, "valve").anchor.value;
    for a in &high.objects[0].affordances {
        let AffordanceKind::PrehensilePoint { position, .. } = &a.kind else {
            panic!()
        };
        let r = ((position.value[1] - centre[1]).powi(2) + (position.value[2] - centre[2]).powi(2))
            .sqrt();
        assert!((r - 0.25).abs() < 1e-9, "{r}");
    }
    let goal = high.task.unwrap().goal.objects[0].range;
    assert!((goal.center() - 4.0 * std::f64::consts::PI).abs() < 1e-9);
}

#[test]
fn obstacle_and_door_variants() {
    let feet = problem("obstacle.loco", Some("feet"));
    assert_eq!(
        feet.rules
            .disabled
            .iter()
            .map(|d| d.value.as_str())
            .collect::<Vec<_>>(),
        ["gripper"]
    );
    let arm = problem("obstacle.loco", Some("arm"));
    assert!(arm.rules.disabled.is_empty());
    assert_eq!(arm.rules.forbid[0].affordance.value, "far_side");
    let small = problem("obstacle.loco", Some("small_box"));
    let size = |p: &Problem| match &p.objects[0].shapes[0].geometry {
        Geometry::Box { size } => size.value,
        g => panic!("{g:?}"),
    };
    assert!(size(&small)[1] < 0.5 && size(&arm)[1] > 0.9);
    let ObjectKind::Planar(body) = &arm.objects[0].kind else {
        panic!()
    };
    assert_eq!(body.contact_points.len(), 4);
    assert!((arm.objects[0].mass.value - 2.0).abs() < 1e-12);

    let push = problem("door.loco", Some("push_recoil"));
    let pull = problem("door.loco", Some("pull_recoil"));
    let free = problem("door.loco", Some("push_no_recoil"));
    assert!(
        push.objects[0].dynamics.stiffness.value > 0.0
            && free.objects[0].dynamics.stiffness.value == 0.0
    );
    assert_eq!(joint(&pull, "door").range.hi, 0.0);
    assert!(joint(&push, "door").range.hi > 1.5);
    let slide = problem("sliding_door.loco", Some("recoil"));
    let j = joint(&slide, "sliding_door");
    assert_eq!(j.kind, JointKind::Prismatic);
    assert!((slide.objects[0].dynamics.stiffness.value - 20.0).abs() < 1e-12);
}

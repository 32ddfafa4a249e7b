//! End to end on a paper scenario: "valve + 1 nonprehensile contact" (`examples/valve.loco`,
//! variant `nonprehensile`), planned by the bilevel search over the real segment OCP. The
//! schedule is discovered, not given: the gripper must establish the spoke contact and keep
//! pushing it until the wheel has turned through the goal's 720°.

#[path = "task_common/mod.rs"]
mod task_common;

#[test]
fn the_valve_is_turned_through_one_nonprehensile_contact() {
    let ir = task_common::example("valve.loco", Some("nonprehensile"));
    let plan = task_common::plan_solved(&ir, "valve.loco", 1, None);

    // The gripper touches the spoke at some point and the wheel ends in the goal region.
    let gripper = task_common::end_effector(&ir, "gripper");
    assert!(
        plan.samples
            .iter()
            .any(|s| s.end_effectors[gripper].contact.contains("spoke")),
        "the gripper pushes the spoke"
    );
    let last = plan.samples.last().unwrap();
    let angle = last.object_positions[0].to_degrees();
    assert!(
        (710.0..=730.0).contains(&angle),
        "the valve ends at {angle}° (goal 720 ± 10°)"
    );
    // The wheel turns only while pushed: it never runs backwards by more than a few degrees.
    let mut max = f64::NEG_INFINITY;
    for s in &plan.samples {
        max = max.max(s.object_positions[0]);
        assert!(
            s.object_positions[0] >= max - 5f64.to_radians(),
            "the valve turns back at t = {}",
            s.t
        );
    }
}

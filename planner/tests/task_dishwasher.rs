//! End to end on a paper scenario: the heavy dishwasher opened (`examples/dishwasher.loco`,
//! variant `open`: a 15 kg door hinged at its bottom edge with 12 N·m of stiction, shut at
//! the start, the goal 80–90° open), planned by the bilevel search over the real segment
//! OCP, with long-horizon polishing. The schedule is discovered, not given: the robot stands
//! (the task's gait), so the door can only be opened by the gripper and the front feet.
//! Seed 1 found (2026-12-18, 0.05 s search grid) the gripper behind the door's top edge
//! pulling it open, the left front foot on its front face, then the gripper letting go. On the
//! 0.1 s search grid (same day, `locoman plan examples/dishwasher.loco --variant open --seed 1
//! --no-polish`) the same schedule: the gripper pulls the door to 52°, the foot takes it under
//! its front face, and when the gripper lets go the foot lifts it back to 22° before lowering
//! it to 81° — a detour the cost does not penalise, so the test asks only that the door is
//! never shut again once opened.

#[path = "task_common/mod.rs"]
mod task_common;

#[test]
fn the_dishwasher_is_opened_by_the_arm_and_a_front_foot() {
    let ir = task_common::example("dishwasher.loco", Some("open"));
    // The task's 60 s budget is for an idle machine; the search is deterministic for a seed
    // as long as the budget does not run out.
    let plan = task_common::plan_solved(&ir, "dishwasher.loco", 1, Some(300.0));

    // The door ends 80–90° open (the hinge's range is −90°..0°, −90° flat).
    let last = plan.samples.last().unwrap();
    let angle = last.object_positions[0].to_degrees();
    assert!(
        (-90.0 - 1e-6..=-80.0 + 1e-6).contains(&angle),
        "the door ends at {angle}° (goal −90°..−80°)"
    );
    // Something other than a foot on the ground touches the door, and once opened past 20°
    // the door is never shut again (back within 5° of its stop).
    assert!(
        plan.samples.iter().any(|s| s
            .end_effectors
            .iter()
            .any(|e| e.contact != "none" && e.contact != "ground")),
        "an end effector is on the door"
    );
    let mut opened = false;
    for s in &plan.samples {
        opened |= s.object_positions[0] < -20f64.to_radians();
        assert!(
            !opened || s.object_positions[0] < -5f64.to_radians(),
            "the door is shut again at t = {}",
            s.t
        );
    }
    // The hind feet are no manipulators here and the gait is a stand: they carry the robot
    // on the ground throughout.
    for f in ["LH_FOOT", "RH_FOOT"].map(|f| task_common::end_effector(&ir, f)) {
        for s in &plan.samples {
            assert_eq!(s.end_effectors[f].contact, "ground", "t = {}", s.t);
        }
    }
}

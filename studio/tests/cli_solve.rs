//! `locoman solve` end to end on the examples' push door: a walk up to the door writes a
//! solved one-segment plan (exit 0); an unknown contact in `--mode` is a task error (exit 1);
//! a reference without yaw is a usage error (exit 2, nothing written).

mod cli_common;
use cli_common::{door, locoman, scratch};

use locoman_planner::plan::Plan;

#[test]
fn one_segment_is_solved_and_written_in_the_plan_format() {
    let dir = scratch("walk");
    let door = door();
    let base = ["solve", &door, "--variant", "push_no_recoil"];
    let o = locoman(
        &dir,
        &[
            &base[..],
            &["--mode", "keep", "--reference", "0.3,0,0,0", "-o", "s.json"],
        ]
        .concat(),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    let plan = Plan::from_json(&std::fs::read_to_string(dir.join("s.json")).unwrap()).unwrap();
    assert!(plan.solved);
    assert_eq!(plan.segments.len(), 1);
    assert_eq!(plan.object_coordinates.len(), 1);
    let last = plan.samples.last().unwrap();
    assert!(
        (last.base_position[0] - 0.3).abs() < 0.05,
        "{:?}",
        last.base_position
    );

    let o = locoman(
        &dir,
        &[
            &base[..],
            &[
                "--mode",
                "gripper=bogus",
                "--reference",
                "0,0,0,0",
                "-o",
                "b.json",
            ],
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bogus"));

    let o = locoman(
        &dir,
        &[
            &base[..],
            &["--mode", "keep", "--reference", "0,0", "-o", "c.json"],
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(!dir.join("c.json").exists());
}

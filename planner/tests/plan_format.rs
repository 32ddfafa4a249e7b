//! The plan format round-trips through JSON and MessagePack and refuses malformed plans.

use locoman_planner::plan::{
    Action, EndEffectorSample, PLAN_FORMAT_VERSION, Plan, PlanError, PlanStats, RobotHeader,
    Sample, Segment,
};

fn sample(t: f64, contact: &str) -> Sample {
    Sample {
        t,
        base_position: [0.1 * t, 0.0, 0.52],
        base_quaternion: [0.0, 0.0, 0.0, 1.0],
        joint_positions: vec![0.1, -0.2],
        centroidal_momentum: [1.0, 0.0, 0.0, 0.0, 0.0, 0.5],
        com: [0.1 * t, 0.0, 0.5],
        end_effectors: vec![EndEffectorSample {
            position: [0.3, 0.2, 0.0],
            force: [0.0, 0.0, 120.0],
            torque: [0.0; 3],
            contact: contact.to_string(),
        }],
        object_positions: vec![0.2],
        object_velocities: vec![-0.1],
    }
}

fn plan() -> Plan {
    Plan {
        format_version: PLAN_FORMAT_VERSION,
        task: "door.loco".into(),
        variant: "push_no_recoil".into(),
        seed: 7,
        solved: true,
        stats: PlanStats {
            planning_time_s: 1.5,
            tree_nodes: 12,
            ..PlanStats::default()
        },
        robot: RobotHeader {
            name: "locobot".into(),
            mass: 50.0,
            joints: vec!["a".into(), "b".into()],
            end_effectors: vec!["gripper".into()],
        },
        object_coordinates: vec!["hinge".into()],
        object_contacts: vec!["handle".into()],
        segments: vec![
            Segment {
                t0: 0.0,
                t1: 1.4,
                contacts: vec![0],
                action: Action {
                    end_effector: 1,
                    contact: 1,
                },
            },
            Segment {
                t0: 1.4,
                t1: 2.8,
                contacts: vec![1],
                action: Action {
                    end_effector: 0,
                    contact: 0,
                },
            },
        ],
        sample_rate: 10.0,
        samples: vec![sample(0.0, "none"), sample(0.1, "handle")],
    }
}

#[test]
fn json_round_trip_is_exact_and_stable() {
    let p = plan();
    let text = p.to_json();
    let back = Plan::from_json(&text).unwrap();
    assert_eq!(back, p);
    assert_eq!(back.to_json(), text, "equal plans give equal bytes");
}

#[test]
fn binary_round_trip_is_exact_and_smaller() {
    let p = plan();
    let bytes = p.to_binary();
    assert_eq!(Plan::from_binary(&bytes).unwrap(), p);
    assert!(bytes.len() < p.to_json().len());
}

#[test]
fn newer_format_is_refused() {
    let mut p = plan();
    p.format_version = PLAN_FORMAT_VERSION + 1;
    let err = Plan::from_json(&p.to_json()).unwrap_err();
    assert!(matches!(err, PlanError::TooNew { .. }), "{err}");
}

#[test]
fn inconsistent_plans_are_refused_with_a_reason() {
    let mut p = plan();
    p.samples[1].t = 0.0;
    assert!(p.validate().unwrap_err().to_string().contains("sample 1"));

    let mut p = plan();
    p.samples[0].end_effectors[0].contact = "knob".into();
    assert!(p.validate().unwrap_err().to_string().contains("knob"));

    let mut p = plan();
    p.segments[1].t0 = 1.5;
    assert!(p.validate().unwrap_err().to_string().contains("segment 1"));

    let mut p = plan();
    p.segments[0].contacts = vec![2];
    assert!(p.validate().is_err());

    let mut p = plan();
    p.samples[0].joint_positions.pop();
    assert!(p.validate().is_err());
}

#[test]
fn garbage_is_an_error_not_a_panic() {
    assert!(Plan::from_json("{").is_err());
    assert!(Plan::from_binary(&[0xc1, 0x00, 0xff]).is_err());
    assert!(Plan::from_binary(&[]).is_err());
}

//! The hinged door in the plant's world: its spring returns it to rest through the damping, and
//! Coulomb friction holds it where the spring is weaker than the friction torque.

mod common;

use common::{FEET, locobot, standing_q};
use locoman_model::nalgebra::Isometry3;
use locoman_tracker::objects::HingedDoorSpec;
use locoman_tracker::plant::{PlantConfig, RobotPlant};

fn door(stiffness: f64, damping: f64, friction: f64) -> HingedDoorSpec {
    HingedDoorSpec {
        // 1.5 m in front of the robot, hinge on the left.
        hinge: Isometry3::translation(1.5, -0.45, 0.0),
        size: [0.9, 0.04, 2.0],
        mass: 15.0,
        stiffness,
        damping,
        friction,
        rest_angle: 0.0,
        initial_angle: 0.5,
    }
}

fn plant() -> RobotPlant {
    let model = locobot();
    let q0 = standing_q(&model);
    RobotPlant::new(
        &model,
        &q0,
        PlantConfig {
            contact_frames: FEET.iter().map(|s| s.to_string()).collect(),
            ..PlantConfig::default()
        },
    )
    .unwrap()
}

#[test]
fn spring_closes_the_door_and_friction_holds_it() {
    let mut p = plant();
    let free = p.add_hinged_door(door(30.0, 10.0, 0.0)).unwrap();
    let stuck = p
        .add_hinged_door(HingedDoorSpec {
            hinge: Isometry3::translation(-1.5, -0.45, 0.0),
            ..door(5.0, 1.0, 5.0)
        })
        .unwrap();
    let slipping = p
        .add_hinged_door(HingedDoorSpec {
            hinge: Isometry3::translation(0.0, 2.5, 0.0),
            ..door(5.0, 1.0, 1.0)
        })
        .unwrap();
    let (a0, _) = p.door_angle(free);
    assert!((a0 - 0.5).abs() < 1e-9, "initial angle {a0}");
    let mut peak_rate = 0.0f64;
    for _ in 0..(4.0 * 400.0) as usize {
        p.step();
        peak_rate = peak_rate.max(p.door_angle(free).1.abs());
    }
    let (a_free, _) = p.door_angle(free);
    let (a_stuck, _) = p.door_angle(stuck);
    eprintln!(
        "after 4 s: sprung door {a_free:.4} rad (peak rate {peak_rate:.3}), frictional door {a_stuck:.4} rad"
    );
    assert!(peak_rate > 0.1, "the sprung door never moved");
    assert!(
        a_free.abs() < 0.02,
        "the sprung door did not close: {a_free} rad"
    );
    // Spring torque 5 × 0.5 = 2.5 N·m < 5 N·m friction: it stays open.
    assert!(
        (a_stuck - 0.5).abs() < 0.02,
        "the frictional door moved to {a_stuck} rad"
    );
    // Friction 1 N·m < spring 2.5 N·m: it closes until the spring no longer beats friction,
    // |θ| ≤ 1/5 rad.
    let (a_slip, _) = p.door_angle(slipping);
    eprintln!("slipping door {a_slip:.4} rad");
    assert!(
        a_slip.abs() <= 0.2 + 0.02,
        "the slipping door stayed at {a_slip} rad"
    );
}

#[test]
fn bad_door_specs_are_errors() {
    let mut p = plant();
    let mut spec = door(1.0, 1.0, 0.0);
    spec.mass = 0.0;
    assert!(p.add_hinged_door(spec).is_err());
    let mut spec = door(1.0, 1.0, 0.0);
    spec.friction = -1.0;
    assert!(p.add_hinged_door(spec).is_err());
}

#[test]
fn a_sliding_box_stops_where_coulomb_friction_says() {
    let mut p = plant();
    let (mu, v0) = (0.4, 1.0);
    let id = p
        .add_planar_box(locoman_tracker::objects::PlanarBoxSpec {
            pose: [2.0, 2.0, 0.3],
            size: [0.4, 0.4, 0.3],
            mass: 5.0,
            friction: mu,
            velocity: [v0, 0.0, 0.0],
        })
        .unwrap();
    for _ in 0..(1.5 * 400.0) as usize {
        p.step();
    }
    let (pose, vel) = p.box_state(id);
    let travelled = pose[0] - 2.0;
    let expected = v0 * v0 / (2.0 * mu * 9.81);
    eprintln!(
        "box slid {travelled:.4} m (Coulomb: {expected:.4} m), final speed {:.1e}",
        vel[0]
    );
    assert!(vel[0].abs() < 1e-3, "box still moving at {}", vel[0]);
    assert!(
        (travelled - expected).abs() < 0.1 * expected,
        "slid {travelled} m, expected {expected}"
    );
    assert!(
        (pose[1] - 2.0).abs() < 1e-3 && (pose[2] - 0.3).abs() < 1e-3,
        "pose {pose:?}"
    );
}

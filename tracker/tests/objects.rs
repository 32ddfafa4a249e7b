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

/// A dishwasher door: the same hinged panel on a horizontal hinge at the bottom, so gravity
/// pulls it open against its spring. With the spring weaker than the panel's gravity moment
/// (k < m g w/2) it settles where k θ = m g (w/2) sin θ; with a stiffer spring it closes.
#[test]
fn dishwasher_door_settles_where_spring_balances_gravity() {
    use locoman_model::nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion};
    // Hinge frame: x (the closed panel's direction) up, z (the hinge) along world y.
    let r = Rotation3::from_matrix_unchecked(Matrix3::new(
        0.0, 1.0, 0.0, //
        0.0, 0.0, 1.0, //
        1.0, 0.0, 0.0,
    ));
    let hinge = Isometry3::from_parts(
        Translation3::new(1.5, -0.3, 0.1),
        UnitQuaternion::from_rotation_matrix(&r),
    );
    let (mass, width) = (5.0, 0.6);
    let moment = mass * 9.81 * width / 2.0;
    let dishwasher = |stiffness: f64| HingedDoorSpec {
        hinge,
        size: [width, 0.03, 0.6],
        mass,
        stiffness,
        damping: 3.0,
        friction: 0.0,
        rest_angle: 0.0,
        initial_angle: 0.3,
    };
    let mut p = plant();
    let weak = p.add_hinged_door(dishwasher(10.0)).unwrap();
    let stiff = p
        .add_hinged_door(HingedDoorSpec {
            hinge: Isometry3::translation(0.0, 1.0, 0.0) * hinge,
            ..dishwasher(30.0)
        })
        .unwrap();
    for _ in 0..(6.0 * 400.0) as usize {
        p.step();
    }
    // k θ = m g (w/2) sin θ by bisection on (0, π).
    let (mut lo, mut hi) = (0.5, 3.0);
    for _ in 0..60 {
        let mid: f64 = 0.5 * (lo + hi);
        if 10.0 * mid < moment * mid.sin() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (open, rate) = p.door_angle(weak);
    let (closed, _) = p.door_angle(stiff);
    eprintln!(
        "dishwasher: weak spring settles at {open:.4} rad (theory {lo:.4}), stiff spring at \
         {closed:.4} rad"
    );
    assert!((open - lo).abs() < 0.01, "{open} vs {lo}");
    assert!(rate.abs() < 1e-3, "still moving at {rate} rad/s");
    assert!(closed.abs() < 0.01, "{closed}");
}

/// Object model mismatch: a door whose spring is twice the modelled one closes faster, and the
/// simulated sliding box with half the modelled friction slides twice as far (Coulomb:
/// v²/2μg); bad factors are errors.
#[test]
fn mismatch_factors_change_the_simulated_object() {
    use locoman_tracker::objects::{ObjectMismatch, PlanarBoxSpec};
    let model = door(10.0, 2.0, 0.0);
    let stiffer = ObjectMismatch {
        stiffness: 2.0,
        ..ObjectMismatch::default()
    };
    let mut p = plant();
    let nominal = p.add_hinged_door(model.clone()).unwrap();
    let mismatched = p
        .add_hinged_door(HingedDoorSpec {
            hinge: Isometry3::translation(-1.5, -0.45, 0.0),
            ..stiffer.door(&model).unwrap()
        })
        .unwrap();
    let box_model = PlanarBoxSpec {
        pose: [0.0, 3.0, 0.0],
        size: [0.4, 0.4, 0.3],
        mass: 5.0,
        friction: 0.4,
        velocity: [1.0, 0.0, 0.0],
    };
    let slippery = ObjectMismatch {
        friction: 0.5,
        ..ObjectMismatch::default()
    };
    let sliding = p
        .add_planar_box(slippery.planar_box(&box_model).unwrap())
        .unwrap();
    for _ in 0..100 {
        p.step();
    }
    let (a_nominal, _) = p.door_angle(nominal);
    let (a_stiff, _) = p.door_angle(mismatched);
    eprintln!("after 0.25 s: nominal door {a_nominal:.4} rad, 2× spring {a_stiff:.4} rad");
    assert!(a_stiff < a_nominal - 0.01, "{a_stiff} vs {a_nominal}");
    for _ in 0..400 {
        p.step();
    }
    let ([x, _, _], [vx, _, _]) = p.box_state(sliding);
    let expected = 1.0 / (2.0 * 0.2 * 9.81);
    eprintln!("box with half the friction stops after {x:.4} m (Coulomb {expected:.4} m)");
    assert!(
        vx.abs() < 1e-3 && (x - expected).abs() < 0.01 * expected,
        "{x} {vx}"
    );
    let bad = ObjectMismatch {
        mass: 0.0,
        ..ObjectMismatch::default()
    };
    assert!(bad.door(&model).is_err() && bad.planar_box(&box_model).is_err());
}

/// A valve (a 2 kg wheel of 0.2 m radius, I = ½ m r² = 0.04 kg·m² about its axis) spun at
/// 5 rad/s: Coulomb friction of 0.5 N·m stops it after ω₀² I / (2 τ) = 1 rad; viscous damping
/// of 0.02 N·m·s/rad alone decays the rate as e^(−c t / I) (3.03 rad/s after 1 s).
#[test]
fn valve_spins_down_as_friction_and_damping_say() {
    use locoman_model::nalgebra::{Translation3, UnitQuaternion, Vector3};
    use locoman_tracker::objects::ValveSpec;
    let axis = Isometry3::from_parts(
        Translation3::new(1.2, 0.0, 1.0),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2),
    );
    let valve = |damping: f64, friction: f64| ValveSpec {
        axis,
        radius: 0.2,
        thickness: 0.04,
        mass: 2.0,
        damping,
        friction,
        initial_angle: 0.2,
        initial_rate: 5.0,
    };
    let mut p = plant();
    let coulomb = p.add_valve(valve(0.0, 0.5)).unwrap();
    let viscous = p
        .add_valve(ValveSpec {
            axis: Isometry3::translation(0.0, 1.0, 0.0) * axis,
            ..valve(0.02, 0.0)
        })
        .unwrap();
    let (a0, w0) = p.door_angle(coulomb);
    assert!(
        (a0 - 0.2).abs() < 1e-9 && (w0 - 5.0).abs() < 1e-9,
        "{a0} {w0}"
    );
    for _ in 0..400 {
        p.step();
    }
    let (a, w) = p.door_angle(coulomb);
    let (_, w_visc) = p.door_angle(viscous);
    let expected = 5.0f64 * (-0.02f64 / 0.04).exp();
    eprintln!(
        "valve: friction stops it after {:.4} rad (theory 1.0000), rate {w:.2e}; damped rate \
         after 1 s {w_visc:.4} rad/s (theory {expected:.4})",
        a - 0.2
    );
    assert!(((a - 0.2) - 1.0).abs() < 0.02, "turned {}", a - 0.2);
    assert!(w.abs() < 1e-2, "still turning at {w}");
    assert!(
        (w_visc - expected).abs() < 0.02 * expected,
        "{w_visc} vs {expected}"
    );
    // The viscous valve's angle is continuous: ∫ω dt = ω₀ I/c (1 − e^(−ct/I)) = 3.93 rad
    // after 1 s, past π, read as such rather than wrapped to (−π, π].
    let (a_visc, _) = p.door_angle(viscous);
    let turned = 5.0 * 0.04 / 0.02 * (1.0 - (-0.02f64 / 0.04).exp());
    eprintln!(
        "viscous valve turned {:.4} rad (theory {turned:.4})",
        a_visc - 0.2
    );
    assert!(
        ((a_visc - 0.2) - turned).abs() < 0.02 * turned,
        "{} rad vs {turned}",
        a_visc - 0.2
    );
    // Started beyond a turn, a valve reads its angle beyond a turn.
    let wound = p
        .add_valve(ValveSpec {
            axis: Isometry3::translation(0.0, -1.0, 0.0) * axis,
            initial_angle: 7.0,
            initial_rate: 0.0,
            ..valve(0.0, 0.0)
        })
        .unwrap();
    assert!((p.door_angle(wound).0 - 7.0).abs() < 1e-9);
    p.step();
    assert!((p.door_angle(wound).0 - 7.0).abs() < 1e-6);
    let mut bad = valve(0.0, 0.5);
    bad.radius = -1.0;
    assert!(p.add_valve(bad).is_err());
    // A valve with twice the modelled friction.
    let mismatch = locoman_tracker::objects::ObjectMismatch {
        friction: 2.0,
        ..Default::default()
    };
    let sticky = mismatch.valve(&valve(0.0, 0.5)).unwrap();
    assert_eq!((sticky.friction, sticky.mass), (1.0, 2.0));
}

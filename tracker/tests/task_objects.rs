//! A compiled task's objects as plant bodies (`task_objects`): the example tasks' door, valve
//! and box are built from their IR, the door's hinge, spring, damping, friction and inertia
//! act as the task says (the released recoil door crosses its friction-shifted equilibrium
//! when the damped oscillator does), a box rests where the task starts it, and what the plant
//! cannot simulate (a prismatic joint, a mesh-only object) is a clear error.

mod common;

use common::{FEET, locobot, standing_q};
use locoman_compiler::ir::{GeometryIr, ProblemIr, compile_document};
use locoman_dsl::{Document, SourceLoader};
use locoman_model::nalgebra::Vector3;
use locoman_tracker::plant::{PlantConfig, RobotPlant};
use locoman_tracker::task_objects::{TaskObjectError, TaskObjectKind, task_objects};
use std::path::PathBuf;

struct Fs;

impl SourceLoader for Fs {
    fn load(&self, path: &str) -> Result<Vec<u8>, String> {
        std::fs::read(path).map_err(|e| e.to_string())
    }
}

fn example(name: &str, variant: Option<&str>) -> ProblemIr {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name);
    let path = path.to_string_lossy().into_owned();
    let doc = Document::load(&path, &Fs).expect("the example loads");
    let c = compile_document(&doc, &Fs);
    assert!(!c.has_errors(), "{name}: {:#?}", c.diagnostics);
    c.variant(variant)
        .and_then(|v| v.ir.clone())
        .expect("an IR")
}

/// A plant with locobot standing far from the objects (it is not controlled here).
fn plant() -> RobotPlant {
    let model = locobot();
    let mut q0 = standing_q(&model);
    q0[0] = -5.0;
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
fn the_recoil_door_swings_as_its_task_says() {
    let ir = example("door.loco", Some("push_recoil"));
    let objects = task_objects(ir.data()).unwrap();
    assert_eq!(objects.len(), 1);
    let door = &objects[0];
    let TaskObjectKind::Revolute {
        hinge,
        stiffness,
        damping,
        friction,
        ..
    } = door.kind
    else {
        panic!("a door is revolute: {:?}", door.kind)
    };
    assert!((hinge.translation.vector - Vector3::new(1.2, -0.45, 0.0)).norm() < 1e-12);
    // The task's axis points down (positive angles swing the door away from the robot).
    assert!((hinge.rotation * Vector3::z() + Vector3::z()).norm() < 1e-12);
    assert_eq!((stiffness, damping, friction), (6.0, 2.0, 1.0));
    // Released at 0.5 rad: I θ̈ + c θ̇ + k θ = τ_f (Coulomb opposing the closing motion), so
    // θ − τ_f/k is a damped oscillator that first crosses zero at
    // t = (π − atan(√(1−ζ²)/ζ)) / ω_d.
    let (i, k, c) = (door.inertia, stiffness, damping);
    let (wn, zeta) = ((k / i).sqrt(), c / (2.0 * (k * i).sqrt()));
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let expected = (std::f64::consts::PI - ((1.0 - zeta * zeta).sqrt() / zeta).atan()) / wd;
    let mut p = plant();
    let id = p.add_task_object(door, &[0.5]).unwrap();
    assert!((p.task_object_coordinates(id)[0] - 0.5).abs() < 1e-9);
    let shifted = friction / k;
    let mut crossed = None;
    for _ in 0..(4.0 * 400.0) as usize {
        p.step();
        if p.task_object_coordinates(id)[0] < shifted {
            crossed = Some(p.time());
            break;
        }
    }
    let t = crossed.expect("the spring closes the door past its friction band");
    eprintln!("door crosses {shifted:.4} rad at {t:.3} s (oscillator: {expected:.3} s)");
    assert!((t - expected).abs() < 0.1, "{t} s vs {expected} s");
}

#[test]
fn valve_axis_and_box_pose_come_from_the_task() {
    let valve = task_objects(example("valve.loco", None).data()).unwrap();
    let TaskObjectKind::Revolute { hinge, .. } = valve[0].kind else {
        panic!("a valve is revolute")
    };
    assert!((hinge.rotation * Vector3::z() - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-12);

    let ir = example("obstacle.loco", None);
    let boxes = task_objects(ir.data()).unwrap();
    assert!(matches!(
        boxes[0].kind,
        TaskObjectKind::Planar { ground_friction } if ground_friction == 0.4
    ));
    let start = ir.data().start.objects[0].clone();
    let mut p = plant();
    let id = p.add_task_object(&boxes[0], &start).unwrap();
    for _ in 0..400 {
        p.step();
    }
    let now = p.task_object_coordinates(id);
    for (a, b) in now.iter().zip(&start) {
        assert!((a - b).abs() < 1e-3, "the box rests: {now:?} vs {start:?}");
    }
    // Wrong number of coordinates: an error, not a panic.
    assert!(p.add_task_object(&boxes[0], &[0.0]).is_err());
}

#[test]
fn what_the_plant_cannot_simulate_is_a_clear_error() {
    let sliding = example("sliding_door.loco", None);
    assert!(matches!(
        task_objects(sliding.data()),
        Err(TaskObjectError::Prismatic(name)) if name == "sliding_door"
    ));
    let mut data = example("door.loco", Some("push_no_recoil")).data().clone();
    for s in &mut data.objects[0].shapes {
        s.geometry = GeometryIr::Mesh {
            file: "door.obj".into(),
            scale: [1.0; 3],
        };
    }
    let e = task_objects(&data).unwrap_err();
    assert_eq!(e, TaskObjectError::NoShape("door".into()));
    assert!(e.to_string().contains("door"));
}

/// The valve's spoke affordance (a nonprehensile point 1.5 cm in front of the plain wheel,
/// facing −y) becomes a contact surface in the hinge frame; the prehensile variant's grasp
/// points do not; the door's front surface keeps its rectangle.
#[test]
fn nonprehensile_affordances_become_contact_surfaces() {
    let valve = task_objects(example("valve.loco", Some("nonprehensile")).data()).unwrap();
    let TaskObjectKind::Revolute { hinge, .. } = valve[0].kind else {
        panic!("a valve is revolute")
    };
    let surfaces = &valve[0].contact_surfaces;
    assert_eq!(surfaces.len(), 1);
    let spoke = &surfaces[0];
    assert_eq!(spoke.affordance, "spoke");
    // Back in world axes (about the anchor): where the task puts it.
    let centre = hinge.rotation * spoke.centre;
    assert!(
        (centre - Vector3::new(-0.03, 0.0, 0.12)).norm() < 1e-12,
        "{centre}"
    );
    let normal = hinge.rotation * spoke.normal;
    assert!(
        (normal - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12,
        "{normal}"
    );
    assert!(spoke.first_side.dot(&spoke.normal).abs() < 1e-12);
    assert!(
        task_objects(example("valve.loco", Some("prehensile_low")).data()).unwrap()[0]
            .contact_surfaces
            .is_empty()
    );
    let door = task_objects(example("door.loco", Some("push_no_recoil")).data()).unwrap();
    assert!(
        door[0]
            .contact_surfaces
            .iter()
            .any(|c| c.affordance == "front")
    );
    // The plant takes them (pads on the object's collider).
    let mut p = plant();
    let id = p.add_task_object(&valve[0], &[0.0]).unwrap();
    p.step();
    assert!(p.task_object_coordinates(id)[0].abs() < 1e-6);
}

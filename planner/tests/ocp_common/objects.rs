//! Object fixtures: a valve and a no-recoil door placed so that their affordance sits where
//! locobot's gripper is in the standing state (the segment starts in contact), and the
//! structures of pushing them with the gripper while the four feet stand.

use locoman_model::object::{Affordance, ArticulatedJoint, JointType, ObjectKind, ObjectModel};
use locoman_planner::ocp::{CentroidalModel, OcpStructure, Phase, PhaseKind, Se2};
use nalgebra::{DVector, Point3, Unit, Vector3};

use super::{MU, kinematics, locobot, nominal_joints, standing_state};

/// Index of the gripper in locobot's end-effector list.
pub const GRIPPER: usize = 4;
/// Valve wheel radius at the pushed spoke, m.
pub const VALVE_RADIUS: f64 = 0.15;
/// Distance of the door contact from the hinge, m.
pub const DOOR_LEVER: f64 = 0.35;
/// Friction at the object contacts.
pub const CONTACT_MU: f64 = 0.5;

/// The gripper position in the standing state.
pub fn gripper_at_standing() -> Vector3<f64> {
    let m = locobot();
    kinematics(&m, &standing_state(&m)).1[GRIPPER]
}

/// A valve whose axis is world x through `p_g − (0, R, 0)`: the spoke point is the gripper
/// position, its outward normal +z (the gripper presses down, turning the valve negatively).
pub fn valve_at(p_g: Vector3<f64>) -> ObjectModel {
    let anchor = Point3::from(p_g - Vector3::new(0.0, VALVE_RADIUS, 0.0));
    let mut joint =
        ArticulatedJoint::about_world_axis(JointType::Revolute, anchor, Vector3::x_axis(), 0.05);
    joint.damping = 0.5;
    joint.range = Some([-1.2, 1.2]);
    let spoke =
        Affordance::nonprehensile_point("spoke", Point3::new(0.0, VALVE_RADIUS, 0.0), Vector3::z())
            .unwrap();
    ObjectModel::new("valve", ObjectKind::Articulated(joint), vec![spoke]).unwrap()
}

/// A door hinged about world z at `p_g + (0, L, 0)`, its panel the plane through the gripper
/// facing the robot (outward normal −x): pushing along +x opens it (positive angle). No
/// spring (no recoil), viscous damping.
pub fn door_at(p_g: Vector3<f64>) -> ObjectModel {
    let hinge = Point3::from(p_g + Vector3::new(0.0, DOOR_LEVER, 0.0));
    let axis: Unit<Vector3<f64>> = Vector3::z_axis();
    let mut joint = ArticulatedJoint::about_world_axis(JointType::Revolute, hinge, axis, 1.0);
    joint.damping = 2.0;
    joint.range = Some([-0.1, 1.5]);
    let panel = Affordance::nonprehensile_surface(
        "panel",
        Point3::new(0.0, -0.3, 0.0),
        -Vector3::x(),
        Vector3::y(),
        [0.25, 0.2],
    )
    .unwrap();
    ObjectModel::new("door", ObjectKind::Articulated(joint), vec![panel]).unwrap()
}

/// locobot with `object`, and the standing state extended by `q_o = 0, v_o = 0`.
pub fn with_object(object: ObjectModel) -> (CentroidalModel, DVector<f64>) {
    let robot_only = locobot();
    let x_r = standing_state(&robot_only);
    let model = locobot().with_object(object);
    let mut x0 = DVector::zeros(model.layout().nx());
    x0.rows_mut(0, x_r.len()).copy_from(&x_r);
    (model, x0)
}

/// Four feet standing, the gripper in `arm` phases, object target `q_target`.
pub fn pushing_structure(
    model: &CentroidalModel,
    x0: &DVector<f64>,
    horizon: f64,
    dt: f64,
    arm: Vec<Phase>,
    q_target: f64,
) -> OcpStructure {
    let stance = vec![Phase {
        t0: 0.0,
        t1: horizon,
        kind: PhaseKind::Stance {
            ground_height: 0.0,
            mu: MU,
        },
    }];
    let mut contacts = vec![stance; 4];
    contacts.push(arm);
    let mut s = OcpStructure::new(
        horizon,
        dt,
        contacts,
        nominal_joints(model),
        x0[8],
        Se2 {
            x: x0[6],
            y: x0[7],
            yaw: x0[9],
        },
    );
    s.object_target = vec![q_target];
    s
}

/// The gripper in a closed nonprehensile contact with affordance 0 over the whole horizon.
pub fn pressing(horizon: f64) -> Vec<Phase> {
    vec![Phase {
        t0: 0.0,
        t1: horizon,
        kind: PhaseKind::Nonprehensile {
            affordance: 0,
            mu: CONTACT_MU,
            establish: false,
        },
    }]
}

/// The gripper pose (position, rotation) in the standing state.
pub fn gripper_pose_at_standing() -> nalgebra::Isometry3<f64> {
    use locoman_planner::ocp::Derivatives;
    let m = locobot();
    let x = standing_state(&m);
    let mut ws = m.workspace();
    let mut ev = m.node_eval();
    let u = DVector::zeros(m.layout().nu());
    m.evaluate(
        &mut ws,
        x.as_slice(),
        u.as_slice(),
        Derivatives::None,
        &mut ev,
    )
    .unwrap();
    let rot = nalgebra::UnitQuaternion::from_matrix(&ev.ee_rot[GRIPPER]);
    nalgebra::Isometry3::from_parts(ev.ee_pos[GRIPPER].into(), rot)
}

/// The valve of [`valve_at`] with a prehensile handle whose grasp frame is `grip` (world, at
/// valve angle 0) instead of the pushable spoke.
pub fn valve_with_handle(grip: nalgebra::Isometry3<f64>) -> ObjectModel {
    let p_g = grip.translation.vector;
    let anchor = p_g - Vector3::new(0.0, VALVE_RADIUS, 0.0);
    let mut joint = ArticulatedJoint::about_world_axis(
        JointType::Revolute,
        Point3::from(anchor),
        Vector3::x_axis(),
        0.05,
    );
    joint.damping = 0.5;
    joint.range = Some([-1.2, 1.2]);
    let local = nalgebra::Isometry3::from_parts((p_g - anchor).into(), grip.rotation);
    let handle = Affordance::prehensile_point("handle", local).unwrap();
    ObjectModel::new("valve", ObjectKind::Articulated(joint), vec![handle]).unwrap()
}

/// The gripper grasping affordance 0 over the whole horizon.
pub fn grasping(horizon: f64) -> Vec<Phase> {
    vec![Phase {
        t0: 0.0,
        t1: horizon,
        kind: PhaseKind::Prehensile {
            affordance: 0,
            max_force: 60.0,
            max_torque: 10.0,
            establish: false,
        },
    }]
}

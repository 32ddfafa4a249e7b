//! Forward kinematics and frame Jacobians over a preallocated workspace.
//!
//! Configuration `q` = [base position (3), base quaternion x y z w (4), joints]; velocity `v` =
//! [base linear velocity, base angular velocity — both in the base frame —, joint rates]
//! (Pinocchio's free-flyer conventions). Jacobians are LOCAL_WORLD_ALIGNED: 6 × nv, linear rows
//! then angular, world axes, linear velocity of the frame origin. Nothing here allocates after
//! [`KinematicsData::new`]; call [`RobotModel::forward_kinematics`] before anything that reads poses.

use crate::robot::{JointKind, RobotModel};
use crate::spatial::{Force, Inertia, Motion, axis_angle, skew};
use nalgebra::{Matrix3, Matrix6xX, Quaternion, UnitQuaternion, Vector3};

/// Precomputed per-body data and the results of the last evaluation.
#[derive(Debug, Clone)]
pub struct KinematicsData {
    // Precomputed, per body (index 0 = base, unused).
    pub(crate) pl_rot: Vec<Matrix3<f64>>,
    pub(crate) pl_pos: Vec<Vector3<f64>>,
    pub(crate) axis: Vec<Vector3<f64>>,
    pub(crate) prismatic: Vec<bool>,
    pub(crate) parent: Vec<usize>,
    // Precomputed, per frame.
    pub(crate) fr_rot: Vec<Option<Matrix3<f64>>>,
    pub(crate) fr_pos: Vec<Vector3<f64>>,
    pub(crate) fr_body: Vec<usize>,
    // Results of forward kinematics (world).
    pub(crate) rot: Vec<Matrix3<f64>>,
    pub(crate) pos: Vec<Vector3<f64>>,
    pub(crate) axis_w: Vec<Vector3<f64>>,
    pub(crate) frame_rot: Vec<Matrix3<f64>>,
    pub(crate) frame_pos: Vec<Vector3<f64>>,
    // Centroidal quantities about the reference point `ref_point` (the base origin).
    pub(crate) ref_point: Vector3<f64>,
    pub(crate) inertia: Vec<Inertia>,
    pub(crate) composite: Vec<Inertia>,
    pub(crate) com: Vector3<f64>,
    pub(crate) ag: Matrix6xX<f64>,
    // Velocities (at `ref_point`) and subtree momenta, for derivatives.
    pub(crate) vel: Vec<Motion>,
    pub(crate) momentum: Vec<Force>,
}

impl KinematicsData {
    /// Allocates the workspace for `model` once.
    pub fn new(model: &RobotModel) -> Self {
        let nb = model.bodies.len();
        let mut pl_rot = Vec::with_capacity(nb);
        let mut pl_pos = Vec::with_capacity(nb);
        let mut axis = Vec::with_capacity(nb);
        let mut prismatic = Vec::with_capacity(nb);
        let mut parent = Vec::with_capacity(nb);
        for b in &model.bodies {
            pl_rot.push(*b.placement.rotation.to_rotation_matrix().matrix());
            pl_pos.push(b.placement.translation.vector);
            let j = b.joint.map(|j| &model.joints[j]);
            axis.push(j.map_or(Vector3::zeros(), |j| j.axis));
            prismatic.push(j.is_some_and(|j| j.kind == JointKind::Prismatic));
            parent.push(b.parent.unwrap_or(0));
        }
        let fr_rot = model
            .frames
            .iter()
            .map(|f| {
                let r = *f.placement.rotation.to_rotation_matrix().matrix();
                if (r - Matrix3::identity()).abs().max() == 0.0 {
                    None
                } else {
                    Some(r)
                }
            })
            .collect();
        let nf = model.frames.len();
        KinematicsData {
            pl_rot,
            pl_pos,
            axis,
            prismatic,
            parent,
            fr_rot,
            fr_pos: model
                .frames
                .iter()
                .map(|f| f.placement.translation.vector)
                .collect(),
            fr_body: model.frames.iter().map(|f| f.body).collect(),
            rot: vec![Matrix3::identity(); nb],
            pos: vec![Vector3::zeros(); nb],
            axis_w: vec![Vector3::zeros(); nb],
            frame_rot: vec![Matrix3::identity(); nf],
            frame_pos: vec![Vector3::zeros(); nf],
            ref_point: Vector3::zeros(),
            inertia: vec![Inertia::default(); nb],
            composite: vec![Inertia::default(); nb],
            com: Vector3::zeros(),
            ag: Matrix6xX::zeros(model.nv()),
            vel: vec![Motion::default(); nb],
            momentum: vec![Force::default(); nb],
        }
    }

    /// World position of a frame (after forward kinematics).
    pub fn frame_position(&self, frame: usize) -> &Vector3<f64> {
        &self.frame_pos[frame]
    }

    /// World rotation of a frame (after forward kinematics).
    pub fn frame_rotation(&self, frame: usize) -> &Matrix3<f64> {
        &self.frame_rot[frame]
    }

    /// Centre of mass (after [`RobotModel::centroidal_momentum_matrix`]).
    pub fn com(&self) -> &Vector3<f64> {
        &self.com
    }

    /// The centroidal momentum matrix A_G, 6 × nv: linear momentum then angular momentum about
    /// the CoM, world axes (after [`RobotModel::centroidal_momentum_matrix`]).
    pub fn centroidal_momentum_matrix(&self) -> &Matrix6xX<f64> {
        &self.ag
    }
}

impl RobotModel {
    /// Base rotation from the quaternion in `q[3..7]` (x, y, z, w), normalised.
    fn base_rotation(q: &[f64]) -> Matrix3<f64> {
        let quat = Quaternion::new(q[6], q[3], q[4], q[5]);
        *UnitQuaternion::from_quaternion(quat)
            .to_rotation_matrix()
            .matrix()
    }

    /// Poses of every body and frame for configuration `q` (length [`RobotModel::nq`]). The
    /// quaternion is normalised before use.
    ///
    /// # Panics
    /// If `q.len() != self.nq()` or `data` was made for another model.
    pub fn forward_kinematics(&self, data: &mut KinematicsData, q: &[f64]) {
        assert_eq!(q.len(), self.nq(), "configuration length must be nq");
        assert_eq!(
            data.rot.len(),
            self.bodies.len(),
            "workspace made for another model"
        );
        assert_eq!(
            data.frame_pos.len(),
            self.frames.len(),
            "workspace made for another model"
        );
        data.rot[0] = Self::base_rotation(q);
        data.pos[0] = Vector3::new(q[0], q[1], q[2]);
        for b in 1..data.rot.len() {
            let p = data.parent[b];
            let qj = q[6 + b];
            let m = data.rot[p] * data.pl_rot[b];
            let a = m * data.axis[b];
            let origin = data.pos[p] + data.rot[p] * data.pl_pos[b];
            data.axis_w[b] = a;
            if data.prismatic[b] {
                data.rot[b] = m;
                data.pos[b] = origin + a * qj;
            } else {
                data.rot[b] = m * axis_angle(&data.axis[b], qj);
                data.pos[b] = origin;
            }
        }
        for f in 0..data.frame_pos.len() {
            let b = data.fr_body[f];
            data.frame_pos[f] = data.pos[b] + data.rot[b] * data.fr_pos[f];
            data.frame_rot[f] = match &data.fr_rot[f] {
                Some(r) => data.rot[b] * r,
                None => data.rot[b],
            };
        }
    }

    /// The LOCAL_WORLD_ALIGNED Jacobian of `frame` into `out` (6 × nv), after forward kinematics.
    pub fn frame_jacobian(&self, data: &KinematicsData, frame: usize, out: &mut Matrix6xX<f64>) {
        let p = data.frame_pos[frame];
        out.fill(0.0);
        let r0 = &data.rot[0];
        let d = p - data.pos[0];
        for c in 0..3 {
            let e = r0.column(c).into_owned();
            out.fixed_view_mut::<3, 1>(0, c).copy_from(&e);
            out.fixed_view_mut::<3, 1>(0, 3 + c).copy_from(&e.cross(&d));
            out.fixed_view_mut::<3, 1>(3, 3 + c).copy_from(&e);
        }
        let mut b = data.fr_body[frame];
        while b != 0 {
            let a = data.axis_w[b];
            let col = 5 + b;
            if data.prismatic[b] {
                out.fixed_view_mut::<3, 1>(0, col).copy_from(&a);
            } else {
                out.fixed_view_mut::<3, 1>(0, col)
                    .copy_from(&a.cross(&(p - data.pos[b])));
                out.fixed_view_mut::<3, 1>(3, col).copy_from(&a);
            }
            b = data.parent[b];
        }
    }

    /// Centre of mass and centroidal momentum matrix, after forward kinematics. Results are read
    /// with [`KinematicsData::com`] and [`KinematicsData::centroidal_momentum_matrix`].
    pub fn centroidal_momentum_matrix(&self, data: &mut KinematicsData) {
        let r = data.pos[0];
        data.ref_point = r;
        for (b, body) in self.bodies.iter().enumerate() {
            let rot = &data.rot[b];
            let d = data.pos[b] + rot * body.com - r;
            let m = body.mass;
            let inertia = Inertia {
                m,
                h: d * m,
                i: rot * body.inertia * rot.transpose() + crate::spatial::parallel_axis(&d) * m,
            };
            data.inertia[b] = inertia;
            data.composite[b] = inertia;
        }
        for b in (1..data.composite.len()).rev() {
            let p = data.parent[b];
            let c = data.composite[b];
            data.composite[p].add(&c);
        }
        let total = data.composite[0];
        let g_rel = total.h / total.m;
        data.com = r + g_rel;
        // Base columns: a whole-body translation and a whole-body rotation about the base origin.
        let rot0 = data.rot[0];
        let i_g = total.i - crate::spatial::parallel_axis(&g_rel) * total.m;
        let lin_ang = -skew(&g_rel) * rot0 * total.m;
        let ang_ang = i_g * rot0;
        data.ag.fill(0.0);
        data.ag
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(rot0 * total.m));
        data.ag.fixed_view_mut::<3, 3>(0, 3).copy_from(&lin_ang);
        data.ag.fixed_view_mut::<3, 3>(3, 3).copy_from(&ang_ang);
        for b in 1..data.composite.len() {
            let s = joint_motion(data, b, &r);
            let f = data.composite[b].apply(&s);
            let ang = f.ang - g_rel.cross(&f.lin);
            data.ag.fixed_view_mut::<3, 1>(0, 5 + b).copy_from(&f.lin);
            data.ag.fixed_view_mut::<3, 1>(3, 5 + b).copy_from(&ang);
        }
    }
}

/// The unit motion of body `b`'s joint, at reference point `r`, world axes (after FK).
#[inline]
pub(crate) fn joint_motion(data: &KinematicsData, b: usize, r: &Vector3<f64>) -> Motion {
    let a = data.axis_w[b];
    if data.prismatic[b] {
        Motion {
            lin: a,
            ang: Vector3::zeros(),
        }
    } else {
        Motion {
            lin: a.cross(&(r - data.pos[b])),
            ang: a,
        }
    }
}

//! The robot plant: the URDF robot as a rapier3d-f64 reduced-coordinate multibody on a ground
//! plane, driven by joint torques.
//!
//! Why rapier's multibody: it integrates the robot in joint coordinates (no joint drift), like
//! the rigid-body model the controller uses, while contacts come from the engine's solver rather
//! than from anything the controller assumes.
//!
//! Construction: one dynamic rigid body per body of the merged [`RobotModel`] tree (frame = the
//! body frame; mass, CoM and inertia set from the model, colliders massless), one multibody joint
//! per actuated joint (free axis = the URDF axis; the base is the free root). Every URDF collision
//! shape becomes a collider that collides with the environment only (collision groups,
//! [`groups`]; robot self-collision is off: the planner keeps the robot collision-free, and
//! adjacent links overlap by design). Contact frames (the feet) get a ball of the configured
//! radius unless their link already has a sphere. Object contact frames (a gripper that
//! pushes objects) get a ball at the frame that alone touches objects
//! ([`PlantConfig::object_contact_frames`]).
//!
//! Actuation: a joint torque τ is applied as a pure couple τ·axis on the child body and −τ·axis
//! on the parent (a force pair at the joint origin for prismatic joints), which maps to exactly τ
//! on that joint and zero on every other coordinate. Torques are clamped to the URDF effort limit.
//!
//! State read-out: (q, v) in the model's conventions (Pinocchio free flyer), computed from the
//! rigid-body poses and velocities, so it is independent of rapier's internal coordinates.
//! Invariant: `step` advances exactly `config.dt`, in `config.substeps` engine steps.

use locoman_model::nalgebra::{
    Isometry3, Matrix3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3,
};
use locoman_model::{JointKind, RobotModel, Shape};
use rapier3d_f64::prelude::*;

/// Plant settings.
#[derive(Debug, Clone)]
pub struct PlantConfig {
    /// Controller period: one [`RobotPlant::step`] advances this much time (default 1/400 s).
    pub dt: f64,
    /// Engine steps per controller period (default 2).
    pub substeps: usize,
    /// Coulomb friction coefficient between contact frames and the ground (default 0.8).
    pub ground_friction: f64,
    /// Friction of other robot colliders against the ground (default 0.5).
    pub link_friction: f64,
    /// Frames in contact with the ground (feet), in the order contact forces are reported.
    pub contact_frames: Vec<String>,
    /// Radius of the ball added at a contact frame whose link has no sphere (default 0.03 m).
    pub contact_radius: f64,
    /// Gravity in world axes (default (0, 0, −9.81)).
    pub gravity: Vector3<f64>,
    /// Viscous damping on each joint coordinate, N·m·s/rad (default 0).
    pub joint_damping: f64,
    /// Whether joint torques are clamped to the URDF effort limits (default true).
    pub clamp_torques: bool,
    /// The plant's actuators as a fraction of the URDF effort limits (default 1): an actuator
    /// limit disturbance, weaker (or stronger) drives than the controller's model assumes.
    pub effort_scale: f64,
    /// rapier's solver iterations (TGS substeps) per engine step (default 4).
    pub solver_iterations: usize,
    /// Natural frequency of rapier's soft contacts, Hz (default 100; rapier's own is 30). The stiffer
    /// the contact, the less a loaded foot sinks into the ground (at 30 Hz a trotting locobot's
    /// stance feet sink 0.5–2.5 cm, which delays the load transfer at touchdown).
    pub contact_frequency: f64,
    /// Frames that make the plan's object contacts (a gripper pushing a valve's spoke). The
    /// planner models such a contact as the frame's point on the affordance, so each gets a
    /// ball of `object_contact_radius` centred at the frame, and that ball, not the link's own
    /// shapes, is what touches objects: the gripper's 6 × 8 × 4 cm URDF box reaches up to 4 cm
    /// past the frame sideways, and pushing a spoke with it put the wheel 0.3 rad ahead of the
    /// plan. Objects' contact surfaces sit that radius inside the affordance
    /// ([`crate::task_objects`]), so the ball touches when the frame is where the plan puts it.
    /// Frames that are also ground contact frames keep their ground ball and are not changed.
    pub object_contact_frames: Vec<String>,
    /// Radius of the object contact balls, m (default 0.01).
    pub object_contact_radius: f64,
}

/// Collision groups of the plant's colliders (memberships; what meets what is in each
/// builder): why they are split is that articulated objects must not touch the ground they
/// stand on, planar ones must, and an object contact frame's link meets objects only through
/// its contact ball.
pub(crate) mod groups {
    use rapier3d_f64::prelude::{Group, InteractionGroups};
    pub const ROBOT: Group = Group::GROUP_1;
    pub const GROUND: Group = Group::GROUP_2;
    pub const PLANAR: Group = Group::GROUP_3;
    pub const ARTICULATED: Group = Group::GROUP_4;
    pub const CONTACT_BALL: Group = Group::GROUP_5;

    /// Robot links: the ground and every object.
    pub fn robot() -> InteractionGroups {
        InteractionGroups::new(ROBOT, GROUND.union(PLANAR).union(ARTICULATED))
    }
    /// The link of an object contact frame: the ground only (objects meet its ball).
    pub fn object_contact_link() -> InteractionGroups {
        InteractionGroups::new(ROBOT, GROUND)
    }
    /// An object contact ball: objects only.
    pub fn contact_ball() -> InteractionGroups {
        InteractionGroups::new(CONTACT_BALL, PLANAR.union(ARTICULATED))
    }
    /// The ground: the robot and the planar objects resting on it.
    pub fn ground() -> InteractionGroups {
        InteractionGroups::new(GROUND, ROBOT.union(PLANAR))
    }
    /// A planar object: the robot, its contact balls and the ground.
    pub fn planar() -> InteractionGroups {
        InteractionGroups::new(PLANAR, ROBOT.union(GROUND).union(CONTACT_BALL))
    }
    /// An articulated object (door, valve): the robot and its contact balls.
    pub fn articulated() -> InteractionGroups {
        InteractionGroups::new(ARTICULATED, ROBOT.union(CONTACT_BALL))
    }
}

impl Default for PlantConfig {
    fn default() -> Self {
        PlantConfig {
            dt: 1.0 / 400.0,
            substeps: 2,
            ground_friction: 0.8,
            link_friction: 0.5,
            contact_frames: Vec::new(),
            contact_radius: 0.03,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            joint_damping: 0.0,
            clamp_torques: true,
            effort_scale: 1.0,
            solver_iterations: 4,
            contact_frequency: 100.0,
            object_contact_frames: Vec::new(),
            object_contact_radius: 0.01,
        }
    }
}

/// Why a plant could not be built or driven.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PlantError {
    #[error("contact frame \"{0}\" is not a frame of the robot")]
    UnknownFrame(String),
    #[error("{what} has length {got}, expected {expected}")]
    Dimension {
        what: &'static str,
        got: usize,
        expected: usize,
    },
    #[error("body \"{0}\" has zero mass; rapier multibody links need positive mass")]
    MasslessBody(String),
    #[error("invalid plant setting: {0}")]
    Setting(String),
    #[error("rapier refused the multibody joint of \"{0}\"")]
    Joint(String),
}

/// A push on the base: a world force applied at the base origin during a time window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    pub force: Vector3<f64>,
    pub start: f64,
    pub duration: f64,
}

/// The simulated robot on flat ground.
pub struct RobotPlant {
    config: PlantConfig,
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    pub(crate) bodies: RigidBodySet,
    pub(crate) colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    pub(crate) multibody_joints: MultibodyJointSet,
    ccd: CCDSolver,
    ground: ColliderHandle,
    /// Rigid body of each model body.
    handles: Vec<RigidBodyHandle>,
    /// Per contact frame: its colliders.
    contact_colliders: Vec<Vec<ColliderHandle>>,
    contact_forces: Vec<Vector3<f64>>,
    /// Friction (tangential) part of `contact_forces`, same order and averaging.
    friction_forces: Vec<Vector3<f64>>,
    /// Linear velocity of each rigid body at the start of the engine step, keyed by handle:
    /// rapier picks the friction basis from it, so the read-out must too.
    pre_step_linvel: Vec<(RigidBodyHandle, Vector3<f64>)>,
    /// Warm-start impulses (normal, tangent) of each ground contact point at the start of the
    /// engine step, keyed by (robot collider, manifold, point): rapier's reported impulse
    /// includes them, the impulse actually applied does not.
    pre_step_warmstart: Vec<(ContactPointKey, f64, [f64; 2])>,
    // Model data copied for read-out and actuation.
    parent: Vec<usize>,
    joint_rot: Vec<Matrix3<f64>>,
    joint_pos: Vec<Vector3<f64>>,
    axis: Vec<Vector3<f64>>,
    kind: Vec<JointKind>,
    effort: Vec<f64>,
    torques: Vec<f64>,
    pushes: Vec<Push>,
    last_q: Vec<f64>,
    time: f64,
    pub(crate) objects: Vec<crate::objects::HingedDoor>,
    /// Per object contact frame (config order): its ball (`None` for a ground contact frame).
    object_contact_balls: Vec<Option<ColliderHandle>>,
    /// Object colliders with contact pads: the pads are one-sided and touch only while
    /// enabled ([`ContactHooks`]).
    pub(crate) pads: Vec<PadSet>,
    pub(crate) boxes: Vec<RigidBodyHandle>,
    /// Planar objects under the task's smooth ground friction ([`crate::objects::SmoothGround`]).
    pub(crate) smooth_grounds: Vec<crate::objects::SmoothGround>,
    /// Collision shapes that could not be represented (meshes), as (link, kind).
    pub skipped_shapes: Vec<(String, &'static str)>,
}

/// The contact pads of one object collider: every sub-shape from `first` on is a pad, named
/// by its affordance (`names[k]` is sub-shape `first + k`), touching only while `enabled[k]`.
#[derive(Debug, Clone)]
pub(crate) struct PadSet {
    pub collider: ColliderHandle,
    pub first: u32,
    pub names: Vec<String>,
    pub enabled: Vec<bool>,
}

/// Contact pads touch only while enabled ([`RobotPlant::set_contact_surfaces`]: in playback,
/// while the plan is in contact with that affordance), and are one-sided, like a one-way
/// platform: a pad pushes only along its outward
/// normal (the pad's local +z). Why: a pad is the stand-in for an affordance the planner
/// models as a point with a normal and nothing behind it, and its plans reach the point from
/// any side — on the valve, the gripper comes down onto a spoke whose face looks down through
/// where the spoke's body would be. A contact whose normal is more than 60° off the pad's is
/// dropped and, as for rapier's one-way platforms, stays dropped until the bodies separate,
/// so an end effector that entered from behind passes through.
///
/// A contact ball meets such an object only through its pads, not its own shapes: a pad's
/// face lies the ball's radius inside its affordance, so the ball touches it when the frame
/// is where the plan puts the contact; when the affordance lies on a face of one of the
/// object's shapes (a door's front, a box's side) the shape is in front of the pad, and the
/// ball touching it made contact one radius early — the searched door plan's door ran 0.2 rad
/// ahead of the plan.
///
/// The same hook zeroes the engine's friction between the ground and a planar object that
/// carries the task's smooth ground law ([`crate::objects::SmoothGround`]), which the plant
/// applies as a force instead.
struct ContactHooks<'a> {
    pads: &'a [PadSet],
    balls: &'a [Option<ColliderHandle>],
    ground: ColliderHandle,
    smooth: &'a [crate::objects::SmoothGround],
}

impl PhysicsHooks for ContactHooks<'_> {
    fn modify_solver_contacts(&self, ctx: &mut ContactModificationContext) {
        let (c1, c2) = (ctx.collider1, ctx.collider2);
        let smooth = |c: ColliderHandle| self.smooth.iter().any(|g| g.collider == c);
        if (c1 == self.ground && smooth(c2)) || (c2 == self.ground && smooth(c1)) {
            for c in ctx.solver_contacts.iter_mut() {
                c.friction = 0.0;
            }
            return;
        }
        const UNKNOWN: u32 = 0;
        const ALLOWED: u32 = 1;
        const FORBIDDEN: u32 = 2;
        // Whether (collider, sub-shape) is a pad, and if so whether it is enabled.
        let pad_of = |c: ColliderHandle, sub: u32| {
            self.pads
                .iter()
                .find(|p| p.collider == c && sub >= p.first)
                .map(|p| p.enabled.get((sub - p.first) as usize) == Some(&true))
        };
        // The contact normal out of the pad, in the pad's own frame.
        let (normal, enabled) = if let Some(on) = pad_of(ctx.collider1, ctx.manifold.subshape1) {
            (ctx.manifold.local_n1, on)
        } else if let Some(on) = pad_of(ctx.collider2, ctx.manifold.subshape2) {
            (ctx.manifold.local_n2, on)
        } else {
            // A contact ball against a non-pad shape of an object with pads: dropped.
            let has_pads = |c: ColliderHandle| self.pads.iter().any(|p| p.collider == c);
            let is_ball = |c: ColliderHandle| self.balls.contains(&Some(c));
            if (has_pads(ctx.collider1) && is_ball(ctx.collider2))
                || (has_pads(ctx.collider2) && is_ball(ctx.collider1))
            {
                ctx.solver_contacts.clear();
            }
            return;
        };
        if !enabled {
            ctx.solver_contacts.clear();
            *ctx.user_data = UNKNOWN;
            return;
        }
        let ok = normal.z >= 0.5;
        match *ctx.user_data {
            UNKNOWN if ok => *ctx.user_data = ALLOWED,
            UNKNOWN => {
                ctx.solver_contacts.clear();
                // A zero normal (touching at a point) says nothing yet.
                if normal.norm_squared() > 0.1 {
                    *ctx.user_data = FORBIDDEN;
                }
            }
            FORBIDDEN => {
                if ok && ctx.solver_contacts.iter().all(|c| c.dist > 0.0) {
                    *ctx.user_data = ALLOWED;
                } else {
                    ctx.solver_contacts.clear();
                }
            }
            _ => {
                if ctx.solver_contacts.is_empty() {
                    *ctx.user_data = UNKNOWN;
                }
            }
        }
    }
}

/// A ground contact point: (robot collider, manifold index, point index).
type ContactPointKey = (ColliderHandle, usize, usize);

/// rapier 0.30's friction basis for a contact (`compute_tangent_contact_directions`): with
/// `dir = −normal`, the first tangent is the tangential part of the bodies' relative linear
/// velocity (body1 − body2) at the start of the step, or a fixed orthonormal vector of `dir`
/// when that is below 1e-4 m/s; the second is `dir × t1`. rapier stores friction impulses in
/// this basis without the basis itself, so the read-out recomputes it.
fn friction_basis(normal: &Vector3<f64>, relative_linvel: &Vector3<f64>) -> [Vector3<f64>; 2] {
    let dir = -normal;
    let tangential = relative_linvel - dir * dir.dot(relative_linvel);
    let norm = tangential.norm();
    let t1 = if norm < 1.0e-4 {
        // rapier's `SimdBasis::orthonormal_vector` (Pixar's branchless basis, second vector).
        let sign = 1.0f64.copysign(dir.z);
        let a = -1.0 / (sign + dir.z);
        let b = dir.x * dir.y * a;
        Vector3::new(b, sign + dir.y * dir.y * a, -dir.y)
    } else {
        tangential / norm
    };
    [t1, dir.cross(&t1)]
}

/// The rotation taking the x axis onto `axis` (rapier's free revolute/prismatic axis is local x).
fn x_to(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        // axis = −x: any half turn about an axis orthogonal to x.
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    })
}

fn shape_collider(shape: &Shape) -> Option<(ColliderBuilder, Isometry3<f64>)> {
    let upright = Isometry3::identity();
    // rapier cylinders lie along y; URDF cylinders along z.
    let z_to_y = Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2);
    match shape {
        Shape::Box { size } => Some((
            ColliderBuilder::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0),
            upright,
        )),
        Shape::Sphere { radius } => Some((ColliderBuilder::ball(*radius), upright)),
        Shape::Cylinder { radius, length } => {
            Some((ColliderBuilder::cylinder(length / 2.0, *radius), z_to_y))
        }
        Shape::Capsule { radius, length } => {
            Some((ColliderBuilder::capsule_z(length / 2.0, *radius), upright))
        }
        Shape::Mesh { .. } => None,
    }
}

impl RobotPlant {
    /// Builds the plant with the robot at configuration `q0` and at rest.
    pub fn new(model: &RobotModel, q0: &[f64], config: PlantConfig) -> Result<Self, PlantError> {
        if !(config.dt > 0.0 && config.dt.is_finite()) || config.substeps == 0 {
            return Err(PlantError::Setting(format!(
                "dt {} must be positive and substeps {} at least 1",
                config.dt, config.substeps
            )));
        }
        let scale_ok = config.effort_scale >= 0.0 && config.effort_scale.is_finite();
        let frequency_ok = config.contact_frequency > 0.0 && config.contact_frequency.is_finite();
        let radius_ok =
            config.object_contact_radius > 0.0 && config.object_contact_radius.is_finite();
        if !scale_ok || !frequency_ok || !radius_ok {
            return Err(PlantError::Setting(format!(
                "effort scale {} must be non-negative, contact frequency {} Hz and object \
                 contact radius {} m positive",
                config.effort_scale, config.contact_frequency, config.object_contact_radius
            )));
        }
        if q0.len() != model.nq() {
            return Err(PlantError::Dimension {
                what: "q0",
                got: q0.len(),
                expected: model.nq(),
            });
        }
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut multibody_joints = MultibodyJointSet::new();
        let robot_groups = groups::robot();
        let env_groups = groups::ground();
        // Links of object contact frames (not also ground contacts): their ball touches objects.
        let mut object_contact_links = Vec::new();
        for name in &config.object_contact_frames {
            let f = model
                .frame_id(name)
                .ok_or_else(|| PlantError::UnknownFrame(name.clone()))?;
            if !config.contact_frames.contains(name) {
                object_contact_links.push(model.frames[f].body);
            }
        }

        // Bodies start where rapier's joint coordinates (all zero) put them: q0's base pose with
        // every joint at 0; `set_state(q0)` below then moves the joints.
        let mut q_zero = model.neutral();
        q_zero[..7].copy_from_slice(&q0[..7]);
        let mut kin = locoman_model::KinematicsData::new(model);
        model.forward_kinematics(&mut kin, &q_zero);
        let body_pose = |b: usize| -> Isometry3<f64> {
            let link = &model.bodies[b].link;
            let f = model.frame_id(link).expect("every body's link is a frame");
            let r =
                locoman_model::nalgebra::Rotation3::from_matrix_unchecked(*kin.frame_rotation(f));
            Isometry3::from_parts(
                Translation3::from(*kin.frame_position(f)),
                UnitQuaternion::from_rotation_matrix(&r),
            )
        };

        let mut handles = Vec::with_capacity(model.bodies.len());
        for (b, body) in model.bodies.iter().enumerate() {
            if body.mass <= 0.0 {
                return Err(PlantError::MasslessBody(body.link.clone()));
            }
            let mprops = MassProperties::with_inertia_matrix(
                Point3::from(body.com),
                body.mass,
                body.inertia,
            );
            let rb = RigidBodyBuilder::dynamic()
                .pose(body_pose(b))
                .additional_mass_properties(mprops)
                .can_sleep(false)
                .build();
            handles.push(bodies.insert(rb));
        }

        // Colliders of every link, placed in their body's frame.
        let mut skipped_shapes = Vec::new();
        let mut link_colliders: Vec<Vec<(ColliderHandle, bool)>> =
            vec![Vec::new(); model.links.len()];
        for (li, link) in model.links.iter().enumerate() {
            let frame = &model.frames[link.frame];
            for geom in &link.collisions {
                let Some((builder, fix)) = shape_collider(&geom.shape) else {
                    skipped_shapes.push((link.name.clone(), geom.shape.kind()));
                    continue;
                };
                let pose = frame.placement * geom.origin * fix;
                let groups = if object_contact_links.contains(&frame.body) {
                    groups::object_contact_link()
                } else {
                    robot_groups
                };
                let c = builder
                    .position(pose)
                    .density(0.0)
                    .friction(config.link_friction)
                    .collision_groups(groups)
                    .build();
                let h = colliders.insert_with_parent(c, handles[frame.body], &mut bodies);
                let is_sphere = matches!(geom.shape, Shape::Sphere { .. });
                link_colliders[li].push((h, is_sphere));
            }
        }
        let mut contact_colliders = Vec::with_capacity(config.contact_frames.len());
        for name in &config.contact_frames {
            let f = model
                .frame_id(name)
                .ok_or_else(|| PlantError::UnknownFrame(name.clone()))?;
            let frame = &model.frames[f];
            let link = model.links.iter().position(|l| l.frame == f);
            let spheres: Vec<ColliderHandle> = link
                .map(|l| {
                    link_colliders[l]
                        .iter()
                        .filter(|(_, s)| *s)
                        .map(|(h, _)| *h)
                        .collect()
                })
                .unwrap_or_default();
            let handles_here = if spheres.is_empty() {
                let c = ColliderBuilder::ball(config.contact_radius)
                    .position(frame.placement)
                    .density(0.0)
                    .collision_groups(robot_groups)
                    .build();
                vec![colliders.insert_with_parent(c, handles[frame.body], &mut bodies)]
            } else {
                spheres
            };
            for h in &handles_here {
                colliders[*h].set_friction(config.ground_friction);
                colliders[*h].set_friction_combine_rule(CoefficientCombineRule::Min);
            }
            contact_colliders.push(handles_here);
        }

        let mut object_contact_balls = Vec::with_capacity(config.object_contact_frames.len());
        for name in &config.object_contact_frames {
            if config.contact_frames.contains(name) {
                object_contact_balls.push(None);
                continue;
            }
            let frame = &model.frames[model.frame_id(name).expect("checked above")];
            // Friction combined by the minimum: the object's surface friction governs.
            let c = ColliderBuilder::ball(config.object_contact_radius)
                .position(frame.placement)
                .density(0.0)
                .friction(1.0)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .collision_groups(groups::contact_ball())
                .build();
            object_contact_balls.push(Some(colliders.insert_with_parent(
                c,
                handles[frame.body],
                &mut bodies,
            )));
        }

        // The ground: a fixed half-space z ≤ 0.
        let ground_body = bodies.insert(RigidBodyBuilder::fixed().build());
        let ground = colliders.insert_with_parent(
            ColliderBuilder::halfspace(Vector3::z_axis())
                .friction(config.ground_friction.max(config.link_friction))
                .friction_combine_rule(CoefficientCombineRule::Min)
                .collision_groups(env_groups)
                .build(),
            ground_body,
            &mut bodies,
        );

        // Joints: frame1 in the parent body = placement · (x → axis), frame2 in the child = (x → axis).
        for (k, joint) in model.joints.iter().enumerate() {
            let b = joint.body;
            let body = &model.bodies[b];
            let parent = body.parent.expect("a joint's body has a parent");
            let align = Isometry3::from_parts(Translation3::identity(), x_to(&joint.axis));
            let mask = match joint.kind {
                JointKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
                JointKind::Revolute | JointKind::Continuous => JointAxesMask::LOCKED_REVOLUTE_AXES,
            };
            let data = GenericJointBuilder::new(mask)
                .local_frame1(body.placement * align)
                .local_frame2(align)
                .build();
            multibody_joints
                .insert(handles[parent], handles[b], data, true)
                .ok_or_else(|| PlantError::Joint(model.joints[k].name.clone()))?;
        }

        let nb = model.bodies.len();
        let mut plant = RobotPlant {
            pipeline: PhysicsPipeline::new(),
            params: IntegrationParameters {
                dt: config.dt / config.substeps as f64,
                num_solver_iterations: config.solver_iterations.max(1),
                contact_natural_frequency: config.contact_frequency,
                ..IntegrationParameters::default()
            },
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints,
            ccd: CCDSolver::new(),
            ground,
            handles,
            contact_forces: vec![Vector3::zeros(); contact_colliders.len()],
            friction_forces: vec![Vector3::zeros(); contact_colliders.len()],
            pre_step_linvel: Vec::new(),
            pre_step_warmstart: Vec::new(),
            contact_colliders,
            parent: model.bodies.iter().map(|b| b.parent.unwrap_or(0)).collect(),
            joint_rot: model
                .bodies
                .iter()
                .map(|b| *b.placement.rotation.to_rotation_matrix().matrix())
                .collect(),
            joint_pos: model
                .bodies
                .iter()
                .map(|b| b.placement.translation.vector)
                .collect(),
            axis: (0..nb)
                .map(|b| {
                    model.bodies[b]
                        .joint
                        .map_or(Vector3::zeros(), |j| model.joints[j].axis)
                })
                .collect(),
            kind: model.joints.iter().map(|j| j.kind).collect(),
            effort: model.joints.iter().map(|j| j.limits.effort).collect(),
            torques: vec![0.0; model.joints.len()],
            pushes: Vec::new(),
            last_q: q0.to_vec(),
            time: 0.0,
            objects: Vec::new(),
            object_contact_balls,
            pads: Vec::new(),
            boxes: Vec::new(),
            smooth_grounds: Vec::new(),
            skipped_shapes,
            config,
        };
        plant.set_state(q0, &vec![0.0; model.nv()])?;
        Ok(plant)
    }

    /// Simulated time since construction.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The settings the plant was built with.
    pub fn config(&self) -> &PlantConfig {
        &self.config
    }

    /// Puts the robot in state (q, v) (model conventions).
    pub fn set_state(&mut self, q: &[f64], v: &[f64]) -> Result<(), PlantError> {
        let nq = 7 + self.kind.len();
        let nv = 6 + self.kind.len();
        if q.len() != nq {
            return Err(PlantError::Dimension {
                what: "q",
                got: q.len(),
                expected: nq,
            });
        }
        if v.len() != nv {
            return Err(PlantError::Dimension {
                what: "v",
                got: v.len(),
                expected: nv,
            });
        }
        // Joint displacements relative to the current joint coordinates (read before moving).
        let mut current_q = vec![0.0; nq];
        let mut current_v = vec![0.0; nv];
        self.read_state(&mut current_q, &mut current_v, false);
        let rot = UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]));
        let base = Isometry3::from_parts(Translation3::new(q[0], q[1], q[2]), rot);
        self.bodies[self.handles[0]].set_position(base, true);
        let mut disp = vec![0.0; nv];
        for k in 0..self.kind.len() {
            disp[6 + k] = q[7 + k] - current_q[7 + k];
        }
        let damping = self.config.joint_damping;
        let handles = self.handles.clone();
        let (bodies, mb_set) = (&mut self.bodies, &mut self.multibody_joints);
        let link = *mb_set.rigid_body_link(handles[0]).expect("root");
        let mb = mb_set.get_multibody_mut(link.multibody).expect("multibody");
        mb.apply_displacements(&disp);
        mb.forward_kinematics(bodies, true);
        mb.update_rigid_bodies(bodies, true);
        {
            let d = mb.damping_mut();
            d.fill(damping);
            d.fixed_rows_mut::<6>(0).fill(0.0);
        }
        // Generalised velocity: root = (CoM linear velocity, angular velocity), world; then joints.
        let rb0 = &bodies[handles[0]];
        let r = rot.to_rotation_matrix();
        let w = r * Vector3::new(v[3], v[4], v[5]);
        let v_origin = r * Vector3::new(v[0], v[1], v[2]);
        let com = rb0.center_of_mass().coords;
        let v_com = v_origin + w.cross(&(com - base.translation.vector));
        let mut gv = mb.generalized_velocity_mut();
        gv.fixed_rows_mut::<3>(0).copy_from(&v_com);
        gv.fixed_rows_mut::<3>(3).copy_from(&w);
        for k in 0..self.kind.len() {
            gv[6 + k] = v[6 + k];
        }
        // Propagate the velocities to the rigid bodies through one kinematic pass.
        self.sync_body_velocities(v);
        self.last_q.copy_from_slice(q);
        Ok(())
    }

    /// Writes rigid-body velocities consistent with the generalised velocity `v` so that read-out
    /// right after `set_state` returns `v`.
    fn sync_body_velocities(&mut self, v: &[f64]) {
        let nb = self.handles.len();
        let mut lin = vec![Vector3::zeros(); nb]; // velocity of each body origin
        let mut ang = vec![Vector3::zeros(); nb];
        let rb0 = &self.bodies[self.handles[0]];
        let r0 = rb0.position().rotation;
        lin[0] = r0 * Vector3::new(v[0], v[1], v[2]);
        ang[0] = r0 * Vector3::new(v[3], v[4], v[5]);
        for b in 1..nb {
            let p = self.parent[b];
            let pp = *self.bodies[self.handles[p]].position();
            let pb = *self.bodies[self.handles[b]].position();
            let a = pb.rotation * self.axis[b];
            let d = pb.translation.vector - pp.translation.vector;
            let qd = v[5 + b];
            let (dl, da) = match self.kind[b - 1] {
                JointKind::Prismatic => (a * qd, Vector3::zeros()),
                _ => (Vector3::zeros(), a * qd),
            };
            lin[b] = lin[p] + ang[p].cross(&d) + dl;
            ang[b] = ang[p] + da;
        }
        for b in 0..nb {
            let rb = &mut self.bodies[self.handles[b]];
            let com = rb.center_of_mass().coords;
            let origin = rb.position().translation.vector;
            let vc = lin[b] + ang[b].cross(&(com - origin));
            rb.set_linvel(vc, true);
            rb.set_angvel(ang[b], true);
        }
    }

    /// Joint torques to apply from now on (model joint order), clamped to effort limits if
    /// configured.
    pub fn set_joint_torques(&mut self, tau: &[f64]) -> Result<(), PlantError> {
        if tau.len() != self.torques.len() {
            return Err(PlantError::Dimension {
                what: "joint torques",
                got: tau.len(),
                expected: self.torques.len(),
            });
        }
        for (k, t) in tau.iter().enumerate() {
            let lim = self.effort[k] * self.config.effort_scale;
            self.torques[k] = if self.config.clamp_torques && lim > 0.0 {
                t.clamp(-lim, lim)
            } else {
                *t
            };
        }
        Ok(())
    }

    /// The torques currently applied (after clamping).
    pub fn joint_torques(&self) -> &[f64] {
        &self.torques
    }

    /// Schedules a push on the base.
    pub fn add_push(&mut self, push: Push) {
        self.pushes.push(push);
    }

    fn apply_forces(&mut self, t: f64) {
        for h in &self.handles {
            let rb = &mut self.bodies[*h];
            rb.reset_forces(true);
            rb.reset_torques(true);
        }
        for b in 1..self.handles.len() {
            let k = b - 1;
            let tau = self.torques[k];
            if tau == 0.0 {
                continue;
            }
            let p = self.parent[b];
            let pose = *self.bodies[self.handles[b]].position();
            let a = pose.rotation * self.axis[b];
            match self.kind[k] {
                JointKind::Prismatic => {
                    let at = Point3::from(pose.translation.vector);
                    self.bodies[self.handles[b]].add_force_at_point(a * tau, at, true);
                    self.bodies[self.handles[p]].add_force_at_point(-a * tau, at, true);
                }
                _ => {
                    self.bodies[self.handles[b]].add_torque(a * tau, true);
                    self.bodies[self.handles[p]].add_torque(-a * tau, true);
                }
            }
        }
        for door in &mut self.objects {
            door.apply_spring(&mut self.bodies);
        }
        for g in &self.smooth_grounds {
            g.apply(&mut self.bodies);
        }
        let base = self.handles[0];
        for push in &self.pushes {
            if t >= push.start && t < push.start + push.duration {
                let at = Point3::from(self.bodies[base].position().translation.vector);
                self.bodies[base].add_force_at_point(push.force, at, true);
            }
        }
    }

    /// Advances the simulation by one controller period.
    pub fn step(&mut self) {
        let h = self.params.dt;
        for f in self
            .contact_forces
            .iter_mut()
            .chain(self.friction_forces.iter_mut())
        {
            *f = Vector3::zeros();
        }
        for _ in 0..self.config.substeps {
            let t = self.time;
            self.apply_forces(t);
            self.pre_step_linvel.clear();
            for (h, b) in self.bodies.iter() {
                if b.is_dynamic() {
                    let v = self.engine_linvel(h).unwrap_or(*b.linvel());
                    self.pre_step_linvel.push((h, v));
                }
            }
            self.record_warmstart();
            self.pipeline.step(
                &self.config.gravity,
                &self.params,
                &mut self.islands,
                &mut self.broad_phase,
                &mut self.narrow_phase,
                &mut self.bodies,
                &mut self.colliders,
                &mut self.impulse_joints,
                &mut self.multibody_joints,
                &mut self.ccd,
                &ContactHooks {
                    pads: &self.pads,
                    balls: &self.object_contact_balls,
                    ground: self.ground,
                    smooth: &self.smooth_grounds,
                },
                &(),
            );
            self.time += h;
            self.accumulate_contact_forces(h);
        }
        let n = self.config.substeps as f64;
        for f in self
            .contact_forces
            .iter_mut()
            .chain(self.friction_forces.iter_mut())
        {
            *f /= n;
        }
    }

    fn pre_step_velocity(&self, body: Option<RigidBodyHandle>) -> Vector3<f64> {
        body.and_then(|h| {
            self.pre_step_linvel
                .iter()
                .find(|(k, _)| *k == h)
                .map(|(_, v)| *v)
        })
        .unwrap_or_else(Vector3::zeros)
    }

    /// The centre-of-mass velocity rapier will give a multibody link's rigid body when the next
    /// step builds its contact constraints: from the multibody's generalized velocities (the
    /// rigid body's own `linvel` is refreshed only inside the solver, a substep behind).
    fn engine_linvel(&self, h: RigidBodyHandle) -> Option<Vector3<f64>> {
        self.engine_velocity(h).map(|(lin, _)| lin)
    }

    /// A multibody link's centre-of-mass linear and angular velocity from the multibody's
    /// generalized velocities (see [`Self::engine_linvel`]).
    fn engine_velocity(&self, h: RigidBodyHandle) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let link = self.multibody_joints.rigid_body_link(h)?;
        let mb = self.multibody_joints.get_multibody(link.multibody)?;
        let (jac, gv) = (mb.body_jacobian(link.id), mb.generalized_velocity());
        // Before the multibody's first forward-kinematics pass its Jacobians are not sized.
        if jac.ncols() != gv.len() {
            return None;
        }
        let v = jac * gv;
        Some((
            Vector3::new(v[0], v[1], v[2]),
            Vector3::new(v[3], v[4], v[5]),
        ))
    }

    /// Whether object contact frame `i` (in [`PlantConfig::object_contact_frames`] order)
    /// touches an object after the last step: its ball has an active contact. A frame that is
    /// also a ground contact frame has no ball and reads false.
    pub fn object_contact(&self, i: usize) -> bool {
        let Some(Some(ball)) = self.object_contact_balls.get(i) else {
            return false;
        };
        // Solver contacts, not `has_any_active_contact`: that is set before the contact
        // hooks, which may have dropped them (a pad touched from behind).
        self.narrow_phase.contact_pairs_with(*ball).any(|pair| {
            pair.manifolds
                .iter()
                .any(|m| !m.data.solver_contacts.is_empty())
        })
    }

    /// Enables the contact pads of the affordances `active` names (catalog names, as a plan's
    /// `object_contacts`) and disables every other pad.
    pub fn set_contact_surfaces(&mut self, active: &[&str]) {
        for set in &mut self.pads {
            for (name, on) in set.names.iter().zip(set.enabled.iter_mut()) {
                *on = active.contains(&name.as_str());
            }
        }
    }

    /// Records the warm-start impulses the next engine step will start its contacts from.
    fn record_warmstart(&mut self) {
        self.pre_step_warmstart.clear();
        for pair in self.narrow_phase.contact_pairs_with(self.ground) {
            let other = if pair.collider1 == self.ground {
                pair.collider2
            } else {
                pair.collider1
            };
            for (m, manifold) in pair.manifolds.iter().enumerate() {
                for (k, p) in manifold.points.iter().enumerate() {
                    let t = p.data.warmstart_tangent_impulse;
                    self.pre_step_warmstart.push((
                        (other, m, k),
                        p.data.warmstart_impulse,
                        [t[0], t[1]],
                    ));
                }
            }
        }
    }

    /// The warm start a contact point started the last engine step from (zero for a new one).
    fn warmstart_of(&self, key: ContactPointKey) -> (f64, [f64; 2]) {
        self.pre_step_warmstart
            .iter()
            .find(|(k, _, _)| *k == key)
            .map_or((0.0, [0.0; 2]), |(_, n, t)| (*n, *t))
    }

    fn accumulate_contact_forces(&mut self, h: f64) {
        for pair in self.narrow_phase.contact_pairs_with(self.ground) {
            let other = if pair.collider1 == self.ground {
                pair.collider2
            } else {
                pair.collider1
            };
            let Some(i) = self
                .contact_colliders
                .iter()
                .position(|cs| cs.contains(&other))
            else {
                continue;
            };
            // The manifold normal points from collider1 to collider2; the force on the robot
            // collider is along the normal pointing into it.
            let sign = if pair.collider1 == self.ground {
                1.0
            } else {
                -1.0
            };
            for (mi, m) in pair.manifolds.iter().enumerate() {
                let n = m.data.normal * sign;
                let tangents = friction_basis(
                    &m.data.normal,
                    &(self.pre_step_velocity(m.data.rigid_body1)
                        - self.pre_step_velocity(m.data.rigid_body2)),
                );
                for (pi, p) in m.points.iter().enumerate() {
                    // rapier 0.30 reports `impulse` (and `tangent_impulse`) as the warm start
                    // the step began from plus every solver substep's impulse; only the latter
                    // act on the bodies. The warm start is the previous step's last-substep
                    // impulse, recorded before the step. Friction impulses act on collider1
                    // along the basis (and oppositely on collider2).
                    let (w_n, w_t) = self.warmstart_of((other, mi, pi));
                    let dt = [
                        p.data.tangent_impulse[0] - w_t[0],
                        p.data.tangent_impulse[1] - w_t[1],
                    ];
                    let on_first = tangents[0] * dt[0] + tangents[1] * dt[1];
                    self.friction_forces[i] -= on_first * (sign / h);
                    let impulse = p.data.impulse - w_n;
                    self.contact_forces[i] += n * (impulse / h) - on_first * (sign / h);
                }
            }
        }
    }

    /// Ground reaction force on each contact frame (world axes, averaged over the last period),
    /// in the order of [`PlantConfig::contact_frames`]: normal plus friction impulses of the
    /// contact solver.
    pub fn contact_forces(&self) -> &[Vector3<f64>] {
        &self.contact_forces
    }

    /// The friction (tangential) part of [`Self::contact_forces`].
    pub fn friction_forces(&self) -> &[Vector3<f64>] {
        &self.friction_forces
    }

    /// Reads the state (q, v) in the model's conventions.
    pub fn state(&mut self, q: &mut [f64], v: &mut [f64]) {
        self.read_state(q, v, true);
    }

    fn read_state(&mut self, q: &mut [f64], v: &mut [f64], unwrap: bool) {
        let nb = self.handles.len();
        let rb0 = &self.bodies[self.handles[0]];
        let pose0 = *rb0.position();
        let r0 = pose0.rotation.to_rotation_matrix();
        q[..3].copy_from_slice(pose0.translation.vector.as_slice());
        let quat = pose0.rotation;
        q[3] = quat.i;
        q[4] = quat.j;
        q[5] = quat.k;
        q[6] = quat.w;
        let w0 = *rb0.angvel();
        let v0 = rb0.linvel() + w0.cross(&(pose0.translation.vector - rb0.center_of_mass().coords));
        let rt = r0.transpose();
        v[..3].copy_from_slice((rt * v0).as_slice());
        v[3..6].copy_from_slice((rt * w0).as_slice());
        for b in 1..nb {
            let k = b - 1;
            let parent = &self.bodies[self.handles[self.parent[b]]];
            let child = &self.bodies[self.handles[b]];
            let pp = parent.position();
            let pc = child.position();
            let frame_rot = pp.rotation.to_rotation_matrix().matrix() * self.joint_rot[b];
            let a = pc.rotation * self.axis[b];
            match self.kind[k] {
                JointKind::Prismatic => {
                    let origin = pp.translation.vector + pp.rotation * self.joint_pos[b];
                    q[7 + k] = a.dot(&(pc.translation.vector - origin));
                    let vel = |rb: &RigidBody, x: &Vector3<f64>| {
                        rb.linvel() + rb.angvel().cross(&(x - rb.center_of_mass().coords))
                    };
                    let x = pc.translation.vector;
                    v[6 + k] = a.dot(&(vel(child, &x) - vel(parent, &x)));
                }
                _ => {
                    let rel = frame_rot.transpose() * pc.rotation.to_rotation_matrix().matrix();
                    let rq = UnitQuaternion::from_matrix(&rel);
                    let s = Vector3::new(rq.i, rq.j, rq.k).dot(&self.axis[b]);
                    let mut angle = 2.0 * s.atan2(rq.w);
                    if angle > std::f64::consts::PI {
                        angle -= 2.0 * std::f64::consts::PI;
                    } else if angle <= -std::f64::consts::PI {
                        angle += 2.0 * std::f64::consts::PI;
                    }
                    if unwrap {
                        let prev = self.last_q[7 + k];
                        let tau = 2.0 * std::f64::consts::PI;
                        angle += tau * ((prev - angle) / tau).round();
                    }
                    q[7 + k] = angle;
                    v[6 + k] = a.dot(&(child.angvel() - parent.angvel()));
                }
            }
        }
        if unwrap {
            self.last_q.copy_from_slice(q);
        }
    }

    /// Total mass as rapier sees it (diagnostics).
    pub fn engine_mass(&self) -> f64 {
        self.handles.iter().map(|h| self.bodies[*h].mass()).sum()
    }

    /// World pose of a model body in the plant (for logging and tests).
    pub fn body_pose(&self, body: usize) -> Isometry3<f64> {
        *self.bodies[self.handles[body]].position()
    }
}

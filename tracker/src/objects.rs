//! Objects in the plant's world: a hinged door (a panel on a revolute joint about any axis —
//! vertical for a door, horizontal for a dishwasher door — with a torsional spring, viscous
//! damping and Coulomb friction), a valve (a wheel on the same kind of joint about its own
//! centre) and a planar box (a cuboid sliding on the ground with Coulomb friction, rotating
//! only about the vertical).
//!
//! The panel is a one-link rapier multibody with a fixed root (the door frame), so its angle is
//! a joint coordinate like the robot's. Spring and damping are applied as a couple on panel and
//! frame at every engine step; Coulomb friction is rapier's joint motor driving the hinge rate to
//! zero with its torque capped at the friction torque (a motor saturating at the friction torque
//! is Coulomb friction). The panel collides with the robot and not with the ground.

use crate::plant::{PlantError, RobotPlant};
use locoman_model::nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};
use locoman_model::object::SmoothFriction;
use rapier3d_f64::prelude::*;

/// A hinged door. The hinge frame's z axis is the hinge; the closed panel extends along its +x.
#[derive(Debug, Clone, PartialEq)]
pub struct HingedDoorSpec {
    /// World pose of the hinge frame.
    pub hinge: Isometry3<f64>,
    /// Panel width (along x), thickness (y), height (z), metres.
    pub size: [f64; 3],
    pub mass: f64,
    /// Torsional spring stiffness (N·m/rad) towards `rest_angle`.
    pub stiffness: f64,
    /// Viscous damping (N·m·s/rad).
    pub damping: f64,
    /// Coulomb friction torque (N·m).
    pub friction: f64,
    pub rest_angle: f64,
    /// Angle at construction.
    pub initial_angle: f64,
}

/// Index of an object in its plant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObjectId(pub usize);

/// A door in the world (handles into the plant's sets).
#[derive(Debug, Clone)]
pub struct HingedDoor {
    pub spec: HingedDoorSpec,
    frame: RigidBodyHandle,
    panel: RigidBodyHandle,
    /// The angle at the last engine step, unwrapped (see [`Self::coordinate`]).
    angle: f64,
}

impl HingedDoor {
    /// Door angle and rate: rotation of the panel about the hinge z axis relative to the frame.
    /// The angle is continuous, not wrapped to (−π, π]: a valve turned twice reads 4π. The
    /// relative rotation gives it modulo 2π; the turn count comes from the angle of the
    /// previous engine step, which is exact as long as the object turns less than π per
    /// engine step (1.25 ms at the default rates: 2500 rad/s).
    fn coordinate(&self, bodies: &RigidBodySet) -> (f64, f64) {
        let f = &bodies[self.frame];
        let p = &bodies[self.panel];
        let rel = f.position().rotation.inverse() * p.position().rotation;
        let x = rel * Vector3::x();
        let axis = f.position().rotation * Vector3::z();
        let wrapped = x.y.atan2(x.x);
        let tau = std::f64::consts::TAU;
        let angle = wrapped + tau * ((self.angle - wrapped) / tau).round();
        (angle, axis.dot(&(p.angvel() - f.angvel())))
    }

    /// Spring and damping for the coming engine step; also advances the unwrapped angle.
    pub(crate) fn apply_spring(&mut self, bodies: &mut RigidBodySet) {
        let (angle, rate) = self.coordinate(bodies);
        self.angle = angle;
        let torque =
            -self.spec.stiffness * (angle - self.spec.rest_angle) - self.spec.damping * rate;
        let axis = bodies[self.frame].position().rotation * Vector3::z();
        let panel = &mut bodies[self.panel];
        panel.reset_torques(true);
        panel.add_torque(axis * torque, true);
    }
}

/// A valve: a wheel turning about its own axis (the z axis of `axis`, origin at its centre).
#[derive(Debug, Clone, PartialEq)]
pub struct ValveSpec {
    /// World pose of the wheel's centre; its z axis is the turning axis.
    pub axis: Isometry3<f64>,
    pub radius: f64,
    pub thickness: f64,
    pub mass: f64,
    /// Viscous damping (N·m·s/rad).
    pub damping: f64,
    /// Coulomb friction torque (N·m).
    pub friction: f64,
    pub initial_angle: f64,
    /// Initial turning rate, rad/s.
    pub initial_rate: f64,
}

/// A planar task object whose ground friction is the task's smooth law
/// ([`crate::task_objects::PlanarGroundLaw`]) rather than the engine's: the engine's friction
/// on its ground contacts is zeroed by the plant's contact hook and this force applied instead.
#[derive(Debug, Clone)]
pub(crate) struct SmoothGround {
    pub body: RigidBodyHandle,
    pub collider: ColliderHandle,
    /// Ground friction coefficient (mismatch applied).
    pub mu: f64,
    pub law: crate::task_objects::PlanarGroundLaw,
}

impl SmoothGround {
    /// The friction and damping force for the coming engine step, from the body's current
    /// velocity (explicit: at the default rates the law's slope μN/ε moves a 2 kg box's
    /// velocity by 10 % of itself per engine step, well inside stability).
    pub(crate) fn apply(&self, bodies: &mut RigidBodySet) {
        let rb = &bodies[self.body];
        let rot = rb.position().rotation;
        let com = rb.center_of_mass().coords;
        let origin = rb.position().translation.vector;
        let (v, w) = (*rb.linvel(), rb.angvel().z);
        let mut force = Vector3::zeros();
        let mut torque = 0.0;
        for (c, normal) in &self.law.support {
            let law = SmoothFriction {
                kinetic: self.mu * normal,
                stiction: 0.0,
                epsilon: self.law.smoothing,
            };
            // The point on the ground and its sliding velocity (about the centre of mass).
            let at = origin + rot * Vector3::new(c[0], c[1], 0.0);
            let r = at - com;
            let u = Vector2::new(v.x - w * r.y, v.y + w * r.x);
            let (f, _) = law.planar(&u);
            force += Vector3::new(f.x, f.y, 0.0);
            torque += r.x * f.y - r.y * f.x;
        }
        force -= Vector3::new(v.x, v.y, 0.0) * self.law.damping;
        let rb = &mut bodies[self.body];
        rb.reset_forces(true);
        rb.reset_torques(true);
        rb.add_force(force, true);
        rb.add_torque(Vector3::new(0.0, 0.0, torque), true);
    }
}

/// A box resting on the ground that slides and turns in the plane.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarBoxSpec {
    /// Initial (x, y, yaw) of the box centre.
    pub pose: [f64; 3],
    /// Full edge lengths.
    pub size: [f64; 3],
    pub mass: f64,
    /// Coulomb friction with the ground (combined by the minimum with the ground's).
    pub friction: f64,
    /// Initial planar velocity (vx, vy, yaw rate).
    pub velocity: [f64; 3],
}

/// Object model mismatch, as plain data: the simulated object's parameters are the modelled ones
/// times these factors (all 1 by default), so a controller built on the model meets an object
/// heavier, stiffer, more damped or more frictional than it expects (the paper's robustness
/// experiments, movie S6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectMismatch {
    pub mass: f64,
    pub stiffness: f64,
    pub damping: f64,
    pub friction: f64,
}

impl Default for ObjectMismatch {
    fn default() -> Self {
        ObjectMismatch {
            mass: 1.0,
            stiffness: 1.0,
            damping: 1.0,
            friction: 1.0,
        }
    }
}

impl ObjectMismatch {
    fn check(&self) -> Result<(), PlantError> {
        let f = [self.mass, self.stiffness, self.damping, self.friction];
        if f.iter().all(|x| *x >= 0.0 && x.is_finite()) && self.mass > 0.0 {
            Ok(())
        } else {
            Err(PlantError::Setting(format!(
                "object mismatch factors must be finite, non-negative and the mass factor \
                 positive (got {self:?})"
            )))
        }
    }

    /// The door as simulated: mass, spring, damping and friction scaled.
    pub fn door(&self, spec: &HingedDoorSpec) -> Result<HingedDoorSpec, PlantError> {
        self.check()?;
        Ok(HingedDoorSpec {
            mass: spec.mass * self.mass,
            stiffness: spec.stiffness * self.stiffness,
            damping: spec.damping * self.damping,
            friction: spec.friction * self.friction,
            ..spec.clone()
        })
    }

    /// The valve as simulated: mass, damping and friction scaled.
    pub fn valve(&self, spec: &ValveSpec) -> Result<ValveSpec, PlantError> {
        self.check()?;
        Ok(ValveSpec {
            mass: spec.mass * self.mass,
            damping: spec.damping * self.damping,
            friction: spec.friction * self.friction,
            ..spec.clone()
        })
    }

    /// The box as simulated: mass and ground friction scaled.
    pub fn planar_box(&self, spec: &PlanarBoxSpec) -> Result<PlanarBoxSpec, PlantError> {
        self.check()?;
        Ok(PlanarBoxSpec {
            mass: spec.mass * self.mass,
            friction: spec.friction * self.friction,
            ..spec.clone()
        })
    }
}

impl RobotPlant {
    /// Adds a planar box on the ground.
    pub fn add_planar_box(&mut self, spec: PlanarBoxSpec) -> Result<ObjectId, PlantError> {
        let ok = spec.size.iter().all(|s| *s > 0.0 && s.is_finite())
            && spec.mass > 0.0
            && spec.friction >= 0.0;
        if !ok {
            return Err(PlantError::Setting(format!(
                "box: sizes and mass must be positive and friction non-negative (got {spec:?})"
            )));
        }
        let [x, y, yaw] = spec.pose;
        let [hx, hy, hz] = spec.size.map(|s| s / 2.0);
        let pose = Isometry3::from_parts(
            Translation3::new(x, y, hz),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
        );
        let body = self.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(pose)
                .enabled_rotations(false, false, true)
                .linvel(Vector3::new(spec.velocity[0], spec.velocity[1], 0.0))
                .angvel(Vector3::new(0.0, 0.0, spec.velocity[2]))
                .can_sleep(false)
                .build(),
        );
        // The box touches the robot and the ground.
        let groups = crate::plant::groups::planar();
        self.colliders.insert_with_parent(
            ColliderBuilder::cuboid(hx, hy, hz)
                .mass(spec.mass)
                .friction(spec.friction)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .collision_groups(groups)
                .build(),
            body,
            &mut self.bodies,
        );
        self.boxes.push(body);
        Ok(ObjectId(self.boxes.len() - 1))
    }

    /// A body carrying `collider` that slides on the ground and yaws, its body frame at
    /// `pose` = (x, y, yaw) on the ground, with Coulomb friction `friction` against the ground
    /// (combined by the minimum, as for [`Self::add_planar_box`]). Read with [`Self::box_state`].
    pub(crate) fn add_planar_body(
        &mut self,
        collider: ColliderBuilder,
        pose: &[f64],
        friction: f64,
    ) -> Result<ObjectId, PlantError> {
        if !(friction >= 0.0 && friction.is_finite()) || pose.len() != 3 {
            return Err(PlantError::Setting(format!(
                "planar body: a pose (x, y, yaw) and a non-negative friction expected \
                 (got {pose:?}, {friction})"
            )));
        }
        let iso = Isometry3::from_parts(
            Translation3::new(pose[0], pose[1], 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), pose[2]),
        );
        let body = self.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(iso)
                .enabled_rotations(false, false, true)
                .can_sleep(false)
                .build(),
        );
        let groups = crate::plant::groups::planar();
        self.colliders.insert_with_parent(
            collider
                .friction(friction)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .collision_groups(groups)
                .build(),
            body,
            &mut self.bodies,
        );
        self.boxes.push(body);
        Ok(ObjectId(self.boxes.len() - 1))
    }

    /// A box's planar pose (x, y, yaw) and velocity (vx, vy, yaw rate).
    pub fn box_state(&self, id: ObjectId) -> ([f64; 3], [f64; 3]) {
        let rb = &self.bodies[self.boxes[id.0]];
        let p = rb.position();
        let yaw = p.rotation.euler_angles().2;
        let (v, w) = (rb.linvel(), rb.angvel());
        ([p.translation.x, p.translation.y, yaw], [v.x, v.y, w.z])
    }

    /// Adds a hinged door to the world.
    pub fn add_hinged_door(&mut self, spec: HingedDoorSpec) -> Result<ObjectId, PlantError> {
        let positive = spec.size.iter().all(|s| *s > 0.0 && s.is_finite()) && spec.mass > 0.0;
        let non_negative = [spec.stiffness, spec.damping, spec.friction]
            .iter()
            .all(|x| *x >= 0.0 && x.is_finite());
        if !positive || !non_negative {
            return Err(PlantError::Setting(format!(
                "door: sizes and mass must be positive and stiffness, damping, friction \
                 non-negative (got {spec:?})"
            )));
        }
        let [w, t, h] = spec.size;
        let panel = ColliderBuilder::cuboid(w / 2.0, t / 2.0, h / 2.0)
            .translation(Vector3::new(w / 2.0, 0.0, h / 2.0))
            .mass(spec.mass);
        self.add_revolute(spec, panel, 0.0)
    }

    /// Adds a valve: a wheel (a cylinder of `radius` and `thickness`) turning about its own
    /// axis, the z axis of `axis`, with viscous damping and Coulomb friction, starting at
    /// `initial_angle` and turning at `initial_rate`. Its coordinate is read like a door's
    /// ([`Self::door_angle`]).
    pub fn add_valve(&mut self, spec: ValveSpec) -> Result<ObjectId, PlantError> {
        let positive = [spec.radius, spec.thickness, spec.mass]
            .iter()
            .all(|x| *x > 0.0 && x.is_finite());
        let non_negative = [spec.damping, spec.friction]
            .iter()
            .all(|x| *x >= 0.0 && x.is_finite());
        if !positive || !non_negative || !spec.initial_rate.is_finite() {
            return Err(PlantError::Setting(format!(
                "valve: radius, thickness and mass must be positive, damping and friction \
                 non-negative (got {spec:?})"
            )));
        }
        // rapier's cylinder axis is its local y: turn it onto the valve's z.
        let wheel = ColliderBuilder::cylinder(spec.thickness / 2.0, spec.radius)
            .rotation(Vector3::x() * std::f64::consts::FRAC_PI_2)
            .mass(spec.mass);
        let as_door = HingedDoorSpec {
            hinge: spec.axis,
            size: [2.0 * spec.radius, 2.0 * spec.radius, spec.thickness],
            mass: spec.mass,
            stiffness: 0.0,
            damping: spec.damping,
            friction: spec.friction,
            rest_angle: 0.0,
            initial_angle: spec.initial_angle,
        };
        self.add_revolute(as_door, wheel, spec.initial_rate)
    }

    /// A body on a revolute joint about the z axis of `spec.hinge` (a one-link multibody on a
    /// fixed frame), carrying `collider`, with the spec's spring, damping and friction.
    pub(crate) fn add_revolute(
        &mut self,
        spec: HingedDoorSpec,
        collider: ColliderBuilder,
        initial_rate: f64,
    ) -> Result<ObjectId, PlantError> {
        let frame = self
            .bodies
            .insert(RigidBodyBuilder::fixed().pose(spec.hinge).build());
        let open = Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), spec.initial_angle),
        );
        let panel = self.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(spec.hinge * open)
                .can_sleep(false)
                .build(),
        );
        let groups = crate::plant::groups::articulated();
        self.colliders.insert_with_parent(
            collider.collision_groups(groups).build(),
            panel,
            &mut self.bodies,
        );
        // rapier's free revolute axis is local x: rotate x onto the hinge z in both frames.
        let x_to_z = Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::rotation_between(&Vector3::x(), &Vector3::z()).expect("x and z"),
        );
        let mut joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(x_to_z)
            .local_frame2(x_to_z)
            .build();
        if spec.friction > 0.0 {
            joint
                .set_motor_velocity(JointAxis::AngX, 0.0, 1e3)
                .set_motor_max_force(JointAxis::AngX, spec.friction);
        }
        let handle = self
            .multibody_joints
            .insert(frame, panel, joint, true)
            .ok_or_else(|| PlantError::Joint("object hinge".into()))?;
        // Start at the initial angle and rate: the joint coordinate starts at 0, so displace it.
        if let Some((mb, _)) = self.multibody_joints.get_mut(handle) {
            let n = mb.ndofs();
            if n > 0 {
                let mut disp = vec![0.0; n];
                disp[n - 1] = spec.initial_angle;
                mb.apply_displacements(&disp);
                mb.generalized_velocity_mut()[n - 1] = initial_rate;
            }
            mb.forward_kinematics(&self.bodies, true);
            mb.update_rigid_bodies(&mut self.bodies, true);
        }
        let axis = spec.hinge.rotation * Vector3::z();
        self.bodies[panel].set_angvel(axis * initial_rate, true);
        let angle = spec.initial_angle;
        self.objects.push(HingedDoor {
            spec,
            frame,
            panel,
            angle,
        });
        Ok(ObjectId(self.objects.len() - 1))
    }

    /// The rigid body of a revolute object (door panel, valve wheel).
    pub(crate) fn revolute_body(&self, id: ObjectId) -> RigidBodyHandle {
        self.objects[id.0].panel
    }

    /// The door's angle (rad) and rate (rad/s).
    pub fn door_angle(&self, id: ObjectId) -> (f64, f64) {
        self.objects[id.0].coordinate(&self.bodies)
    }
}

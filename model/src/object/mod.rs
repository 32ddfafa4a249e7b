//! Object models: the manipulated object's coordinates, dynamics and affordances.
//!
//! The paper's OCP carries the object state `x_o = (q_o, v_o)` and its dynamics
//! `M_o v̇_o = τ_passive(q_o, v_o) + Σ_c J_{o,c}(q_o)ᵀ w_c`, where `w_c` are the
//! wrenches the robot applies at the object's affordances. Two kinds cover the
//! paper's scenarios (dishwasher, valve, spring-loaded door, movable box):
//!
//! * [`ArticulatedJoint`]: one revolute or prismatic degree of freedom about (along)
//!   a fixed axis, with inertia, viscous damping, smooth Coulomb + stiction
//!   friction, an optional recoil spring and gravity on the moving part;
//! * [`PlanarBody`]: a body sliding on flat ground with coordinates `(x, y, yaw)`,
//!   ground friction acting through its support points.
//!
//! These are plain Rust values built from numbers; the compiler lowers the task
//! language into them (this crate does not know the language).
//!
//! Conventions (shared with the robot kinematics, Pinocchio's LOCAL_WORLD_ALIGNED):
//! * `q̇_o = v_o` for both kinds (no quaternions), `n_q = n_v`.
//! * A frame Jacobian is 6 × n_v: rows 0–2 the world-frame linear velocity of the
//!   frame origin, rows 3–5 the world-frame angular velocity.
//! * A wrench is `(force, torque)` in world axes, applied at a frame's origin, so
//!   its generalised force is `Jᵀ w`.
//! * Affordance frames and centres of mass are given in the object's *body frame*,
//!   the frame that moves with the object ([`ObjectModel::body_pose`]).
//!
//! Invariant: an [`ObjectModel`] is validated on construction (finite, physically
//! meaningful parameters, unique affordance names), so the evaluation functions
//! never see NaN parameters. Evaluation functions panic only on a dimension
//! mismatch (a programming error, stated under `# Panics`).

mod affordance;
mod articulated;
mod dynamics;
mod friction;
mod kinematics;
mod planar;

pub use affordance::{Affordance, AffordanceKind, BoxFace};
pub use articulated::{ArticulatedJoint, GravityLoad, JointType, Spring};
pub use dynamics::{AppliedWrench, ForwardDynamicsDerivatives, PassiveForce};
pub use friction::SmoothFriction;
pub use planar::PlanarBody;

use nalgebra::{DMatrix, DVector, Isometry3, Matrix6xX, Vector3};

/// A parameter of an object or affordance that failed validation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObjectError {
    /// A field has a value that makes no physical sense (negative mass, NaN, …).
    /// Fix the value in the task file at the named item and field.
    #[error("`{item}`: `{field}` {reason}")]
    Invalid {
        /// The object or affordance name.
        item: String,
        /// The offending field.
        field: String,
        /// What the value must satisfy.
        reason: String,
    },
}

impl ObjectError {
    pub(crate) fn invalid(item: &str, field: &str, reason: &str) -> Self {
        Self::Invalid {
            item: item.to_owned(),
            field: field.to_owned(),
            reason: reason.to_owned(),
        }
    }
}

/// The dynamics kind of an object.
#[derive(Debug, Clone, PartialEq)]
pub enum ObjectKind {
    /// One revolute or prismatic joint to the world.
    Articulated(ArticulatedJoint),
    /// A free body on flat ground, coordinates `(x, y, yaw)`.
    Planar(PlanarBody),
}

/// A validated object: its dynamics kind and its affordances.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectModel {
    name: String,
    kind: ObjectKind,
    affordances: Vec<Affordance>,
    /// Constant Jacobian of the body-frame origin (see [`kinematics`]).
    origin_jacobian: Matrix6xX<f64>,
    /// Ground-point friction laws of a planar body (empty otherwise), with the
    /// normal force of each point already folded into the magnitudes.
    ground_laws: Vec<SmoothFriction>,
}

impl ObjectModel {
    /// Validates the parameters and builds the object.
    pub fn new(
        name: &str,
        kind: ObjectKind,
        affordances: Vec<Affordance>,
    ) -> Result<Self, ObjectError> {
        if name.trim().is_empty() {
            return Err(ObjectError::invalid(
                "<unnamed object>",
                "name",
                "must not be empty",
            ));
        }
        let ground_laws = match &kind {
            ObjectKind::Articulated(joint) => {
                joint.validate(name)?;
                Vec::new()
            }
            ObjectKind::Planar(body) => {
                body.validate(name)?;
                body.ground_laws(name)?
            }
        };
        for (i, a) in affordances.iter().enumerate() {
            if affordances[..i].iter().any(|b| b.name == a.name) {
                return Err(ObjectError::invalid(
                    name,
                    "affordances",
                    &format!("name `{}` is used twice", a.name),
                ));
            }
        }
        let origin_jacobian = kinematics::origin_jacobian(&kind);
        Ok(Self {
            name: name.to_owned(),
            kind,
            affordances,
            origin_jacobian,
            ground_laws,
        })
    }

    /// The object's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The dynamics kind and its parameters.
    pub fn kind(&self) -> &ObjectKind {
        &self.kind
    }

    /// The affordances, in the order given at construction (their indices are the
    /// object-contact indices of the contact state).
    pub fn affordances(&self) -> &[Affordance] {
        &self.affordances
    }

    /// Index of the affordance called `name`.
    pub fn affordance_index(&self, name: &str) -> Option<usize> {
        self.affordances.iter().position(|a| a.name == name)
    }

    /// Number of generalised coordinates (= velocities): 1 or 3.
    pub fn nq(&self) -> usize {
        match self.kind {
            ObjectKind::Articulated(_) => 1,
            ObjectKind::Planar(_) => 3,
        }
    }

    /// The constant generalised mass matrix `M_o` (n × n, symmetric positive definite).
    pub fn mass_matrix(&self) -> DMatrix<f64> {
        match &self.kind {
            ObjectKind::Articulated(j) => DMatrix::from_element(1, 1, j.inertia),
            ObjectKind::Planar(b) => {
                DMatrix::from_diagonal(&DVector::from_vec(vec![b.mass, b.mass, b.yaw_inertia]))
            }
        }
    }

    /// World pose of the body frame at coordinates `q`.
    ///
    /// # Panics
    /// If `q.len() != self.nq()`.
    pub fn body_pose(&self, q: &DVector<f64>) -> Isometry3<f64> {
        self.check_dim("q", q);
        kinematics::body_pose(&self.kind, q)
    }

    /// World pose of a frame fixed in the body (`local` in body coordinates).
    pub fn frame_pose(&self, q: &DVector<f64>, local: &Isometry3<f64>) -> Isometry3<f64> {
        self.body_pose(q) * local
    }

    /// Jacobian (6 × n) of a body-fixed frame: world linear velocity of its origin,
    /// then world angular velocity.
    pub fn frame_jacobian(&self, q: &DVector<f64>, local: &Isometry3<f64>) -> Matrix6xX<f64> {
        let r = self.lever(q, local);
        kinematics::shifted_jacobian(&self.origin_jacobian, &r)
    }

    /// Jacobian (6 × n) of the body frame itself: the map from `v_o` to the body
    /// twist that multiplies a collision gradient of the object's shapes.
    pub fn body_jacobian(&self, q: &DVector<f64>) -> Matrix6xX<f64> {
        self.frame_jacobian(q, &Isometry3::identity())
    }

    /// `∂(J(q) v)/∂q` (6 × n) for the frame Jacobian `J` of a body-fixed frame.
    pub fn frame_jacobian_times_vector_derivative(
        &self,
        q: &DVector<f64>,
        local: &Isometry3<f64>,
        v: &DVector<f64>,
    ) -> Matrix6xX<f64> {
        self.check_dim("v", v);
        let r = self.lever(q, local);
        kinematics::jacobian_times_vector_derivative(&self.origin_jacobian, &r, v)
    }

    /// `∂(J(q)ᵀ w)/∂q` (n × n) for the frame Jacobian `J` and a world wrench `w`
    /// (force, torque) held fixed.
    pub fn frame_jacobian_transpose_times_wrench_derivative(
        &self,
        q: &DVector<f64>,
        local: &Isometry3<f64>,
        wrench: &nalgebra::Vector6<f64>,
    ) -> DMatrix<f64> {
        let r = self.lever(q, local);
        kinematics::jacobian_transpose_times_wrench_derivative(&self.origin_jacobian, &r, wrench)
    }

    /// World pose of affordance `index`.
    ///
    /// # Panics
    /// If `index` is out of range or `q` has the wrong length.
    pub fn affordance_pose(&self, q: &DVector<f64>, index: usize) -> Isometry3<f64> {
        self.frame_pose(q, &self.affordances[index].local)
    }

    /// Jacobian (6 × n) of affordance `index` (see [`Self::frame_jacobian`]).
    pub fn affordance_jacobian(&self, q: &DVector<f64>, index: usize) -> Matrix6xX<f64> {
        self.frame_jacobian(q, &self.affordances[index].local)
    }

    /// World outward normal of affordance `index` (its frame's z axis).
    pub fn affordance_normal(&self, q: &DVector<f64>, index: usize) -> Vector3<f64> {
        self.affordance_pose(q, index).rotation * Vector3::z()
    }

    /// `∂n/∂q` (3 × n) of the world normal of affordance `index`: column k is
    /// `ω_k × n`, with `ω_k` the angular-velocity column k.
    pub fn affordance_normal_jacobian(
        &self,
        q: &DVector<f64>,
        index: usize,
    ) -> nalgebra::Matrix3xX<f64> {
        let n = self.affordance_normal(q, index);
        let mut out = nalgebra::Matrix3xX::zeros(self.nq());
        for k in 0..self.nq() {
            let w: Vector3<f64> = self.origin_jacobian.fixed_view::<3, 1>(3, k).into();
            out.set_column(k, &w.cross(&n));
        }
        out
    }

    /// Vector from the body origin to the frame origin, in world axes.
    fn lever(&self, q: &DVector<f64>, local: &Isometry3<f64>) -> Vector3<f64> {
        let body = self.body_pose(q);
        body.rotation * local.translation.vector
    }

    fn check_dim(&self, what: &str, x: &DVector<f64>) {
        assert_eq!(
            x.len(),
            self.nq(),
            "object `{}`: {what} has length {}, expected {}",
            self.name,
            x.len(),
            self.nq()
        );
    }
}

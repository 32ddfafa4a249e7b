//! A free body sliding on flat, horizontal ground: coordinates `(x, y, yaw)`.
//!
//! This is the paper's movable obstacle (a 2 kg box with four bottom-vertex
//! contacts). The body frame sits at the centre of mass, at constant height
//! `height` above the ground (z = 0), yawing about world z; so `M = diag(m, m, I_z)`
//! is constant. Ground friction acts at each support point `k` (body-frame
//! `(x, y)`; the point is on the ground) with the isotropic smooth Coulomb law
//! `F_k = −N_k [μ s + μ_s 2 s (1 − s²)] u_k/‖u_k‖`, `s = tanh(‖u_k‖/ε)`, where
//! `u_k` is the point's sliding velocity (see [`super::SmoothFriction`]), plus an
//! optional viscous damping `−b (ẋ, ẏ)` on the translation.
//!
//! Normal forces `N_k` split the weight over the points: the minimum-norm split
//! that balances force and moment about the CoM, `Σ N_k = m g`,
//! `Σ N_k c_k = 0`. This is the equal split for a symmetric support and is fixed at
//! construction. It does not include vertical components of wrenches the robot
//! applies (a documented simplification of the planar model; the planner's
//! friction cones bound those).
//!
//! Invariants (checked): m, I_z > 0; at least one point; the CoM inside the support
//! so that every `N_k ≥ 0`.

use nalgebra::{DMatrix, DVector, Vector2};

use super::articulated::{STANDARD_GRAVITY, validate_friction};
use super::{ObjectError, SmoothFriction};

/// Parameters of a planar body; validated by [`super::ObjectModel::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarBody {
    /// Mass (kg, > 0).
    pub mass: f64,
    /// Inertia about the vertical axis through the CoM (kg·m², > 0).
    pub yaw_inertia: f64,
    /// Height of the body frame (the CoM) above the ground.
    pub height: f64,
    /// Support points on the ground in body-frame `(x, y)` (e.g. the bottom corners).
    pub support_points: Vec<Vector2<f64>>,
    /// Friction coefficients (dimensionless `μ` in `kinetic`, `μ_s` in `stiction`)
    /// and the sliding-speed scale `ε` (m/s).
    pub friction: SmoothFriction,
    /// Viscous damping on the translation, `F = −b (ẋ, ẏ)` (N·s/m, ≥ 0). Default 0.
    pub damping: f64,
    /// Gravitational acceleration magnitude (m/s², > 0). Default 9.81.
    pub gravity: f64,
}

impl PlanarBody {
    /// A box of the given mass and size resting on the ground, with its four bottom
    /// corners as support points, uniform density, and friction coefficient `mu`.
    pub fn cuboid(mass: f64, size: [f64; 3], mu: f64, epsilon: f64) -> Self {
        let [lx, ly, lz] = size;
        let (hx, hy) = (0.5 * lx, 0.5 * ly);
        Self {
            mass,
            yaw_inertia: mass * (lx * lx + ly * ly) / 12.0,
            height: 0.5 * lz,
            support_points: vec![
                Vector2::new(hx, hy),
                Vector2::new(-hx, hy),
                Vector2::new(-hx, -hy),
                Vector2::new(hx, -hy),
            ],
            friction: SmoothFriction {
                kinetic: mu,
                stiction: 0.0,
                epsilon,
            },
            damping: 0.0,
            gravity: STANDARD_GRAVITY,
        }
    }

    /// The body-frame offset of support point `k` (on the ground, z = −height).
    pub fn support_point_offset(&self, k: usize) -> nalgebra::Vector3<f64> {
        let c = self.support_points[k];
        nalgebra::Vector3::new(c.x, c.y, -self.height)
    }

    /// Normal forces `N_k` (minimum-norm split of the weight, see the module doc).
    pub fn normal_forces(&self, object: &str) -> Result<Vec<f64>, ObjectError> {
        let n = self.support_points.len();
        let mut a = DMatrix::zeros(3, n);
        for (k, c) in self.support_points.iter().enumerate() {
            a[(0, k)] = 1.0;
            a[(1, k)] = c.x;
            a[(2, k)] = c.y;
        }
        let b = DVector::from_vec(vec![self.mass * self.gravity, 0.0, 0.0]);
        let pinv = a.clone().pseudo_inverse(1e-12).map_err(|_| {
            ObjectError::invalid(object, "support_points", "cannot split the weight")
        })?;
        let forces = &pinv * &b;
        let residual = (&a * &forces - &b).norm();
        let weight = self.mass * self.gravity;
        if residual > 1e-9 * weight || forces.iter().any(|f| *f < -1e-9 * weight) {
            return Err(ObjectError::invalid(
                object,
                "support_points",
                "must surround the centre of mass (the weight cannot be split with non-negative normal forces)",
            ));
        }
        Ok(forces.iter().map(|f| f.max(0.0)).collect())
    }

    /// One friction law per support point with `N_k` folded into the magnitudes.
    pub(super) fn ground_laws(&self, object: &str) -> Result<Vec<SmoothFriction>, ObjectError> {
        let forces = self.normal_forces(object)?;
        Ok(forces
            .into_iter()
            .map(|n| SmoothFriction {
                kinetic: self.friction.kinetic * n,
                stiction: self.friction.stiction * n,
                epsilon: self.friction.epsilon,
            })
            .collect())
    }

    pub(super) fn validate(&self, object: &str) -> Result<(), ObjectError> {
        let bad = |field: &str, reason: &str| Err(ObjectError::invalid(object, field, reason));
        if !(self.mass.is_finite() && self.mass > 0.0) {
            return bad("mass", "must be finite and > 0");
        }
        if !(self.yaw_inertia.is_finite() && self.yaw_inertia > 0.0) {
            return bad("yaw_inertia", "must be finite and > 0");
        }
        if !self.height.is_finite() {
            return bad("height", "must be finite");
        }
        if !(self.damping.is_finite() && self.damping >= 0.0) {
            return bad("damping", "must be finite and >= 0");
        }
        if !(self.gravity.is_finite() && self.gravity > 0.0) {
            return bad("gravity", "must be finite and > 0");
        }
        if self.support_points.is_empty() {
            return bad("support_points", "must not be empty");
        }
        if !self
            .support_points
            .iter()
            .all(|c| c.iter().all(|v| v.is_finite()))
        {
            return bad("support_points", "must be finite");
        }
        validate_friction(object, &self.friction)
    }
}

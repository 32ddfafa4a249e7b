//! Small spatial-algebra helpers shared by kinematics, centroidal dynamics and derivatives.
//!
//! Convention everywhere in this crate: a motion (twist) is `(u, ω)` — linear part first, taken at a
//! stated reference point — and a force (momentum) is `(f, n)` with `n` about that point.

use nalgebra::{Matrix3, Vector3};

/// The cross-product matrix `[a]×`, so that `skew(a) * b == a × b`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// `|d|² I − d dᵀ`: what a unit point mass at `d` adds to an inertia tensor.
#[inline]
pub fn parallel_axis(d: &Vector3<f64>) -> Matrix3<f64> {
    let (x, y, z) = (d.x, d.y, d.z);
    Matrix3::new(
        y * y + z * z,
        -x * y,
        -x * z,
        -x * y,
        x * x + z * z,
        -y * z,
        -x * z,
        -y * z,
        x * x + y * y,
    )
}

/// Rotation by `angle` about the unit `axis` (Rodrigues).
#[inline]
pub fn axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Matrix3::new(
        c + t * x * x,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        c + t * y * y,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        c + t * z * z,
    )
}

/// Spatial motion `(u, ω)` at a reference point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    pub lin: Vector3<f64>,
    pub ang: Vector3<f64>,
}

/// Spatial force or momentum `(f, n)` at a reference point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    pub lin: Vector3<f64>,
    pub ang: Vector3<f64>,
}

impl Motion {
    /// Motion cross product `self ×m m` (how `m` changes when the world moves by `self`).
    #[inline]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
            ang: self.ang.cross(&m.ang),
        }
    }

    /// Force cross product `self ×* f`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            lin: self.ang.cross(&f.lin),
            ang: self.lin.cross(&f.lin) + self.ang.cross(&f.ang),
        }
    }
}

/// A spatial inertia about a reference point `r` in world axes, stored so that sums are exact:
/// mass `m`, first moment `h = m (c − r)`, rotational inertia `i` about `r`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inertia {
    pub m: f64,
    pub h: Vector3<f64>,
    pub i: Matrix3<f64>,
}

impl Inertia {
    /// Momentum of this inertia moving with `v`.
    #[inline]
    pub fn apply(&self, v: &Motion) -> Force {
        Force {
            lin: v.lin * self.m + v.ang.cross(&self.h),
            ang: self.i * v.ang + self.h.cross(&v.lin),
        }
    }

    #[inline]
    pub fn add(&mut self, o: &Inertia) {
        self.m += o.m;
        self.h += o.h;
        self.i += o.i;
    }
}

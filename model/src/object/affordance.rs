//! Affordances: the places on an object where the robot may make contact.
//!
//! The paper classifies object contacts as prehensile points, nonprehensile points
//! and nonprehensile surfaces. Every affordance here carries a frame fixed in the
//! object's moving body (the body frame of [`super::ObjectModel::body_pose`]):
//!
//! * prehensile point: the full frame is the grasp frame (a closed prehensile
//!   contact constrains the whole relative twist);
//! * nonprehensile point: the frame origin is the point and its **z axis is the
//!   outward surface normal** (the robot can only push along −z);
//! * nonprehensile surface: a rectangle centred at the frame origin in the frame's
//!   x–y plane, half extents `(a, b)` along x and y, outward normal z.
//!
//! Invariants (checked by the constructors): finite data, unit normals, positive
//! half extents, non-empty names.

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};

use super::ObjectError;

/// The kind of an affordance, with the data only that kind has.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AffordanceKind {
    /// A graspable point; the affordance frame is the grasp frame.
    PrehensilePoint,
    /// A pushable point; outward normal = frame z.
    NonprehensilePoint,
    /// A pushable rectangle in the frame's x–y plane; outward normal = frame z.
    NonprehensileSurface {
        /// Half extents along the frame's x and y axes (> 0).
        half_extents: [f64; 2],
    },
}

/// An affordance: a named contact frame fixed in the object's moving body.
#[derive(Debug, Clone, PartialEq)]
pub struct Affordance {
    /// Name used by the task language (unique within an object).
    pub name: String,
    /// What kind of contact this affordance admits.
    pub kind: AffordanceKind,
    /// Frame of the affordance in the object's body frame.
    pub local: Isometry3<f64>,
}

impl Affordance {
    /// A prehensile (graspable) point with a full grasp frame in the body frame.
    pub fn prehensile_point(name: &str, local: Isometry3<f64>) -> Result<Self, ObjectError> {
        check_name(name)?;
        check_isometry(name, &local)?;
        Ok(Self {
            name: name.to_owned(),
            kind: AffordanceKind::PrehensilePoint,
            local,
        })
    }

    /// A nonprehensile point at `point` with outward normal `normal` (body frame).
    pub fn nonprehensile_point(
        name: &str,
        point: Point3<f64>,
        normal: Vector3<f64>,
    ) -> Result<Self, ObjectError> {
        check_name(name)?;
        let rotation = frame_with_z(name, &normal, None)?;
        check_point(name, &point)?;
        Ok(Self {
            name: name.to_owned(),
            kind: AffordanceKind::NonprehensilePoint,
            local: Isometry3::from_parts(Translation3::from(point.coords), rotation),
        })
    }

    /// A nonprehensile rectangle: centre, outward normal, a direction for the
    /// rectangle's first side (projected onto the plane) and half extents along the
    /// first and second sides (body frame).
    pub fn nonprehensile_surface(
        name: &str,
        centre: Point3<f64>,
        normal: Vector3<f64>,
        first_side: Vector3<f64>,
        half_extents: [f64; 2],
    ) -> Result<Self, ObjectError> {
        check_name(name)?;
        check_point(name, &centre)?;
        let rotation = frame_with_z(name, &normal, Some(&first_side))?;
        if !half_extents.iter().all(|h| h.is_finite() && *h > 0.0) {
            return Err(ObjectError::invalid(
                name,
                "half_extents",
                "must be finite and > 0",
            ));
        }
        Ok(Self {
            name: name.to_owned(),
            kind: AffordanceKind::NonprehensileSurface { half_extents },
            local: Isometry3::from_parts(Translation3::from(centre.coords), rotation),
        })
    }

    /// Outward normal in the body frame (frame z); meaningful for nonprehensile kinds.
    pub fn local_normal(&self) -> Vector3<f64> {
        self.local.rotation * Vector3::z()
    }

    /// The four corners of a surface affordance in the body frame, counter-clockwise
    /// about the normal; `None` for point affordances.
    pub fn surface_corners(&self) -> Option<[Point3<f64>; 4]> {
        match self.kind {
            AffordanceKind::NonprehensileSurface {
                half_extents: [a, b],
            } => {
                let c = |x: f64, y: f64| self.local * Point3::new(x, y, 0.0);
                Some([c(a, b), c(-a, b), c(-a, -b), c(a, -b)])
            }
            _ => None,
        }
    }
}

fn check_name(name: &str) -> Result<(), ObjectError> {
    if name.trim().is_empty() {
        return Err(ObjectError::invalid(
            "<unnamed affordance>",
            "name",
            "must not be empty",
        ));
    }
    Ok(())
}

fn check_point(name: &str, p: &Point3<f64>) -> Result<(), ObjectError> {
    if p.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ObjectError::invalid(name, "position", "must be finite"))
    }
}

fn check_isometry(name: &str, iso: &Isometry3<f64>) -> Result<(), ObjectError> {
    let finite = iso
        .translation
        .vector
        .iter()
        .chain(iso.rotation.coords.iter())
        .all(|v| v.is_finite());
    if finite {
        Ok(())
    } else {
        Err(ObjectError::invalid(name, "frame", "must be finite"))
    }
}

/// A rotation whose z axis is `normal`; x follows `first_side` projected onto the
/// plane if given, otherwise the world axis least aligned with the normal (a
/// deterministic completion, so the same input gives the same frame).
fn frame_with_z(
    name: &str,
    normal: &Vector3<f64>,
    first_side: Option<&Vector3<f64>>,
) -> Result<UnitQuaternion<f64>, ObjectError> {
    if !normal.iter().all(|v| v.is_finite()) {
        return Err(ObjectError::invalid(name, "normal", "must be finite"));
    }
    let z = Unit::try_new(*normal, 1e-12)
        .ok_or_else(|| ObjectError::invalid(name, "normal", "must be non-zero"))?;
    let seed = match first_side {
        Some(side) => {
            if !side.iter().all(|v| v.is_finite()) {
                return Err(ObjectError::invalid(name, "first_side", "must be finite"));
            }
            *side
        }
        None => {
            let a = z.into_inner().map(f64::abs);
            if a.x <= a.y && a.x <= a.z {
                Vector3::x()
            } else if a.y <= a.z {
                Vector3::y()
            } else {
                Vector3::z()
            }
        }
    };
    let x = Unit::try_new(seed - z.dot(&seed) * z.into_inner(), 1e-9).ok_or_else(|| {
        ObjectError::invalid(name, "first_side", "must not be parallel to the normal")
    })?;
    let y = z.cross(&x);
    let rot = Rotation3::from_basis_unchecked(&[x.into_inner(), y, z.into_inner()]);
    Ok(UnitQuaternion::from_rotation_matrix(&rot))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nonprehensile_point_frame_has_the_normal_as_z() {
        let n = Vector3::new(0.0, -2.0, 0.0);
        let a = Affordance::nonprehensile_point("push", Point3::new(0.1, 0.2, 0.3), n).unwrap();
        assert!((a.local_normal() - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
        assert!((a.local.translation.vector - Vector3::new(0.1, 0.2, 0.3)).norm() < 1e-15);
    }

    #[test]
    fn surface_corners_span_the_half_extents() {
        let a = Affordance::nonprehensile_surface(
            "front",
            Point3::new(0.0, 0.0, 1.0),
            Vector3::z(),
            Vector3::new(1.0, 0.0, 0.3),
            [0.2, 0.1],
        )
        .unwrap();
        let c = a.surface_corners().unwrap();
        assert!((c[0] - Point3::new(0.2, 0.1, 1.0)).norm() < 1e-12);
        assert!((c[2] - Point3::new(-0.2, -0.1, 1.0)).norm() < 1e-12);
    }

    #[test]
    fn bad_affordances_are_errors_naming_the_field() {
        let e =
            Affordance::nonprehensile_point("p", Point3::origin(), Vector3::zeros()).unwrap_err();
        assert!(e.to_string().contains("normal"), "{e}");
        let e = Affordance::nonprehensile_surface(
            "s",
            Point3::origin(),
            Vector3::z(),
            Vector3::z(),
            [1.0, 1.0],
        )
        .unwrap_err();
        assert!(e.to_string().contains("first_side"), "{e}");
        let e = Affordance::nonprehensile_surface(
            "s",
            Point3::origin(),
            Vector3::z(),
            Vector3::x(),
            [1.0, 0.0],
        )
        .unwrap_err();
        assert!(e.to_string().contains("half_extents"), "{e}");
        let e = Affordance::nonprehensile_point("p", Point3::new(f64::NAN, 0.0, 0.0), Vector3::z())
            .unwrap_err();
        assert!(e.to_string().contains("position"), "{e}");
    }
}

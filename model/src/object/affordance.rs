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

/// A face of a box, by its outward normal in the box frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoxFace {
    /// The face at +x.
    PosX,
    /// The face at −x.
    NegX,
    /// The face at +y.
    PosY,
    /// The face at −y.
    NegY,
    /// The face at +z.
    PosZ,
    /// The face at −z.
    NegZ,
}

impl BoxFace {
    /// Outward normal axis index (0, 1, 2) and sign.
    fn axis_sign(self) -> (usize, f64) {
        match self {
            Self::PosX => (0, 1.0),
            Self::NegX => (0, -1.0),
            Self::PosY => (1, 1.0),
            Self::NegY => (1, -1.0),
            Self::PosZ => (2, 1.0),
            Self::NegZ => (2, -1.0),
        }
    }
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

    /// The nonprehensile surface covering one face of a box shape whose frame is
    /// `box_pose` in the body frame, with half extents `half_extents` (box frame).
    /// The rectangle's first side is the face's next axis in cyclic order (x→y→z→x).
    pub fn box_face(
        name: &str,
        box_pose: &Isometry3<f64>,
        half_extents: &Vector3<f64>,
        face: BoxFace,
    ) -> Result<Self, ObjectError> {
        if !half_extents.iter().all(|h| h.is_finite() && *h > 0.0) {
            return Err(ObjectError::invalid(
                name,
                "half_extents",
                "must be finite and > 0",
            ));
        }
        let (axis, sign) = face.axis_sign();
        let (first, second) = ((axis + 1) % 3, (axis + 2) % 3);
        let unit = |i: usize| Vector3::ith(i, 1.0);
        let centre = box_pose * Point3::from(unit(axis) * (sign * half_extents[axis]));
        let normal = box_pose.rotation * (unit(axis) * sign);
        let side = box_pose.rotation * unit(first);
        Self::nonprehensile_surface(
            name,
            centre,
            normal,
            side,
            [half_extents[first], half_extents[second]],
        )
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
    fn box_faces_sit_on_the_box_with_outward_normals() {
        let pose = Isometry3::from_parts(
            Translation3::new(0.1, 0.2, 0.3),
            UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2),
        );
        let h = Vector3::new(0.4, 0.2, 0.1);
        let a = Affordance::box_face("side", &pose, &h, BoxFace::NegX).unwrap();
        // −x of the box is world −y after the 90° yaw.
        assert!((a.local_normal() - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
        assert!((a.local.translation.vector - Vector3::new(0.1, -0.2, 0.3)).norm() < 1e-12);
        assert_eq!(
            a.kind,
            AffordanceKind::NonprehensileSurface {
                half_extents: [0.2, 0.1]
            }
        );
        let top = Affordance::box_face("top", &Isometry3::identity(), &h, BoxFace::PosZ).unwrap();
        assert!((top.local.translation.vector - Vector3::new(0.0, 0.0, 0.1)).norm() < 1e-12);
        assert_eq!(
            top.kind,
            AffordanceKind::NonprehensileSurface {
                half_extents: [0.4, 0.2]
            }
        );
        // Every corner lies on the box's face.
        for c in a.surface_corners().unwrap() {
            let local = pose.inverse() * c;
            assert!(
                (local.x + 0.4).abs() < 1e-12
                    && local.y.abs() <= 0.2 + 1e-12
                    && local.z.abs() <= 0.1 + 1e-12
            );
        }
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

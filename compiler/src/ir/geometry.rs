//! Closed-form point-to-primitive signed distances (for "the affordance lies on its object's
//! shapes") and shape volumes (for an object's centre of mass). Meshes are not read by the
//! compiler, so they yield `None`.

use locoman_model::nalgebra::{Point3, Vector3};

use super::data::{GeometryIr, ShapeIr};
use super::models::shape_pose;

/// Signed distance from `p` (in the shape's frame) to the shape's surface: negative inside.
pub(crate) fn signed_distance(shape: &ShapeIr, p: [f64; 3]) -> Option<f64> {
    let local = shape_pose(shape).inverse() * Point3::new(p[0], p[1], p[2]);
    let v = local.coords;
    Some(match &shape.geometry {
        GeometryIr::Box { size } => {
            let q = v.abs() - Vector3::new(size[0], size[1], size[2]) * 0.5;
            let outside = q.map(|x| x.max(0.0)).norm();
            outside + q.max().min(0.0)
        }
        GeometryIr::Cylinder { radius, length } => {
            let d = [
                (v.x * v.x + v.y * v.y).sqrt() - radius,
                v.z.abs() - 0.5 * length,
            ];
            let outside = (d[0].max(0.0).powi(2) + d[1].max(0.0).powi(2)).sqrt();
            outside + d[0].max(d[1]).min(0.0)
        }
        GeometryIr::Sphere { radius } => v.norm() - radius,
        GeometryIr::Capsule { radius, length } => {
            let h = 0.5 * length;
            let z = v.z.clamp(-h, h);
            (v - Vector3::new(0.0, 0.0, z)).norm() - radius
        }
        GeometryIr::Mesh { .. } => return None,
    })
}

/// Volume and centroid (in the shape's frame) of a primitive; `None` for meshes.
pub(crate) fn volume_and_centroid(shape: &ShapeIr) -> Option<(f64, [f64; 3])> {
    use std::f64::consts::PI;
    let vol = match &shape.geometry {
        GeometryIr::Box { size } => size[0] * size[1] * size[2],
        GeometryIr::Cylinder { radius, length } => PI * radius * radius * length,
        GeometryIr::Sphere { radius } => 4.0 / 3.0 * PI * radius.powi(3),
        GeometryIr::Capsule { radius, length } => {
            PI * radius * radius * (length + 4.0 / 3.0 * radius)
        }
        GeometryIr::Mesh { .. } => return None,
    };
    // Every primitive is symmetric about its origin.
    Some((vol, shape.position))
}

/// Volume-weighted centroid of the primitives; `None` when none has a volume.
pub(crate) fn centroid(shapes: &[ShapeIr]) -> Option<[f64; 3]> {
    let mut total = 0.0;
    let mut c = [0.0; 3];
    for (v, p) in shapes.iter().filter_map(volume_and_centroid) {
        total += v;
        for k in 0..3 {
            c[k] += v * p[k];
        }
    }
    (total > 0.0).then(|| c.map(|x| x / total))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape(geometry: GeometryIr, position: [f64; 3], rpy: [f64; 3]) -> ShapeIr {
        ShapeIr {
            name: "s".into(),
            geometry,
            position,
            rpy,
        }
    }

    #[test]
    fn box_distances() {
        let b = shape(
            GeometryIr::Box {
                size: [2.0, 2.0, 2.0],
            },
            [1.0, 0.0, 0.0],
            [0.0; 3],
        );
        assert!((signed_distance(&b, [1.0, 0.0, 0.0]).unwrap() + 1.0).abs() < 1e-12);
        assert!((signed_distance(&b, [3.0, 0.0, 0.0]).unwrap() - 1.0).abs() < 1e-12);
        assert!((signed_distance(&b, [3.0, 2.0, 0.0]).unwrap() - 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn rotated_cylinder_distance() {
        // Axis along world x after a 90° pitch.
        let c = shape(
            GeometryIr::Cylinder {
                radius: 0.5,
                length: 0.2,
            },
            [0.0; 3],
            [0.0, std::f64::consts::FRAC_PI_2, 0.0],
        );
        assert!((signed_distance(&c, [0.3, 0.0, 0.0]).unwrap() - 0.2).abs() < 1e-9);
        assert!((signed_distance(&c, [0.0, 0.0, 0.7]).unwrap() - 0.2).abs() < 1e-9);
        assert!((signed_distance(&c, [0.0, 0.0, 0.0]).unwrap() + 0.1).abs() < 1e-9);
    }

    #[test]
    fn capsule_and_sphere() {
        let c = shape(
            GeometryIr::Capsule {
                radius: 0.1,
                length: 1.0,
            },
            [0.0; 3],
            [0.0; 3],
        );
        assert!((signed_distance(&c, [0.0, 0.0, 0.8]).unwrap() - 0.2).abs() < 1e-12);
        let s = shape(
            GeometryIr::Sphere { radius: 1.0 },
            [0.0, 0.0, 1.0],
            [0.0; 3],
        );
        assert!((signed_distance(&s, [0.0, 0.0, 3.0]).unwrap() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn centroid_weights_by_volume() {
        let a = shape(
            GeometryIr::Box {
                size: [1.0, 1.0, 1.0],
            },
            [0.0; 3],
            [0.0; 3],
        );
        let b = shape(
            GeometryIr::Box {
                size: [1.0, 1.0, 3.0],
            },
            [4.0, 0.0, 0.0],
            [0.0; 3],
        );
        assert_eq!(centroid(&[a, b]), Some([3.0, 0.0, 0.0]));
    }
}

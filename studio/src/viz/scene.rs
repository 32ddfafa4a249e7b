//! The static scene of a task: ground, obstacles, goal region, the objects' shapes and the
//! robot's link shapes: a link's URDF visuals, or its collision shapes when it has no visual
//! or a visual cannot be drawn (a mesh file that is missing or unreadable: example-robot-data
//! ships collision meshes only). Meshes of a kind Rerun's asset loader reads (glTF/GLB, OBJ,
//! STL) go to it as files; COLLADA (`.dae`), which it does not read, is read here by
//! `mesh-loader` (the model crate's mesh reader; units applied) and logged as triangles.
//!
//! Shapes are logged once, static, under the entity whose pose changes over time (a link or
//! an object body), each with its own static placement; [`super::plan`] then logs only poses.

use locoman_compiler::ir::{GeometryIr, ProblemIr, ShapeIr};
use locoman_model::nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use locoman_model::{LoadOptions, RobotModel, Shape, load_urdf_str};
use rerun::{EntityPath, EntityPathPart, RecordingStream};
use std::path::Path;

/// Colours (RGBA).
const ROBOT: [u8; 4] = [150, 165, 190, 255];
const OBJECT: [u8; 4] = [230, 140, 50, 255];
const OBSTACLE: [u8; 4] = [120, 120, 120, 255];
const GROUND: [u8; 4] = [70, 80, 70, 255];
const GOAL: [u8; 4] = [60, 220, 90, 255];

/// An entity path from raw parts (names are escaped, never parsed).
pub fn path(parts: &[&str]) -> EntityPath {
    EntityPath::new(parts.iter().map(|p| EntityPathPart::from(*p)).collect())
}

/// One shape, in the repo's two vocabularies (model URDF shapes, IR object/obstacle shapes).
#[derive(Clone, Debug)]
pub enum Geometry<'a> {
    Box([f64; 3]),
    Cylinder {
        radius: f64,
        length: f64,
    },
    Sphere(f64),
    /// Centred, `length` between the sphere centres, along z.
    Capsule {
        radius: f64,
        length: f64,
    },
    Mesh {
        file: &'a Path,
        scale: [f64; 3],
    },
    /// A mesh whose file was not found (logged as a warning, not drawn).
    Missing(&'a str),
}

impl<'a> Geometry<'a> {
    /// From a URDF shape.
    pub fn of_urdf(s: &'a Shape) -> Self {
        match s {
            Shape::Box { size } => Geometry::Box(*size),
            Shape::Cylinder { radius, length } => Geometry::Cylinder {
                radius: *radius,
                length: *length,
            },
            Shape::Capsule { radius, length } => Geometry::Capsule {
                radius: *radius,
                length: *length,
            },
            Shape::Sphere { radius } => Geometry::Sphere(*radius),
            Shape::Mesh { uri, path, scale } => match path {
                Some(p) => Geometry::Mesh {
                    file: p.as_path(),
                    scale: *scale,
                },
                None => Geometry::Missing(uri),
            },
        }
    }

    /// From an IR shape.
    pub fn of_ir(s: &'a GeometryIr) -> Self {
        match s {
            GeometryIr::Box { size } => Geometry::Box(*size),
            GeometryIr::Cylinder { radius, length } => Geometry::Cylinder {
                radius: *radius,
                length: *length,
            },
            GeometryIr::Sphere { radius } => Geometry::Sphere(*radius),
            GeometryIr::Capsule { radius, length } => Geometry::Capsule {
                radius: *radius,
                length: *length,
            },
            GeometryIr::Mesh { file, scale } => {
                let p = Path::new(file.as_str());
                if p.exists() {
                    Geometry::Mesh {
                        file: p,
                        scale: *scale,
                    }
                } else {
                    Geometry::Missing(file)
                }
            }
        }
    }
}

/// A pose as Rerun's transform.
pub fn transform(pose: &Isometry3<f64>) -> rerun::Transform3D {
    let t = pose.translation.vector;
    let q = pose.rotation.coords;
    rerun::Transform3D::from_translation_rotation(
        [t.x as f32, t.y as f32, t.z as f32],
        rerun::Quaternion::from_xyzw([q.x as f32, q.y as f32, q.z as f32, q.w as f32]),
    )
}

/// `position` + roll/pitch/yaw (extrinsic X, Y, Z) as a pose.
pub fn pose_rpy(position: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(position[0], position[1], position[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

fn f3(v: [f64; 3]) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

/// A shape ready to log: everything that can fail (reading mesh files) is done.
enum Drawable {
    Box([f64; 3]),
    Cylinder {
        radius: f64,
        length: f64,
    },
    Sphere(f64),
    Capsule {
        radius: f64,
        length: f64,
    },
    /// A file Rerun's asset loader reads, and its scale.
    Asset(Box<rerun::Asset3D>, [f64; 3]),
    /// Triangles read here (COLLADA), and the scale.
    Triangles(Box<rerun::Mesh3D>, [f64; 3]),
}

/// Whether a mesh file is COLLADA (read by `mesh-loader` rather than the viewer).
fn is_collada(file: &Path) -> bool {
    file.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("dae"))
}

/// A COLLADA file as one triangle mesh (every mesh of the file merged, in the file's units
/// scaled to metres), coloured `color`.
fn collada_mesh(file: &Path, color: [u8; 4]) -> Result<rerun::Mesh3D, String> {
    let scene = mesh_loader::Loader::default()
        .merge_meshes(true)
        .load_collada(file)
        .map_err(|e| e.to_string())?;
    let mesh = mesh_loader::Mesh::merge(scene.meshes);
    if mesh.vertices.is_empty() || mesh.faces.is_empty() {
        return Err("the mesh has no triangles".into());
    }
    let n = mesh.vertices.len() as u32;
    if mesh.faces.iter().flatten().any(|&i| i >= n) {
        return Err("a triangle indexes a vertex the mesh does not have".into());
    }
    let mut m = rerun::Mesh3D::new(mesh.vertices.iter().copied())
        .with_triangle_indices(mesh.faces.iter().copied())
        .with_albedo_factor(rerun::datatypes::Rgba32::from_unmultiplied_rgba(
            color[0], color[1], color[2], color[3],
        ));
    if mesh.normals.len() == mesh.vertices.len() {
        m = m.with_vertex_normals(mesh.normals.iter().copied());
    }
    Ok(m)
}

/// Reads what `geometry` needs; the error says why it cannot be drawn.
fn prepare(geometry: &Geometry<'_>, color: [u8; 4]) -> Result<Drawable, String> {
    Ok(match geometry {
        Geometry::Box(size) => Drawable::Box(*size),
        Geometry::Cylinder { radius, length } => Drawable::Cylinder {
            radius: *radius,
            length: *length,
        },
        Geometry::Sphere(r) => Drawable::Sphere(*r),
        Geometry::Capsule { radius, length } => Drawable::Capsule {
            radius: *radius,
            length: *length,
        },
        Geometry::Mesh { file, scale } if is_collada(file) => Drawable::Triangles(
            Box::new(
                collada_mesh(file, color).map_err(|e| format!("mesh `{}`: {e}", file.display()))?,
            ),
            *scale,
        ),
        Geometry::Mesh { file, scale } => match rerun::Asset3D::from_file_path(file) {
            Ok(asset) if asset.media_type.is_some() => Drawable::Asset(Box::new(asset), *scale),
            Ok(_) => {
                return Err(format!(
                    "mesh `{}`: a format the viewer does not read (use glTF, OBJ, STL or COLLADA)",
                    file.display()
                ));
            }
            Err(e) => return Err(format!("mesh `{}`: {e}", file.display())),
        },
        Geometry::Missing(uri) => return Err(format!("mesh `{uri}`: file not found")),
    })
}

/// Logs a prepared shape at `entity` (static), placed by `placement` in its parent's frame.
fn log_drawable(
    rec: &RecordingStream,
    entity: &EntityPath,
    drawable: &Drawable,
    placement: &Isometry3<f64>,
    color: [u8; 4],
) -> Result<(), rerun::RecordingStreamError> {
    let solid = rerun::components::FillMode::Solid;
    let color = rerun::Color::from_unmultiplied_rgba(color[0], color[1], color[2], color[3]);
    let mut pose = transform(placement);
    match drawable {
        Drawable::Box(size) => rec.log_static(
            entity.clone(),
            &rerun::Boxes3D::from_sizes([f3(*size)])
                .with_fill_mode(solid)
                .with_colors([color]),
        )?,
        Drawable::Cylinder { radius, length } => rec.log_static(
            entity.clone(),
            &rerun::Cylinders3D::from_lengths_and_radii([*length as f32], [*radius as f32])
                .with_fill_mode(solid)
                .with_colors([color]),
        )?,
        Drawable::Sphere(r) => rec.log_static(
            entity.clone(),
            &rerun::Ellipsoids3D::from_radii([*r as f32])
                .with_fill_mode(solid)
                .with_colors([color]),
        )?,
        // Rerun's capsule starts at its origin and extends along +z.
        Drawable::Capsule { radius, length } => rec.log_static(
            entity.clone(),
            &rerun::Capsules3D::from_lengths_and_radii([*length as f32], [*radius as f32])
                .with_translations([[0.0, 0.0, -(*length as f32) / 2.0]])
                .with_colors([color]),
        )?,
        Drawable::Asset(asset, scale) => {
            rec.log_static(entity.clone(), &**asset)?;
            pose = pose.with_scale(f3(*scale));
        }
        Drawable::Triangles(mesh, scale) => {
            rec.log_static(entity.clone(), &**mesh)?;
            pose = pose.with_scale(f3(*scale));
        }
    }
    rec.log_static(entity.clone(), &pose)?;
    Ok(())
}

/// Logs `geometry` at `entity` (static), placed by `placement` in its parent's frame.
/// Returns a warning when the shape cannot be drawn.
pub fn log_shape(
    rec: &RecordingStream,
    entity: &EntityPath,
    geometry: &Geometry<'_>,
    placement: &Isometry3<f64>,
    color: [u8; 4],
) -> Result<Option<String>, rerun::RecordingStreamError> {
    match prepare(geometry, color) {
        Ok(d) => log_drawable(rec, entity, &d, placement, color).map(|_| None),
        Err(w) => Ok(Some(w)),
    }
}

/// The robot model with mesh paths resolved against the URDF's directory (the IR's own model
/// is built from the URDF text alone and knows no directory).
pub fn robot_for_display(ir: &ProblemIr) -> RobotModel {
    let r = &ir.data().robot;
    let dir = Path::new(&r.urdf_path).parent();
    load_urdf_str(&r.urdf_text, dir, &LoadOptions::default())
        .unwrap_or_else(|_| ir.robot_model().clone())
}

/// The shapes of one link prepared for drawing: its visuals when every one can be drawn, else
/// its collision shapes when every one of those can (a stand-in, with a warning), else
/// whatever of the visuals (or, without visuals, of the collisions) can be drawn. Returns the
/// shapes (with their placements) and the warnings.
fn link_shapes(
    link: &locoman_model::Link,
    color: [u8; 4],
) -> (Vec<(Drawable, Isometry3<f64>)>, Vec<String>) {
    let prepared = |shapes: &[locoman_model::LinkGeometry]| {
        shapes
            .iter()
            .map(|g| prepare(&Geometry::of_urdf(&g.shape), color).map(|d| (d, g.origin)))
            .collect::<Vec<_>>()
    };
    let visuals = prepared(&link.visuals);
    let visual_errors: Vec<String> = visuals
        .iter()
        .filter_map(|r| r.as_ref().err().cloned())
        .collect();
    if !visuals.is_empty() && visual_errors.is_empty() {
        return (visuals.into_iter().filter_map(Result::ok).collect(), vec![]);
    }
    let collisions = prepared(&link.collisions);
    let collision_errors: Vec<String> = collisions
        .iter()
        .filter_map(|r| r.as_ref().err().cloned())
        .collect();
    if !collisions.is_empty() && collision_errors.is_empty() {
        let warnings = visual_errors
            .into_iter()
            .map(|w| format!("{w}; drawn with its collision shapes"))
            .collect();
        return (
            collisions.into_iter().filter_map(Result::ok).collect(),
            warnings,
        );
    }
    let (shapes, errors) = if visuals.is_empty() {
        (collisions, collision_errors)
    } else {
        (visuals, visual_errors)
    };
    (shapes.into_iter().filter_map(Result::ok).collect(), errors)
}

/// Logs the robot's link shapes under `world/robot/<link>/…`; returns warnings.
pub fn log_robot(
    rec: &RecordingStream,
    model: &RobotModel,
) -> Result<Vec<String>, rerun::RecordingStreamError> {
    log_robot_under(rec, model, &["world", "robot"], ROBOT)
}

/// Logs the robot's link shapes under `root/<link>/…` in `color` (a second robot: the
/// tracked one beside the plan's); returns warnings.
pub fn log_robot_under(
    rec: &RecordingStream,
    model: &RobotModel,
    root: &[&str],
    color: [u8; 4],
) -> Result<Vec<String>, rerun::RecordingStreamError> {
    let mut warnings = Vec::new();
    for link in &model.links {
        let (shapes, w) = link_shapes(link, color);
        warnings.extend(w.into_iter().map(|w| format!("link `{}`: {w}", link.name)));
        for (k, (d, origin)) in shapes.iter().enumerate() {
            let shape = format!("shape_{k}");
            let mut parts = root.to_vec();
            parts.extend([link.name.as_str(), shape.as_str()]);
            log_drawable(rec, &path(&parts), d, origin, color)?;
        }
    }
    Ok(warnings)
}

fn log_ir_shapes(
    rec: &RecordingStream,
    parent: &[&str],
    shapes: &[ShapeIr],
    color: [u8; 4],
    warnings: &mut Vec<String>,
) -> Result<(), rerun::RecordingStreamError> {
    for s in shapes {
        let mut parts = parent.to_vec();
        parts.push(&s.name);
        let placement = pose_rpy(s.position, s.rpy);
        if let Some(w) = log_shape(
            rec,
            &path(&parts),
            &Geometry::of_ir(&s.geometry),
            &placement,
            color,
        )? {
            warnings.push(format!("shape `{}`: {w}", s.name));
        }
    }
    Ok(())
}

/// Logs the environment, the goal region and the objects' shapes (static); returns warnings.
pub fn log_world(
    rec: &RecordingStream,
    ir: &ProblemIr,
) -> Result<Vec<String>, rerun::RecordingStreamError> {
    let d = ir.data();
    let mut warnings = Vec::new();
    rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    let h = d.environment.ground_height;
    let [sx, sy, _] = d.start.base;
    rec.log_static(
        path(&["world", "environment", "ground"]),
        &rerun::Boxes3D::from_centers_and_sizes(
            [[sx as f32, sy as f32, (h - 0.005) as f32]],
            [[8.0, 8.0, 0.01]],
        )
        .with_fill_mode(rerun::components::FillMode::Solid)
        .with_colors([rerun::Color::from_unmultiplied_rgba(
            GROUND[0], GROUND[1], GROUND[2], GROUND[3],
        )]),
    )?;
    log_ir_shapes(
        rec,
        &["world", "environment", "obstacles"],
        &d.environment.obstacles,
        OBSTACLE,
        &mut warnings,
    )?;
    // The goal region: its base x/y intervals (±1 m about the start where free), on the ground.
    if d.goal.base_x.is_some() || d.goal.base_y.is_some() {
        let x = d.goal.base_x.unwrap_or([sx - 1.0, sx + 1.0]);
        let y = d.goal.base_y.unwrap_or([sy - 1.0, sy + 1.0]);
        rec.log_static(
            path(&["world", "goal"]),
            &rerun::Boxes3D::from_mins_and_sizes(
                [[x[0] as f32, y[0] as f32, h as f32]],
                [[(x[1] - x[0]) as f32, (y[1] - y[0]) as f32, 0.02]],
            )
            .with_colors([rerun::Color::from_unmultiplied_rgba(
                GOAL[0], GOAL[1], GOAL[2], GOAL[3],
            )])
            .with_labels(["goal"]),
        )?;
    }
    for o in &d.objects {
        log_ir_shapes(
            rec,
            &["world", "objects", &o.name],
            &o.shapes,
            OBJECT,
            &mut warnings,
        )?;
    }
    Ok(warnings)
}

/// The object body's pose at coordinates `q` (the IR's object model).
pub fn object_pose(ir: &ProblemIr, object: usize, q: &[f64]) -> Isometry3<f64> {
    let q = locoman_model::nalgebra::DVector::from_column_slice(q);
    ir.object_models()[object].body_pose(&q)
}

/// A vector as f32.
pub fn v3(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

//! Validation of a parsed URDF and construction of the merged kinematic tree.

use super::LoadOptions;
use super::scan::Scan;
use crate::error::{ModelError, ModelErrorKind as K, Warning};
use crate::geometry::{LinkGeometry, Shape};
use crate::robot::{Body, Frame, FrameKind, Joint, JointKind, JointLimits, Link, RobotModel};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let r = UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]);
    Isometry3::from_parts(Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]), r)
}

/// Fails with a `NonFinite` error naming `element` when any value is NaN or infinite.
fn finite(
    values: &[f64],
    element: &str,
    what: &str,
    line: Option<usize>,
) -> Result<(), ModelError> {
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(ModelError::new(
            K::NonFinite,
            element,
            format!("{what} contains {v}, which is not a finite number"),
        )
        .at_line(line));
    }
    Ok(())
}

fn check_pose(p: &urdf_rs::Pose, element: &str, line: Option<usize>) -> Result<(), ModelError> {
    finite(&p.xyz[..], element, "<origin xyz>", line)?;
    finite(&p.rpy[..], element, "<origin rpy>", line)
}

/// Mass and inertia rules: negative mass is an error; zero mass is allowed only with zero inertia
/// (a massless frame link); a negative principal moment is an error; a singular inertia with
/// positive mass is a warning (published models use such tensors on dummy links).
fn check_inertial(
    link: &urdf_rs::Link,
    explicit: bool,
    line: Option<usize>,
    warnings: &mut Vec<Warning>,
) -> Result<(), ModelError> {
    let el = format!("link \"{}\" <inertial>", link.name);
    let i = &link.inertial;
    check_pose(&i.origin, &el, line)?;
    let t = &i.inertia;
    finite(&[i.mass.value], &el, "<mass value>", line)?;
    finite(
        &[t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz],
        &el,
        "<inertia>",
        line,
    )?;
    let m = i.mass.value;
    let tensor = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    let scale = tensor.abs().max();
    if m < 0.0 {
        return Err(ModelError::new(
            K::InvalidMass,
            el,
            format!("mass must not be negative, got {m}"),
        )
        .at_line(line));
    }
    if m == 0.0 {
        if explicit && scale > 0.0 {
            return Err(ModelError::new(
                K::InvalidMass,
                el,
                "mass is 0 but the inertia is not; a massless link must have zero inertia",
            )
            .at_line(line));
        }
        return Ok(());
    }
    let eig = tensor.symmetric_eigenvalues();
    let min = eig.min();
    let tol = 1e-12 * scale.max(f64::MIN_POSITIVE);
    if min < -tol {
        return Err(ModelError::new(
            K::InvalidInertia,
            el,
            format!(
                "inertia is not positive definite (principal moments {:.6e}, {:.6e}, {:.6e})",
                eig[0], eig[1], eig[2]
            ),
        )
        .at_line(line));
    }
    if min <= tol {
        warnings.push(Warning {
            line,
            element: el,
            message: format!("inertia is singular (smallest principal moment {min:.3e}); accepted"),
        });
    }
    Ok(())
}

fn check_joint(j: &urdf_rs::Joint, line: Option<usize>) -> Result<(), ModelError> {
    let el = format!("joint \"{}\"", j.name);
    check_pose(&j.origin, &el, line)?;
    finite(&j.axis.xyz[..], &el, "<axis xyz>", line)?;
    let l = &j.limit;
    for (what, v) in [
        ("lower", l.lower),
        ("upper", l.upper),
        ("velocity", l.velocity),
        ("effort", l.effort),
    ] {
        if v.is_nan() {
            return Err(
                ModelError::new(K::NonFinite, el, format!("<limit {what}> is NaN")).at_line(line),
            );
        }
    }
    if j.joint_type != urdf_rs::JointType::Fixed {
        let a = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
        if a.norm() < 1e-9 {
            return Err(ModelError::new(
                K::InvalidValue,
                el,
                "<axis xyz> must be a non-zero vector",
            )
            .at_line(line));
        }
    }
    let bounded = matches!(
        j.joint_type,
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Prismatic
    );
    if bounded && l.lower > l.upper {
        return Err(ModelError::new(
            K::InvalidValue,
            el,
            format!("<limit> lower {} is above upper {}", l.lower, l.upper),
        )
        .at_line(line));
    }
    if l.velocity < 0.0 || l.effort < 0.0 {
        return Err(ModelError::new(
            K::InvalidValue,
            el,
            "<limit> velocity and effort must not be negative",
        )
        .at_line(line));
    }
    Ok(())
}

/// Resolves a mesh URI to an existing file.
fn resolve_mesh(
    uri: &str,
    base_dir: Option<&Path>,
    options: &LoadOptions,
) -> (Option<PathBuf>, Vec<PathBuf>) {
    let mut tried = Vec::new();
    let mut candidates: Vec<PathBuf> = Vec::new();
    if let Some(rest) = uri.strip_prefix("package://") {
        let (pkg, sub) = rest.split_once('/').unwrap_or((rest, ""));
        let mut dirs: Vec<PathBuf> = options.package_paths.clone();
        if let Ok(env) = std::env::var("ROS_PACKAGE_PATH") {
            dirs.extend(std::env::split_paths(&env));
        }
        for d in &dirs {
            candidates.push(d.join(pkg).join(sub));
            if d.file_name().is_some_and(|n| n == pkg) {
                candidates.push(d.join(sub));
            }
        }
        let mut anc = base_dir;
        while let Some(a) = anc {
            if a.file_name().is_some_and(|n| n == pkg) {
                candidates.push(a.join(sub));
            }
            anc = a.parent();
        }
    } else if let Some(abs) = uri.strip_prefix("file://") {
        candidates.push(PathBuf::from(abs));
    } else {
        let p = PathBuf::from(uri);
        candidates.push(match base_dir {
            Some(b) if p.is_relative() => b.join(p),
            _ => p,
        });
    }
    for c in candidates {
        if c.is_file() {
            return (Some(c), tried);
        }
        tried.push(c);
    }
    (None, tried)
}

fn geometry(
    g: &urdf_rs::Geometry,
    origin: &urdf_rs::Pose,
    name: Option<&String>,
    el: &str,
    ctx: (Option<usize>, Option<&Path>, &LoadOptions),
    warnings: &mut Vec<Warning>,
) -> Result<LinkGeometry, ModelError> {
    let (line, base_dir, options) = ctx;
    check_pose(origin, el, line)?;
    let nonneg = |vals: &[f64]| -> Result<(), ModelError> {
        finite(vals, el, "<geometry>", line)?;
        if vals.iter().any(|v| *v < 0.0) {
            return Err(ModelError::new(
                K::InvalidValue,
                el,
                "<geometry> sizes must not be negative",
            )
            .at_line(line));
        }
        Ok(())
    };
    let shape = match g {
        urdf_rs::Geometry::Box { size } => {
            nonneg(&size[..])?;
            Shape::Box { size: size.0 }
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            nonneg(&[*radius, *length])?;
            Shape::Cylinder {
                radius: *radius,
                length: *length,
            }
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            nonneg(&[*radius, *length])?;
            Shape::Capsule {
                radius: *radius,
                length: *length,
            }
        }
        urdf_rs::Geometry::Sphere { radius } => {
            nonneg(&[*radius])?;
            Shape::Sphere { radius: *radius }
        }
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let scale = scale.map(|s| s.0).unwrap_or([1.0; 3]);
            finite(&scale, el, "<mesh scale>", line)?;
            let (path, tried) = resolve_mesh(filename, base_dir, options);
            if path.is_none() {
                let list: Vec<String> = tried.iter().map(|p| p.display().to_string()).collect();
                warnings.push(Warning {
                    line,
                    element: el.to_string(),
                    message: format!("mesh \"{filename}\" not found (tried: {}); the link's other shapes are used", list.join(", ")),
                });
            }
            Shape::Mesh {
                uri: filename.clone(),
                path,
                scale,
            }
        }
    };
    Ok(LinkGeometry {
        name: name.cloned(),
        origin: pose(origin),
        shape,
    })
}

/// Accumulates inertia about the body origin so lumping is a sum.
#[derive(Clone, Copy)]
struct Lump {
    m: f64,
    mc: Vector3<f64>,
    i_origin: Matrix3<f64>,
}

fn parallel_axis(m: f64, d: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m
}

pub(super) fn build(
    robot: &urdf_rs::Robot,
    scan: &Scan,
    base_dir: Option<&Path>,
    options: &LoadOptions,
) -> Result<RobotModel, ModelError> {
    let mut warnings = Vec::new();
    let link_line = |n: &str| scan.link_lines.get(n).copied();
    let joint_line = |n: &str| scan.joint_lines.get(n).copied();
    if robot.links.is_empty() {
        return Err(ModelError::new(
            K::MultipleRoots,
            "<robot>",
            "the robot has no links",
        ));
    }
    let mut link_idx: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_idx.insert(l.name.as_str(), i).is_some() {
            return Err(ModelError::new(
                K::DuplicateName,
                format!("link \"{}\"", l.name),
                "a link with this name already exists",
            )
            .at_line(scan.duplicate_link_lines.get(&l.name).copied()));
        }
        check_inertial(
            l,
            scan.explicit_inertial.contains(&l.name),
            link_line(&l.name),
            &mut warnings,
        )?;
    }
    let mut joint_names: HashMap<&str, usize> = HashMap::new();
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        let el = format!("joint \"{}\"", j.name);
        let line = joint_line(&j.name);
        if joint_names.insert(j.name.as_str(), ji).is_some() {
            return Err(ModelError::new(
                K::DuplicateName,
                el,
                "a joint with this name already exists",
            )
            .at_line(line));
        }
        check_joint(j, line)?;
        let parent = *link_idx.get(j.parent.link.as_str()).ok_or_else(|| {
            ModelError::new(
                K::MissingLink,
                &el,
                format!("parent link \"{}\" does not exist", j.parent.link),
            )
            .at_line(line)
        })?;
        let child = *link_idx.get(j.child.link.as_str()).ok_or_else(|| {
            ModelError::new(
                K::MissingLink,
                &el,
                format!("child link \"{}\" does not exist", j.child.link),
            )
            .at_line(line)
        })?;
        if parent == child {
            return Err(ModelError::new(
                K::KinematicLoop,
                el,
                "parent and child are the same link",
            )
            .at_line(line));
        }
        if let Some(other) = parent_joint[child] {
            return Err(ModelError::new(
                K::KinematicLoop,
                el,
                format!(
                    "link \"{}\" already has parent joint \"{}\"; kinematic loops are not supported",
                    j.child.link, robot.joints[other].name
                ),
            )
            .at_line(line));
        }
        parent_joint[child] = Some(ji);
        children[parent].push(ji);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parent_joint[i].is_none())
        .collect();
    if roots.is_empty() {
        return Err(ModelError::new(
            K::KinematicLoop,
            "<robot>",
            "every link has a parent joint: the joints form a loop",
        ));
    }
    if roots.len() > 1 {
        let names: Vec<String> = roots
            .iter()
            .map(|&i| format!("\"{}\"", robot.links[i].name))
            .collect();
        return Err(ModelError::new(
            K::MultipleRoots,
            format!("link \"{}\"", robot.links[roots[1]].name),
            format!(
                "the robot has several root links ({}); exactly one link may have no parent joint",
                names.join(", ")
            ),
        )
        .at_line(link_line(&robot.links[roots[1]].name)));
    }

    // Depth-first walk from the root; children in document order.
    let root = roots[0];
    let link_names: std::collections::HashSet<&str> =
        robot.links.iter().map(|l| l.name.as_str()).collect();
    let mut bodies: Vec<Body> = Vec::new();
    let mut lumps: Vec<Lump> = Vec::new();
    let mut joints: Vec<Joint> = Vec::new();
    let mut frames: Vec<Frame> = Vec::new();
    let mut links: Vec<Link> = Vec::new();
    let mut visited = vec![false; robot.links.len()];
    bodies.push(Body {
        link: robot.links[root].name.clone(),
        parent: None,
        joint: None,
        placement: Isometry3::identity(),
        mass: 0.0,
        com: Vector3::zeros(),
        inertia: Matrix3::zeros(),
    });
    lumps.push(Lump {
        m: 0.0,
        mc: Vector3::zeros(),
        i_origin: Matrix3::zeros(),
    });
    let mut stack: Vec<(usize, Attach)> = vec![(
        root,
        Attach::Fixed {
            body: 0,
            t_bl: Isometry3::identity(),
            joint: None,
        },
    )];
    while let Some((li, attach)) = stack.pop() {
        visited[li] = true;
        let l = &robot.links[li];
        let line = link_line(&l.name);
        let (body, t_bl) = match attach {
            Attach::Fixed { body, t_bl, joint } => {
                if let Some(ji) = joint {
                    let name = &robot.joints[ji].name;
                    // A fixed joint's frame is its child link's frame; a link of the same name wins.
                    if !link_names.contains(name.as_str()) {
                        frames.push(Frame {
                            name: name.clone(),
                            kind: FrameKind::FixedJoint,
                            body,
                            placement: t_bl,
                        });
                    }
                }
                (body, t_bl)
            }
            Attach::Joint {
                ji,
                kind,
                parent,
                placement,
            } => {
                let j = &robot.joints[ji];
                let b = bodies.len();
                let a = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]).normalize();
                let limits = match kind {
                    JointKind::Continuous => JointLimits {
                        lower: f64::NEG_INFINITY,
                        upper: f64::INFINITY,
                        velocity: j.limit.velocity,
                        effort: j.limit.effort,
                    },
                    _ => JointLimits {
                        lower: j.limit.lower,
                        upper: j.limit.upper,
                        velocity: j.limit.velocity,
                        effort: j.limit.effort,
                    },
                };
                joints.push(Joint {
                    name: j.name.clone(),
                    kind,
                    axis: a,
                    limits,
                    body: b,
                });
                bodies.push(Body {
                    link: l.name.clone(),
                    parent: Some(parent),
                    joint: Some(joints.len() - 1),
                    placement,
                    mass: 0.0,
                    com: Vector3::zeros(),
                    inertia: Matrix3::zeros(),
                });
                lumps.push(Lump {
                    m: 0.0,
                    mc: Vector3::zeros(),
                    i_origin: Matrix3::zeros(),
                });
                (b, Isometry3::identity())
            }
        };
        frames.push(Frame {
            name: l.name.clone(),
            kind: FrameKind::Link,
            body,
            placement: t_bl,
        });
        let mut collisions = Vec::new();
        for (k, c) in l.collision.iter().enumerate() {
            let el = format!("link \"{}\" <collision> #{}", l.name, k + 1);
            collisions.push(geometry(
                &c.geometry,
                &c.origin,
                c.name.as_ref(),
                &el,
                (line, base_dir, options),
                &mut warnings,
            )?);
        }
        let mut visuals = Vec::new();
        for (k, v) in l.visual.iter().enumerate() {
            let el = format!("link \"{}\" <visual> #{}", l.name, k + 1);
            visuals.push(geometry(
                &v.geometry,
                &v.origin,
                v.name.as_ref(),
                &el,
                (line, base_dir, options),
                &mut warnings,
            )?);
        }
        links.push(Link {
            name: l.name.clone(),
            frame: frames.len() - 1,
            collisions,
            visuals,
        });
        let m = l.inertial.mass.value;
        if m > 0.0 {
            let t_bi = t_bl * pose(&l.inertial.origin);
            let t = &l.inertial.inertia;
            let local = Matrix3::new(
                t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
            );
            let r = t_bi.rotation.to_rotation_matrix();
            let ic = r.matrix() * local * r.matrix().transpose();
            let c = t_bi.translation.vector;
            let lump = &mut lumps[body];
            lump.m += m;
            lump.mc += c * m;
            lump.i_origin += ic + parallel_axis(m, &c);
        }
        // Children, pushed in reverse so they pop in document order.
        for &ji in children[li].iter().rev() {
            let j = &robot.joints[ji];
            let child = link_idx[j.child.link.as_str()];
            let t_bj = t_bl * pose(&j.origin);
            let attach = match j.joint_type {
                urdf_rs::JointType::Fixed => Attach::Fixed {
                    body,
                    t_bl: t_bj,
                    joint: Some(ji),
                },
                urdf_rs::JointType::Revolute => Attach::Joint {
                    ji,
                    kind: JointKind::Revolute,
                    parent: body,
                    placement: t_bj,
                },
                urdf_rs::JointType::Continuous => Attach::Joint {
                    ji,
                    kind: JointKind::Continuous,
                    parent: body,
                    placement: t_bj,
                },
                urdf_rs::JointType::Prismatic => Attach::Joint {
                    ji,
                    kind: JointKind::Prismatic,
                    parent: body,
                    placement: t_bj,
                },
                _ => {
                    return Err(ModelError::new(
                        K::UnknownJointType,
                        format!("joint \"{}\"", j.name),
                        "unsupported joint type",
                    )
                    .at_line(joint_line(&j.name)));
                }
            };
            stack.push((child, attach));
        }
    }
    if let Some(li) = visited.iter().position(|v| !v) {
        let name = &robot.links[li].name;
        return Err(ModelError::new(
            K::KinematicLoop,
            format!("link \"{name}\""),
            "is not reachable from the root link: its joints form a loop",
        )
        .at_line(link_line(name)));
    }
    for (b, lump) in bodies.iter_mut().zip(&lumps) {
        b.mass = lump.m;
        if lump.m > 0.0 {
            b.com = lump.mc / lump.m;
            b.inertia = lump.i_origin - parallel_axis(lump.m, &b.com);
        }
    }
    let total_mass: f64 = bodies.iter().map(|b| b.mass).sum();
    if total_mass <= 0.0 {
        return Err(ModelError::new(
            K::InvalidMass,
            format!("robot \"{}\"", robot.name),
            "total mass is zero: no link has an <inertial> mass",
        ));
    }
    let frame_index = frames
        .iter()
        .enumerate()
        .rev()
        .map(|(i, f)| (f.name.clone(), i))
        .collect();
    let joint_index = joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.clone(), i))
        .collect();
    Ok(RobotModel {
        name: robot.name.clone(),
        bodies,
        joints,
        frames,
        links,
        disabled_collisions: Vec::new(),
        warnings,
        frame_index,
        joint_index,
        total_mass,
    })
}

/// How a link hangs off the tree when the walk reaches it.
enum Attach {
    /// Rigidly on `body` at `t_bl`, through fixed joint `joint` (none for the root).
    Fixed {
        body: usize,
        t_bl: Isometry3<f64>,
        joint: Option<usize>,
    },
    /// Through actuated joint `ji` placed at `placement` in body `parent`.
    Joint {
        ji: usize,
        kind: JointKind,
        parent: usize,
        placement: Isometry3<f64>,
    },
}

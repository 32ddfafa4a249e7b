//! `object` blocks: an articulated object (one `joint`) or a free `planar` body, its mass and
//! passive dynamics, shapes and affordances. Also the shape blocks shared with `environment`.

use super::{ANGLE, LENGTH, PLAIN, param, unit_vector, vec3};
use crate::ast::*;
use crate::diagnostic::{Code, Diagnostic};
use crate::eval::Value;
use crate::reader::{BlockRef, Bounds, Cx, Reader, check_bounds, to_param, to_vec3, type_error};
use crate::span::Spanned;
use crate::units::Dim;

/// Default tanh smoothing velocity of friction terms (rad/s or m/s); see formulation.md §6.
pub const DEFAULT_SMOOTHING: f64 = 0.05;

pub fn lower(cx: &mut Cx<'_>, name: Spanned<String>, b: &BlockRef<'_>) -> Object {
    let mut r = b.reader(cx, &format!("object `{}`", name.value));
    let joints = r.named_blocks(cx, "joint");
    let planar = r.block(cx, "planar");
    let kind = match (joints.first(), planar) {
        (Some((jn, jb)), None) => {
            for (extra, _) in joints.iter().skip(1) {
                cx.error(
                    Diagnostic::error(Code::Duplicate, extra.span, "an object has one joint")
                        .with_label(jn.span, "first joint")
                        .with_help("model each articulated part as its own object"),
                );
            }
            ObjectKind::Articulated(joint(cx, jn.clone(), jb))
        }
        (None, Some(pb)) => ObjectKind::Planar(planar_body(cx, &pb)),
        (Some((jn, _)), Some(pb)) => {
            cx.error(
                Diagnostic::error(
                    Code::Inconsistent,
                    pb.block.kind.span,
                    "an object is either articulated (`joint`) or free (`planar`), not both",
                )
                .with_label(jn.span, "joint declared here"),
            );
            ObjectKind::Planar(planar_body(cx, &pb))
        }
        (None, None) => {
            cx.error(
                Diagnostic::error(
                    Code::Missing,
                    r.span(),
                    format!(
                        "object `{}` has neither a `joint` nor a `planar` block",
                        name.value
                    ),
                )
                .with_help("add `joint hinge { type = revolute ... }` or `planar { ... }`"),
            );
            ObjectKind::Planar(PlanarBody {
                ground_friction: param(0.0, r.span()),
                contact_points: Vec::new(),
                span: r.span(),
            })
        }
    };
    let mass = r.req_bounded(cx, "mass", &[Dim::MASS], "a mass", Bounds::POSITIVE);
    let inertia = r.req_bounded(
        cx,
        "inertia",
        &[Dim::INERTIA],
        "an inertia",
        Bounds::POSITIVE,
    );
    let dynamics = dynamics(cx, &mut r, &kind);
    let shapes = shapes(cx, &mut r);
    let affordances = affordances(cx, &mut r);
    check_faces(cx, &shapes, &affordances);
    r.finish(cx);
    Object {
        name,
        kind,
        mass,
        inertia,
        dynamics,
        shapes,
        affordances,
        span: b.span(),
    }
}

fn joint(cx: &mut Cx<'_>, name: Spanned<String>, b: &BlockRef<'_>) -> ObjectJoint {
    let mut r = b.reader(cx, &format!("joint `{}`", name.value));
    if !r.has("type") {
        r.missing(cx, "type", "`revolute` or `prismatic`");
    }
    let kind = r
        .choice(
            cx,
            "type",
            &[
                ("revolute", JointKind::Revolute),
                ("prismatic", JointKind::Prismatic),
            ],
        )
        .map_or(JointKind::Revolute, |k| k.value);
    let anchor = r.req_vec3(cx, "anchor", Dim::LENGTH);
    let axis = r.req_vec3(cx, "axis", Dim::NONE);
    let axis = unit_vector(cx, axis, "a joint axis");
    let dim = if kind == JointKind::Revolute {
        ANGLE
    } else {
        LENGTH
    };
    if !r.has("range") {
        r.missing(cx, "range", "a range like `0 deg..90 deg`");
    }
    let range = r.interval(cx, "range", dim).unwrap_or(Interval {
        lo: 0.0,
        hi: 0.0,
        span: r.span(),
    });
    r.finish(cx);
    ObjectJoint {
        name,
        kind,
        anchor,
        axis,
        range,
        span: b.span(),
    }
}

fn planar_body(cx: &mut Cx<'_>, b: &BlockRef<'_>) -> PlanarBody {
    let mut r = b.reader(cx, "`planar`");
    let ground_friction = r.req_bounded(
        cx,
        "ground_friction",
        PLAIN,
        "a friction coefficient",
        Bounds::NON_NEGATIVE,
    );
    let mut contact_points = Vec::new();
    match r.value(cx, "contact_points") {
        Some((v, _)) => match &v.v {
            Value::List(items) if !items.is_empty() => {
                for it in items {
                    if let Some(p) = to_vec3(cx, it, Dim::LENGTH) {
                        contact_points.push(p);
                    }
                }
            }
            other => cx.error(type_error(
                v.span,
                "a non-empty list of points `[[x, y, z], ...]`",
                other,
            )),
        },
        None => r.missing(cx, "contact_points", "a list of points"),
    }
    r.finish(cx);
    PlanarBody {
        ground_friction,
        contact_points,
        span: b.span(),
    }
}

fn dynamics(cx: &mut Cx<'_>, r: &mut Reader<'_>, kind: &ObjectKind) -> Dynamics {
    let zero = |r: &Reader<'_>| param(0.0, r.span());
    let Some(db) = r.block(cx, "dynamics") else {
        return Dynamics {
            damping: zero(r),
            coulomb: zero(r),
            stiction: zero(r),
            stiffness: zero(r),
            rest: zero(r),
            smoothing: param(DEFAULT_SMOOTHING, r.span()),
        };
    };
    let mut d = db.reader(cx, "`dynamics`");
    let (damp, force, stiff, pos, vel) = match kind {
        ObjectKind::Articulated(j) if j.kind == JointKind::Prismatic => (
            Dim::LINEAR_DAMPING,
            Dim::FORCE,
            Dim::LINEAR_STIFFNESS,
            Dim::LENGTH,
            Dim::VELOCITY,
        ),
        ObjectKind::Articulated(_) => (
            Dim::ROTATIONAL_DAMPING,
            Dim::TORQUE,
            Dim::ROTATIONAL_STIFFNESS,
            Dim::ANGLE,
            Dim::ANGULAR_VELOCITY,
        ),
        ObjectKind::Planar(_) => (
            Dim::LINEAR_DAMPING,
            Dim::FORCE,
            Dim::LINEAR_STIFFNESS,
            Dim::LENGTH,
            Dim::VELOCITY,
        ),
    };
    let damping = d.quantity_or(cx, "damping", damp, 0.0);
    let planar = matches!(kind, ObjectKind::Planar(_));
    let (coulomb, stiction, stiffness, rest, smoothing) = if planar {
        (
            zero(&d),
            zero(&d),
            zero(&d),
            zero(&d),
            d.quantity_or(cx, "smoothing", vel, DEFAULT_SMOOTHING),
        )
    } else {
        (
            d.quantity_or(cx, "coulomb", force, 0.0),
            d.quantity_or(cx, "stiction", force, 0.0),
            d.quantity_or(cx, "stiffness", stiff, 0.0),
            d.quantity_or(cx, "rest", pos, 0.0),
            d.quantity_or(cx, "smoothing", vel, DEFAULT_SMOOTHING),
        )
    };
    for (p, what) in [
        (&damping, "a damping"),
        (&coulomb, "a Coulomb friction"),
        (&stiction, "a stiction"),
        (&stiffness, "a stiffness"),
    ] {
        check_bounds(cx, p, what, Some(0.0), None, false);
    }
    check_bounds(
        cx,
        &smoothing,
        "a smoothing velocity",
        Some(0.0),
        None,
        true,
    );
    d.finish(cx);
    Dynamics {
        damping,
        coulomb,
        stiction,
        stiffness,
        rest,
        smoothing,
    }
}

/// Shape blocks (`box`, `cylinder`, `sphere`, `capsule`, `mesh`) of an object or environment.
pub fn shapes(cx: &mut Cx<'_>, r: &mut Reader<'_>) -> Vec<Shape> {
    let mut out: Vec<Shape> = Vec::new();
    for kind in ["box", "cylinder", "sphere", "capsule", "mesh"] {
        for (name, b) in r.named_blocks(cx, kind) {
            if let Some(first) = out.iter().find(|s| s.name.value == name.value) {
                cx.error(
                    Diagnostic::error(
                        Code::Duplicate,
                        name.span,
                        format!("two shapes are named `{}`", name.value),
                    )
                    .with_label(first.name.span, "first defined here"),
                );
                continue;
            }
            out.push(shape(cx, kind, name, &b));
        }
    }
    out.sort_by_key(|s| s.span.start);
    out
}

fn positive(cx: &mut Cx<'_>, r: &mut Reader<'_>, key: &'static str, what: &str) -> Param {
    r.req_bounded(cx, key, LENGTH, what, Bounds::POSITIVE)
}

fn shape(cx: &mut Cx<'_>, kind: &str, name: Spanned<String>, b: &BlockRef<'_>) -> Shape {
    let mut r = b.reader(cx, &format!("{kind} `{}`", name.value));
    let geometry = match kind {
        "box" => {
            let size = r.req_vec3(cx, "size", Dim::LENGTH);
            if size.value.iter().any(|x| *x <= 0.0) {
                cx.error(Diagnostic::error(
                    Code::OutOfRange,
                    size.span,
                    "box sizes must be positive",
                ));
            }
            Geometry::Box { size }
        }
        "cylinder" => Geometry::Cylinder {
            radius: positive(cx, &mut r, "radius", "a radius"),
            length: positive(cx, &mut r, "length", "a length"),
        },
        "sphere" => Geometry::Sphere {
            radius: positive(cx, &mut r, "radius", "a radius"),
        },
        "capsule" => Geometry::Capsule {
            radius: positive(cx, &mut r, "radius", "a radius"),
            length: positive(cx, &mut r, "length", "a length"),
        },
        _ => {
            let file = r.req_text(cx, "file");
            let file = Spanned::new(cx.resolve_path(file.span, &file.value), file.span);
            let scale = r
                .vec3(cx, "scale", Dim::NONE)
                .unwrap_or(vec3([1.0; 3], r.span()));
            Geometry::Mesh { file, scale }
        }
    };
    let pose = pose(cx, &mut r);
    r.finish(cx);
    Shape {
        name,
        geometry,
        pose,
        span: b.span(),
    }
}

fn pose(cx: &mut Cx<'_>, r: &mut Reader<'_>) -> Pose {
    let position = r
        .vec3(cx, "position", Dim::LENGTH)
        .unwrap_or(vec3([0.0; 3], r.span()));
    let rpy = r
        .vec3(cx, "rpy", Dim::ANGLE)
        .unwrap_or(vec3([0.0; 3], r.span()));
    Pose { position, rpy }
}

fn affordances(cx: &mut Cx<'_>, r: &mut Reader<'_>) -> Vec<Affordance> {
    let mut out = Vec::new();
    for (name, b) in r.named_blocks(cx, "affordance") {
        let mut a = b.reader(cx, &format!("affordance `{}`", name.value));
        if !a.has("type") {
            a.missing(
                cx,
                "type",
                "`prehensile_point`, `nonprehensile_point` or `nonprehensile_surface`",
            );
        }
        #[derive(Clone, Copy)]
        enum K {
            Pp,
            Np,
            Ns,
        }
        let k = a.choice(
            cx,
            "type",
            &[
                ("prehensile_point", K::Pp),
                ("nonprehensile_point", K::Np),
                ("nonprehensile_surface", K::Ns),
            ],
        );
        let friction = a.req_bounded(
            cx,
            "friction",
            PLAIN,
            "a friction coefficient",
            Bounds::NON_NEGATIVE,
        );
        let kind = match k.map(|k| k.value) {
            Some(K::Pp) | None => {
                let position = a.req_vec3(cx, "position", Dim::LENGTH);
                let approach = a
                    .vec3(cx, "approach", Dim::NONE)
                    .map(|v| unit_vector(cx, v, "an approach direction"));
                AffordanceKind::PrehensilePoint { position, approach }
            }
            Some(K::Np) => {
                let position = a.req_vec3(cx, "position", Dim::LENGTH);
                let normal = a.req_vec3(cx, "normal", Dim::NONE);
                AffordanceKind::NonprehensilePoint {
                    position,
                    normal: unit_vector(cx, normal, "a normal"),
                }
            }
            Some(K::Ns) => AffordanceKind::NonprehensileSurface(surface(cx, &mut a)),
        };
        a.finish(cx);
        out.push(Affordance {
            name,
            kind,
            friction,
            span: b.span(),
        });
    }
    out
}

fn surface(cx: &mut Cx<'_>, a: &mut Reader<'_>) -> Surface {
    if let Some(shape) = a.text(cx, "shape") {
        let face = match a.text(cx, "face") {
            Some(f) => {
                let face = match f.value.as_str() {
                    "+x" => Some(Face::PosX),
                    "-x" => Some(Face::NegX),
                    "+y" => Some(Face::PosY),
                    "-y" => Some(Face::NegY),
                    "+z" => Some(Face::PosZ),
                    "-z" => Some(Face::NegZ),
                    _ => None,
                };
                face.unwrap_or_else(|| {
                    cx.error(
                        Diagnostic::error(
                            Code::InvalidChoice,
                            f.span,
                            format!("`{}` is not a box face", f.value),
                        )
                        .with_help("faces are \"+x\", \"-x\", \"+y\", \"-y\", \"+z\", \"-z\""),
                    );
                    Face::PosX
                });
                Spanned::new(face.unwrap_or(Face::PosX), f.span)
            }
            None => {
                a.missing(cx, "face", "a box face such as \"+x\"");
                Spanned::new(Face::PosX, a.span())
            }
        };
        return Surface::Face { shape, face };
    }
    let center = a.req_vec3(cx, "center", Dim::LENGTH);
    let normal = a.req_vec3(cx, "normal", Dim::NONE);
    let normal = unit_vector(cx, normal, "a normal");
    let width_axis = match a.vec3(cx, "width_axis", Dim::NONE) {
        Some(w) => {
            let w = unit_vector(cx, w, "a width axis");
            let dot: f64 = w.value.iter().zip(normal.value).map(|(x, y)| x * y).sum();
            if dot.abs() > 1e-6 {
                cx.error(Diagnostic::error(
                    Code::Inconsistent,
                    w.span,
                    "the width axis must be perpendicular to the normal",
                ));
            }
            w
        }
        None => default_width_axis(normal),
    };
    let size = match a.value(cx, "size") {
        Some((v, _)) => match &v.v {
            Value::List(items) if items.len() == 2 => {
                let w = to_param(cx, &items[0], LENGTH).unwrap_or(param(0.0, v.span));
                let h = to_param(cx, &items[1], LENGTH).unwrap_or(param(0.0, v.span));
                for p in [&w, &h] {
                    check_bounds(cx, p, "a rectangle side", Some(0.0), None, true);
                }
                [w, h]
            }
            other => {
                cx.error(type_error(v.span, "a list `[width, height]`", other));
                [param(0.0, v.span), param(0.0, v.span)]
            }
        },
        None => {
            a.missing(cx, "size", "`[width, height]`");
            [param(0.0, a.span()), param(0.0, a.span())]
        }
    };
    Surface::Rectangle {
        center,
        normal,
        width_axis,
        size,
    }
}

/// A unit vector perpendicular to `n`: horizontal when `n` is not vertical.
fn default_width_axis(n: Vec3) -> Vec3 {
    let [x, y, z] = n.value;
    let (a, b, c) = if z.abs() < 0.9 {
        (-y, x, 0.0)
    } else {
        (1.0, 0.0, 0.0)
    };
    let len = (a * a + b * b + c * c).sqrt();
    vec3([a / len, b / len, c / len], n.span)
}

/// A surface given as a face must name one of the object's box shapes.
fn check_faces(cx: &mut Cx<'_>, shapes: &[Shape], affordances: &[Affordance]) {
    for a in affordances {
        let AffordanceKind::NonprehensileSurface(Surface::Face { shape, .. }) = &a.kind else {
            continue;
        };
        match shapes.iter().find(|s| s.name.value == shape.value) {
            Some(s) if matches!(s.geometry, Geometry::Box { .. }) => {}
            Some(s) => cx.error(
                Diagnostic::error(Code::Inconsistent, shape.span, format!("`{}` is not a box, so it has no faces", shape.value))
                    .with_label(s.name.span, "shape defined here")
                    .with_help("use a box shape, or give the surface as a rectangle (`center`, `normal`, `size`)"),
            ),
            None => {
                let names: Vec<&str> = shapes.iter().map(|s| s.name.value.as_str()).collect();
                super::refs::unknown_name(cx, "shape", shape, &names);
            }
        }
    }
}

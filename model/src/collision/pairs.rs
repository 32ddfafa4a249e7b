//! Collision bodies, the filtered set of shape pairs to check, and their batch
//! evaluation.
//!
//! A [`CollisionModel`] holds bodies in a fixed order; each is a robot link, an
//! object body or an environment body with a list of shapes in its own frame. It
//! does not know how bodies are posed: [`CollisionModel::evaluate`] takes one world
//! pose per body in that order (so the robot's links can be added in the
//! kinematic model's link order and its forward kinematics output used directly,
//! followed by the object's body pose and the fixed environment poses).
//!
//! Pair set (built once by [`CollisionModel::new`] from a [`PairFilter`]):
//! * robot–self: every two robot links, except the same link, links within
//!   `adjacency_depth` joints of each other in the kinematic tree (1 = parent and
//!   child, the SRDF "Adjacent" rule) and pairs in `disabled` (SRDF
//!   `disable_collisions`);
//! * robot–object, robot–environment, object–environment: every such two bodies,
//!   except pairs in `disabled`;
//! * each kind can be switched off; object–object and environment–environment
//!   pairs are never made.
//!
//! A pair is between two *shapes*; bodies with several shapes give several pairs.
//! Each pair carries a margin (the constraint is `d − margin ≥ 0`): the kind's
//! default unless `margin_overrides` names the two bodies.

use nalgebra::{Isometry3, Vector6};

use super::distance::{SignedDistance, pose_is_finite, signed_distance};
use super::{CollisionError, CollisionShape};

/// What a body is, for pair generation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// A robot link; `parent` is the index (in the body list) of its parent link,
    /// `None` for the root.
    RobotLink {
        /// Parent link's body index.
        parent: Option<usize>,
    },
    /// The manipulated object's moving body.
    Object,
    /// A static environment body (walls, the dishwasher's cabinet, …).
    Environment,
}

/// A body's collision geometry: a robot link's, the object's or an obstacle's
/// shapes in the body frame (built from URDF elements by [`super::robot_collision`],
/// or directly from numbers for objects and the environment).
#[derive(Debug, Clone)]
pub struct CollisionBody {
    /// Unique body name (URDF link name, object or obstacle name).
    pub name: String,
    /// Robot link, object or environment.
    pub kind: BodyKind,
    /// Shapes in the body frame (may be empty: the body then has no pairs).
    pub shapes: Vec<CollisionShape>,
}

/// The kind of a pair, by the kinds of its two bodies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PairKind {
    /// Two robot links.
    RobotSelf,
    /// A robot link (a) and the object (b).
    RobotObject,
    /// A robot link (a) and an environment body (b).
    RobotEnvironment,
    /// The object (a) and an environment body (b).
    ObjectEnvironment,
}

/// Default margins per pair kind (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margins {
    /// Robot–self. Default 0.02.
    pub robot_self: f64,
    /// Robot–object. Default 0.02.
    pub robot_object: f64,
    /// Robot–environment. Default 0.05.
    pub robot_environment: f64,
    /// Object–environment. Default 0.01.
    pub object_environment: f64,
}

impl Default for Margins {
    fn default() -> Self {
        Self {
            robot_self: 0.02,
            robot_object: 0.02,
            robot_environment: 0.05,
            object_environment: 0.01,
        }
    }
}

/// Which pairs to generate; see the module doc. Validated by [`CollisionModel::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct PairFilter {
    /// Make robot–self pairs. Default true.
    pub robot_self: bool,
    /// Make robot–object pairs. Default true.
    pub robot_object: bool,
    /// Make robot–environment pairs. Default true.
    pub robot_environment: bool,
    /// Make object–environment pairs. Default true.
    pub object_environment: bool,
    /// Skip robot links at most this many joints apart (0 = only the same link).
    /// Default 1 (parent–child).
    pub adjacency_depth: usize,
    /// Unordered body-name pairs never checked (SRDF `disable_collisions`).
    pub disabled: Vec<(String, String)>,
    /// Margin per kind.
    pub margins: Margins,
    /// Unordered body-name pairs with their own margin.
    pub margin_overrides: Vec<(String, String, f64)>,
    /// Pairs whose distance certainly exceeds this are reported as inactive
    /// (skipped by [`CollisionModel::evaluate`]); default infinity (all reported).
    pub activation_distance: f64,
}

impl Default for PairFilter {
    fn default() -> Self {
        Self {
            robot_self: true,
            robot_object: true,
            robot_environment: true,
            object_environment: true,
            adjacency_depth: 1,
            disabled: Vec::new(),
            margins: Margins::default(),
            margin_overrides: Vec::new(),
            activation_distance: f64::INFINITY,
        }
    }
}

/// One shape pair to check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionPair {
    /// Kind of the pair.
    pub kind: PairKind,
    /// Body index of side a.
    pub body_a: usize,
    /// Shape index within body a.
    pub shape_a: usize,
    /// Body index of side b.
    pub body_b: usize,
    /// Shape index within body b.
    pub shape_b: usize,
    /// Required clearance: the constraint is `distance − margin ≥ 0`.
    pub margin: f64,
}

/// The evaluated distance of one pair, with its gradient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairDistance {
    /// Index into [`CollisionModel::pairs`].
    pub pair: usize,
    /// Distance, witness points and normal.
    pub distance: SignedDistance,
    /// `∂d/∂ξ` for body a's twist (linear, angular; world-aligned at its origin).
    pub gradient_a: Vector6<f64>,
    /// `∂d/∂ξ` for body b's twist.
    pub gradient_b: Vector6<f64>,
    /// The pair's margin.
    pub margin: f64,
}

impl PairDistance {
    /// The constraint value `distance − margin` (≥ 0 when satisfied).
    pub fn constraint(&self) -> f64 {
        self.distance.distance - self.margin
    }
}

/// Bodies and the filtered pair set.
#[derive(Debug, Clone)]
pub struct CollisionModel {
    bodies: Vec<CollisionBody>,
    pairs: Vec<CollisionPair>,
    activation_distance: f64,
}

impl CollisionModel {
    /// Validates the bodies and the filter and builds the pair set.
    pub fn new(bodies: Vec<CollisionBody>, filter: &PairFilter) -> Result<Self, CollisionError> {
        validate_bodies(&bodies)?;
        validate_filter(&bodies, filter)?;
        let depth = link_depths(&bodies);
        let mut pairs = Vec::new();
        for i in 0..bodies.len() {
            for j in (i + 1)..bodies.len() {
                let Some((kind, a, b)) = pair_kind(&bodies, i, j) else {
                    continue;
                };
                if !kind_enabled(filter, kind)
                    || names_listed(&filter.disabled, &bodies[a].name, &bodies[b].name)
                {
                    continue;
                }
                if kind == PairKind::RobotSelf
                    && tree_distance(&bodies, &depth, a, b) <= filter.adjacency_depth
                {
                    continue;
                }
                let margin = filter
                    .margin_overrides
                    .iter()
                    .find(|(x, y, _)| same_pair(x, y, &bodies[a].name, &bodies[b].name))
                    .map_or_else(|| kind_margin(&filter.margins, kind), |(_, _, m)| *m);
                for sa in 0..bodies[a].shapes.len() {
                    for sb in 0..bodies[b].shapes.len() {
                        pairs.push(CollisionPair {
                            kind,
                            body_a: a,
                            shape_a: sa,
                            body_b: b,
                            shape_b: sb,
                            margin,
                        });
                    }
                }
            }
        }
        Ok(Self {
            bodies,
            pairs,
            activation_distance: filter.activation_distance,
        })
    }

    /// The bodies, in the order poses are expected.
    pub fn bodies(&self) -> &[CollisionBody] {
        &self.bodies
    }

    /// Index of the body called `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The pairs, in a fixed order (bodies by index, then shapes).
    pub fn pairs(&self) -> &[CollisionPair] {
        &self.pairs
    }

    /// Distance and gradient of one pair.
    ///
    /// Returns `Ok(None)` when the pair is beyond the activation distance.
    pub fn evaluate_pair(
        &self,
        index: usize,
        poses: &[Isometry3<f64>],
    ) -> Result<Option<PairDistance>, CollisionError> {
        self.check_poses(poses)?;
        let pair = self.pairs.get(index).ok_or(CollisionError::PairIndex {
            index,
            count: self.pairs.len(),
        })?;
        Ok(self.eval(index, pair, poses))
    }

    /// Distances and gradients of every active pair, appended to `out` in pair order
    /// (`out` is cleared first, so its allocation is reused across calls).
    pub fn evaluate_into(
        &self,
        poses: &[Isometry3<f64>],
        out: &mut Vec<PairDistance>,
    ) -> Result<(), CollisionError> {
        self.check_poses(poses)?;
        out.clear();
        out.extend(
            self.pairs
                .iter()
                .enumerate()
                .filter_map(|(i, p)| self.eval(i, p, poses)),
        );
        Ok(())
    }

    /// Distances and gradients of every active pair, in pair order.
    pub fn evaluate(&self, poses: &[Isometry3<f64>]) -> Result<Vec<PairDistance>, CollisionError> {
        let mut out = Vec::with_capacity(self.pairs.len());
        self.evaluate_into(poses, &mut out)?;
        Ok(out)
    }

    fn eval(
        &self,
        index: usize,
        pair: &CollisionPair,
        poses: &[Isometry3<f64>],
    ) -> Option<PairDistance> {
        let (pa, pb) = (&poses[pair.body_a], &poses[pair.body_b]);
        let sa = &self.bodies[pair.body_a].shapes[pair.shape_a];
        let sb = &self.bodies[pair.body_b].shapes[pair.shape_b];
        let distance = signed_distance(sa, pa, sb, pb, self.activation_distance)?;
        let g = distance.gradient(pa, pb);
        Some(PairDistance {
            pair: index,
            distance,
            gradient_a: g.body_a,
            gradient_b: g.body_b,
            margin: pair.margin,
        })
    }

    fn check_poses(&self, poses: &[Isometry3<f64>]) -> Result<(), CollisionError> {
        if poses.len() != self.bodies.len() {
            return Err(CollisionError::PoseCount {
                expected: self.bodies.len(),
                got: poses.len(),
            });
        }
        if let Some(i) = poses.iter().position(|p| !pose_is_finite(p)) {
            return Err(CollisionError::NonFinitePose {
                body: self.bodies[i].name.clone(),
            });
        }
        Ok(())
    }
}

fn validate_bodies(bodies: &[CollisionBody]) -> Result<(), CollisionError> {
    for (i, b) in bodies.iter().enumerate() {
        if bodies[..i].iter().any(|o| o.name == b.name) {
            return Err(CollisionError::DuplicateBody {
                name: b.name.clone(),
            });
        }
        if let BodyKind::RobotLink { parent: Some(p) } = b.kind {
            let parent_is_link = matches!(
                bodies.get(p),
                Some(CollisionBody {
                    kind: BodyKind::RobotLink { .. },
                    ..
                })
            );
            if p == i || !parent_is_link {
                return Err(CollisionError::InvalidParent {
                    body: b.name.clone(),
                    parent: p,
                });
            }
        }
    }
    // The parent relation must be a forest: following parents from any link ends at a root.
    for (i, b) in bodies.iter().enumerate() {
        let mut cur = i;
        for _ in 0..=bodies.len() {
            match bodies[cur].kind {
                BodyKind::RobotLink { parent: Some(p) } => cur = p,
                _ => break,
            }
        }
        if matches!(bodies[cur].kind, BodyKind::RobotLink { parent: Some(_) }) {
            return Err(CollisionError::KinematicLoop {
                body: b.name.clone(),
            });
        }
    }
    Ok(())
}

fn validate_filter(bodies: &[CollisionBody], filter: &PairFilter) -> Result<(), CollisionError> {
    let known = |name: &str, context: &'static str| {
        if bodies.iter().any(|b| b.name == name) {
            Ok(())
        } else {
            Err(CollisionError::UnknownBody {
                name: name.to_owned(),
                context,
            })
        }
    };
    for (x, y) in &filter.disabled {
        known(x, "disabled collision pair")?;
        known(y, "disabled collision pair")?;
    }
    for (x, y, m) in &filter.margin_overrides {
        known(x, "margin override")?;
        known(y, "margin override")?;
        if !m.is_finite() {
            return Err(CollisionError::InvalidMargin {
                pair: format!("{x}–{y}"),
                value: *m,
            });
        }
    }
    let ms = &filter.margins;
    for (name, m) in [
        ("robot_self", ms.robot_self),
        ("robot_object", ms.robot_object),
        ("robot_environment", ms.robot_environment),
        ("object_environment", ms.object_environment),
    ] {
        if !m.is_finite() {
            return Err(CollisionError::InvalidMargin {
                pair: name.to_owned(),
                value: m,
            });
        }
    }
    if filter.activation_distance.is_nan() {
        return Err(CollisionError::InvalidMargin {
            pair: "activation_distance".to_owned(),
            value: f64::NAN,
        });
    }
    Ok(())
}

/// The pair kind of bodies i < j, ordered so that the robot (then the object) is a.
fn pair_kind(bodies: &[CollisionBody], i: usize, j: usize) -> Option<(PairKind, usize, usize)> {
    use BodyKind::*;
    match (bodies[i].kind, bodies[j].kind) {
        (RobotLink { .. }, RobotLink { .. }) => Some((PairKind::RobotSelf, i, j)),
        (RobotLink { .. }, Object) => Some((PairKind::RobotObject, i, j)),
        (Object, RobotLink { .. }) => Some((PairKind::RobotObject, j, i)),
        (RobotLink { .. }, Environment) => Some((PairKind::RobotEnvironment, i, j)),
        (Environment, RobotLink { .. }) => Some((PairKind::RobotEnvironment, j, i)),
        (Object, Environment) => Some((PairKind::ObjectEnvironment, i, j)),
        (Environment, Object) => Some((PairKind::ObjectEnvironment, j, i)),
        (Object, Object) | (Environment, Environment) => None,
    }
}

fn kind_enabled(filter: &PairFilter, kind: PairKind) -> bool {
    match kind {
        PairKind::RobotSelf => filter.robot_self,
        PairKind::RobotObject => filter.robot_object,
        PairKind::RobotEnvironment => filter.robot_environment,
        PairKind::ObjectEnvironment => filter.object_environment,
    }
}

fn kind_margin(m: &Margins, kind: PairKind) -> f64 {
    match kind {
        PairKind::RobotSelf => m.robot_self,
        PairKind::RobotObject => m.robot_object,
        PairKind::RobotEnvironment => m.robot_environment,
        PairKind::ObjectEnvironment => m.object_environment,
    }
}

fn same_pair(x: &str, y: &str, a: &str, b: &str) -> bool {
    (x == a && y == b) || (x == b && y == a)
}

fn names_listed(list: &[(String, String)], a: &str, b: &str) -> bool {
    list.iter().any(|(x, y)| same_pair(x, y, a, b))
}

/// Depth of each robot link in its tree (0 for roots and non-links).
fn link_depths(bodies: &[CollisionBody]) -> Vec<usize> {
    (0..bodies.len())
        .map(|i| {
            let mut d = 0;
            let mut cur = i;
            while let BodyKind::RobotLink { parent: Some(p) } = bodies[cur].kind {
                cur = p;
                d += 1;
            }
            d
        })
        .collect()
}

/// Number of joints between two robot links (`usize::MAX` if in different trees).
fn tree_distance(bodies: &[CollisionBody], depth: &[usize], mut a: usize, mut b: usize) -> usize {
    let parent = |i: usize| match bodies[i].kind {
        BodyKind::RobotLink { parent } => parent,
        _ => None,
    };
    let mut steps = 0;
    while depth[a] > depth[b] {
        a = parent(a).expect("depth > 0 has a parent");
        steps += 1;
    }
    while depth[b] > depth[a] {
        b = parent(b).expect("depth > 0 has a parent");
        steps += 1;
    }
    while a != b {
        match (parent(a), parent(b)) {
            (Some(pa), Some(pb)) => {
                a = pa;
                b = pb;
                steps += 2;
            }
            _ => return usize::MAX,
        }
    }
    steps
}

//! A kinematic planar **test model** standing in for the segment OCP in search tests (it is
//! not the paper's OCP and is never used outside tests and the search benchmark).
//!
//! The base is a point with a yaw that moves toward the reference at bounded speed; object
//! coordinates move toward the reference at bounded rate only while a limb holds one of their
//! contacts for the whole segment. Contacts sit on objects (fixed points or points on a
//! hinge); holding a contact keeps the base within the limb's reach of it, and establishing
//! one needs the contact within reach at the end of the segment. Barriers are walls along a
//! line x = const that the base crosses only through an opening, and only while a gating
//! object coordinate is past a threshold (a door that must be opened first). Steps that
//! would break a constraint are not taken, so a blocked robot stops and pays a tracking cost.

#![allow(dead_code)]

use std::f64::consts::PI;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use locoman_compiler::{
    Action, Affordance, AffordanceId, AffordanceKind, Catalog, ContactState, ContactType,
    EndEffector, LimbCategory, RuleConfig, RuleSet, RuleTable, StateIndex,
};
use locoman_planner::search::space::wrap_angle;
use locoman_planner::search::{
    GatePositions, GoalRegion, ModeSolver, RefPoint, ReferenceSpace, SearchProblem, SegmentFailure,
    SegmentOutcome, SegmentRequest,
};

/// Test-model state: base (x, y, yaw) and object coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanarState {
    pub base: [f64; 3],
    pub objects: Vec<f64>,
}

/// A test-model segment: knots along the trajectory (start and end included; every substep
/// up to 64 substeps).
#[derive(Clone, Debug, PartialEq)]
pub struct PlanarSegment {
    pub knots: Vec<PlanarState>,
}

/// Where an object contact sits.
#[derive(Clone, Debug, PartialEq)]
pub enum Attach {
    Fixed([f64; 2]),
    /// hinge + radius·(cos φ, sin φ), φ = angle0 + sign·q[coordinate].
    Hinge {
        coordinate: usize,
        hinge: [f64; 2],
        radius: f64,
        angle0: f64,
        sign: f64,
    },
}

/// A wall along x = `x`, passable for y in `opening` while q[gate.0] ≥ gate.1.
#[derive(Clone, Debug, PartialEq)]
pub struct Barrier {
    pub x: f64,
    pub opening: [f64; 2],
    pub gate: Option<(usize, f64)>,
}

/// The kinematic planar test model and its world.
#[derive(Debug)]
pub struct PlanarTestModel {
    pub table: RuleTable,
    pub space: ReferenceSpace,
    pub goal: GoalRegion,
    pub start: PlanarState,
    pub start_contacts: StateIndex,
    pub attach: Vec<Attach>,
    /// Reach of each end effector from the base, m.
    pub reach: Vec<f64>,
    pub barriers: Vec<Barrier>,
    /// Integration substeps per segment (more = more CPU work per solve, same physics).
    pub substeps: usize,
    /// Optional sleep per solve (a slow solver, for cancellation tests).
    pub delay: Option<Duration>,
    pub solves: AtomicU64,
}

impl PlanarTestModel {
    pub fn problem(&self) -> SearchProblem<'_, PlanarState> {
        SearchProblem {
            rules: &self.table,
            start_contacts: self.start_contacts,
            start: self.start.clone(),
            space: self.space.clone(),
            goal: self.goal.clone(),
        }
    }

    pub fn contact_position(&self, c: usize, objects: &[f64]) -> [f64; 2] {
        match self.attach[c] {
            Attach::Fixed(p) => p,
            Attach::Hinge {
                coordinate,
                hinge,
                radius,
                angle0,
                sign,
            } => {
                let phi = angle0 + sign * objects[coordinate];
                [hinge[0] + radius * phi.cos(), hinge[1] + radius * phi.sin()]
            }
        }
    }

    /// Contacts held throughout a mode, as (limb, contact).
    fn held(from: &ContactState, to: &ContactState) -> Vec<(usize, usize)> {
        from.slots()
            .iter()
            .zip(to.slots())
            .enumerate()
            .filter(|(_, (a, b))| **a > 0 && a == b)
            .map(|(e, (a, _))| (e, usize::from(*a) - 1))
            .collect()
    }

    fn within_reach(&self, held: &[(usize, usize)], base: [f64; 3], objects: &[f64]) -> bool {
        held.iter().all(|&(e, c)| {
            let p = self.contact_position(c, objects);
            (p[0] - base[0]).hypot(p[1] - base[1]) <= self.reach[e] + 1e-9
        })
    }

    fn crosses_blocked(&self, a: [f64; 3], b: [f64; 3], objects: &[f64]) -> bool {
        self.barriers.iter().any(|w| {
            let (sa, sb) = (a[0] - w.x, b[0] - w.x);
            if sa * sb > 0.0 || (sa == 0.0 && sb == 0.0) || sa == sb {
                return false;
            }
            let t = sa / (sa - sb);
            let y = a[1] + t * (b[1] - a[1]);
            let through_opening = y > w.opening[0] && y < w.opening[1];
            let open = w.gate.is_none_or(|(j, min)| objects[j] >= min);
            !(through_opening && open)
        })
    }

    fn step_toward(v: f64, target: f64, max: f64) -> f64 {
        v + (target - v).clamp(-max, max)
    }
}

impl ModeSolver for PlanarTestModel {
    type State = PlanarState;
    type Segment = PlanarSegment;

    fn reference_point(&self, x: &PlanarState) -> RefPoint {
        RefPoint::new(x.base, x.objects.clone())
    }

    fn gate(&self, x: &PlanarState) -> Option<GatePositions> {
        let n_e = self.table.rules().catalog().n_end_effectors();
        Some(GatePositions {
            limb_roots: vec![[x.base[0], x.base[1], 0.5]; n_e],
            affordances: (0..self.attach.len())
                .map(|c| {
                    let p = self.contact_position(c, &x.objects);
                    [p[0], p[1], 0.5]
                })
                .collect(),
        })
    }

    fn solve(
        &self,
        req: SegmentRequest<'_, PlanarState, PlanarSegment>,
    ) -> Result<SegmentOutcome<PlanarState, PlanarSegment>, SegmentFailure> {
        self.solves.fetch_add(1, Ordering::Relaxed);
        if let Some(d) = self.delay {
            std::thread::sleep(d);
        }
        let held = Self::held(&req.mode.from_contacts, &req.mode.to_contacts);
        let n = self.substeps.max(1);
        let dt = req.horizon / n as f64;
        let (v, w) = (self.space.max_base_speed * dt, self.space.max_yaw_rate * dt);
        let r = req.reference;
        let mut x = req.from.clone();
        let mut knots = vec![x.clone()];
        let (mut path, mut object_travel) = (0.0, 0.0);
        let knot_every = (n / 64).max(1);
        for k in 0..n {
            // Proposed base step.
            let (dx, dy) = (r.base[0] - x.base[0], r.base[1] - x.base[1]);
            let dist = dx.hypot(dy);
            let s = if dist > 0.0 { dist.min(v) / dist } else { 0.0 };
            let mut base = [x.base[0] + dx * s, x.base[1] + dy * s, 0.0];
            base[2] = wrap_angle(x.base[2] + wrap_angle(r.base[2] - x.base[2]).clamp(-w, w));
            // Proposed object step: only coordinates whose contact is held throughout.
            let mut objects = x.objects.clone();
            for &(_, c) in &held {
                if let Attach::Hinge { coordinate: j, .. } = self.attach[c] {
                    let rate = self.space.max_object_rates[j] * dt;
                    let [lo, hi] = self.space.object_bounds[j];
                    objects[j] = Self::step_toward(x.objects[j], r.objects[j], rate).clamp(lo, hi);
                }
            }
            if self.crosses_blocked(x.base, base, &x.objects) {
                base = [x.base[0], x.base[1], base[2]];
            }
            // Keep every held contact within reach: try the full step, then objects only,
            // then the base only, else stand still.
            let candidates = [
                (base, objects.clone()),
                (x.base, objects),
                (base, x.objects.clone()),
            ];
            let next = candidates
                .into_iter()
                .find(|(b, o)| self.within_reach(&held, *b, o));
            if let Some((b, o)) = next {
                path += (b[0] - x.base[0]).hypot(b[1] - x.base[1]);
                object_travel += o
                    .iter()
                    .zip(&x.objects)
                    .map(|(a, b)| (a - b).abs())
                    .sum::<f64>();
                x = PlanarState {
                    base: b,
                    objects: o,
                };
            }
            if (k + 1) % knot_every == 0 || k + 1 == n {
                knots.push(x.clone());
            }
        }
        if let Action::Establish(e, c) = req.mode.action {
            let p = self.contact_position(c.index(), &x.objects);
            if (p[0] - x.base[0]).hypot(p[1] - x.base[1]) > self.reach[e.index()] {
                return Err(SegmentFailure::new("contact out of reach at the switch"));
            }
        }
        // Merit: a time term, effort, and the tracking residual in per-segment units.
        let reach = self.space.reach(req.horizon);
        let mut tracking =
            ((r.base[0] - x.base[0]).powi(2) + (r.base[1] - x.base[1]).powi(2)) / reach[0].powi(2);
        tracking += (wrap_angle(r.base[2] - x.base[2]) / reach[2]).powi(2);
        for j in 0..x.objects.len() {
            tracking += ((r.objects[j] - x.objects[j]) / reach[3 + j]).powi(2);
        }
        let merit = 0.1 + 0.2 * path / reach[0] + 0.2 * object_travel + tracking;
        Ok(SegmentOutcome {
            terminal: x,
            merit,
            violation: 0.0,
            segment: PlanarSegment { knots },
        })
    }
}

fn foot(name: &str) -> EndEffector {
    EndEffector {
        name: name.into(),
        category: LimbCategory::Foot,
        contact: ContactType::Nonprehensile,
        reach_radius: None,
    }
}

fn arm(reach: f64) -> EndEffector {
    EndEffector {
        name: "arm".into(),
        category: LimbCategory::Arm,
        contact: ContactType::Prehensile,
        reach_radius: Some(reach),
    }
}

fn affordance(name: &str, object: &str, kind: AffordanceKind) -> Affordance {
    Affordance {
        name: name.into(),
        object: object.into(),
        kind,
    }
}

fn table(ees: Vec<EndEffector>, affs: Vec<Affordance>) -> RuleTable {
    let catalog = Catalog::new(ees, affs).expect("test catalog");
    RuleTable::build(RuleSet::new(catalog, RuleConfig::default()).expect("test rules"))
}

/// A push door in a wall at x = 0: the base starts at x = −1.5 and must reach x ∈ [1.5, 2.5];
/// the doorway (|y| < 0.5) is passable only once the door angle is ≥ 1 rad, and the door
/// moves only while a limb holds it. `with_panel` adds a nonprehensile door panel that feet
/// and the arm may push (more branching: four feet can try it).
pub fn door_world(with_panel: bool) -> PlanarTestModel {
    let mut ees: Vec<EndEffector> = ["LF", "RF", "LH", "RH"].into_iter().map(foot).collect();
    ees.push(arm(1.0));
    let mut affs = vec![affordance(
        "handle",
        "door",
        AffordanceKind::PrehensilePoint,
    )];
    let hinge = [0.0, -0.6];
    let mut attach = vec![Attach::Hinge {
        coordinate: 0,
        hinge,
        radius: 1.0,
        angle0: PI / 2.0,
        sign: -1.0,
    }];
    let mut drivers = vec![AffordanceId(0)];
    if with_panel {
        affs.push(affordance(
            "panel",
            "door",
            AffordanceKind::NonprehensileSurface,
        ));
        attach.push(Attach::Hinge {
            coordinate: 0,
            hinge,
            radius: 0.6,
            angle0: PI / 2.0,
            sign: -1.0,
        });
        drivers.push(AffordanceId(1));
    }
    let table = table(ees, affs);
    let start_contacts = table.space().index(&ContactState::all_open(5)).unwrap();
    PlanarTestModel {
        table,
        space: ReferenceSpace {
            base_bounds: [[-3.0, 3.0], [-2.0, 2.0], [-PI, PI]],
            object_bounds: vec![[0.0, 1.6]],
            max_base_speed: 0.6,
            max_yaw_rate: 1.0,
            max_object_rates: vec![0.5],
            object_drivers: vec![drivers],
        },
        goal: GoalRegion {
            base: [Some([1.5, 2.5]), Some([-1.0, 1.0]), None],
            objects: vec![None],
        },
        start: PlanarState {
            base: [-1.5, 0.0, 0.0],
            objects: vec![0.0],
        },
        start_contacts,
        attach,
        reach: vec![0.6, 0.6, 0.6, 0.6, 1.0],
        barriers: vec![Barrier {
            x: 0.0,
            opening: [-0.5, 0.5],
            gate: Some((0, 1.0)),
        }],
        substeps: 40,
        delay: None,
        solves: AtomicU64::new(0),
    }
}

/// A valve at (1.5, 0) whose angle must reach [1.5, 1.7] rad; only the arm can turn it.
pub fn valve_world() -> PlanarTestModel {
    let ees = vec![foot("LF"), foot("RF"), arm(1.0)];
    let table = table(
        ees,
        vec![affordance(
            "wheel",
            "valve",
            AffordanceKind::PrehensilePoint,
        )],
    );
    let start_contacts = table.space().index(&ContactState::all_open(3)).unwrap();
    PlanarTestModel {
        table,
        space: ReferenceSpace {
            base_bounds: [[-3.0, 3.0], [-2.0, 2.0], [-PI, PI]],
            object_bounds: vec![[0.0, 3.0]],
            max_base_speed: 0.6,
            max_yaw_rate: 1.0,
            max_object_rates: vec![0.6],
            object_drivers: vec![vec![AffordanceId(0)]],
        },
        goal: GoalRegion {
            base: [None, None, None],
            objects: vec![Some([1.5, 1.7])],
        },
        start: PlanarState {
            base: [-1.0, 0.0, 0.0],
            objects: vec![0.0],
        },
        start_contacts,
        attach: vec![Attach::Hinge {
            coordinate: 0,
            hinge: [1.5, 0.0],
            radius: 0.2,
            angle0: 0.0,
            sign: 1.0,
        }],
        reach: vec![0.6, 0.6, 1.0],
        barriers: vec![],
        substeps: 40,
        delay: None,
        solves: AtomicU64::new(0),
    }
}

/// The door world with a door no contact can move (its only contact sits on another,
/// fixed object): the goal behind the wall is unreachable.
pub fn locked_door_world() -> PlanarTestModel {
    let mut w = door_world(false);
    w.space.object_drivers = vec![vec![]];
    w.attach = vec![Attach::Fixed([-1.0, 1.0])];
    w
}

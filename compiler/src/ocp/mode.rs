//! The contact terms of a mode `(s, a)`: per end effector, which phase kinds are active over
//! the segment, given the slots `s[e]` before and `s'[e]` after the action (Eq. 3):
//! - open on both sides: a foot follows the task's gait ([`GridGait`]) from the segment's
//!   global grid step (stance: zero velocity, friction cone on the ground; swing: zero force,
//!   swing-height profile), an arm is [`PhaseKind::Free`];
//! - the same object contact c on both sides (kept): the closed contact over the whole
//!   segment — [`PhaseKind::Prehensile`] (zero relative twist, wrench limits) for a prehensile
//!   end effector on a prehensile affordance, [`PhaseKind::Nonprehensile`] (zero relative
//!   linear velocity, unilateral normal force in the friction cone) otherwise (a gripper on a
//!   point or surface pushes); a nonprehensile end effector cannot hold a grasp point;
//! - establishing c: approach ([`PhaseKind::Free`]) until the switch time, then the contact
//!   phase with `establish = true` (on the affordance at the switch node);
//! - breaking c: the contact phase until the switch time, then [`PhaseKind::Release`]
//!   (zero wrench, at least [`RELEASE_CLEARANCE`] off the affordance at the end).
//!
//! A foot's open slot is the ground, so a foot switching to or from an object contact starts
//! or ends the segment standing: establishing stands until half the switch time before it lifts off to
//! approach the affordance (the base shifts its weight onto the other feet first, instead
//! of losing a support at t = 0 with the centre of mass on the edge of the remaining
//! triangle); breaking releases for a quarter of what follows the switch, swings free and
//! lands at the middle of it, then stands (the planner lands a free foot at the node before a
//! stance phase), so the next segment's stance starts on the ground and not where the foot
//! left the object. Grids too short for the intervals fall back to the arm's phases.
//!
//! Feet in an object contact leave the gait; a periodic gait needs all its feet, so the
//! remaining feet then stand for the segment.
//!
//! The object dynamics a mode drives: the segment OCP carries one object's state, that of the
//! first object contact of the mode (before or after the action); a mode touching two objects
//! cannot be expressed ([`ModeError::TwoObjects`]). A mode that touches no object drives
//! none; the planner may still carry an object that is moving at the node (after a release).
//!
//! Choices: stance feet stand on the ground plane (the phase's ground height is that of the
//! foot *frame*, `ground + radius`); grasp wrench limits bound each component by the end
//! effector's force (torque) norm bound — a box around the IR's ball, looser by up to √3; an
//! unbounded torque gets [`UNBOUNDED_TORQUE`].

use serde::{Deserialize, Serialize};

use super::gait::GridGait;
use super::grid::TimeGrid;
use super::phase::{ObjectLoad, Phase, PhaseKind};
use crate::contact::{ContactState, ContactType, LimbCategory};

/// Distance (m) off the affordance plane at the end of a release.
pub const RELEASE_CLEARANCE: f64 = 0.03;

/// Per-component torque bound (N·m) of a grasp whose end effector has no torque bound.
pub const UNBOUNDED_TORQUE: f64 = 1e3;

/// The contact part of one mode's OCP.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModeStructure {
    /// One phase list per end effector (model end-effector order), tiling `[0, T]`.
    pub contacts: Vec<Vec<Phase>>,
    /// The object whose dynamics the mode's contacts drive (task object index), if any.
    pub object: Option<usize>,
    /// End effectors in, establishing or breaking a contact with [`Self::object`]: their
    /// limb links are not paired with it for collision avoidance (they touch it by design).
    pub touching: Vec<usize>,
}

impl ModeStructure {
    /// The active object contacts during `[t0, t1)` phases, per end effector and phase.
    pub fn loads(&self) -> Vec<(f64, f64, ObjectLoad)> {
        let mut out = Vec::new();
        for (ee, phases) in self.contacts.iter().enumerate() {
            for p in phases {
                if let Some(affordance) = p.kind.object_contact() {
                    out.push((p.t0, p.t1, ObjectLoad { ee, affordance }));
                }
            }
        }
        out
    }
}

/// Why a mode cannot be expressed as a segment OCP.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ModeError {
    /// A state has the wrong number of slots.
    #[error("a contact state has {got} slots for {expected} end effectors")]
    StateLength {
        /// Slots given.
        got: usize,
        /// End effectors.
        expected: usize,
    },
    /// A slot names no catalog contact.
    #[error("contact {slot} of `{ee}` is not in the catalog")]
    UnknownContact {
        /// End-effector name.
        ee: String,
        /// The slot.
        slot: u8,
    },
    /// The mode touches two objects.
    #[error(
        "mode touches two objects (the segment OCP carries one object): `{ee}` on object {object}"
    )]
    TwoObjects {
        /// End-effector name.
        ee: String,
        /// The second object.
        object: usize,
    },
    /// A nonprehensile end effector on a grasp point.
    #[error("`{ee}` is a point contact and cannot grasp a prehensile affordance")]
    CannotGrasp {
        /// End-effector name.
        ee: String,
    },
    /// One end effector switches between two contacts in one action.
    #[error("`{ee}` switches from contact {from} to {to} in one action")]
    DoubleSwitch {
        /// End-effector name.
        ee: String,
        /// Slot before.
        from: u8,
        /// Slot after.
        to: u8,
    },
}

/// Per end effector, what the mapping needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Limb {
    /// Name.
    pub name: String,
    /// Foot or arm.
    pub category: LimbCategory,
    /// Prehensile (wrench) or nonprehensile (point).
    pub contact: ContactType,
    /// Height of the end-effector frame when it stands on the ground, m.
    pub stance_height: f64,
    /// Force norm bound, N.
    pub max_force: f64,
    /// Torque norm bound, N·m (`None`: unbounded).
    pub max_torque: Option<f64>,
}

/// Per catalog affordance: its object, index in the object, kind and friction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactSite {
    /// Task object index.
    pub object: usize,
    /// Affordance index in the object model.
    pub local: usize,
    /// A grasp point.
    pub prehensile: bool,
    /// Friction coefficient.
    pub mu: f64,
}

/// The mapping (s, a) → contact phases of one task variant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModeMap {
    /// The segment grid.
    pub grid: TimeGrid,
    /// The gait on the grid.
    pub gait: GridGait,
    /// End effectors, task order.
    pub limbs: Vec<Limb>,
    /// Catalog affordances, catalog order.
    pub sites: Vec<ContactSite>,
    /// Ground friction coefficient.
    pub ground_mu: f64,
}

impl ModeMap {
    /// The contact part of mode `from → to` for a segment starting at global grid step
    /// `start` (which fixes the gait phase).
    pub fn mode(
        &self,
        start: usize,
        from: &ContactState,
        to: &ContactState,
    ) -> Result<ModeStructure, ModeError> {
        let n = self.limbs.len();
        for s in [from, to] {
            if s.slots().len() != n {
                return Err(ModeError::StateLength {
                    got: s.slots().len(),
                    expected: n,
                });
            }
        }
        let (object, touching) = self.drive(from, to)?;
        let gait_kept = self.gait_kept(from, to);
        let contacts = (0..n)
            .map(|e| self.limb_phases(e, start, from.slots()[e], to.slots()[e], gait_kept))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(ModeStructure {
            contacts,
            object,
            touching,
        })
    }

    /// Whether the gait is kept: no walking foot is in an object contact on either side (a
    /// periodic gait needs all its feet).
    pub fn gait_kept(&self, from: &ContactState, to: &ContactState) -> bool {
        self.limbs.iter().enumerate().all(|(e, l)| {
            l.category != LimbCategory::Foot
                || !self.gait.walks(e)
                || (from.slots()[e] == 0 && to.slots()[e] == 0)
        })
    }

    /// The object the mode drives and the end effectors touching it.
    pub fn drive(
        &self,
        from: &ContactState,
        to: &ContactState,
    ) -> Result<(Option<usize>, Vec<usize>), ModeError> {
        let object = self.object(from, to)?;
        let touching = (0..self
            .limbs
            .len()
            .min(from.slots().len())
            .min(to.slots().len()))
            .filter(|&e| {
                [from.slots()[e], to.slots()[e]]
                    .iter()
                    .any(|&c| c > 0 && self.site(e, c).is_ok_and(|s| Some(s.object) == object))
            })
            .collect();
        Ok((object, touching))
    }

    /// The object of the first contact on either side; an error if a second object appears.
    fn object(&self, from: &ContactState, to: &ContactState) -> Result<Option<usize>, ModeError> {
        let mut object = None;
        for side in [from, to] {
            for (e, &c) in side.slots().iter().enumerate() {
                if c == 0 {
                    continue;
                }
                let o = self.site(e, c)?.object;
                match object {
                    None => object = Some(o),
                    Some(first) if first != o => {
                        return Err(ModeError::TwoObjects {
                            ee: self.limbs[e].name.clone(),
                            object: o,
                        });
                    }
                    Some(_) => {}
                }
            }
        }
        Ok(object)
    }

    fn site(&self, e: usize, c: u8) -> Result<&ContactSite, ModeError> {
        usize::from(c)
            .checked_sub(1)
            .and_then(|i| self.sites.get(i))
            .ok_or_else(|| ModeError::UnknownContact {
                ee: self.limbs[e].name.clone(),
                slot: c,
            })
    }

    /// The closed-contact phase kind of end effector `e` on catalog contact `c` (1-based).
    fn contact_kind(&self, e: usize, c: u8, establish: bool) -> Result<PhaseKind, ModeError> {
        let l = &self.limbs[e];
        let a = self.site(e, c)?;
        match (l.contact, a.prehensile) {
            (ContactType::Prehensile, true) => Ok(PhaseKind::Prehensile {
                affordance: a.local,
                max_force: l.max_force,
                max_torque: l.max_torque.unwrap_or(UNBOUNDED_TORQUE),
                establish,
            }),
            (ContactType::Nonprehensile, true) => {
                Err(ModeError::CannotGrasp { ee: l.name.clone() })
            }
            (_, false) => Ok(PhaseKind::Nonprehensile {
                affordance: a.local,
                mu: a.mu,
                establish,
            }),
        }
    }

    /// The phases of end effector `e` with slot `a` before and `b` after the action, in a
    /// segment from global step `start` (`gait_kept`: [`Self::gait_kept`]).
    pub fn limb_phases(
        &self,
        e: usize,
        start: usize,
        a: u8,
        b: u8,
        gait_kept: bool,
    ) -> Result<Vec<Phase>, ModeError> {
        let horizon = self.grid.horizon();
        let ts = self.grid.switch_time();
        let whole = |kind| {
            vec![Phase {
                t0: 0.0,
                t1: horizon,
                kind,
            }]
        };
        let split = |a, b| {
            vec![
                Phase {
                    t0: 0.0,
                    t1: ts,
                    kind: a,
                },
                Phase {
                    t0: ts,
                    t1: horizon,
                    kind: b,
                },
            ]
        };
        let l = &self.limbs[e];
        Ok(match (a, b) {
            (0, 0) => match l.category {
                LimbCategory::Foot if gait_kept && self.gait.walks(e) => self.gait.foot_phases(
                    e,
                    start,
                    self.grid.intervals,
                    l.stance_height,
                    self.ground_mu,
                ),
                LimbCategory::Foot => whole(PhaseKind::Stance {
                    ground_height: l.stance_height,
                    mu: self.ground_mu,
                }),
                LimbCategory::Arm => whole(PhaseKind::Free),
            },
            (0, c) => {
                let contact = self.contact_kind(e, c, true)?;
                match l.category {
                    LimbCategory::Foot => self.foot_establish(l, contact),
                    LimbCategory::Arm => split(PhaseKind::Free, contact),
                }
            }
            (c, 0) => {
                let kind = self.contact_kind(e, c, false)?;
                let affordance = kind.object_contact().expect("a contact phase");
                let release = PhaseKind::Release {
                    affordance,
                    clearance: RELEASE_CLEARANCE,
                };
                match l.category {
                    LimbCategory::Foot => self.foot_break(l, kind, release),
                    LimbCategory::Arm => split(kind, release),
                }
            }
            (c, d) if c == d => whole(self.contact_kind(e, c, false)?),
            (c, d) => {
                return Err(ModeError::DoubleSwitch {
                    ee: l.name.clone(),
                    from: c,
                    to: d,
                });
            }
        })
    }

    /// A foot's stance on the ground (its open slot).
    fn foot_stance(&self, l: &Limb) -> PhaseKind {
        PhaseKind::Stance {
            ground_height: l.stance_height,
            mu: self.ground_mu,
        }
    }

    /// Phases over `[0, T]` from `(end node, kind)` pairs in order (the last ends at `N`).
    fn phases_at(&self, parts: &[(usize, PhaseKind)]) -> Vec<Phase> {
        let dt = self.grid.dt;
        let mut start = 0;
        parts
            .iter()
            .map(|&(end, kind)| {
                let p = Phase {
                    t0: start as f64 * dt,
                    t1: end as f64 * dt,
                    kind,
                };
                start = end;
                p
            })
            .collect()
    }

    /// A foot establishing an object contact: stance until half the switch time, the free
    /// approach, the contact from the switch node (the arm's phases when the switch node is 1).
    fn foot_establish(&self, l: &Limb, contact: PhaseKind) -> Vec<Phase> {
        let (ks, n) = (self.grid.switch_node, self.grid.intervals);
        let lift = ks / 2;
        let mut parts = Vec::with_capacity(3);
        if lift >= 1 {
            parts.push((lift, self.foot_stance(l)));
        }
        parts.extend([(ks, PhaseKind::Free), (n, contact)]);
        self.phases_at(&parts)
    }

    /// A foot breaking an object contact: the contact until the switch node, the release for
    /// a quarter of the rest (at least one interval), free until the middle of the rest, then
    /// stance on the ground to the horizon. With fewer than three intervals after the switch
    /// there is no room to land: the arm's phases.
    fn foot_break(&self, l: &Limb, contact: PhaseKind, release: PhaseKind) -> Vec<Phase> {
        let (ks, n) = (self.grid.switch_node, self.grid.intervals);
        let rest = n - ks;
        if rest < 3 {
            return self.phases_at(&[(ks, contact), (n, release)]);
        }
        let cleared = ks + (rest / 4).max(1);
        let landed = (ks + rest / 2).max(cleared + 1);
        self.phases_at(&[
            (ks, contact),
            (cleared, release),
            (landed, PhaseKind::Free),
            (n, self.foot_stance(l)),
        ])
    }
}

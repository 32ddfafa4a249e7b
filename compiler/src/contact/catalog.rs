//! The contact catalog: the robot's end effectors and the objects' contacts (affordances).
//!
//! This is the paper's "manual classification of robot-object contacts": end effectors are feet
//! or arms, prehensile or not; object contacts are prehensile points, nonprehensile points or
//! nonprehensile surfaces. Everything the rules decide follows from these attributes.
//!
//! Invariants of a [`Catalog`] (checked by [`Catalog::new`], also on deserialisation):
//! 1 ≤ n_e ≤ [`MAX_END_EFFECTORS`], n_c ≤ [`MAX_AFFORDANCES`], names are valid and unique
//! within their list, reach radii are finite and positive, and the state space
//! (n_c + 1)^n_e has at most [`MAX_STATES`] states.

use serde::{Deserialize, Serialize};

use crate::error::CatalogError;

/// Most end effectors a catalog may hold.
pub const MAX_END_EFFECTORS: usize = 16;
/// Most object contacts a catalog may hold (affordance sets are 64-bit masks).
pub const MAX_AFFORDANCES: usize = 64;
/// Most contact states, (n_c + 1)^n_e, a catalog may span; state indices are `u32`.
pub const MAX_STATES: u64 = 1 << 24;

/// Whether an end effector walks (and may also manipulate) or only manipulates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LimbCategory {
    /// A foot: open means it is not manipulating and walks with the gait.
    Foot,
    /// An arm: open means it is free.
    Arm,
}

/// How an end effector can hold an object.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactType {
    /// Can grasp (a gripper); may also push.
    Prehensile,
    /// Can only push (a point foot, a ball-shaped end effector).
    Nonprehensile,
}

/// What kind of object contact an affordance offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AffordanceKind {
    /// A graspable point (a handle): held by at most one prehensile end effector.
    PrehensilePoint,
    /// A point to push (a button): held by at most one end effector.
    NonprehensilePoint,
    /// A surface to push (a box side): may host several end effectors.
    NonprehensileSurface,
}

impl AffordanceKind {
    /// Points hold at most one limb; surfaces may host several.
    pub fn is_point(self) -> bool {
        !matches!(self, AffordanceKind::NonprehensileSurface)
    }

    /// Only prehensile end effectors may take prehensile object contacts.
    pub fn is_prehensile(self) -> bool {
        matches!(self, AffordanceKind::PrehensilePoint)
    }
}

/// One robot end effector.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndEffector {
    /// Name used in task files, explanations and the `NAME=...` notation.
    pub name: String,
    /// Foot or arm.
    pub category: LimbCategory,
    /// Prehensile or nonprehensile.
    pub contact: ContactType,
    /// Reach radius from the limb's root (hip or shoulder), in metres. `None`: no reach gate.
    #[serde(default)]
    pub reach_radius: Option<f64>,
}

/// One object contact (an affordance).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Affordance {
    /// Name used in task files, explanations and the `NAME=...` notation.
    pub name: String,
    /// Name of the object the contact lies on (used by per-object contact caps).
    pub object: String,
    /// Point or surface, prehensile or not.
    pub kind: AffordanceKind,
}

/// Index of an end effector in its catalog (0-based; the paper's limb index is this plus one).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct EndEffectorId(pub u16);

/// Index of an object contact in its catalog (0-based; the paper's contact index is this plus one).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct AffordanceId(pub u16);

impl EndEffectorId {
    /// The index as `usize`.
    pub fn index(self) -> usize {
        usize::from(self.0)
    }
}

impl AffordanceId {
    /// The index as `usize`.
    pub fn index(self) -> usize {
        usize::from(self.0)
    }
}

/// A validated set of end effectors and object contacts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "CatalogData")]
pub struct Catalog {
    end_effectors: Vec<EndEffector>,
    affordances: Vec<Affordance>,
}

/// Unvalidated mirror of [`Catalog`], so deserialisation goes through [`Catalog::new`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CatalogData {
    end_effectors: Vec<EndEffector>,
    affordances: Vec<Affordance>,
}

impl TryFrom<CatalogData> for Catalog {
    type Error = CatalogError;
    fn try_from(data: CatalogData) -> Result<Self, Self::Error> {
        Catalog::new(data.end_effectors, data.affordances)
    }
}

/// Words with a meaning of their own in the state/action notation.
const RESERVED: [&str; 2] = ["open", "keep"];

/// Why a name cannot be used, if it cannot.
fn name_problem(name: &str) -> Option<&'static str> {
    if name.is_empty() {
        return Some("it is empty");
    }
    if RESERVED.contains(&name) {
        return Some("`open` and `keep` are reserved words");
    }
    if name
        .chars()
        .any(|ch| ch.is_whitespace() || matches!(ch, '=' | ',' | '(' | ')'))
    {
        return Some("it contains whitespace or one of `=`, `,`, `(`, `)`");
    }
    if name.starts_with(|ch: char| ch.is_ascii_digit()) {
        return Some("it starts with a digit (numbers are indices in the notation)");
    }
    None
}

fn check_names<'a>(
    what: &'static str,
    names: impl Iterator<Item = &'a str>,
) -> Result<(), CatalogError> {
    let mut seen: Vec<&str> = Vec::new();
    for (index, name) in names.enumerate() {
        if let Some(why) = name_problem(name) {
            return Err(CatalogError::InvalidName {
                what,
                index,
                name: name.to_owned(),
                why,
            });
        }
        if let Some(first) = seen.iter().position(|n| *n == name) {
            return Err(CatalogError::DuplicateName {
                what,
                name: name.to_owned(),
                first,
                second: index,
            });
        }
        seen.push(name);
    }
    Ok(())
}

/// (n_c + 1)^n_e, saturating far above [`MAX_STATES`].
pub(crate) fn state_count(n_end_effectors: usize, n_affordances: usize) -> u64 {
    let radix = n_affordances as u64 + 1;
    let mut n: u64 = 1;
    for _ in 0..n_end_effectors {
        n = n.saturating_mul(radix);
    }
    n
}

impl Catalog {
    /// Validates and builds a catalog.
    pub fn new(
        end_effectors: Vec<EndEffector>,
        affordances: Vec<Affordance>,
    ) -> Result<Self, CatalogError> {
        if end_effectors.is_empty() {
            return Err(CatalogError::NoEndEffectors);
        }
        if end_effectors.len() > MAX_END_EFFECTORS {
            return Err(CatalogError::TooManyEndEffectors {
                count: end_effectors.len(),
                max: MAX_END_EFFECTORS,
            });
        }
        if affordances.len() > MAX_AFFORDANCES {
            return Err(CatalogError::TooManyAffordances {
                count: affordances.len(),
                max: MAX_AFFORDANCES,
            });
        }
        check_names(
            "end effector",
            end_effectors.iter().map(|e| e.name.as_str()),
        )?;
        check_names(
            "object contact",
            affordances.iter().map(|a| a.name.as_str()),
        )?;
        for (index, a) in affordances.iter().enumerate() {
            if a.object.is_empty() {
                return Err(CatalogError::EmptyObjectName {
                    index,
                    affordance: a.name.clone(),
                });
            }
        }
        for (index, e) in end_effectors.iter().enumerate() {
            if let Some(r) = e.reach_radius
                && !(r.is_finite() && r > 0.0)
            {
                return Err(CatalogError::InvalidReach {
                    index,
                    name: e.name.clone(),
                    radius: r,
                });
            }
        }
        let states = state_count(end_effectors.len(), affordances.len());
        if states > MAX_STATES {
            return Err(CatalogError::StateSpaceTooLarge {
                n_end_effectors: end_effectors.len(),
                n_affordances: affordances.len(),
                max: MAX_STATES,
            });
        }
        Ok(Catalog {
            end_effectors,
            affordances,
        })
    }

    /// All end effectors, in index order.
    pub fn end_effectors(&self) -> &[EndEffector] {
        &self.end_effectors
    }

    /// All object contacts, in index order.
    pub fn affordances(&self) -> &[Affordance] {
        &self.affordances
    }

    /// n_e.
    pub fn n_end_effectors(&self) -> usize {
        self.end_effectors.len()
    }

    /// n_c.
    pub fn n_affordances(&self) -> usize {
        self.affordances.len()
    }

    /// The end effector with this id. Panics on an id from another catalog.
    pub fn end_effector(&self, id: EndEffectorId) -> &EndEffector {
        &self.end_effectors[id.index()]
    }

    /// The object contact with this id. Panics on an id from another catalog.
    pub fn affordance(&self, id: AffordanceId) -> &Affordance {
        &self.affordances[id.index()]
    }

    /// Looks an end effector up by name.
    pub fn find_end_effector(&self, name: &str) -> Option<EndEffectorId> {
        self.end_effectors
            .iter()
            .position(|e| e.name == name)
            .map(|i| EndEffectorId(i as u16))
    }

    /// Looks an object contact up by name.
    pub fn find_affordance(&self, name: &str) -> Option<AffordanceId> {
        self.affordances
            .iter()
            .position(|a| a.name == name)
            .map(|i| AffordanceId(i as u16))
    }

    /// Whether some object contact lies on an object of this name.
    pub fn has_object(&self, object: &str) -> bool {
        self.affordances.iter().any(|a| a.object == object)
    }

    /// Ids of all end effectors.
    pub fn end_effector_ids(&self) -> impl Iterator<Item = EndEffectorId> + use<> {
        (0..self.end_effectors.len() as u16).map(EndEffectorId)
    }

    /// Ids of all object contacts.
    pub fn affordance_ids(&self) -> impl Iterator<Item = AffordanceId> + use<> {
        (0..self.affordances.len() as u16).map(AffordanceId)
    }

    /// Name of an end effector (for messages).
    pub fn ee_name(&self, id: EndEffectorId) -> &str {
        &self.end_effector(id).name
    }

    /// Name of an object contact (for messages).
    pub fn aff_name(&self, id: AffordanceId) -> &str {
        &self.affordance(id).name
    }
}

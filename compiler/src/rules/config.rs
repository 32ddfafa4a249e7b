//! The user-facing rule configuration: the domain rules' settings and the user's own rules.
//!
//! Names are resolved against a catalog by `RuleSet::new`; this type only carries text, so the
//! lowering from the task language can fill it directly. Defaults follow the quadruped-with-arm
//! case of the paper: three feet keep walking while a fourth manipulates, and no action undoes
//! the previous one.

use serde::{Deserialize, Serialize};

/// Settings of the domain rules plus the user's own rules.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RuleConfig {
    /// Fewest feet that must stay open (walking with the gait) after a foot establishes an object
    /// contact. 0 turns the rule off; a value above the number of feet keeps every foot walking.
    pub min_locomoting_feet: u8,
    /// End effectors the task disables for manipulation (e.g. the arm carries a load): they never
    /// establish object contacts. They may still break a contact they start with.
    pub disabled: Vec<String>,
    /// Whether an action may not undo the previous one (break right after establishing the same
    /// contact, or re-establish right after breaking it).
    pub no_immediate_undo: bool,
    /// User rules `forbid END_EFFECTOR with OBJECT_CONTACT`.
    pub forbid: Vec<ForbidPairing>,
    /// User rules capping simultaneous closed object contacts, overall or per object.
    pub caps: Vec<ContactCap>,
}

impl Default for RuleConfig {
    fn default() -> Self {
        RuleConfig {
            min_locomoting_feet: 3,
            disabled: Vec::new(),
            no_immediate_undo: true,
            forbid: Vec::new(),
            caps: Vec::new(),
        }
    }
}

/// `forbid END_EFFECTOR with OBJECT_CONTACT`: that limb never establishes that contact.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForbidPairing {
    /// End-effector name.
    pub end_effector: String,
    /// Object-contact name.
    pub affordance: String,
}

/// At most `max` limbs hold object contacts at once: any contact, or those of one object.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactCap {
    /// Object name; `None` caps all object contacts together.
    #[serde(default)]
    pub object: Option<String>,
    /// Most closed contacts allowed.
    pub max: u8,
}

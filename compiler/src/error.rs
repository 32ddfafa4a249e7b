//! Error types, one per phase: building a catalog, resolving a rule configuration, querying a
//! state space or table, reading the text notation, and loading a serialised table.
//!
//! Errors name the offending item by its name and its position in the input list, so the
//! lowering from the task language can map them back to a span.

use thiserror::Error;

/// Why a catalog of end effectors and object contacts was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CatalogError {
    /// The catalog has no end effector; there is nothing to plan contacts for.
    #[error("the robot has no end effectors; declare at least one")]
    NoEndEffectors,
    /// More end effectors than the state encoding supports.
    #[error("{count} end effectors declared; at most {max} are supported")]
    TooManyEndEffectors {
        /// Number declared.
        count: usize,
        /// Supported maximum.
        max: usize,
    },
    /// More object contacts than the 64-bit affordance masks support.
    #[error("{count} object contacts declared; at most {max} are supported")]
    TooManyAffordances {
        /// Number declared.
        count: usize,
        /// Supported maximum.
        max: usize,
    },
    /// A name cannot be used in the notation.
    #[error("{what} #{index} has the name `{name}`, which cannot be used: {why}")]
    InvalidName {
        /// "end effector" or "object contact".
        what: &'static str,
        /// Position in the input list.
        index: usize,
        /// The name.
        name: String,
        /// Why not.
        why: &'static str,
    },
    /// Two items of one list share a name.
    #[error("{what} `{name}` is declared twice (#{first} and #{second})")]
    DuplicateName {
        /// "end effector" or "object contact".
        what: &'static str,
        /// The name.
        name: String,
        /// First position.
        first: usize,
        /// Second position.
        second: usize,
    },
    /// An object contact names no object.
    #[error("object contact #{index} `{affordance}` names no object")]
    EmptyObjectName {
        /// Position in the input list.
        index: usize,
        /// The contact's name.
        affordance: String,
    },
    /// A reach radius is not a positive finite length.
    #[error(
        "end effector #{index} `{name}` has reach radius {radius}; it must be positive and finite (metres)"
    )]
    InvalidReach {
        /// Position in the input list.
        index: usize,
        /// The end effector's name.
        name: String,
        /// The radius given.
        radius: f64,
    },
    /// (n_c + 1)^n_e exceeds the supported number of contact states.
    #[error(
        "{n_end_effectors} end effectors × {n_affordances} object contacts span more than {max} contact states; declare fewer"
    )]
    StateSpaceTooLarge {
        /// n_e.
        n_end_effectors: usize,
        /// n_c.
        n_affordances: usize,
        /// Supported maximum.
        max: u64,
    },
}

/// Why a rule configuration does not fit its catalog.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum RuleConfigError {
    /// A rule names an end effector the catalog lacks.
    #[error("{rule}: no end effector is named `{name}`")]
    UnknownEndEffector {
        /// Which rule, e.g. `disabled[0]` or `forbid[2]`.
        rule: String,
        /// The name.
        name: String,
    },
    /// A rule names an object contact the catalog lacks.
    #[error("{rule}: no object contact is named `{name}`")]
    UnknownAffordance {
        /// Which rule.
        rule: String,
        /// The name.
        name: String,
    },
    /// A contact cap names an object with no contacts in the catalog.
    #[error("{rule}: no object contact lies on an object named `{name}`")]
    UnknownObject {
        /// Which rule.
        rule: String,
        /// The name.
        name: String,
    },
}

/// A state, action or index that does not belong to the space it was used with.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum QueryError {
    /// The state has the wrong number of slots.
    #[error("state has {got} slots; the robot has {expected} end effectors")]
    StateLength {
        /// Slots given.
        got: usize,
        /// n_e.
        expected: usize,
    },
    /// A slot names an object contact that does not exist.
    #[error("slot {slot} of limb #{limb} exceeds n_c = {n_affordances}")]
    SlotOutOfRange {
        /// 0-based limb.
        limb: usize,
        /// The slot.
        slot: u8,
        /// n_c.
        n_affordances: usize,
    },
    /// A state index past the end of the space.
    #[error("state index {index} is out of range (the space has {n_states} states)")]
    StateIndexOutOfRange {
        /// The index.
        index: u32,
        /// |S|.
        n_states: u32,
    },
    /// An action names a limb that does not exist.
    #[error("action names limb #{limb}; the robot has {n_end_effectors} end effectors")]
    LimbOutOfRange {
        /// 0-based limb.
        limb: usize,
        /// n_e.
        n_end_effectors: usize,
    },
    /// An action names an object contact that does not exist.
    #[error("action names object contact #{affordance}; there are {n_affordances}")]
    AffordanceOutOfRange {
        /// 0-based contact.
        affordance: usize,
        /// n_c.
        n_affordances: usize,
    },
}

/// Why a state or action text could not be read.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum NotationError {
    /// Not a number.
    #[error("`{token}` is not a non-negative integer")]
    BadNumber {
        /// The token.
        token: String,
    },
    /// A numeric state of the wrong length.
    #[error("state has {got} entries; the robot has {expected} end effectors")]
    StateLength {
        /// Entries given.
        got: usize,
        /// n_e.
        expected: usize,
    },
    /// A numeric slot past n_c.
    #[error("slot {slot} of `{limb}` exceeds the number of object contacts ({n_affordances})")]
    SlotOutOfRange {
        /// Limb name.
        limb: String,
        /// The slot.
        slot: usize,
        /// n_c.
        n_affordances: usize,
    },
    /// A numeric action outside {0..n_e} × {0..n_c}.
    #[error("action ({e} {c}) is outside {{0..{n_end_effectors}}} × {{0..{n_affordances}}}")]
    PairOutOfRange {
        /// Limb (1-based, 0 keep).
        e: usize,
        /// Contact (1-based, 0 break).
        c: usize,
        /// n_e.
        n_end_effectors: usize,
        /// n_c.
        n_affordances: usize,
    },
    /// Text of no recognised form.
    #[error("cannot read `{text}`: expected {expected}")]
    Malformed {
        /// The text.
        text: String,
        /// What was expected.
        expected: &'static str,
    },
    /// A limb named twice in one state.
    #[error("end effector `{limb}` is given twice")]
    RepeatedLimb {
        /// Limb name.
        limb: String,
    },
    /// Unknown end-effector name.
    #[error("no end effector is named `{name}`")]
    UnknownEndEffector {
        /// The name.
        name: String,
    },
    /// Unknown object-contact name.
    #[error("no object contact is named `{name}`")]
    UnknownAffordance {
        /// The name.
        name: String,
    },
}

/// Why a rule table could not be built or loaded.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TableError {
    /// The rule set inside a serialised table was refused.
    #[error("rule table: {0}")]
    Config(#[from] RuleConfigError),
    /// The bit array does not have the shape its rule set implies.
    #[error("rule table has {got} words; its rule set implies {expected}")]
    Shape {
        /// Words present.
        got: usize,
        /// Words expected.
        expected: usize,
    },
    /// Bits are set past the last action of some state.
    #[error("rule table sets bits past the last action of state {state}")]
    Padding {
        /// The state index.
        state: u32,
    },
    /// The stored bits disagree with the rules (see `RuleTable::verify`).
    #[error(
        "rule table disagrees with its rules at state {state}, action {action_index} (stored {stored})"
    )]
    Mismatch {
        /// The state index.
        state: u32,
        /// The dense action index.
        action_index: usize,
        /// The stored bit.
        stored: bool,
    },
}

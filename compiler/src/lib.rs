//! locoman compiler: the contact state space, contact switching actions and the rule tables
//! that prune them (paper: Robot-object interaction rules).
//!
//! Inputs are plain Rust values: a [`Catalog`] of end effectors and object contacts and a
//! [`RuleConfig`]. [`RuleSet::new`] resolves them, [`RuleTable::build`] precomputes which
//! (state, action) pairs the state-only rules admit, and [`RuleTable::admitted`] /
//! [`RuleTable::admitted_actions`] add the rules that need the previous step or the
//! continuous state. [`RuleSet::explain`] says which rule admits or prunes an action and why.
//!
//! The crate does no IO and knows nothing of the robot model: positions for the reach gate
//! come through the [`GateContext`] trait.

#![warn(missing_docs)]

pub mod contact;
pub mod error;
pub mod rules;

pub use contact::{
    Action, Affordance, AffordanceId, AffordanceKind, Catalog, ContactState, ContactType,
    EndEffector, EndEffectorId, LimbCategory, StateIndex, StateSpace,
};
pub use error::{CatalogError, NotationError, QueryError, RuleConfigError, TableError};
pub use rules::{
    ContactCap, Explanation, ForbidPairing, GateContext, GateFns, Origin, Outcome, Pass, Reason, Rule, RuleConfig,
    RuleId, RuleKind, RuleSet, RuleTable, Stage, Step, Verdict, Violation,
};

//! locoman compiler: the contact state space, contact switching actions and the rule tables
//! that prune them (paper: Robot-object interaction rules).
//!
//! Inputs are plain Rust values: a [`Catalog`] of end effectors and object contacts and a
//! [`RuleConfig`]. [`RuleSet::new`] resolves them, [`RuleTable::build`] precomputes which
//! (state, action) pairs the state-only rules admit, and [`RuleTable::admitted`] /
//! [`RuleTable::admitted_actions`] add the rules that need the previous step or the
//! continuous state. [`RuleSet::explain`] says which rule admits or prunes an action and why.
//!
//! [`ocp`] turns a problem IR into the OCP problem structures of its modes (per end effector
//! the contact phases of a segment, the always-on terms, weights, references, layout, grid);
//! [`pack`] writes them into task packs with the IR and the rule table.
//!
//! The crate does no IO and knows nothing of the robot model: positions for the reach gate
//! come through the [`GateContext`] trait.
//!
//! ```
//! use locoman_compiler::contact::notation::{parse_action, parse_state};
//! use locoman_compiler::*;
//!
//! let foot = |name: &str| EndEffector {
//!     name: name.into(),
//!     category: LimbCategory::Foot,
//!     contact: ContactType::Nonprehensile,
//!     reach_radius: None,
//! };
//! let mut ees: Vec<_> = ["LF", "RF", "LH", "RH"].into_iter().map(foot).collect();
//! ees.push(EndEffector {
//!     name: "arm".into(),
//!     category: LimbCategory::Arm,
//!     contact: ContactType::Prehensile,
//!     reach_radius: None,
//! });
//! let handle = Affordance {
//!     name: "handle".into(),
//!     object: "door".into(),
//!     kind: AffordanceKind::PrehensilePoint,
//! };
//! let catalog = Catalog::new(ees, vec![handle])?;
//! let table = RuleTable::build(RuleSet::new(catalog, RuleConfig::default())?);
//! let rules = table.rules();
//!
//! let open = rules.space().index(&parse_state(rules.catalog(), "open")?)?;
//! // Keep, or the arm grasps the handle; feet cannot take a prehensile contact.
//! let admitted: Vec<Action> = table.admitted_actions(open, None, None)?.collect();
//! assert_eq!(admitted.len(), 2);
//! let v = table.admitted(open, parse_action(rules.catalog(), "LF=handle")?, None, None)?;
//! let Verdict::Pruned(why) = v else { panic!() };
//! assert_eq!(
//!     rules.describe_violation(&why),
//!     "pruned by rule `prehensile-pairing` (paper): `LF` is nonprehensile and `handle` is a prehensile contact"
//! );
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod contact;
pub mod error;
pub mod ir;
pub mod ocp;
pub mod pack;
pub mod rules;

pub use contact::{
    Action, Affordance, AffordanceId, AffordanceKind, Catalog, ContactState, ContactType,
    EndEffector, EndEffectorId, LimbCategory, StateIndex, StateSpace,
};
pub use error::{CatalogError, NotationError, QueryError, RuleConfigError, TableError};
pub use rules::{
    ContactCap, Explanation, ForbidPairing, GateContext, GateFns, GatePositions, Origin, Outcome,
    Pass, Reason, Rule, RuleConfig, RuleId, RuleKind, RuleSet, RuleTable, Stage, Step, Verdict,
    Violation,
};

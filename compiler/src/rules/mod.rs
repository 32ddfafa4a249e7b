//! Rules that prune contact switching actions, and the tables that precompute them
//! (paper: Robot-object interaction rules; Eq. 2's Ā(s_k, s_{k−1}, x_{T_k})).
//!
//! [`rule`] defines a rule as a value and what evaluating it yields; `paper`, `domain` and
//! `user` hold the rules by origin; [`config`] is the user-facing configuration; [`set`]
//! resolves it against a catalog and evaluates; [`table`] precomputes the state × action part;
//! [`gate`] carries the inputs beyond (s, a); [`explain`] puts verdicts into words.

pub mod config;
mod domain;
pub mod explain;
pub mod gate;
mod paper;
pub mod rule;
pub mod set;
pub mod table;
mod user;

pub use config::{ContactCap, ForbidPairing, RuleConfig};
pub use explain::{Explanation, Finding, Outcome, StateListing};
pub use gate::{GateContext, GateFns, GatePositions, Step};
pub use rule::{
    Origin, Pass, Reason, Rule, RuleId, RuleKind, RuleOutcome, Stage, Verdict, Violation,
};
pub use set::RuleSet;
pub use table::RuleTable;

//! Contact states and switching actions (paper: Robot-object interaction rules, Eq. 3).
//!
//! [`catalog`] classifies end effectors and object contacts, [`state`] spans S = {0..n_c}^{n_e}
//! with a mixed-radix index and the transition map Γ, [`action`] is a = (e, c), and
//! [`notation`] reads and writes both as text.

pub mod action;
pub mod catalog;
pub mod notation;
pub mod state;

pub use action::Action;
pub use catalog::{
    Affordance, AffordanceId, AffordanceKind, Catalog, ContactType, EndEffector, EndEffectorId,
    LimbCategory, MAX_AFFORDANCES, MAX_END_EFFECTORS, MAX_STATES,
};
pub use state::{ContactState, StateIndex, StateSpace};

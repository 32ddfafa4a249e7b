//! The planner: the contact-driven OCP, its solvers, and the bilevel contact-mode search.
//!
//! [`bench`](mod@bench): the planner benchmark behind `locoman bench` (the paper's Table 1).
//! [`ocp`]: the contact-driven OCP (centroidal model, terms, multiple-shooting SQP).
//! [`qp`]: the QP layer (stage-wise OCP QP, structured interior-point solver, Clarabel reference).
//! [`search`]: the outer level of the bilevel planner (contact-mode tree search, ANA*).
//! [`polish`]: long-horizon polishing of a searched path (one OCP over the whole schedule).
//! [`task`]: a compiled task planned end to end (search over the real OCP, plan assembly).

pub mod bench;
pub mod ocp;
pub mod plan;
pub mod polish;
pub mod qp;
pub mod search;
pub mod task;

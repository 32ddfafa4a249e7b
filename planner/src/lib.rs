//! The planner: the contact-driven OCP, its solvers, and the bilevel contact-mode search.
//!
//! [`ocp`]: the contact-driven OCP (centroidal model, terms, multiple-shooting SQP).
//! [`qp`]: the QP layer (stage-wise OCP QP, structured interior-point solver, Clarabel reference).
//! [`search`]: the outer level of the bilevel planner (contact-mode tree search, ANA*).
//! [`task`]: a compiled task planned end to end (search over the real OCP, plan assembly).

pub mod ocp;
pub mod plan;
pub mod qp;
pub mod search;
pub mod task;

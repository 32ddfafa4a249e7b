//! The planner: the contact-driven OCP, its solvers, and the bilevel contact-mode search.

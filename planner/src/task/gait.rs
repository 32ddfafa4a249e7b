//! The task's gait on the OCP grid. It is compiler data (`locoman_compiler::ocp::GridGait`:
//! which feet stand and which swing at every grid step of the whole plan, with the rounding
//! choices documented there); the search reads it to start consecutive segments in one cycle.

pub use locoman_compiler::ocp::GridGait;

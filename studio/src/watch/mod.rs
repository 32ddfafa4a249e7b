//! `locoman watch`: the edit → replan loop (issue 7).
//!
//! - [`session`]: the state machine (debounce, errors keep the last plan, cancel and replan),
//!   no IO;
//! - [`loader`]: one check-and-compile, recording every file it read or looked for;
//! - [`incremental`]: recompiling after an edit, reusing unchanged inputs, the robot model and
//!   the syntax trees of unchanged files, and lowering only the watched variant;
//! - [`parses`]: the syntax-tree cache, by path, file id and content hash;
//! - [`fswatch`]: `notify` on the dependencies' directories (atomic saves, delete/recreate);
//! - [`run`]: the event loop wiring them to the planner thread and the Rerun viewer, reporting
//!   to an [`run::Observer`] (the terminal in the binary, a probe in the benchmark).
//!
//! Invariants: the session never writes the files it watches, and never stops on bad input —
//! an unreadable, missing or broken task is a report, and the loop goes on.

pub mod fswatch;
pub mod incremental;
pub mod loader;
pub mod parses;
pub mod run;
pub mod session;

pub use incremental::Incremental;
pub use loader::{Compilation, Reuse, compile};
pub use parses::ParseCount;
pub use run::{Observer, Report, TrackingStage, WatchOptions, run};
pub use session::{Action, Session};

//! How a controller (the browser panel) steers the watch loop: the loop polls [`Steering`] for
//! [`Steer`] commands each turn and asks it for the task text to compile (the file with the
//! panel's overrides patched in, in memory; `crate::watch::Incremental` compiles it). The file
//! on disk is never written here.

use std::path::Path;

/// A command for the watch loop.
#[derive(Clone, Debug, PartialEq)]
pub enum Steer {
    /// Check and compile again now, for this variant (`None`: the base task).
    Recompile { variant: Option<String> },
    /// Plan again even when the problem is unchanged.
    Replan,
    /// Stop the planning in progress (its best plan so far is reported as usual).
    Cancel,
}

/// What the watch loop asks of a controller.
pub trait Steering {
    /// Commands since the last call, in order.
    fn poll(&mut self) -> Vec<Steer>;
    /// The task file's text to compile instead of the file on disk, if any.
    fn overlay(&mut self, file: &Path) -> Option<String>;
}

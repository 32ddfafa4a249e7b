//! The library side of `locoman` (the binary is `src/main.rs`): the subcommands, the watch
//! session and the Rerun logging, as modules the integration tests can reach.
//!
//! Only this crate talks to the outside world (files, terminal rendering, viewers); the other
//! crates return plain data.

pub mod commands;
pub mod panel;
pub mod viz;
pub mod watch;

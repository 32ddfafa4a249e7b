//! Rerun logging of plans, planner progress and diagnostics (issue 7). The `rerun` crate is
//! used only here, so every other crate builds without it.
//!
//! Layout of the entity tree (one recording per planning run, see [`sink::Viewer`]):
//! - `world/environment/…`, `world/goal`: static scene (ground, obstacles, goal region);
//! - `world/robot/<link>`: link poses along the plan (timeline `plan_time`), with the URDF's
//!   visual shapes (collision shapes when a link has no visual) as static children;
//! - `world/objects/<object>`: object body poses along the plan, shapes as static children;
//! - `world/forces`: contact forces as arrows at the end effectors;
//! - `world/trajectories/{base,com,objects/<object>}`: whole-plan paths (static);
//! - `modes/<end effector>`: the contact-mode timeline (state changes);
//! - `forces/<end effector>`: force components as time series;
//! - `planner/…`: tree size and best cost while the search runs (timeline `planner_time`, and
//!   `plan_time` at the same search seconds so the default layout's plot shows them);
//!   `planner/search_tree/{nodes,edges}`: the search tree in the reference space (see
//!   [`progress`]);
//! - `diagnostics`: the task file's diagnostics as text logs;
//! - `world/tracked/<link>`, `world/tracking/…`, `tracking/…`: a tracking run of the plan in
//!   the physics plant, reference vs actual (see [`tracking`]).
//!
//! Invariants: everything is in world axes and SI units, as in the plan format; logging
//! failures (a viewer that went away) never stop planning: they are reported, not fatal.

pub mod blueprint;
pub mod plan;
pub mod progress;
pub mod record;
pub mod scene;
pub mod sink;
pub mod tracking;

pub use sink::{Target, Viewer};

/// The application id every recording uses, so the viewer groups them.
pub const APP_ID: &str = "locoman";
/// The plan's time axis (s from the plan's start).
pub const PLAN_TIME: &str = "plan_time";
/// The planner's time axis (s since the search started).
pub const PLANNER_TIME: &str = "planner_time";

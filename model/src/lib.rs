//! Robot and object models: URDF loading, kinematics, centroidal dynamics, collision geometry.

pub mod collision;
pub mod object;

pub mod configuration;
pub mod derivatives;
pub mod dynamics;
pub mod error;
pub mod geometry;
pub mod kinematics;
pub mod robot;
pub mod spatial;
pub mod srdf;
pub mod urdf;

/// The linear-algebra crate of this API's types, re-exported so callers match its version.
pub use nalgebra;

pub use error::{ModelError, ModelErrorKind, Warning};
pub use geometry::{LinkGeometry, Shape};
pub use kinematics::KinematicsData;
pub use robot::{Body, Frame, FrameKind, Joint, JointKind, JointLimits, Link, RobotModel};
pub use urdf::{LoadOptions, load_urdf, load_urdf_str};

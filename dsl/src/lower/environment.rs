//! The `environment` block: ground height and friction, static obstacles as shapes.

use super::object::shapes;
use crate::ast::Environment;
use crate::reader::{BlockRef, Cx, check_bounds};
use crate::units::Dim;

/// Ground friction when none is given (rubber feet on a floor).
pub const DEFAULT_GROUND_FRICTION: f64 = 0.7;

pub fn lower(cx: &mut Cx<'_>, b: &BlockRef<'_>) -> Environment {
    let mut r = b.reader(cx, "`environment`");
    let (ground_height, ground_friction) = match r.block(cx, "ground") {
        Some(gb) => {
            let mut g = gb.reader(cx, "`ground`");
            let h = g.quantity_or(cx, "height", Dim::LENGTH, 0.0);
            let f = g.quantity_or(cx, "friction", Dim::NONE, DEFAULT_GROUND_FRICTION);
            check_bounds(cx, &f, "a friction coefficient", Some(0.0), None, false);
            g.finish(cx);
            (h, f)
        }
        None => (
            super::param(0.0, r.span()),
            super::param(DEFAULT_GROUND_FRICTION, r.span()),
        ),
    };
    let obstacles = shapes(cx, &mut r);
    r.finish(cx);
    Environment {
        ground_height,
        ground_friction,
        obstacles,
    }
}

//! Domain rules with settings: feet that keep walking, disabled end effectors, no immediate
//! undo (looks at s_{k−1}, a_{k−1}) and the reach gate (looks at x through a `GateContext`).

use super::gate::distance;
use super::rule::{Cx, LimbMask, Pass, Reason};
use crate::contact::{Action, Catalog, LimbCategory};

fn open_feet(catalog: &Catalog, slots: &[u8]) -> u8 {
    catalog
        .end_effectors()
        .iter()
        .zip(slots)
        .filter(|(ee, s)| ee.category == LimbCategory::Foot && **s == 0)
        .count() as u8
}

/// Establish (e, c) by a foot needs at least `min` feet open after it (open meaning walking).
pub(crate) fn min_locomoting_feet(cx: &Cx, min: u8) -> Result<Pass, Reason> {
    let Action::Establish(e, _) = cx.action else {
        return Ok(Pass::NotApplicable);
    };
    if cx.catalog.end_effector(e).category != LimbCategory::Foot {
        return Ok(Pass::NotApplicable);
    }
    let open_after = open_feet(cx.catalog, cx.slots) - u8::from(cx.slots[e.index()] == 0);
    if open_after < min {
        Err(Reason::TooFewLocomotingFeet {
            limb: e,
            open_after,
            min,
        })
    } else {
        Ok(Pass::Satisfied)
    }
}

pub(crate) fn min_locomoting_feet_mask(
    catalog: &Catalog,
    slots: &[u8],
    min: u8,
    out: &mut [LimbMask],
) {
    let open = open_feet(catalog, slots);
    for ((m, ee), &s) in out.iter_mut().zip(catalog.end_effectors()).zip(slots) {
        if ee.category == LimbCategory::Foot && open - u8::from(s == 0) < min {
            m.establish = 0;
        }
    }
}

/// Establish (e, c) needs e not disabled (bit e of `limbs`).
pub(crate) fn disabled(cx: &Cx, limbs: u64) -> Result<Pass, Reason> {
    match cx.action {
        Action::Establish(e, _) if limbs & (1 << e.0) != 0 => Err(Reason::Disabled { limb: e }),
        Action::Establish(..) => Ok(Pass::Satisfied),
        _ => Ok(Pass::NotApplicable),
    }
}

pub(crate) fn disabled_mask(limbs: u64, out: &mut [LimbMask]) {
    for (e, m) in out.iter_mut().enumerate() {
        if limbs & (1 << e) != 0 {
            m.establish = 0;
        }
    }
}

/// The action must not be the one that undoes the previous action. Keep undoes nothing.
pub(crate) fn no_immediate_undo(cx: &Cx) -> Result<Pass, Reason> {
    if cx.action == Action::Keep {
        return Ok(Pass::NotApplicable);
    }
    match cx.prev {
        None => Ok(Pass::NotEvaluated),
        Some((previous, Some(undo))) if undo == cx.action => Err(Reason::Undo { previous }),
        Some(_) => Ok(Pass::Satisfied),
    }
}

/// Establish (e, c), for e with a reach radius, needs |p_c − p_root(e)| ≤ radius at x.
pub(crate) fn reach_gate(cx: &Cx) -> Result<Pass, Reason> {
    let Action::Establish(e, c) = cx.action else {
        return Ok(Pass::NotApplicable);
    };
    let Some(radius) = cx.catalog.end_effector(e).reach_radius else {
        return Ok(Pass::NotApplicable);
    };
    let Some(gate) = cx.gate else {
        return Ok(Pass::NotEvaluated);
    };
    let d = distance(gate.limb_root(e), gate.affordance_position(c));
    // A non-finite position (NaN) fails the comparison and so prunes.
    if d <= radius {
        Ok(Pass::Satisfied)
    } else {
        Err(Reason::OutOfReach {
            limb: e,
            affordance: c,
            distance: d,
            radius,
        })
    }
}

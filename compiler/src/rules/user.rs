//! The user's own rules: forbidden pairings (`forbid arm with handle`) and caps on how many
//! object contacts are closed at once (overall or on one object).

use super::rule::{Cx, LimbMask, Pass, Reason, bit, held};
use crate::contact::{Action, AffordanceId, EndEffectorId};

/// Establish (limb, affordance) is pruned.
pub(crate) fn forbid(
    cx: &Cx,
    limb: EndEffectorId,
    affordance: AffordanceId,
) -> Result<Pass, Reason> {
    match cx.action {
        Action::Establish(e, c) if e == limb && c == affordance => {
            Err(Reason::Forbidden { limb, affordance })
        }
        Action::Establish(e, _) if e == limb => Ok(Pass::Satisfied),
        _ => Ok(Pass::NotApplicable),
    }
}

/// Limbs holding a contact in `scope`, ignoring limb `skip`.
fn closed_in_scope(slots: &[u8], scope: u64, skip: usize) -> u8 {
    slots
        .iter()
        .enumerate()
        .filter(|&(j, &s)| j != skip && held(s).is_some_and(|c| scope & bit(c) != 0))
        .count() as u8
}

/// Establish (e, c) with c in scope needs at most `max` limbs on scope contacts after it.
pub(crate) fn cap(cx: &Cx, scope: u64, max: u8) -> Result<Pass, Reason> {
    let Action::Establish(e, c) = cx.action else {
        return Ok(Pass::NotApplicable);
    };
    if scope & bit(c) == 0 {
        return Ok(Pass::NotApplicable);
    }
    let closed_after = closed_in_scope(cx.slots, scope, e.index()) + 1;
    if closed_after > max {
        Err(Reason::CapExceeded { closed_after, max })
    } else {
        Ok(Pass::Satisfied)
    }
}

pub(crate) fn cap_mask(slots: &[u8], scope: u64, max: u8, out: &mut [LimbMask]) {
    let total = closed_in_scope(slots, scope, usize::MAX);
    for (m, &s) in out.iter_mut().zip(slots) {
        let own = u8::from(held(s).is_some_and(|c| scope & bit(c) != 0));
        if total - own + 1 > max {
            m.establish &= !scope;
        }
    }
}

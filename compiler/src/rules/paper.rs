//! The paper's rules (Robot-object interaction rules): break only a closed contact, establish
//! only from open, one limb per point contact, no nonprehensile limb on a prehensile contact.
//! (One limb per action is structural: the `Action` type cannot express more.)
//!
//! Each rule has its definition (`fn name(cx)`) and its fused mask form (`fn name_mask`).

use super::rule::{Cx, LimbMask, Pass, Reason, bit, held};
use crate::contact::{Action, AffordanceId, Catalog, ContactType, EndEffectorId};

/// Break (e, 0) needs limb e to hold a contact.
pub(crate) fn break_needs_contact(cx: &Cx) -> Result<Pass, Reason> {
    match cx.action {
        Action::Break(e) if cx.slots[e.index()] == 0 => Err(Reason::NothingToBreak { limb: e }),
        Action::Break(_) => Ok(Pass::Satisfied),
        _ => Ok(Pass::NotApplicable),
    }
}

pub(crate) fn break_needs_contact_mask(slots: &[u8], out: &mut [LimbMask]) {
    for (m, &s) in out.iter_mut().zip(slots) {
        m.break_ok &= s != 0;
    }
}

/// Establish (e, c) needs limb e open.
pub(crate) fn establish_from_open(cx: &Cx) -> Result<Pass, Reason> {
    match cx.action {
        Action::Establish(e, _) => match held(cx.slots[e.index()]) {
            Some(holds) => Err(Reason::NotOpen { limb: e, holds }),
            None => Ok(Pass::Satisfied),
        },
        _ => Ok(Pass::NotApplicable),
    }
}

pub(crate) fn establish_from_open_mask(slots: &[u8], out: &mut [LimbMask]) {
    for (m, &s) in out.iter_mut().zip(slots) {
        if s != 0 {
            m.establish = 0;
        }
    }
}

/// Establish (e, c) with c a point needs no other limb on c.
pub(crate) fn point_single_occupancy(cx: &Cx) -> Result<Pass, Reason> {
    let Action::Establish(e, c) = cx.action else {
        return Ok(Pass::NotApplicable);
    };
    if !cx.catalog.affordance(c).kind.is_point() {
        return Ok(Pass::Satisfied);
    }
    let slot = c.0 as u8 + 1;
    match cx
        .slots
        .iter()
        .enumerate()
        .find(|&(j, &s)| j != e.index() && s == slot)
    {
        Some((j, _)) => Err(Reason::PointOccupied {
            affordance: c,
            by: EndEffectorId(j as u16),
        }),
        None => Ok(Pass::Satisfied),
    }
}

pub(crate) fn point_single_occupancy_mask(catalog: &Catalog, slots: &[u8], out: &mut [LimbMask]) {
    // Points held by one limb, and points held by two or more.
    let (mut once, mut twice) = (0u64, 0u64);
    for &s in slots {
        if let Some(c) = held(s)
            && catalog.affordance(c).kind.is_point()
        {
            twice |= once & bit(c);
            once |= bit(c);
        }
    }
    for (m, &s) in out.iter_mut().zip(slots) {
        // Occupied by others: everything held, except a point only this limb holds.
        let mut others = once;
        if let Some(c) = held(s)
            && twice & bit(c) == 0
        {
            others &= !bit(c);
        }
        m.establish &= !others;
    }
}

fn mismatch(catalog: &Catalog, e: EndEffectorId, c: AffordanceId) -> bool {
    catalog.end_effector(e).contact == ContactType::Nonprehensile
        && catalog.affordance(c).kind.is_prehensile()
}

/// Establish (e, c) with e nonprehensile needs c nonprehensile.
pub(crate) fn prehensile_pairing(cx: &Cx) -> Result<Pass, Reason> {
    match cx.action {
        Action::Establish(e, c) if mismatch(cx.catalog, e, c) => Err(Reason::PrehensileMismatch {
            limb: e,
            affordance: c,
        }),
        Action::Establish(..) => Ok(Pass::Satisfied),
        _ => Ok(Pass::NotApplicable),
    }
}

pub(crate) fn prehensile_pairing_mask(catalog: &Catalog, out: &mut [LimbMask]) {
    let prehensile: u64 = catalog
        .affordance_ids()
        .filter(|&c| catalog.affordance(c).kind.is_prehensile())
        .fold(0, |m, c| m | bit(c));
    for (m, ee) in out.iter_mut().zip(catalog.end_effectors()) {
        if ee.contact == ContactType::Nonprehensile {
            m.establish &= !prehensile;
        }
    }
}

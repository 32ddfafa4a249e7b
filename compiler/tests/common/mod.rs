//! Shared fixtures and an independent brute-force rule evaluator.
//!
//! The brute-force evaluator works on plain vectors and the paper's 1-based pairs (e, c), and
//! states each rule from its definition on Γ(s, a) (e.g. "after the action the point has at
//! most one holder"), not the way the crate computes it, so the two can disagree.

#![allow(dead_code)]

use locoman_compiler::{
    Affordance, AffordanceKind, Catalog, ContactType, EndEffector, LimbCategory, RuleConfig,
    RuleSet,
};

pub fn foot(name: &str) -> EndEffector {
    EndEffector {
        name: name.into(),
        category: LimbCategory::Foot,
        contact: ContactType::Nonprehensile,
        reach_radius: None,
    }
}

pub fn arm(name: &str) -> EndEffector {
    EndEffector {
        name: name.into(),
        category: LimbCategory::Arm,
        contact: ContactType::Prehensile,
        reach_radius: None,
    }
}

pub fn aff(name: &str, object: &str, kind: AffordanceKind) -> Affordance {
    Affordance {
        name: name.into(),
        object: object.into(),
        kind,
    }
}

/// Four nonprehensile feet LF RF LH RH and a prehensile arm, in that order.
pub fn quadruped_arm() -> Vec<EndEffector> {
    vec![foot("LF"), foot("RF"), foot("LH"), foot("RH"), arm("arm")]
}

/// The first `n` of: handle (prehensile point, door), button (nonprehensile point, panel),
/// box_top (surface, box), knob (prehensile point, door), wall (surface, wall).
pub fn affordances(n: usize) -> Vec<Affordance> {
    use AffordanceKind::*;
    let all = vec![
        aff("handle", "door", PrehensilePoint),
        aff("button", "panel", NonprehensilePoint),
        aff("box_top", "box", NonprehensileSurface),
        aff("knob", "door", PrehensilePoint),
        aff("wall", "wall", NonprehensileSurface),
    ];
    all.into_iter().take(n).collect()
}

pub fn rules(ees: Vec<EndEffector>, affs: Vec<Affordance>, config: RuleConfig) -> RuleSet {
    RuleSet::new(Catalog::new(ees, affs).unwrap(), config).unwrap()
}

/// The problem in plain vectors.
#[derive(Clone, Debug)]
pub struct Plain {
    pub foot: Vec<bool>,
    pub prehensile_ee: Vec<bool>,
    pub radius: Vec<Option<f64>>,
    pub point: Vec<bool>,
    pub prehensile_aff: Vec<bool>,
    pub object: Vec<String>,
    pub min_feet: usize,
    pub disabled: Vec<bool>,
    pub no_undo: bool,
    /// (e, c), 1-based.
    pub forbid: Vec<(usize, usize)>,
    /// (object or None, max)
    pub caps: Vec<(Option<String>, usize)>,
}

impl Plain {
    pub fn from_inputs(ees: &[EndEffector], affs: &[Affordance], cfg: &RuleConfig) -> Self {
        let ee_pos = |n: &str| ees.iter().position(|e| e.name == n).unwrap() + 1;
        let aff_pos = |n: &str| affs.iter().position(|a| a.name == n).unwrap() + 1;
        Plain {
            foot: ees
                .iter()
                .map(|e| e.category == LimbCategory::Foot)
                .collect(),
            prehensile_ee: ees
                .iter()
                .map(|e| e.contact == ContactType::Prehensile)
                .collect(),
            radius: ees.iter().map(|e| e.reach_radius).collect(),
            point: affs
                .iter()
                .map(|a| a.kind != AffordanceKind::NonprehensileSurface)
                .collect(),
            prehensile_aff: affs
                .iter()
                .map(|a| a.kind == AffordanceKind::PrehensilePoint)
                .collect(),
            object: affs.iter().map(|a| a.object.clone()).collect(),
            min_feet: usize::from(cfg.min_locomoting_feet),
            disabled: ees.iter().map(|e| cfg.disabled.contains(&e.name)).collect(),
            no_undo: cfg.no_immediate_undo,
            forbid: cfg
                .forbid
                .iter()
                .map(|f| (ee_pos(&f.end_effector), aff_pos(&f.affordance)))
                .collect(),
            caps: cfg
                .caps
                .iter()
                .map(|c| (c.object.clone(), usize::from(c.max)))
                .collect(),
        }
    }

    pub fn n_e(&self) -> usize {
        self.foot.len()
    }

    pub fn n_c(&self) -> usize {
        self.point.len()
    }
}

/// Γ on plain vectors.
pub fn gamma(s: &[usize], (e, c): (usize, usize)) -> Vec<usize> {
    let mut n = s.to_vec();
    if e > 0 {
        n[e - 1] = c;
    }
    n
}

/// Limb roots and object-contact positions, for the reach gate.
pub type Positions<'a> = (&'a [[f64; 3]], &'a [[f64; 3]]);

pub struct BruteInput<'a> {
    pub state: &'a [usize],
    pub action: (usize, usize),
    /// (s_{k−1}, a_{k−1}); `state` is Γ of it.
    pub prev: Option<(&'a [usize], (usize, usize))>,
    /// (limb roots, affordance positions)
    pub gate: Option<Positions<'a>>,
}

/// Each rule's name and whether it is met (`None`: not applicable or not evaluated), in the
/// order the crate documents.
pub fn brute(p: &Plain, x: &BruteInput) -> Vec<(String, Option<bool>)> {
    let (e, c) = x.action;
    let s = x.state;
    let next = gamma(s, x.action);
    let establish = e > 0 && c > 0;
    let brk = e > 0 && c == 0;
    let mut out: Vec<(String, Option<bool>)> = vec![
        ("one-limb-per-action".into(), Some(true)),
        ("break-needs-contact".into(), brk.then(|| s[e - 1] != 0)),
        (
            "establish-from-open".into(),
            establish.then(|| s[e - 1] == 0),
        ),
        (
            "point-single-occupancy".into(),
            (establish && p.point[c - 1]).then(|| next.iter().filter(|&&k| k == c).count() <= 1),
        ),
        (
            "prehensile-pairing".into(),
            establish.then(|| p.prehensile_ee[e - 1] || !p.prehensile_aff[c - 1]),
        ),
    ];
    if p.min_feet > 0 {
        let open_after = (0..p.n_e()).filter(|&i| p.foot[i] && next[i] == 0).count();
        out.push((
            "min-locomoting-feet".into(),
            (establish && p.foot[e - 1]).then_some(open_after >= p.min_feet),
        ));
    }
    if p.disabled.iter().any(|&d| d) {
        out.push((
            "disabled-end-effectors".into(),
            establish.then(|| !p.disabled[e - 1]),
        ));
    }
    for &(fe, fc) in &p.forbid {
        out.push((
            format!("forbid-{fe}-{fc}"),
            establish.then_some((e, c) != (fe, fc)),
        ));
    }
    for (object, max) in &p.caps {
        let in_scope = |k: usize| k > 0 && object.as_ref().is_none_or(|o| p.object[k - 1] == *o);
        out.push((
            format!("cap-{object:?}-{max}"),
            (establish && in_scope(c))
                .then(|| next.iter().filter(|&&k| in_scope(k)).count() <= *max),
        ));
    }
    if p.no_undo {
        out.push((
            "no-immediate-undo".into(),
            match x.prev {
                Some((before, _)) if e > 0 => Some(!(before != s && next.as_slice() == before)),
                _ => None,
            },
        ));
    }
    if p.radius.iter().any(Option::is_some) {
        out.push((
            "reach-gate".into(),
            match (establish, x.gate) {
                (true, Some((roots, pos))) => p.radius[e - 1].map(|r| {
                    let (a, b) = (roots[e - 1], pos[c - 1]);
                    let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2))
                        .sqrt();
                    d <= r
                }),
                _ => None,
            },
        ));
    }
    out
}

/// The crate's rule names mapped to the brute evaluator's (user rules are named differently).
pub fn brute_name(p: &Plain, set: &RuleSet, crate_name: &str) -> String {
    let _ = p;
    for r in set.rules() {
        if r.name == crate_name {
            return match &r.kind {
                locoman_compiler::RuleKind::ForbidPairing { limb, affordance } => {
                    format!("forbid-{}-{}", limb.0 + 1, affordance.0 + 1)
                }
                locoman_compiler::RuleKind::ContactCap { object, max, .. } => {
                    format!("cap-{object:?}-{max}")
                }
                _ => crate_name.to_owned(),
            };
        }
    }
    panic!("no rule {crate_name}")
}

//! What `locoman pack inspect` shows: per variant the sizes of the contact problem and of its
//! stored form, as plain serialisable data with a text rendering.

use std::fmt;

use serde::Serialize;

use super::{FORMAT_VERSION, Pack, PackVariant};
use crate::contact::notation::format_state;

/// One variant's figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VariantSummary {
    /// `None` for the base task.
    pub variant: Option<String>,
    /// Contact-state slots.
    pub n_end_effectors: usize,
    /// Object contacts (affordances) over all objects.
    pub n_contacts: usize,
    /// |S| = (n_contacts + 1)^n_end_effectors.
    pub n_states: u32,
    /// |A| = 1 + n_e (n_c + 1).
    pub n_actions: usize,
    /// (state, action) pairs the table-stage rules admit, over all of S (keep included).
    pub admitted_pairs: u64,
    /// States reachable from the start state under the table-stage rules.
    pub reachable_states: usize,
    /// The start contact state, paper notation.
    pub start_state: String,
    /// End effectors that may manipulate.
    pub manipulators: Vec<String>,
    /// Object names.
    pub objects: Vec<String>,
    /// Static obstacles.
    pub n_obstacles: usize,
    /// Robot name, configuration and velocity dimensions.
    pub robot: String,
    /// nq.
    pub nq: usize,
    /// nv.
    pub nv: usize,
    /// The gait the task walks with.
    pub gait: String,
    /// Rule names, in evaluation order.
    pub rules: Vec<String>,
    /// Whether the table's bits are stored (else rebuilt on load).
    pub table_stored: bool,
    /// Bytes of the table's bit array.
    pub table_bytes: usize,
    /// Encoded bytes of the variant in the pack.
    pub encoded_bytes: usize,
    /// OCP structures: admitted pairs × gait situations.
    pub ocp_structures: usize,
    /// Whether they are stored (else made per mode when planning).
    pub ocp_structures_stored: bool,
    /// Gait situations a segment can start in.
    pub gait_situations: usize,
    /// Distinct end-effector phase lists the structures are made of.
    pub ocp_phase_lists: usize,
    /// Structures whose mode the OCP cannot express (e.g. two objects at once).
    pub ocp_inexpressible: usize,
}

/// One stored plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanSummary {
    /// `None` for the base task.
    pub variant: Option<String>,
    /// The plan format version of the stored bytes.
    pub plan_format: u32,
    /// Bytes of the stored plan.
    pub bytes: usize,
    /// SHA-256 of the stored plan.
    pub sha256: String,
}

/// The whole pack.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PackSummary {
    /// Pack format version.
    pub format_version: u16,
    /// Compiler that wrote it.
    pub compiler_version: String,
    /// SHA-256 of all sources.
    pub source_hash: String,
    /// Source files and their hashes.
    pub sources: Vec<super::SourceEntry>,
    /// Per variant.
    pub variants: Vec<VariantSummary>,
    /// The plans section.
    pub plans: Vec<PlanSummary>,
}

fn variant_summary(v: &PackVariant) -> VariantSummary {
    let d = v.ir.data();
    let rules = v.ir.rules();
    let start = rules
        .space()
        .state(v.ir.start_state())
        .map(|s| format_state(&s))
        .unwrap_or_default();
    let reachable = rules
        .space()
        .state(v.ir.start_state())
        .ok()
        .and_then(|s| v.table.reachable_states(&s).ok())
        .map_or(0, |r| r.len());
    let model = v.ir.robot_model();
    let situations = v
        .ocp
        .modes
        .gait
        .segment_starts(v.ocp.grid().intervals)
        .len();
    VariantSummary {
        variant: d.variant.clone(),
        n_end_effectors: d.n_end_effectors(),
        n_contacts: d.n_contacts(),
        n_states: rules.space().n_states(),
        n_actions: rules.space().n_actions(),
        admitted_pairs: v.table.admitted_pairs(),
        reachable_states: reachable,
        start_state: start,
        manipulators: d
            .robot
            .end_effectors
            .iter()
            .filter(|e| e.manipulator)
            .map(|e| e.name.clone())
            .collect(),
        objects: d.objects.iter().map(|o| o.name.clone()).collect(),
        n_obstacles: d.environment.obstacles.len(),
        robot: d.robot.name.clone(),
        nq: model.nq(),
        nv: model.nv(),
        gait: d.robot.gaits[d.gait].name.clone(),
        rules: rules.rules().iter().map(|r| r.name.clone()).collect(),
        table_stored: v.table_stored,
        table_bytes: v.table.bits().len() * 8,
        encoded_bytes: Pack::variant_size(v),
        ocp_structures: v.table.admitted_pairs() as usize * situations,
        ocp_structures_stored: v.structures.is_some(),
        gait_situations: situations,
        ocp_phase_lists: v.structures.as_ref().map_or(0, |s| s.plans.len()),
        ocp_inexpressible: v.structures.as_ref().map_or(0, |s| s.n_inexpressible()),
    }
}

impl Pack {
    /// Figures for `locoman pack inspect`.
    pub fn summary(&self) -> PackSummary {
        PackSummary {
            format_version: FORMAT_VERSION,
            compiler_version: self.compiler_version.clone(),
            source_hash: self.source_hash.clone(),
            sources: self.sources.clone(),
            variants: self.variants.iter().map(variant_summary).collect(),
            plans: self
                .plans
                .iter()
                .map(|p| PlanSummary {
                    variant: p.variant.clone(),
                    plan_format: p.plan_format,
                    bytes: p.bytes.len(),
                    sha256: p.sha256.clone(),
                })
                .collect(),
        }
    }
}

impl fmt::Display for PackSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "task pack, format {}, written by locoman-compiler {}",
            self.format_version, self.compiler_version
        )?;
        writeln!(f, "sources sha256 {}", self.source_hash)?;
        for s in &self.sources {
            writeln!(f, "  {}  {}", &s.sha256[..16], s.path)?;
        }
        for v in &self.variants {
            let name = v
                .variant
                .as_deref()
                .map_or("(base task)".to_owned(), |n| format!("variant {n}"));
            writeln!(f, "{name}")?;
            writeln!(
                f,
                "  robot {} (nq {}, nv {}), gait {}, objects [{}], {} obstacles",
                v.robot,
                v.nq,
                v.nv,
                v.gait,
                v.objects.join(", "),
                v.n_obstacles
            )?;
            writeln!(
                f,
                "  n_end_effectors {}  n_contacts {}  manipulators [{}]",
                v.n_end_effectors,
                v.n_contacts,
                v.manipulators.join(", ")
            )?;
            writeln!(
                f,
                "  contact states {}  actions {}  admitted (state, action) pairs {}",
                v.n_states, v.n_actions, v.admitted_pairs
            )?;
            writeln!(
                f,
                "  start state {}  reachable states {}",
                v.start_state, v.reachable_states
            )?;
            writeln!(f, "  rules: {}", v.rules.join(", "))?;
            let how = if v.table_stored {
                "stored"
            } else {
                "rebuilt on load"
            };
            writeln!(
                f,
                "  rule table {} bytes ({how}), variant {} bytes in the pack",
                v.table_bytes, v.encoded_bytes
            )?;
            if v.ocp_structures_stored {
                writeln!(
                    f,
                    "  OCP structures {} stored ({} gait situations × admitted pairs; {} distinct phase lists; {} inexpressible)",
                    v.ocp_structures, v.gait_situations, v.ocp_phase_lists, v.ocp_inexpressible
                )?;
            } else {
                writeln!(
                    f,
                    "  OCP structures {} ({} gait situations × admitted pairs), made per mode when planning (over the pack's budget)",
                    v.ocp_structures, v.gait_situations
                )?;
            }
        }
        if self.plans.is_empty() {
            writeln!(
                f,
                "plans: none (add one with `locoman plan TASK --pack PACK`)"
            )?;
        } else {
            writeln!(f, "plans: {}", self.plans.len())?;
            for p in &self.plans {
                let name = p
                    .variant
                    .as_deref()
                    .map_or("(base task)".to_owned(), |n| format!("variant {n}"));
                writeln!(
                    f,
                    "  {name}: {} bytes, plan format {}, sha256 {}",
                    p.bytes,
                    p.plan_format,
                    &p.sha256[..16]
                )?;
            }
        }
        Ok(())
    }
}

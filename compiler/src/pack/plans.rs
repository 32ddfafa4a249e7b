//! The plans section of a pack (format 3): at most one plan per variant, so a robot's motion
//! library can execute a task from the pack alone (`locoman track PACK`).
//!
//! A plan is stored as the bytes of the planner's binary plan format (`Plan::to_binary`,
//! docs/plan-format.md): the compiler sits below the planner in the crate graph and does not
//! decode it. What the pack checks on load is what it can without the planner: every plan names
//! a variant of the pack, no variant has two, and each plan's bytes hash to the SHA-256 stored
//! beside them (the payload checksum covers the file; this one identifies the plan in `pack
//! inspect`). The studio decodes the plan and checks it against the variant's IR.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::{Pack, PackError, hex, variant_label};

/// One stored plan.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StoredPlan {
    /// The variant it was planned for (`None`: the base task).
    pub variant: Option<String>,
    /// The plan format version of `bytes` (the planner's `PLAN_FORMAT_VERSION` when written).
    pub plan_format: u32,
    /// SHA-256 of `bytes`, lower-case hex.
    pub sha256: String,
    /// The plan, in the planner's binary plan format.
    pub bytes: Vec<u8>,
}

impl StoredPlan {
    /// A plan for `variant` from its binary bytes.
    pub fn new(variant: Option<&str>, plan_format: u32, bytes: Vec<u8>) -> Self {
        StoredPlan {
            variant: variant.map(str::to_owned),
            plan_format,
            sha256: hex(&Sha256::digest(&bytes)),
            bytes,
        }
    }
}

impl Pack {
    /// The plan stored for `variant` (`None`: the base task).
    pub fn plan(&self, variant: Option<&str>) -> Option<&StoredPlan> {
        self.plans.iter().find(|p| p.variant.as_deref() == variant)
    }

    /// Stores `plan` for its variant. A plan already stored for that variant is replaced only
    /// with `replace`; the other variants' plans are never touched. Plans stay in the pack's
    /// variant order, so the bytes do not depend on the order plans were added in.
    pub fn set_plan(&mut self, plan: StoredPlan, replace: bool) -> Result<(), PackError> {
        let label = variant_label(plan.variant.as_deref());
        let Some(rank) = self.variant_rank(plan.variant.as_deref()) else {
            return Err(PackError::UnknownVariant(label));
        };
        if let Some(i) = self.plans.iter().position(|p| p.variant == plan.variant) {
            if !replace {
                return Err(PackError::PlanExists(label));
            }
            self.plans[i] = plan;
            return Ok(());
        }
        let at = self
            .plans
            .iter()
            .position(|p| self.variant_rank(p.variant.as_deref()) > Some(rank))
            .unwrap_or(self.plans.len());
        self.plans.insert(at, plan);
        Ok(())
    }

    /// The position of `variant` among the pack's variants.
    fn variant_rank(&self, variant: Option<&str>) -> Option<usize> {
        self.variants
            .iter()
            .position(|v| v.ir.data().variant.as_deref() == variant)
    }

    /// Checks a loaded plans section against the pack's variants (see the module docs).
    pub(super) fn check_plans(&self) -> Result<(), PackError> {
        let mut last = None;
        for p in &self.plans {
            let label = variant_label(p.variant.as_deref());
            let Some(rank) = self.variant_rank(p.variant.as_deref()) else {
                return Err(PackError::Decode(format!(
                    "a stored plan is for {label}, which the pack does not hold"
                )));
            };
            if last.is_some_and(|l| l >= rank) {
                return Err(PackError::Decode(format!(
                    "the stored plans are not one per variant in variant order (at {label})"
                )));
            }
            last = Some(rank);
            if hex(&Sha256::digest(&p.bytes)) != p.sha256 {
                return Err(PackError::Inconsistent {
                    variant: label,
                    reason: "the stored plan does not match its SHA-256".into(),
                });
            }
        }
        Ok(())
    }
}

//! The search's own settings, with documented defaults and [`SearchSettings::validate`].
//!
//! The problem IR's planner block (`PlannerIr`: seed, horizon, time budget, switch cost,
//! extension limit, …) maps onto this struct field by field; fields the IR does not carry keep
//! their defaults. Every default below is a choice made here (the paper's table S4 is not
//! available) and is stated next to its field.

use std::time::Duration;

use super::SearchError;

/// When the search stops (besides cancellation, the time budget and the extension limit, which
/// always apply).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StopRule {
    /// Stop at the first solution (the paper's default use: a feasible plan, then polishing).
    FirstSolution,
    /// Keep improving until the time budget or the extension limit.
    Budget,
    /// Stop once ANA*'s suboptimality bound ε (the weight α of the paper) is at most this
    /// value (≥ 1). With the paper's non-admissible heuristic the bound is an estimate.
    Bound(f64),
    /// Stop once the best cost is at most `(1 − relative)` times the first solution's cost
    /// (`relative` in (0, 1)).
    Improvement {
        /// Fraction of the first solution's cost to shave off.
        relative: f64,
    },
}

/// How a goal-directed sample treats components the goal region leaves free.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FreeComponents {
    /// No pull: the reference keeps the node's value there.
    Keep,
    /// Free object coordinates are drawn uniformly over their bounds (the goal region spans
    /// them whole); free base components keep the node's value.
    UniformObjects,
}

/// Weights of the nearest-node metric on SE(2) × Rⁿ.
///
/// Each component difference is first divided by how far that component can move in one
/// segment at maximum velocity (`v_max·T`, `ω_max·T`, `rate_j·T`), so the metric is in units
/// of "segments" and needs no per-robot tuning; these weights then trade the groups off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricWeights {
    /// Base position (x, y together). Default 1.
    pub position: f64,
    /// Base yaw (wrapped to (−π, π]). Default 0.5: turning in place is cheap for a legged base.
    pub yaw: f64,
    /// Every object coordinate. Default 1.
    pub object: f64,
}

impl Default for MetricWeights {
    fn default() -> Self {
        MetricWeights {
            position: 1.0,
            yaw: 0.5,
            object: 1.0,
        }
    }
}

/// Settings of the contact-mode search (Algorithm 1 of the paper).
#[derive(Clone, Debug, PartialEq)]
pub struct SearchSettings {
    /// Seed of the ChaCha8 generator that draws every sample ŷ. Default 0.
    pub seed: u64,
    /// Segment horizon T in seconds (the paper: 1.4 s). Default 1.4.
    pub horizon: f64,
    /// Wall-clock budget, checked between extensions. Default 60 s (the paper solves every
    /// scenario in under a minute).
    pub time_budget: Duration,
    /// Most tree extensions (GenerateSuccessors calls). Default 100 000.
    pub max_extensions: u64,
    /// When to stop besides the limits. Default [`StopRule::FirstSolution`].
    pub stop: StopRule,
    /// Discrete part of the edge cost E, added for every action other than keep. Default 1.
    pub switch_penalty: f64,
    /// Probability that a round of Algorithm 1 starts with its goal-directed phase (the
    /// uniformly random phase always runs). Default 1: the paper's strict alternation; the
    /// task language's `goal_bias` maps here.
    pub goal_bias: f64,
    /// ANA*'s behaviour before the first solution: `None` is ANA* proper (greedy on h);
    /// `Some(w)`, w ≥ 1, ranks by g + w·h (weighted A*) until the first solution, after which
    /// ANA* takes over. The task language's `heuristic_weight` maps here. Default `None`.
    pub initial_weight: Option<f64>,
    /// Most node expansions in one goal-directed phase (the "max iterations" of Algorithm 1).
    /// Default 8.
    pub goal_expansions: usize,
    /// Nodes a goal-directed phase pops at once and extends together, all their successors
    /// solved in one parallel pass (the paper's future work: parallel tree extensions). 1 is
    /// Algorithm 1 as written (each extension sees the nodes the previous one added); k > 1
    /// keeps k solves per node busy on more threads at the price of extending nodes popped
    /// before their batch-mates' successors were inserted. The tree depends on k, not on the
    /// thread count. Default 1.
    pub extension_batch: usize,
    /// Uniform samples tried per random phase before giving up on adding a node. Default 8.
    pub random_attempts: usize,
    /// Consecutive rounds that add no node, with the open set empty, after which the search
    /// stops as exhausted. Default 25.
    pub max_stalled_rounds: usize,
    /// Standard deviation of the goal-directed normal as a multiple of each goal interval's
    /// half-width; draws are truncated to the goal interval ([`super::sampling`]). Default 1.
    pub goal_sigma: f64,
    /// Free components of goal-directed samples. Default [`FreeComponents::UniformObjects`].
    pub goal_free: FreeComponents,
    /// Weights of the nearest-node and pruning metric.
    pub metric: MetricWeights,
    /// Two nodes with the same contact state closer than this (metric units: segments) are
    /// duplicates; only the cheaper is kept. Default 0.02. 0 disables.
    pub duplicate_radius: f64,
    /// A new node is dominated (dropped) when a node with the same contact state lies within
    /// this radius with no higher cost-to-come and no larger distance to the goal; an open
    /// node it dominates leaves the open set. Default 0.1. Must be ≥ `duplicate_radius`.
    pub dominance_radius: f64,
    /// Threads that solve the successors of one node: 0 uses rayon's global pool, n ≥ 1 a
    /// dedicated pool of n threads. The result does not depend on this. Default 0.
    pub threads: usize,
    /// Lower bound on E_average in the heuristic, so h stays positive off the goal even when
    /// every edge so far was free. Default 1e-6.
    pub min_edge_cost: f64,
}

impl Default for SearchSettings {
    fn default() -> Self {
        SearchSettings {
            seed: 0,
            horizon: 1.4,
            time_budget: Duration::from_secs(60),
            max_extensions: 100_000,
            stop: StopRule::FirstSolution,
            switch_penalty: 1.0,
            goal_bias: 1.0,
            initial_weight: None,
            goal_expansions: 8,
            extension_batch: 1,
            random_attempts: 8,
            max_stalled_rounds: 25,
            goal_sigma: 1.0,
            goal_free: FreeComponents::UniformObjects,
            metric: MetricWeights::default(),
            duplicate_radius: 0.02,
            dominance_radius: 0.1,
            threads: 0,
            min_edge_cost: 1e-6,
        }
    }
}

impl SearchSettings {
    /// Fails with the first field that is out of range.
    pub fn validate(&self) -> Result<(), SearchError> {
        let bad = |field: &'static str, why: String| Err(SearchError::Settings { field, why });
        let positive = |x: f64| x.is_finite() && x > 0.0;
        let non_negative = |x: f64| x.is_finite() && x >= 0.0;
        if !positive(self.horizon) {
            return bad(
                "horizon",
                format!("must be a positive number of seconds, got {}", self.horizon),
            );
        }
        if self.time_budget.is_zero() {
            return bad("time_budget", "must be positive".into());
        }
        if self.max_extensions == 0 {
            return bad("max_extensions", "must be at least 1".into());
        }
        match self.stop {
            StopRule::Bound(b) if !(b.is_finite() && b >= 1.0) => {
                return bad(
                    "stop",
                    format!("a suboptimality bound must be ≥ 1, got {b}"),
                );
            }
            StopRule::Improvement { relative } if !(relative > 0.0 && relative < 1.0) => {
                return bad(
                    "stop",
                    format!("a relative improvement must lie in (0, 1), got {relative}"),
                );
            }
            _ => {}
        }
        if !non_negative(self.switch_penalty) {
            return bad(
                "switch_penalty",
                format!("must be finite and ≥ 0, got {}", self.switch_penalty),
            );
        }
        if !(self.goal_bias >= 0.0 && self.goal_bias <= 1.0) {
            return bad(
                "goal_bias",
                format!("must lie in [0, 1], got {}", self.goal_bias),
            );
        }
        if let Some(w) = self.initial_weight
            && !(w.is_finite() && w >= 1.0)
        {
            return bad("initial_weight", format!("must be finite and ≥ 1, got {w}"));
        }
        if self.goal_expansions == 0 {
            return bad("goal_expansions", "must be at least 1".into());
        }
        if self.extension_batch == 0 {
            return bad("extension_batch", "must be at least 1".into());
        }
        if self.random_attempts == 0 {
            return bad("random_attempts", "must be at least 1".into());
        }
        if self.max_stalled_rounds == 0 {
            return bad("max_stalled_rounds", "must be at least 1".into());
        }
        if !positive(self.goal_sigma) {
            return bad(
                "goal_sigma",
                format!("must be positive, got {}", self.goal_sigma),
            );
        }
        let m = self.metric;
        if !(positive(m.position) && positive(m.yaw) && positive(m.object)) {
            return bad("metric", format!("weights must be positive, got {m:?}"));
        }
        if !non_negative(self.duplicate_radius) {
            return bad(
                "duplicate_radius",
                format!("must be finite and ≥ 0, got {}", self.duplicate_radius),
            );
        }
        if !(non_negative(self.dominance_radius) && self.dominance_radius >= self.duplicate_radius)
        {
            return bad(
                "dominance_radius",
                format!(
                    "must be finite and ≥ duplicate_radius ({}), got {}",
                    self.duplicate_radius, self.dominance_radius
                ),
            );
        }
        if !positive(self.min_edge_cost) {
            return bad(
                "min_edge_cost",
                format!("must be positive, got {}", self.min_edge_cost),
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate() {
        SearchSettings::default().validate().unwrap();
    }

    #[test]
    fn each_bad_field_is_named() {
        type Edit = Box<dyn Fn(&mut SearchSettings)>;
        let cases: Vec<(&str, Edit)> = vec![
            ("horizon", Box::new(|s| s.horizon = 0.0)),
            ("horizon", Box::new(|s| s.horizon = f64::NAN)),
            ("time_budget", Box::new(|s| s.time_budget = Duration::ZERO)),
            ("max_extensions", Box::new(|s| s.max_extensions = 0)),
            ("stop", Box::new(|s| s.stop = StopRule::Bound(0.5))),
            (
                "stop",
                Box::new(|s| s.stop = StopRule::Improvement { relative: 1.0 }),
            ),
            ("switch_penalty", Box::new(|s| s.switch_penalty = -1.0)),
            ("goal_bias", Box::new(|s| s.goal_bias = 1.5)),
            ("initial_weight", Box::new(|s| s.initial_weight = Some(0.5))),
            ("goal_expansions", Box::new(|s| s.goal_expansions = 0)),
            ("extension_batch", Box::new(|s| s.extension_batch = 0)),
            ("random_attempts", Box::new(|s| s.random_attempts = 0)),
            ("max_stalled_rounds", Box::new(|s| s.max_stalled_rounds = 0)),
            ("goal_sigma", Box::new(|s| s.goal_sigma = 0.0)),
            ("metric", Box::new(|s| s.metric.yaw = 0.0)),
            ("duplicate_radius", Box::new(|s| s.duplicate_radius = -0.1)),
            ("dominance_radius", Box::new(|s| s.dominance_radius = 0.01)),
            ("min_edge_cost", Box::new(|s| s.min_edge_cost = 0.0)),
        ];
        for (field, edit) in cases {
            let mut s = SearchSettings::default();
            edit(&mut s);
            match s.validate() {
                Err(SearchError::Settings { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: expected an error, got {other:?}"),
            }
        }
    }
}

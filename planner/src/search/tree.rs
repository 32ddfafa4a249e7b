//! The multimodal tree: nodes ⟨s, x_T⟩ joined by edges that are solved segments.
//!
//! Invariants: node 0 is the root (no parent, g = 0, depth 0); every other node has exactly
//! one incoming edge, whose `from` node was created earlier, and g(child) = g(parent) + E.
//! Nodes and edges are only appended (ids are indices), so ids stay valid; pruning changes a
//! node's [`NodeStatus`], never removes it.

use std::time::Duration;

use locoman_compiler::{StateIndex, Step};

use super::solver::Mode;
use super::space::{Metric, RefPoint};

/// Index of a node.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct NodeId(pub u32);

/// Index of an edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct EdgeId(pub u32);

impl NodeId {
    /// The index as `usize`.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl EdgeId {
    /// The index as `usize`.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Where a node stands in the search.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeStatus {
    /// In ANA*'s open set.
    Open,
    /// Popped and expanded by a goal-directed phase.
    Expanded,
    /// In the goal region: a solution ends here.
    Goal,
    /// Created with g + h ≥ G, or removed from the open set by that test after a solution.
    Pruned,
    /// Replaced by a cheaper duplicate (same contact state, same point within tolerance).
    Superseded,
    /// Removed from the open set by a nearby node with no higher g and no larger
    /// distance to the goal.
    Dominated,
}

/// A tree node ⟨s, x_T⟩.
#[derive(Clone, Debug)]
pub struct Node<S> {
    /// The incoming edge (`None` at the root).
    pub parent: Option<EdgeId>,
    /// Contact state s.
    pub contacts: StateIndex,
    /// The step that led here (s_{k−1}, a_{k−1}), for the no-immediate-undo rule.
    pub prev: Option<Step>,
    /// Terminal state x_T of the incoming segment (the start state at the root).
    pub state: S,
    /// Reference-space coordinates of `state`.
    pub point: RefPoint,
    /// Cost-to-come g: the sum of edge costs from the root.
    pub g: f64,
    /// Edges from the root.
    pub depth: u32,
    /// Continuous segment count to the goal (see [`GoalRegion::segments_to_goal`]).
    ///
    /// [`GoalRegion::segments_to_goal`]: super::space::GoalRegion::segments_to_goal
    pub to_goal: f64,
    /// Whether `state` is in the goal region.
    pub in_goal: bool,
    /// Search status.
    pub status: NodeStatus,
}

impl<S> Node<S> {
    /// Whether random extension may still grow from this node: not replaced, not dominated,
    /// not pruned, not a goal.
    pub fn extendable(&self) -> bool {
        matches!(self.status, NodeStatus::Open | NodeStatus::Expanded)
    }
}

/// A tree edge: one solved segment.
#[derive(Clone, Debug)]
pub struct Edge<G> {
    /// Parent node.
    pub from: NodeId,
    /// Child node.
    pub to: NodeId,
    /// The mode ⟨s, a⟩.
    pub mode: Mode,
    /// The reference r̃ the segment tracked.
    pub reference: RefPoint,
    /// Edge cost E = switch penalty + merit.
    pub cost: f64,
    /// The segment's merit.
    pub merit: f64,
    /// The segment's remaining violation.
    pub violation: f64,
    /// The solved segment.
    pub segment: G,
    /// Wall time of the solve.
    pub solve_time: Duration,
}

/// Nodes and edges.
#[derive(Clone, Debug)]
pub struct Tree<S, G> {
    nodes: Vec<Node<S>>,
    edges: Vec<Edge<G>>,
    edge_cost_sum: f64,
}

impl<S, G> Tree<S, G> {
    /// A tree holding only the root.
    pub fn new(root: Node<S>) -> Self {
        Tree {
            nodes: vec![root],
            edges: Vec::new(),
            edge_cost_sum: 0.0,
        }
    }

    /// The root's id.
    pub fn root(&self) -> NodeId {
        NodeId(0)
    }

    /// All nodes, by id.
    pub fn nodes(&self) -> &[Node<S>] {
        &self.nodes
    }

    /// All edges, by id.
    pub fn edges(&self) -> &[Edge<G>] {
        &self.edges
    }

    /// A node.
    pub fn node(&self, id: NodeId) -> &Node<S> {
        &self.nodes[id.index()]
    }

    /// A node, mutably (the search updates statuses).
    pub(crate) fn node_mut(&mut self, id: NodeId) -> &mut Node<S> {
        &mut self.nodes[id.index()]
    }

    /// An edge.
    pub fn edge(&self, id: EdgeId) -> &Edge<G> {
        &self.edges[id.index()]
    }

    /// Mean edge cost, E_average of the heuristic (`None` without edges).
    pub fn mean_edge_cost(&self) -> Option<f64> {
        (!self.edges.is_empty()).then(|| self.edge_cost_sum / self.edges.len() as f64)
    }

    /// Appends a child reached through `edge` (whose `to` is set here) and returns its id.
    pub(crate) fn add_child(&mut self, mut node: Node<S>, mut edge: Edge<G>) -> NodeId {
        let id = NodeId(self.nodes.len() as u32);
        let eid = EdgeId(self.edges.len() as u32);
        edge.to = id;
        node.parent = Some(eid);
        self.edge_cost_sum += edge.cost;
        self.edges.push(edge);
        self.nodes.push(node);
        id
    }

    /// Edges from the root to `node`, in order.
    pub fn path_to(&self, node: NodeId) -> Vec<EdgeId> {
        let mut path = Vec::new();
        let mut at = node;
        while let Some(e) = self.node(at).parent {
            path.push(e);
            at = self.edge(e).from;
        }
        path.reverse();
        path
    }

    /// The extendable node nearest to `point` under `metric`, counting only components where
    /// `mask` is true; ties go to the lower id.
    pub fn nearest(
        &self,
        point: &RefPoint,
        metric: &Metric,
        mask: Option<&[bool]>,
        g_best: f64,
    ) -> Option<NodeId> {
        let mut best: Option<(f64, NodeId)> = None;
        for (i, n) in self.nodes.iter().enumerate() {
            if !n.extendable() || n.g >= g_best {
                continue;
            }
            let d = metric.distance_masked(&n.point, point, mask);
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, NodeId(i as u32)));
            }
        }
        best.map(|(_, id)| id)
    }
}

//! Anytime nonparametric A* (ANA*, van den Berg, Shah, Huang and Goldberg, AAAI 2011): the
//! open set and its selection rule, shared by the contact-mode search and by
//! [`ana_star`], a plain implementation over explicit graphs that pins the rule down in tests.
//!
//! Selection: the open node with the largest e(s) = (G − g(s)) / h(s), G the best solution
//! cost so far (∞ before the first). Ties, including the all-∞ ties before the first
//! solution (when ANA* is greedy best-first), go to the smaller h, then the smaller
//! tie-break value, then the smaller g, then the smaller id — a total order, so selection is
//! deterministic. A node with h = 0 and g < G has e = ∞. On every pop the suboptimality
//! bound ε ← min(ε, e(s)); after a solution, open nodes with g + h ≥ G are pruned.
//!
//! h is stored as a count of segments and multiplied by a common scale at selection time
//! (the search's E_average changes as the tree grows); the order by e does not depend on the
//! scale, but pruning does, so [`AnaOpen::pop_best`] also drops nodes that the current
//! scale puts at g + h ≥ G.

use std::cmp::Ordering;

/// One open node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpenEntry {
    /// Caller's id (a tree node index).
    pub id: u32,
    /// Cost-to-come g.
    pub g: f64,
    /// Heuristic in units of the scale passed to the selection (h = units × scale).
    pub h_units: f64,
    /// Secondary tie-break, smaller first (the search passes the continuous distance to goal).
    pub tie: f64,
}

/// e(s) = (G − g) / h with the conventions above.
pub fn ana_key(g_best: f64, g: f64, h: f64) -> f64 {
    if g_best == f64::INFINITY {
        return f64::INFINITY;
    }
    if h <= 0.0 {
        return if g < g_best {
            f64::INFINITY
        } else {
            f64::NEG_INFINITY
        };
    }
    (g_best - g) / h
}

/// The ANA* open set. Linear-time selection: keys change with G and the scale, and tree sizes
/// (hundreds to thousands of nodes, each costing an OCP solve) make a scan cheaper than
/// re-heapifying.
#[derive(Clone, Debug, Default)]
pub struct AnaOpen {
    entries: Vec<OpenEntry>,
}

/// Result of a pop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Popped {
    /// The selected node.
    pub entry: OpenEntry,
    /// Its key e(s).
    pub key: f64,
}

impl AnaOpen {
    /// An empty open set.
    pub fn new() -> Self {
        AnaOpen::default()
    }

    /// Number of open nodes.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether no node is open.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Whether `id` is open.
    pub fn contains(&self, id: u32) -> bool {
        self.entries.iter().any(|e| e.id == id)
    }

    /// The open entries, in insertion order.
    pub fn entries(&self) -> &[OpenEntry] {
        &self.entries
    }

    /// Inserts a node, replacing an entry with the same id (a decreased g).
    pub fn insert(&mut self, entry: OpenEntry) {
        match self.entries.iter_mut().find(|e| e.id == entry.id) {
            Some(e) => *e = entry,
            None => self.entries.push(entry),
        }
    }

    /// Removes `id`; returns whether it was open.
    pub fn remove(&mut self, id: u32) -> bool {
        let before = self.entries.len();
        self.entries.retain(|e| e.id != id);
        before != self.entries.len()
    }

    /// Removes and returns the cheapest entry with h = 0 (a goal), if any: the one
    /// [`AnaOpen::pop_best`] would select first.
    pub fn pop_goal(&mut self) -> Option<OpenEntry> {
        let best = (0..self.entries.len())
            .filter(|&i| self.entries[i].h_units == 0.0)
            .min_by(|&a, &b| {
                let (a, b) = (&self.entries[a], &self.entries[b]);
                a.g.total_cmp(&b.g)
                    .then(a.tie.total_cmp(&b.tie))
                    .then(a.id.cmp(&b.id))
            })?;
        Some(self.entries.remove(best))
    }

    /// Removes and returns every entry with g + h ≥ G, in insertion order.
    pub fn prune(&mut self, g_best: f64, h_scale: f64) -> Vec<OpenEntry> {
        let (pruned, kept) = self
            .entries
            .iter()
            .partition(|e| e.g + e.h_units * h_scale >= g_best);
        self.entries = kept;
        pruned
    }

    /// Removes the node with the largest e(s) and returns it. Nodes found at g + h ≥ G are
    /// removed too and appended to `pruned`.
    ///
    /// `initial_weight` applies only before the first solution (G = ∞): ∞ is ANA* proper
    /// (greedy on h); a finite w ≥ 1 ranks by g + w·h instead (weighted A*, whose first
    /// solution is within w of the optimum for an admissible h), and the returned key is w.
    pub fn pop_best(
        &mut self,
        g_best: f64,
        h_scale: f64,
        initial_weight: f64,
        pruned: &mut Vec<OpenEntry>,
    ) -> Option<Popped> {
        pruned.extend(self.prune(g_best, h_scale));
        let best = (0..self.entries.len()).max_by(|&a, &b| {
            let (a, b) = (&self.entries[a], &self.entries[b]);
            compare(a, b, g_best, h_scale, initial_weight)
        })?;
        let entry = self.entries.remove(best);
        let key = if g_best == f64::INFINITY {
            initial_weight
        } else {
            ana_key(g_best, entry.g, entry.h_units * h_scale)
        };
        Some(Popped { entry, key })
    }
}

/// Greater = selected first.
fn compare(
    a: &OpenEntry,
    b: &OpenEntry,
    g_best: f64,
    h_scale: f64,
    initial_weight: f64,
) -> Ordering {
    let (ha, hb) = (a.h_units * h_scale, b.h_units * h_scale);
    let primary = if g_best == f64::INFINITY && initial_weight.is_finite() {
        // Smaller g + w·h first.
        (b.g + initial_weight * hb).total_cmp(&(a.g + initial_weight * ha))
    } else {
        ana_key(g_best, a.g, ha).total_cmp(&ana_key(g_best, b.g, hb))
    };
    primary
        .then(hb.total_cmp(&ha))
        .then(b.tie.total_cmp(&a.tie))
        .then(b.g.total_cmp(&a.g))
        .then(b.id.cmp(&a.id))
}

/// An explicit graph for [`ana_star`].
pub trait ExplicitGraph {
    /// Number of nodes (ids 0..n).
    fn node_count(&self) -> usize;
    /// Outgoing edges (successor, cost ≥ 0).
    fn successors(&self, n: usize) -> Vec<(usize, f64)>;
    /// Heuristic h(n) ≥ 0.
    fn heuristic(&self, n: usize) -> f64;
    /// Whether n is a goal.
    fn is_goal(&self, n: usize) -> bool;
}

/// One improved solution of [`ana_star`].
#[derive(Clone, Debug, PartialEq)]
pub struct AnaSolution {
    /// Its cost G.
    pub cost: f64,
    /// Node ids from start to goal.
    pub path: Vec<usize>,
    /// The suboptimality bound ε when it was found (with an admissible h, G ≤ ε · optimum).
    pub bound: f64,
}

/// What [`ana_star`] did.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct AnaRun {
    /// Expanded (non-goal) nodes, in order.
    pub expansions: Vec<usize>,
    /// Solutions, each cheaper than the one before.
    pub solutions: Vec<AnaSolution>,
    /// Nodes pruned from the open set because g + h ≥ G, in order.
    pub pruned: Vec<usize>,
    /// Whether the open set emptied (the last solution is then optimal for an admissible h).
    pub exhausted: bool,
}

/// ANA* over an explicit graph from `start`, at most `max_pops` pops (van den Berg et al.'s
/// Algorithm: improve the solution until OPEN empties, pruning after each solution), with
/// `initial_weight` as in [`AnaOpen::pop_best`] (∞ for ANA* proper).
pub fn ana_star(
    graph: &impl ExplicitGraph,
    start: usize,
    max_pops: usize,
    initial_weight: f64,
) -> AnaRun {
    let n = graph.node_count();
    let mut g = vec![f64::INFINITY; n];
    let mut pred = vec![usize::MAX; n];
    let mut open = AnaOpen::new();
    let mut run = AnaRun::default();
    let (mut g_best, mut bound) = (f64::INFINITY, f64::INFINITY);
    g[start] = 0.0;
    let entry = |id: usize, g: f64| OpenEntry {
        id: id as u32,
        g,
        h_units: graph.heuristic(id),
        tie: 0.0,
    };
    open.insert(entry(start, 0.0));
    let mut pruned = Vec::new();
    for _ in 0..max_pops {
        let Some(p) = open.pop_best(g_best, 1.0, initial_weight, &mut pruned) else {
            run.exhausted = true;
            break;
        };
        let s = p.entry.id as usize;
        bound = bound.min(p.key);
        if graph.is_goal(s) {
            g_best = g[s];
            let mut path = vec![s];
            while *path.last().unwrap() != start {
                path.push(pred[*path.last().unwrap()]);
            }
            path.reverse();
            run.solutions.push(AnaSolution {
                cost: g_best,
                path,
                bound,
            });
            pruned.extend(open.prune(g_best, 1.0));
            continue;
        }
        run.expansions.push(s);
        for (t, c) in graph.successors(s) {
            let gt = g[s] + c;
            if gt < g[t] {
                g[t] = gt;
                pred[t] = s;
                if gt + graph.heuristic(t) < g_best {
                    open.insert(entry(t, gt));
                }
            }
        }
    }
    run.pruned = pruned.iter().map(|e| e.id as usize).collect();
    if open.is_empty() {
        run.exhausted = true;
    }
    run
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys() {
        assert_eq!(ana_key(f64::INFINITY, 3.0, 1.0), f64::INFINITY);
        assert_eq!(ana_key(10.0, 4.0, 2.0), 3.0);
        assert_eq!(ana_key(10.0, 4.0, 0.0), f64::INFINITY);
        assert_eq!(ana_key(10.0, 12.0, 0.0), f64::NEG_INFINITY);
    }

    #[test]
    fn greedy_before_a_solution_then_by_key() {
        let mut open = AnaOpen::new();
        open.insert(OpenEntry {
            id: 0,
            g: 5.0,
            h_units: 2.0,
            tie: 0.0,
        });
        open.insert(OpenEntry {
            id: 1,
            g: 1.0,
            h_units: 3.0,
            tie: 0.0,
        });
        open.insert(OpenEntry {
            id: 2,
            g: 0.5,
            h_units: 2.0,
            tie: 0.0,
        });
        let mut pruned = Vec::new();
        // G = ∞: smallest h, then the tie-break (equal), then smaller g: id 2.
        assert_eq!(
            open.pop_best(f64::INFINITY, 1.0, f64::INFINITY, &mut pruned)
                .unwrap()
                .entry
                .id,
            2
        );
        open.insert(OpenEntry {
            id: 2,
            g: 0.5,
            h_units: 2.0,
            tie: 0.0,
        });
        // G = 8, scale 2 (h = 4, 6, 4): id 0 has g + h = 9 ≥ 8 and is pruned; of the others
        // e = 7/6 and 7.5/4, so id 2 is popped.
        let p = open.pop_best(8.0, 2.0, f64::INFINITY, &mut pruned).unwrap();
        assert_eq!((p.entry.id, p.key), (2, 7.5 / 4.0));
        assert_eq!(pruned.iter().map(|e| e.id).collect::<Vec<_>>(), vec![0]);
        // G = 6, scale 1: id 1 (g + h = 4 < 6, e = 5/3) is popped.
        let p = open.pop_best(6.0, 1.0, f64::INFINITY, &mut pruned).unwrap();
        assert_eq!((p.entry.id, p.key), (1, 5.0 / 3.0));
        assert_eq!(pruned.len(), 1);
        assert!(open.is_empty());
    }
}

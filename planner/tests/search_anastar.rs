//! ANA* on small explicit graphs against hand-computed expansion orders, solutions, bounds
//! and pruning.

use locoman_planner::search::anastar::{AnaSolution, ExplicitGraph, ana_star};

/// Adjacency lists, heuristic and goal set.
struct Graph {
    edges: Vec<Vec<(usize, f64)>>,
    h: Vec<f64>,
    goal: usize,
}

impl ExplicitGraph for Graph {
    fn node_count(&self) -> usize {
        self.h.len()
    }
    fn successors(&self, n: usize) -> Vec<(usize, f64)> {
        self.edges[n].clone()
    }
    fn heuristic(&self, n: usize) -> f64 {
        self.h[n]
    }
    fn is_goal(&self, n: usize) -> bool {
        n == self.goal
    }
}

const S: usize = 0;
const A: usize = 1;
const B: usize = 2;
const C: usize = 3;
const GOAL: usize = 4;
const D: usize = 5;

/// S→A 1, S→B 4, S→D 2, A→GOAL 10, A→C 5, B→C 1, C→GOAL 1, D→GOAL 9.5; h admissible:
/// h(S) = 3, h(A) = 1, h(B) = 2, h(C) = 1, h(D) = 9.5, h(GOAL) = 0. Optimum S-B-C-GOAL = 6.
fn graph() -> Graph {
    let mut edges = vec![Vec::new(); 6];
    edges[S] = vec![(A, 1.0), (B, 4.0), (D, 2.0)];
    edges[A] = vec![(GOAL, 10.0), (C, 5.0)];
    edges[B] = vec![(C, 1.0)];
    edges[C] = vec![(GOAL, 1.0)];
    edges[D] = vec![(GOAL, 9.5)];
    Graph {
        edges,
        h: vec![3.0, 1.0, 2.0, 1.0, 0.0, 9.5],
        goal: GOAL,
    }
}

/// Hand trace (G = best cost, ε = bound):
/// 1. G = ∞: every e = ∞, ties to the smaller h. Pop S; open A(g1,h1), B(4,2), D(2,9.5).
/// 2. Pop A (h 1); open B, D, GOAL(11,0), C(6,1).
/// 3. Pop GOAL (h 0): first solution S-A-GOAL, G = 11, ε = ∞. Prune g + h ≥ 11: D (11.5).
/// 4. e(B) = 7/2, e(C) = 5/1: pop C, ε = 5; GOAL improves to g 7.
/// 5. Pop GOAL (e = ∞): solution S-A-C-GOAL, G = 7, ε = 5. B: 4 + 2 = 6 < 7 stays.
/// 6. Pop B (e = 3/2), ε = 1.5; C improves to g 5 (5 + 1 < 7, reinserted).
/// 7. Pop C (e = 2, ε stays 1.5); GOAL improves to g 6.
/// 8. Pop GOAL: solution S-B-C-GOAL, G = 6, ε = 1.5. Open empties: done.
#[test]
fn hand_traced_order_solutions_and_bounds() {
    let run = ana_star(&graph(), S, 100, f64::INFINITY);
    assert_eq!(run.expansions, vec![S, A, C, B, C]);
    assert_eq!(
        run.solutions,
        vec![
            AnaSolution {
                cost: 11.0,
                path: vec![S, A, GOAL],
                bound: f64::INFINITY
            },
            AnaSolution {
                cost: 7.0,
                path: vec![S, A, C, GOAL],
                bound: 5.0
            },
            AnaSolution {
                cost: 6.0,
                path: vec![S, B, C, GOAL],
                bound: 1.5
            },
        ]
    );
    assert_eq!(
        run.pruned,
        vec![D],
        "D never expanded: pruned after the first solution"
    );
    assert!(run.exhausted);
    // With an admissible h each solution is within its bound of the optimum.
    for s in &run.solutions {
        assert!(s.cost <= s.bound * 6.0);
    }
}

#[test]
fn pop_limit_stops_anytime_with_the_solutions_so_far() {
    // Three pops: S, A, then GOAL — the greedy first solution only.
    let run = ana_star(&graph(), S, 3, f64::INFINITY);
    assert_eq!(run.expansions, vec![S, A]);
    assert_eq!(run.solutions.len(), 1);
    assert_eq!(run.solutions[0].cost, 11.0);
    assert!(!run.exhausted);
}

/// A chain with an exact heuristic and a costly direct edge: greedy takes the direct edge
/// first, then ANA* improves to the optimum.
#[test]
fn greedy_solution_first_then_the_optimum() {
    // 0 →(1) 1 →(1) 2 →(1) 3, and a shortcut-looking 0 →(5) 3.
    let g = Graph {
        edges: vec![
            vec![(1, 1.0), (3, 5.0)],
            vec![(2, 1.0)],
            vec![(3, 1.0)],
            vec![],
        ],
        h: vec![3.0, 2.0, 1.0, 0.0],
        goal: 3,
    };
    let run = ana_star(&g, 0, 100, f64::INFINITY);
    // G = ∞: pop 0; open 1 (h 2) and 3 (g 5, h 0) → 3 first (smaller h): solution 5.
    // Then e(1) = (5 − 1)/2 = 2: pop 1, ε = 2; 2 (g 2, h 1): e = 3, ε stays 2; goal g 3.
    assert_eq!(run.expansions, vec![0, 1, 2]);
    let costs: Vec<f64> = run.solutions.iter().map(|s| s.cost).collect();
    assert_eq!(costs, vec![5.0, 3.0]);
    assert_eq!(run.solutions[1].bound, 2.0);
    assert_eq!(run.solutions[1].path, vec![0, 1, 2, 3]);
}

/// With an initial weight the first phase is weighted A*: w = 1 is A*, which on the same
/// graph finds the optimum first. Hand trace by f = g + h: S(3); A(2), B(6), D(11.5) → pop A;
/// GOAL(f 11), C(f 7) → pop B (6); C improves to g 5 (f 6) → pop C; GOAL improves to g 6 →
/// pop GOAL: cost 6, bound w = 1; D pruned (11.5 ≥ 6).
#[test]
fn initial_weight_one_is_a_star() {
    let run = ana_star(&graph(), S, 100, 1.0);
    assert_eq!(run.expansions, vec![S, A, B, C]);
    assert_eq!(
        run.solutions,
        vec![AnaSolution {
            cost: 6.0,
            path: vec![S, B, C, GOAL],
            bound: 1.0
        }]
    );
    assert_eq!(run.pruned, vec![D]);
}

/// w = 3: f = g + 3h. S(9); A(4), B(10), D(30.5) → pop A; GOAL(11), C(9) → pop C (9);
/// GOAL improves to g 7 → pop GOAL: cost 7, bound 3. Then ANA*: e(B) = 3/2 → pop B, bound
/// 1.5; C g 5 → e = 2 → pop C; GOAL g 6 → pop GOAL: cost 6, bound 1.5.
#[test]
fn weight_three_then_ana_star() {
    let run = ana_star(&graph(), S, 100, 3.0);
    assert_eq!(run.expansions, vec![S, A, C, B, C]);
    let got: Vec<(f64, f64)> = run.solutions.iter().map(|s| (s.cost, s.bound)).collect();
    assert_eq!(got, vec![(7.0, 3.0), (6.0, 1.5)]);
}

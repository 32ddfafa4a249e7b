//! The reference space R = SE(2) × Rⁿ of the paper (the robot's planar base pose and the
//! objects' generalized coordinates), its bounds and speed limits, the goal region over it,
//! and the metric the search measures nearness with.
//!
//! Component order, used by every flat index in this module: 0 base x (m), 1 base y (m),
//! 2 base yaw (rad, the only angular component: it wraps to (−π, π]), then object coordinates
//! in problem order (object order, coordinate order), as the problem IR lists them.
//!
//! Invariant of a validated [`ReferenceSpace`]: bounds are finite with lower < upper, speed
//! limits are positive and finite, and every object coordinate has a rate and a driver list.

use std::f64::consts::PI;

use locoman_compiler::{AffordanceId, ContactState};

use super::SearchError;
use super::settings::MetricWeights;

/// Index of base x in the flat component order.
pub const BASE_X: usize = 0;
/// Index of base y.
pub const BASE_Y: usize = 1;
/// Index of base yaw.
pub const BASE_YAW: usize = 2;
/// Index of the first object coordinate.
pub const FIRST_OBJECT: usize = 3;

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI { w - 2.0 * PI } else { w }
}

/// A point of the reference space: a node's base pose and object coordinates, a sample ŷ or
/// a segment reference r̃.
#[derive(Clone, Debug, PartialEq)]
pub struct RefPoint {
    /// Base x (m), y (m), yaw (rad).
    pub base: [f64; 3],
    /// Object coordinates, in problem order.
    pub objects: Vec<f64>,
}

impl RefPoint {
    /// A point from its parts.
    pub fn new(base: [f64; 3], objects: Vec<f64>) -> Self {
        RefPoint { base, objects }
    }

    /// Number of components (3 + object coordinates).
    pub fn dim(&self) -> usize {
        FIRST_OBJECT + self.objects.len()
    }

    /// Component `i` in the flat order.
    pub fn get(&self, i: usize) -> f64 {
        if i < FIRST_OBJECT {
            self.base[i]
        } else {
            self.objects[i - FIRST_OBJECT]
        }
    }

    /// Sets component `i` in the flat order.
    pub fn set(&mut self, i: usize, v: f64) {
        if i < FIRST_OBJECT {
            self.base[i] = v;
        } else {
            self.objects[i - FIRST_OBJECT] = v;
        }
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.base.iter().chain(&self.objects).all(|v| v.is_finite())
    }
}

/// Bounds, speed limits and object drivers of the reference space.
///
/// `object_drivers[j]` lists the object contacts whose contact moves coordinate j (for an
/// articulated object: every contact on that object). The search only asks the OCP to move
/// coordinate j in a mode where some limb holds one of them (see [`ReferenceSpace::driven`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceSpace {
    /// Lower and upper bound of base x, y, yaw (yaw bounds only shape uniform samples;
    /// typically [−π, π]).
    pub base_bounds: [[f64; 2]; 3],
    /// Lower and upper bound per object coordinate.
    pub object_bounds: Vec<[f64; 2]>,
    /// Largest base speed in the plane (m/s).
    pub max_base_speed: f64,
    /// Largest base yaw rate (rad/s).
    pub max_yaw_rate: f64,
    /// Largest rate per object coordinate (its unit per second).
    pub max_object_rates: Vec<f64>,
    /// Per object coordinate, the object contacts that drive it.
    pub object_drivers: Vec<Vec<AffordanceId>>,
}

impl ReferenceSpace {
    /// Number of components.
    pub fn dim(&self) -> usize {
        FIRST_OBJECT + self.object_bounds.len()
    }

    /// Number of object coordinates.
    pub fn n_objects(&self) -> usize {
        self.object_bounds.len()
    }

    /// Bounds of component `i`.
    pub fn bounds(&self, i: usize) -> [f64; 2] {
        if i < FIRST_OBJECT {
            self.base_bounds[i]
        } else {
            self.object_bounds[i - FIRST_OBJECT]
        }
    }

    /// Checks shapes and ranges; `n_affordances` is the catalog's object-contact count.
    pub fn validate(&self, n_affordances: usize) -> Result<(), SearchError> {
        let bad = |why: String| Err(SearchError::ReferenceSpace(why));
        let n = self.object_bounds.len();
        if self.max_object_rates.len() != n || self.object_drivers.len() != n {
            return bad(format!(
                "{n} object coordinates but {} rates and {} driver lists",
                self.max_object_rates.len(),
                self.object_drivers.len()
            ));
        }
        for i in 0..self.dim() {
            let [lo, hi] = self.bounds(i);
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return bad(format!(
                    "component {} has bounds [{lo}, {hi}]; need finite lower < upper",
                    component_name(i)
                ));
            }
        }
        let rate_ok = |r: f64| r.is_finite() && r > 0.0;
        if !rate_ok(self.max_base_speed) || !rate_ok(self.max_yaw_rate) {
            return bad(format!(
                "base speed limits must be positive, got {} m/s and {} rad/s",
                self.max_base_speed, self.max_yaw_rate
            ));
        }
        for (j, &r) in self.max_object_rates.iter().enumerate() {
            if !rate_ok(r) {
                return bad(format!(
                    "object coordinate {j} has rate {r}; need a positive rate"
                ));
            }
        }
        for (j, drivers) in self.object_drivers.iter().enumerate() {
            if let Some(c) = drivers.iter().find(|c| c.index() >= n_affordances) {
                return bad(format!(
                    "object coordinate {j} names driver contact {} but the catalog has {n_affordances}",
                    c.index()
                ));
            }
        }
        Ok(())
    }

    /// Largest change of each component in one segment of `horizon` seconds at maximum
    /// velocity; the base x and y entries both hold the planar reach `v_max·T`.
    pub fn reach(&self, horizon: f64) -> Vec<f64> {
        let mut r = vec![
            self.max_base_speed * horizon,
            self.max_base_speed * horizon,
            self.max_yaw_rate * horizon,
        ];
        r.extend(self.max_object_rates.iter().map(|v| v * horizon));
        r
    }

    /// Whether a limb holds a driver of object coordinate `j` in `contacts`.
    pub fn held(&self, j: usize, contacts: &ContactState) -> bool {
        let drivers = &self.object_drivers[j];
        contacts
            .slots()
            .iter()
            .any(|&slot| slot > 0 && drivers.iter().any(|c| c.index() + 1 == usize::from(slot)))
    }

    /// Object coordinates the mode (s, a) may move: those whose driver is held both before
    /// and after the action, i.e. throughout the segment. An establish moves the object only
    /// from the next segment on, a break releases it: the conservative reading keeps the
    /// reference on the object still whenever contact is not certain for the whole segment.
    pub fn driven(&self, from: &ContactState, to: &ContactState) -> Vec<bool> {
        (0..self.n_objects())
            .map(|j| self.held(j, from) && self.held(j, to))
            .collect()
    }

    /// Clamps a point into the bounds (yaw is wrapped instead).
    pub fn clamp(&self, p: &mut RefPoint) {
        for i in 0..self.dim() {
            let v = p.get(i);
            let v = if i == BASE_YAW {
                wrap_angle(v)
            } else {
                let [lo, hi] = self.bounds(i);
                v.clamp(lo, hi)
            };
            p.set(i, v);
        }
    }
}

/// Human-readable name of a flat component index.
pub fn component_name(i: usize) -> String {
    match i {
        BASE_X => "base x".into(),
        BASE_Y => "base y".into(),
        BASE_YAW => "base yaw".into(),
        _ => format!("object coordinate {}", i - FIRST_OBJECT),
    }
}

/// The goal region: an interval per constrained component (the problem IR's `GoalIr`); a
/// `None` component is free. The yaw interval is read on the circle: `[lo, hi]` covers the
/// angles reached turning counter-clockwise from `lo` by `hi − lo` (at most 2π).
#[derive(Clone, Debug, PartialEq)]
pub struct GoalRegion {
    /// Base x, y, yaw intervals.
    pub base: [Option<[f64; 2]>; 3],
    /// One entry per object coordinate.
    pub objects: Vec<Option<[f64; 2]>>,
}

impl GoalRegion {
    /// Interval of component `i`.
    pub fn interval(&self, i: usize) -> Option<[f64; 2]> {
        if i < FIRST_OBJECT {
            self.base[i]
        } else {
            self.objects[i - FIRST_OBJECT]
        }
    }

    /// Number of components.
    pub fn dim(&self) -> usize {
        FIRST_OBJECT + self.objects.len()
    }

    /// Checks the shape against a reference space and each interval's range.
    pub fn validate(&self, space: &ReferenceSpace) -> Result<(), SearchError> {
        let bad = |why: String| Err(SearchError::Goal(why));
        if self.objects.len() != space.n_objects() {
            return bad(format!(
                "{} object intervals for {} object coordinates",
                self.objects.len(),
                space.n_objects()
            ));
        }
        for i in 0..self.dim() {
            if let Some([lo, hi]) = self.interval(i) {
                if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                    return bad(format!(
                        "{} has the interval [{lo}, {hi}]",
                        component_name(i)
                    ));
                }
                if i == BASE_YAW && hi - lo > 2.0 * PI {
                    return bad(format!(
                        "base yaw interval [{lo}, {hi}] is wider than a turn"
                    ));
                }
            }
        }
        Ok(())
    }

    /// Distance of component `i` of `p` to its interval (0 inside or when free).
    pub fn gap(&self, p: &RefPoint, i: usize) -> f64 {
        let Some([lo, hi]) = self.interval(i) else {
            return 0.0;
        };
        let v = p.get(i);
        if i == BASE_YAW {
            let width = hi - lo;
            let past = (v - lo).rem_euclid(2.0 * PI);
            if past <= width {
                0.0
            } else {
                (past - width).min(2.0 * PI - past)
            }
        } else if v < lo {
            lo - v
        } else if v > hi {
            v - hi
        } else {
            0.0
        }
    }

    /// Whether `p` lies in the region.
    pub fn contains(&self, p: &RefPoint) -> bool {
        (0..self.dim()).all(|i| self.gap(p, i) == 0.0)
    }

    /// Segments needed to reach the region moving freely at maximum velocity, as a real
    /// number: the largest, over the base position (planar distance to the x–y box), the yaw
    /// and each object coordinate, of distance ÷ reach per segment. Components move together,
    /// hence the maximum rather than the sum.
    pub fn segments_to_goal(&self, p: &RefPoint, reach: &[f64]) -> f64 {
        let planar = self.gap(p, BASE_X).hypot(self.gap(p, BASE_Y)) / reach[BASE_X];
        (BASE_YAW..self.dim())
            .map(|i| self.gap(p, i) / reach[i])
            .fold(planar, f64::max)
    }

    /// Centre of component `i`'s interval (the mean of the goal-directed normal).
    pub fn centre(&self, i: usize) -> Option<f64> {
        self.interval(i).map(|[lo, hi]| 0.5 * (lo + hi))
    }
}

/// The metric on SE(2) × Rⁿ: each component difference divided by its per-segment reach and
/// weighted ([`MetricWeights`]); yaw differences wrap around.
#[derive(Clone, Debug, PartialEq)]
pub struct Metric {
    /// Per-component factor weight ÷ reach.
    scale: Vec<f64>,
}

impl Metric {
    /// The metric of a space for segments of `horizon` seconds.
    pub fn new(space: &ReferenceSpace, horizon: f64, weights: MetricWeights) -> Self {
        let reach = space.reach(horizon);
        let scale = reach
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let w = match i {
                    BASE_X | BASE_Y => weights.position,
                    BASE_YAW => weights.yaw,
                    _ => weights.object,
                };
                w / r
            })
            .collect();
        Metric { scale }
    }

    /// Difference `b − a` of component `i` (wrapped for yaw).
    pub fn difference(a: &RefPoint, b: &RefPoint, i: usize) -> f64 {
        let d = b.get(i) - a.get(i);
        if i == BASE_YAW { wrap_angle(d) } else { d }
    }

    /// Distance between two points, counting only components where `mask` is true (`None`:
    /// all components).
    pub fn distance_masked(&self, a: &RefPoint, b: &RefPoint, mask: Option<&[bool]>) -> f64 {
        self.scale
            .iter()
            .enumerate()
            .filter(|(i, _)| mask.is_none_or(|m| m[*i]))
            .map(|(i, s)| (s * Self::difference(a, b, i)).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// Distance between two points.
    pub fn distance(&self, a: &RefPoint, b: &RefPoint) -> f64 {
        self.distance_masked(a, b, None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn space() -> ReferenceSpace {
        ReferenceSpace {
            base_bounds: [[-5.0, 5.0], [-5.0, 5.0], [-PI, PI]],
            object_bounds: vec![[0.0, 2.0]],
            max_base_speed: 0.5,
            max_yaw_rate: 1.0,
            max_object_rates: vec![0.25],
            object_drivers: vec![vec![AffordanceId(0)]],
        }
    }

    #[test]
    fn wrap_is_in_half_open_interval() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-12);
        assert!((wrap_angle(2.0 * PI + 0.25) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn metric_wraps_yaw_and_scales_by_reach() {
        let m = Metric::new(
            &space(),
            2.0,
            MetricWeights {
                position: 1.0,
                yaw: 1.0,
                object: 1.0,
            },
        );
        let a = RefPoint::new([0.0, 0.0, PI - 0.1], vec![0.0]);
        let b = RefPoint::new([0.0, 0.0, -PI + 0.1], vec![0.0]);
        // 0.2 rad across the cut, reach 2 rad per segment.
        assert!((m.distance(&a, &b) - 0.1).abs() < 1e-12);
        let c = RefPoint::new([3.0, 4.0, PI - 0.1], vec![1.0]);
        // 5 m at 1 m per segment, 1 unit at 0.5 per segment.
        assert!((m.distance(&a, &c) - (25.0f64 + 4.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn goal_gap_and_segments() {
        let g = GoalRegion {
            base: [Some([2.0, 3.0]), None, Some([3.0, -3.0 + 2.0 * PI])],
            objects: vec![Some([1.0, 1.5])],
        };
        let p = RefPoint::new([0.0, 7.0, PI], vec![1.2]);
        assert_eq!(g.gap(&p, BASE_X), 2.0);
        assert_eq!(g.gap(&p, BASE_Y), 0.0);
        // The yaw interval crosses ±π, so π is inside it.
        assert_eq!(g.gap(&p, BASE_YAW), 0.0);
        assert!(!g.contains(&p));
        let q = RefPoint::new([2.5, 7.0, 0.0], vec![1.2]);
        // 0 rad lies 3 rad from both ends of [3, 2π − 3].
        assert!((g.gap(&q, BASE_YAW) - 3.0).abs() < 1e-12);
        let reach = space().reach(2.0);
        assert!((g.segments_to_goal(&p, &reach) - 2.0).abs() < 1e-12);
        assert!((g.segments_to_goal(&q, &reach) - 1.5).abs() < 1e-12);
        let inside = RefPoint::new([2.5, 0.0, -PI + 0.05], vec![1.0]);
        assert!(g.contains(&inside));
        assert_eq!(g.segments_to_goal(&inside, &reach), 0.0);
    }

    #[test]
    fn driven_needs_the_contact_on_both_sides() {
        let s = space();
        let open = ContactState::from_slots(vec![0, 0]);
        let holding = ContactState::from_slots(vec![0, 1]);
        assert_eq!(s.driven(&holding, &holding), vec![true]);
        assert_eq!(s.driven(&open, &holding), vec![false]);
        assert_eq!(s.driven(&holding, &open), vec![false]);
    }

    #[test]
    fn validation_names_the_problem() {
        let mut s = space();
        s.object_bounds[0] = [1.0, 1.0];
        assert!(
            matches!(s.validate(1), Err(SearchError::ReferenceSpace(m)) if m.contains("object coordinate 0"))
        );
        let mut s = space();
        s.object_drivers[0] = vec![AffordanceId(3)];
        assert!(s.validate(1).is_err());
        assert!(space().validate(1).is_ok());
    }
}

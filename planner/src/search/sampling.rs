//! The samples ŷ that steer tree extensions: goal-directed ones from a normal distribution
//! around the goal region, truncated to it, exploratory ones uniform over the reference-space bounds.
//!
//! Every draw comes from one ChaCha8 stream seeded by the settings and is made on the
//! search's main thread in a fixed order (components in flat order, one draw per sampled
//! component), so a seed fixes the whole sequence of samples.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::settings::FreeComponents;
use super::space::{BASE_YAW, FIRST_OBJECT, GoalRegion, RefPoint, ReferenceSpace, wrap_angle};

/// Most draws of one truncated goal-directed component before it is clamped into the goal
/// interval (a fixed count keeps the draw sequence a function of the seed alone).
pub const TRUNCATION_TRIES: usize = 16;

/// A sample ŷ. Components marked `free` carry no pull: the reference keeps the node's own
/// value there (a goal-directed sample leaves components the goal does not constrain free).
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// The sampled point (free components hold the goal-free placeholder 0).
    pub point: RefPoint,
    /// Per component, whether it is free.
    pub free: Vec<bool>,
}

/// Which distribution a sample came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SampleKind {
    /// ŷ ~ N around the goal region.
    GoalDirected,
    /// ŷ ~ U over the reference-space bounds.
    Uniform,
}

/// The seeded source of samples.
#[derive(Clone, Debug)]
pub struct Sampler {
    rng: ChaCha8Rng,
}

impl Sampler {
    /// A sampler for a seed.
    pub fn new(seed: u64) -> Self {
        Sampler {
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// ŷ ~ N: per constrained component, mean = interval centre and standard deviation =
    /// `sigma_scale` × half-width (a degenerate interval gives its point); free components
    /// follow `free_mode`. Samples are clamped into the bounds (yaw wrapped).
    pub fn goal_directed(
        &mut self,
        goal: &GoalRegion,
        space: &ReferenceSpace,
        sigma_scale: f64,
        free_mode: FreeComponents,
    ) -> Target {
        let dim = space.dim();
        let mut point = RefPoint::new([0.0; 3], vec![0.0; space.n_objects()]);
        let mut free = vec![true; dim];
        for (i, is_free) in free.iter_mut().enumerate() {
            let Some([lo, hi]) = goal.interval(i) else {
                if free_mode == FreeComponents::UniformObjects && i >= FIRST_OBJECT {
                    let [lo, hi] = space.bounds(i);
                    point.set(i, self.rng.random_range(lo..hi));
                    *is_free = false;
                }
                continue;
            };
            *is_free = false;
            let mean = 0.5 * (lo + hi);
            let sigma = sigma_scale * 0.5 * (hi - lo);
            let v = match Normal::new(mean, sigma) {
                Ok(n) if sigma > 0.0 => self.truncated(&n, lo, hi),
                _ => mean,
            };
            point.set(i, v);
        }
        space.clamp(&mut point);
        Target { point, free }
    }

    /// A draw of `n` inside `[lo, hi]`: rejection with at most [`TRUNCATION_TRIES`] draws,
    /// then the last draw clamped. Why truncated: one goal-directed sample steers a whole
    /// phase of up to `goal_expansions` extensions, and the nodes it produces end where the
    /// sample is; a sample just outside the goal region (a third of the draws per component
    /// with σ = the half-width) made the whole phase converge beside the goal (seen on a
    /// 0.2 m walk: two segments spent reaching a point 4 cm short of the goal's x interval).
    fn truncated(&mut self, n: &Normal<f64>, lo: f64, hi: f64) -> f64 {
        let mut v = n.sample(&mut self.rng);
        for _ in 1..TRUNCATION_TRIES {
            if (lo..=hi).contains(&v) {
                return v;
            }
            v = n.sample(&mut self.rng);
        }
        v.clamp(lo, hi)
    }

    /// True with probability `p` (no draw when p is 0 or 1).
    pub fn chance(&mut self, p: f64) -> bool {
        if p >= 1.0 {
            true
        } else if p <= 0.0 {
            false
        } else {
            self.rng.random_bool(p)
        }
    }

    /// ŷ ~ U over the bounds, every component drawn (yaw over its bounds, then wrapped).
    pub fn uniform(&mut self, space: &ReferenceSpace) -> Target {
        let dim = space.dim();
        let mut point = RefPoint::new([0.0; 3], vec![0.0; space.n_objects()]);
        for i in 0..dim {
            let [lo, hi] = space.bounds(i);
            let v = self.rng.random_range(lo..hi);
            point.set(i, if i == BASE_YAW { wrap_angle(v) } else { v });
        }
        Target {
            point,
            free: vec![false; dim],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use locoman_compiler::AffordanceId;
    use std::f64::consts::PI;

    fn space() -> ReferenceSpace {
        ReferenceSpace {
            base_bounds: [[-5.0, 5.0], [-2.0, 2.0], [-PI, PI]],
            object_bounds: vec![[0.0, 2.0]],
            max_base_speed: 0.5,
            max_yaw_rate: 1.0,
            max_object_rates: vec![0.25],
            object_drivers: vec![vec![AffordanceId(0)]],
        }
    }

    #[test]
    fn same_seed_same_samples_and_bounds_hold() {
        let goal = GoalRegion {
            base: [Some([4.0, 4.5]), None, None],
            objects: vec![Some([1.0, 1.2])],
        };
        let (mut a, mut b) = (Sampler::new(7), Sampler::new(7));
        let mut c = Sampler::new(8);
        let mut differs = false;
        for _ in 0..200 {
            let (ta, tb, tc) = (
                a.goal_directed(&goal, &space(), 1.0, FreeComponents::Keep),
                b.goal_directed(&goal, &space(), 1.0, FreeComponents::Keep),
                c.goal_directed(&goal, &space(), 1.0, FreeComponents::Keep),
            );
            assert_eq!(ta, tb);
            differs |= ta != tc;
            assert_eq!(ta.free, vec![false, true, true, false]);
            assert!((-5.0..=5.0).contains(&ta.point.base[0]));
            let u = a.uniform(&space());
            assert_eq!(u, b.uniform(&space()));
            c.uniform(&space());
            assert!(
                (-2.0..=2.0).contains(&u.point.base[1])
                    && (0.0..=2.0).contains(&u.point.objects[0])
            );
        }
        assert!(differs);
    }

    #[test]
    fn goal_directed_components_stay_in_the_goal_region() {
        let goal = GoalRegion {
            base: [Some([4.0, 4.5]), Some([-0.1, 0.1]), None],
            objects: vec![Some([1.0, 1.2])],
        };
        let mut s = Sampler::new(11);
        let ts: Vec<Target> = (0..500)
            .map(|_| s.goal_directed(&goal, &space(), 1.0, FreeComponents::Keep))
            .collect();
        assert!(ts.iter().all(|t| goal.contains(&t.point)));
        // Truncated, not collapsed: the draws still spread over the interval.
        let x: Vec<f64> = ts.iter().map(|t| t.point.base[0]).collect();
        assert!(x.iter().any(|&v| v < 4.1) && x.iter().any(|&v| v > 4.4));
    }

    #[test]
    fn free_object_coordinates_can_be_drawn_uniformly() {
        let goal = GoalRegion {
            base: [Some([4.0, 4.5]), None, None],
            objects: vec![None],
        };
        let mut s = Sampler::new(3);
        let ts: Vec<Target> = (0..500)
            .map(|_| s.goal_directed(&goal, &space(), 1.0, FreeComponents::UniformObjects))
            .collect();
        // Base y and yaw stay free; the object coordinate is drawn over its bounds [0, 2].
        assert!(ts.iter().all(|t| t.free == vec![false, true, true, false]));
        let o: Vec<f64> = ts.iter().map(|t| t.point.objects[0]).collect();
        assert!(o.iter().all(|v| (0.0..2.0).contains(v)));
        assert!(o.iter().any(|&v| v < 0.2) && o.iter().any(|&v| v > 1.8));
    }

    #[test]
    fn goal_samples_centre_on_the_goal() {
        let goal = GoalRegion {
            base: [Some([1.0, 3.0]), None, None],
            objects: vec![None],
        };
        let mut s = Sampler::new(1);
        let n = 4000;
        let xs: Vec<f64> = (0..n)
            .map(|_| {
                s.goal_directed(&goal, &space(), 1.0, FreeComponents::Keep)
                    .point
                    .base[0]
            })
            .collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        // N(2, 1) truncated to [1, 3]: mean 2, standard deviation
        // √(1 − 2φ(1)/(2Φ(1) − 1)) ≈ 0.540; the standard error of the mean is below 0.01.
        assert!((mean - 2.0).abs() < 0.04, "mean {mean}");
        assert!((var.sqrt() - 0.540).abs() < 0.03, "std {}", var.sqrt());
        assert!(xs.iter().all(|x| (1.0..=3.0).contains(x)));
    }
}

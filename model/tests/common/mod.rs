//! Helpers shared by the integration tests: robot paths, a seeded generator, random configurations.
#![allow(dead_code)]

use locoman_model::{LoadOptions, RobotModel, load_urdf};
use std::path::PathBuf;

pub fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `shared/` sits beside the repository (CI: a fresh clone with ../shared).
pub fn shared() -> PathBuf {
    workspace().join("..").join("shared")
}

/// The four robots of the conformance set: (name, URDF path).
pub fn robots() -> Vec<(&'static str, PathBuf)> {
    let erd = shared()
        .join("robots")
        .join("example-robot-data")
        .join("robots");
    vec![
        (
            "anymal_kinova",
            erd.join("anymal_b_simple_description/robots/anymal-kinova.urdf"),
        ),
        (
            "anymal_c",
            erd.join("anymal_c_simple_description/urdf/anymal.urdf"),
        ),
        ("b1_z1", erd.join("b1_description/urdf/b1-z1.urdf")),
        (
            "locobot",
            workspace().join("examples/robots/locobot/locobot.urdf"),
        ),
        (
            "mixed_joints",
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/urdf/mixed_joints.urdf"),
        ),
    ]
}

pub fn load(path: &std::path::Path) -> RobotModel {
    let options = LoadOptions {
        package_paths: vec![shared().join("robots")],
        ..Default::default()
    };
    load_urdf(path, &options).unwrap_or_else(|e| panic!("{e}"))
}

/// splitmix64: small, seeded, reproducible.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// A random configuration: base in [-1, 1]³, a random unit quaternion, joints within limits
/// (or [-π, π] when unbounded).
pub fn random_q(model: &RobotModel, rng: &mut Rng) -> Vec<f64> {
    let mut q = model.neutral();
    for x in &mut q[..3] {
        *x = rng.uniform(-1.0, 1.0);
    }
    loop {
        let v: Vec<f64> = (0..4).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n > 0.1 && n <= 1.0 {
            for k in 0..4 {
                q[3 + k] = v[k] / n;
            }
            break;
        }
    }
    for (k, j) in model.joints.iter().enumerate() {
        let (lo, hi) = if j.limits.lower.is_finite() && j.limits.upper.is_finite() {
            (j.limits.lower, j.limits.upper)
        } else {
            (-std::f64::consts::PI, std::f64::consts::PI)
        };
        q[7 + k] = rng.uniform(lo, hi);
    }
    q
}

pub fn random_v(model: &RobotModel, rng: &mut Rng) -> Vec<f64> {
    (0..model.nv()).map(|_| rng.uniform(-2.0, 2.0)).collect()
}

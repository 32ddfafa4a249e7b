//! How the segment solver fares as the horizon grows (the limit that decides which plans
//! long-horizon polishing can polish, docs/planner.md): locobot standing and trotting from
//! the standing state over 1.4 s to 5.6 s, one line per solve.
//!
//! Run: `cargo run --release -p locoman-planner --example long_horizon`.

#[path = "../tests/ocp_common/mod.rs"]
mod ocp_common;

use locoman_planner::ocp::{Se2, SegmentSolver, SqpSettings};
use ocp_common::*;

fn main() {
    let model = locobot();
    let x = standing_state(&model);
    for h in [1.4, 2.8, 4.2, 5.6] {
        let standing = standing_structure(&model, h, 0.05);
        let trot = trot_structure(
            &model,
            h,
            0.05,
            0.0,
            Se2 {
                x: 0.3 * h,
                y: 0.0,
                yaw: 0.0,
            },
        );
        for (name, s) in [("standing", standing), ("trot", trot)] {
            let mut solver = match SegmentSolver::new(&model, s, SqpSettings::default()) {
                Ok(s) => s,
                Err(e) => {
                    println!("{name:8} {h:.1} s: cannot build: {e}");
                    continue;
                }
            };
            match solver.solve(&x, None) {
                Ok(r) => println!(
                    "{name:8} {h:.1} s: {:?} after {} iterations{}",
                    r.status,
                    r.iterations,
                    r.message.map_or(String::new(), |m| format!(" ({m})"))
                ),
                Err(e) => println!("{name:8} {h:.1} s: error {e}"),
            }
        }
    }
}

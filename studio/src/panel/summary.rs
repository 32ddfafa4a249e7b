//! What the page draws of a plan and of a compilation: the contact-mode timeline and the force
//! time series per end effector, and the located diagnostics. Pure functions of plain data.

use super::protocol::{DiagnosticItem, EndEffectorTrack, Level, ModeSpan, PlanSummary};
use locoman_dsl::{Diagnostic, Severity, SourceMap};
use locoman_planner::plan::Plan;
use locoman_planner::task::TaskOutcome;

/// The summary of run `run`'s outcome.
pub fn plan_summary(run: u64, outcome: &Result<TaskOutcome, String>) -> PlanSummary {
    let mut s = PlanSummary {
        run,
        solved: false,
        failure: None,
        duration: 0.0,
        cost: f64::NAN,
        planned_in_s: 0.0,
        base_end: [0.0; 3],
        contacts: Vec::new(),
        end_effectors: Vec::new(),
    };
    match outcome {
        Err(e) => s.failure = Some(format!("cannot plan: {e}")),
        Ok(o) => {
            s.planned_in_s = o.stats.elapsed.as_secs_f64();
            match &o.plan {
                None => {
                    s.failure = Some(
                        o.failure
                            .clone()
                            .unwrap_or_else(|| "the search found no plan".into()),
                    )
                }
                Some(p) => fill(&mut s, p),
            }
        }
    }
    // JSON has no NaN: a missing cost is sent as 0 with `solved = false` and a failure.
    if !s.cost.is_finite() {
        s.cost = 0.0;
    }
    s
}

fn fill(s: &mut PlanSummary, p: &Plan) {
    s.solved = p.solved;
    s.cost = p.stats.cost_before_polish;
    s.duration = p
        .segments
        .last()
        .map(|g| g.t1)
        .or_else(|| p.samples.last().map(|x| x.t))
        .unwrap_or(0.0);
    s.base_end = p.samples.last().map_or([0.0; 3], |x| x.base_position);
    for (e, name) in p.robot.end_effectors.iter().enumerate() {
        let mut track = EndEffectorTrack {
            name: name.clone(),
            modes: Vec::new(),
            t: Vec::with_capacity(p.samples.len()),
            force: [Vec::new(), Vec::new(), Vec::new()],
        };
        for (i, x) in p.samples.iter().enumerate() {
            let Some(es) = x.end_effectors.get(e) else {
                continue;
            };
            track.t.push(x.t);
            for (series, f) in track.force.iter_mut().zip(es.force) {
                series.push(finite(f));
            }
            let t1 = p.samples.get(i + 1).map_or(s.duration.max(x.t), |n| n.t);
            match track.modes.last_mut() {
                Some(m) if m.contact == es.contact => m.t1 = t1,
                _ => track.modes.push(ModeSpan {
                    t0: x.t,
                    t1,
                    contact: es.contact.clone(),
                }),
            }
            if !s.contacts.contains(&es.contact) {
                s.contacts.push(es.contact.clone());
            }
        }
        s.end_effectors.push(track);
    }
}

fn finite(x: f64) -> f64 {
    if x.is_finite() { x } else { 0.0 }
}

/// Diagnostics with file, line and column.
pub fn diagnostics(sources: &SourceMap, ds: &[Diagnostic]) -> Vec<DiagnosticItem> {
    ds.iter()
        .map(|d| {
            let (file, line, column) = if (d.span.file.0 as usize) < sources.files().count() {
                let f = sources.get(d.span.file);
                let (l, c) = f.line_col(d.span.start);
                (f.path.clone(), l, c)
            } else {
                (String::new(), 0, 0)
            };
            DiagnosticItem {
                severity: match d.severity {
                    Severity::Error => Level::Error,
                    _ => Level::Warning,
                },
                code: d.code.as_str().to_string(),
                message: d.message.clone(),
                file,
                line,
                column,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use locoman_planner::plan::{
        Action, EndEffectorSample, PLAN_FORMAT_VERSION, PlanStats, RobotHeader, Sample, Segment,
    };

    fn sample(t: f64, contacts: [&str; 2], fz: f64) -> Sample {
        Sample {
            t,
            base_position: [t, 0.0, 0.5],
            base_quaternion: [0.0, 0.0, 0.0, 1.0],
            joint_positions: vec![],
            centroidal_momentum: [0.0; 6],
            com: [t, 0.0, 0.5],
            end_effectors: contacts
                .iter()
                .map(|c| EndEffectorSample {
                    position: [0.0; 3],
                    force: [0.0, 0.0, if *c == "none" { 0.0 } else { fz }],
                    torque: [0.0; 3],
                    contact: c.to_string(),
                })
                .collect(),
            object_positions: vec![],
            object_velocities: vec![],
        }
    }

    #[test]
    fn modes_are_maximal_runs_of_one_contact_per_end_effector() {
        let plan = Plan {
            format_version: PLAN_FORMAT_VERSION,
            task: "t".into(),
            variant: "base".into(),
            seed: 1,
            solved: true,
            stats: PlanStats {
                cost_before_polish: 2.5,
                ..PlanStats::default()
            },
            robot: RobotHeader {
                name: "r".into(),
                mass: 1.0,
                joints: vec![],
                end_effectors: vec!["foot".into(), "gripper".into()],
            },
            object_coordinates: vec![],
            object_contacts: vec!["handle".into()],
            segments: vec![Segment {
                t0: 0.0,
                t1: 0.4,
                contacts: vec![0, 0],
                action: Action {
                    end_effector: 0,
                    contact: 0,
                },
            }],
            sample_rate: 10.0,
            samples: vec![
                sample(0.0, ["ground", "none"], 10.0),
                sample(0.1, ["ground", "none"], 11.0),
                sample(0.2, ["none", "handle"], 12.0),
                sample(0.3, ["ground", "handle"], f64::NAN),
            ],
        };
        let mut s = plan_summary(7, &Err("x".into()));
        assert_eq!(s.failure.as_deref(), Some("cannot plan: x"));
        assert!(s.end_effectors.is_empty());
        fill(&mut s, &plan);
        assert_eq!((s.duration, s.cost, s.base_end[0]), (0.4, 2.5, 0.3));
        assert_eq!(s.contacts, ["ground", "none", "handle"]);
        let spans = |e: usize| -> Vec<(f64, f64, String)> {
            s.end_effectors[e]
                .modes
                .iter()
                .map(|m| (m.t0, m.t1, m.contact.clone()))
                .collect()
        };
        assert_eq!(
            spans(0),
            [
                (0.0, 0.2, "ground".to_string()),
                (0.2, 0.3, "none".to_string()),
                (0.3, 0.4, "ground".to_string())
            ]
        );
        assert_eq!(
            spans(1),
            [
                (0.0, 0.2, "none".to_string()),
                (0.2, 0.4, "handle".to_string())
            ]
        );
        // Forces per sample, non-finite values sent as 0 (JSON has no NaN).
        assert_eq!(s.end_effectors[0].force[2], [10.0, 11.0, 0.0, 0.0]);
        assert_eq!(s.end_effectors[1].force[2], [0.0, 0.0, 12.0, 0.0]);
    }
}

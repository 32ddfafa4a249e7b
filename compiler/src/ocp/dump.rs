//! What `locoman compile --dump-ocp` prints: a variant's shared OCP data and the structures of
//! the selected modes, as serialisable data (`--json`) with a readable text rendering.
//!
//! Invariant: the text names every term the structure holds (phase kinds with their
//! parameters, the always-on terms, layout ranges, grid, weights and references), so reading
//! it is enough to review what the planner will impose.

use std::fmt::{self, Write as _};

use serde::Serialize;

use super::always_on::CollisionTarget;
use super::layout::{Range, VariableLayout};
use super::mode::ModeStructure;
use super::phase::{Phase, PhaseKind};
use super::problem::OcpProblem;
use crate::contact::notation::{describe_action, describe_state, format_action, format_state};
use crate::contact::{Action, ContactState};
use crate::ir::ProblemIr;

/// One mode's structure (or why it cannot be expressed) in one gait situation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModeDump {
    /// s, paper notation.
    pub state: String,
    /// a, paper notation.
    pub action: String,
    /// s' = f(s, a), paper notation.
    pub next_state: String,
    /// s, a and s' in names.
    pub description: String,
    /// Global grid step of the segment start (fixes the gait phase).
    pub start_step: usize,
    /// The structure, when the mode can be expressed.
    pub structure: Option<ModeStructure>,
    /// Why it cannot.
    pub error: Option<String>,
}

/// A variant's OCP data and the selected modes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OcpDump {
    /// `None` for the base task.
    pub variant: Option<String>,
    /// End-effector names, in order.
    pub end_effectors: Vec<String>,
    /// Object names, in order.
    pub objects: Vec<String>,
    /// Shared data.
    pub problem: OcpProblem,
    /// The selected modes.
    pub modes: Vec<ModeDump>,
}

impl OcpDump {
    /// The dump of `modes` (each `(s, a)`, in every gait situation a segment can start in).
    pub fn new(ir: &ProblemIr, problem: OcpProblem, modes: &[(ContactState, Action)]) -> Self {
        let catalog = ir.rules().catalog();
        let space = ir.rules().space();
        let starts = problem.modes.gait.segment_starts(problem.grid().intervals);
        let mut out = Vec::new();
        for (from, a) in modes {
            let Ok(to) = space.apply(from, *a) else {
                continue;
            };
            for &start in &starts {
                let m = problem.mode(start, from, &to);
                out.push(ModeDump {
                    state: format_state(from),
                    action: format_action(*a),
                    next_state: format_state(&to),
                    description: format!(
                        "{}; {} → {}",
                        describe_state(catalog, from),
                        describe_action(catalog, *a),
                        describe_state(catalog, &to)
                    ),
                    start_step: start,
                    error: m.as_ref().err().map(ToString::to_string),
                    structure: m.ok(),
                });
            }
        }
        let d = ir.data();
        OcpDump {
            variant: d.variant.clone(),
            end_effectors: d
                .robot
                .end_effectors
                .iter()
                .map(|e| e.name.clone())
                .collect(),
            objects: d.objects.iter().map(|o| o.name.clone()).collect(),
            problem,
            modes: out,
        }
    }
}

fn range(r: &Range) -> String {
    format!("{}..{}", r.start, r.end)
}

fn layout_line(l: &VariableLayout) -> String {
    let w: Vec<String> = l.wrenches.iter().map(range).collect();
    format!(
        "n_x {} [h̄ {}, base position {}, base euler {}, joints {}, object q {}, object v {}], n_u {} [wrenches {}, joint velocities {}]",
        l.n_x,
        range(&l.momentum),
        range(&l.base_position),
        range(&l.base_euler),
        range(&l.joint_positions),
        range(&l.object_positions),
        range(&l.object_velocities),
        l.n_u,
        w.join(" "),
        range(&l.joint_velocities)
    )
}

fn numbers(v: &[f64]) -> String {
    let s: Vec<String> = v.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", s.join(", "))
}

/// One phase in words.
fn phase_text(p: &Phase) -> String {
    let what = match p.kind {
        PhaseKind::Stance { ground_height, mu } => format!(
            "stance: zero velocity, force in the friction cone (ground {ground_height:.3} m, mu {mu})"
        ),
        PhaseKind::Swing {
            liftoff_height,
            touchdown_height,
            start,
            end,
        } => format!(
            "swing: zero force, height profile of the swing [{start:.2}, {end:.2}] s ({liftoff_height:.3} → {touchdown_height:.3} m), landing exactly at the touchdown height"
        ),
        PhaseKind::Free => "free: zero wrench".to_owned(),
        PhaseKind::Nonprehensile {
            affordance,
            mu,
            establish,
        } => format!(
            "{}nonprehensile contact on affordance {affordance}: sticking, unilateral force in the friction cone (mu {mu}), zero torque",
            if establish {
                "establish (on the affordance at the switch), then "
            } else {
                ""
            }
        ),
        PhaseKind::Prehensile {
            affordance,
            max_force,
            max_torque,
            establish,
        } => format!(
            "{}prehensile contact (grasp) on affordance {affordance}: zero relative twist, |f_i| ≤ {max_force} N, |τ_i| ≤ {max_torque} N·m",
            if establish {
                "establish (on and aligned with the grasp at the switch), then "
            } else {
                ""
            }
        ),
        PhaseKind::Release {
            affordance,
            clearance,
        } => format!(
            "release affordance {affordance}: zero wrench, ≥ {clearance} m off it at the end"
        ),
    };
    format!("[{:.2}, {:.2}) {what}", p.t0, p.t1)
}

impl fmt::Display for OcpDump {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = &self.problem;
        let g = p.grid();
        let name = self
            .variant
            .as_deref()
            .map_or("the base task".to_owned(), |v| format!("variant `{v}`"));
        writeln!(f, "OCP problem structures of {name}")?;
        writeln!(
            f,
            "grid: {} intervals of {} s (horizon {:.3} s), switch at node {} ({:.3} s), {:?}",
            g.intervals,
            g.dt,
            g.horizon(),
            g.switch_node,
            g.switch_time(),
            p.scheme
        )?;
        writeln!(
            f,
            "layout without an object: {}",
            layout_line(&p.layouts[0])
        )?;
        for (i, l) in p.layouts.iter().enumerate().skip(1) {
            let o = self.objects.get(i - 1).map_or("?", String::as_str);
            writeln!(f, "layout carrying `{o}`: {}", layout_line(l))?;
        }
        writeln!(
            f,
            "references: nominal base height {:.4} m, nominal joints {}; base and object targets r̃ from the search, interpolated linearly over the segment",
            p.references.nominal_height,
            numbers(&p.references.nominal_joints)
        )?;
        let w = &p.weights;
        writeln!(
            f,
            "weights: momentum {}, base height {}, base tilt {}, joints {}, base xy {}, base yaw {}, terminal xy {}, terminal yaw {}, terminal momentum {}, force {}, torque {}, joint velocity {}, object {}, object velocity {}, terminal object {}",
            numbers(&w.momentum),
            w.base_height,
            w.base_tilt,
            w.joints,
            w.base_xy,
            w.base_yaw,
            w.terminal_xy,
            w.terminal_yaw,
            w.terminal_momentum,
            w.force,
            w.torque,
            w.joint_velocity,
            w.object,
            w.object_velocity,
            w.terminal_object
        )?;
        let s = &p.swing;
        writeln!(
            f,
            "swing profile: apex clearance {} m, liftoff {} m/s, touchdown {} m/s, full scale from {} s, tracking gain {} /s",
            s.clearance, s.liftoff_speed, s.touchdown_speed, s.full_scale_duration, p.swing_gain
        )?;
        writeln!(f, "always on:")?;
        match &p.always_on.joint_limits {
            Some(j) => {
                let pos: Vec<String> = j
                    .position
                    .iter()
                    .map(|[a, b]| format!("[{a:.3}, {b:.3}]"))
                    .collect();
                writeln!(f, "  joint positions: {}", pos.join(" "))?;
                writeln!(f, "  joint velocities: |v| ≤ {}", numbers(&j.velocity))?;
            }
            None => writeln!(f, "  joint limits: off (the task disables them)")?,
        }
        let w = &p.always_on.workspace;
        let axis = |b: Option<[f64; 2]>| match b {
            Some([a, b]) => format!("in [{a:.3}, {b:.3}] m"),
            None => "free".to_string(),
        };
        if w.is_bounded() {
            writeln!(f, "  workspace: base x {}, base y {}", axis(w.x), axis(w.y))?;
        } else {
            writeln!(f, "  workspace: unbounded (the task gives none)")?;
        }
        for r in &p.always_on.object_ranges {
            let o = self.objects.get(r.object).map_or("?", String::as_str);
            match r.range {
                Some([a, b]) => writeln!(f, "  object range: {o}.{} in [{a}, {b}]", r.coordinate)?,
                None => writeln!(f, "  object range: {o}.{} unbounded", r.coordinate)?,
            }
        }
        let c = &p.always_on.collision;
        let targets: Vec<String> = c
            .targets
            .iter()
            .map(|t| match t {
                CollisionTarget::Obstacle { name } => format!("obstacle {name}"),
                CollisionTarget::Object { name, .. } => format!("object {name}"),
            })
            .collect();
        writeln!(
            f,
            "  collision: {} robot links × [{}]; margin {} m to obstacles and static objects, {} m to the carried object; rows inactive beyond {} m",
            c.robot_links.len(),
            targets.join(", "),
            c.environment_margin,
            c.object_margin,
            c.activation_distance
        )?;
        for m in &self.modes {
            writeln!(f)?;
            writeln!(
                f,
                "mode {} {} → {} from step {}: {}",
                m.state, m.action, m.next_state, m.start_step, m.description
            )?;
            let Some(st) = &m.structure else {
                writeln!(
                    f,
                    "  cannot be expressed: {}",
                    m.error.as_deref().unwrap_or("")
                )?;
                continue;
            };
            match st.object {
                Some(i) => {
                    let o = self.objects.get(i).map_or("?", String::as_str);
                    let by: Vec<&str> = st
                        .touching
                        .iter()
                        .map(|&e| self.end_effectors.get(e).map_or("?", String::as_str))
                        .collect();
                    writeln!(
                        f,
                        "  object dynamics: `{o}` (state in x), driven by [{}]",
                        by.join(", ")
                    )?;
                }
                None => writeln!(
                    f,
                    "  object dynamics: none driven (a moving object may still be carried)"
                )?,
            }
            let pairs = c.pairs(st.object, &st.touching).count();
            writeln!(f, "  collision pairs (link × body): {pairs}")?;
            for (e, phases) in st.contacts.iter().enumerate() {
                let name = self.end_effectors.get(e).map_or("?", String::as_str);
                let mut line = String::new();
                for (i, ph) in phases.iter().enumerate() {
                    let sep = if i == 0 { "" } else { "; " };
                    let _ = write!(line, "{sep}{}", phase_text(ph));
                }
                writeln!(f, "  {name}: {line}")?;
            }
        }
        Ok(())
    }
}

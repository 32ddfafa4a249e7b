//! `locoman solve FILE [--variant V] --mode M --reference R [-o segment.json]`: one segment of
//! the contact-driven OCP from the task's start state, for a mode and reference given by hand
//! (what the search's inner level solves per tree extension), written in the plan format
//! (docs/plan-format.md) as a one-segment plan.
//!
//! `--mode` is `ACTION` (from the task's start contact state) or `STATE -> ACTION`, in the
//! notation of `locoman explain` (states `open`, `(0 0 2)`, `gripper=front`; actions `keep`,
//! `(e c)`, `gripper=front`, `gripper=open`). `--reference` is the reference point r̃ as
//! comma-separated numbers: base x (m), y (m), yaw (rad), then the object coordinates in task
//! order (rad or m).
//!
//! Exit codes as for `locoman plan`: 0 the segment converged and passed the consistency check
//! (written); 1 the task has errors, the mode is invalid or the segment did not solve (the
//! reason printed; a converged segment failing the check is still written, `solved: false`);
//! 2 usage or I/O errors. The output is written atomically, never replacing a file without
//! `--force`.

use clap::Args;
use locoman_compiler::RuleTable;
use locoman_compiler::contact::notation::{parse_action, parse_state};
use locoman_planner::ocp::SqpSettings;
use locoman_planner::search::RefPoint;
use locoman_planner::task::solve_mode;
use std::path::PathBuf;
use std::process::ExitCode;

use super::compile::write_atomic;
use super::plan::{fail, problem, refuse_existing, task_output};

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  locoman solve examples/door.loco --variant push_no_recoil --mode keep --reference 0.3,0,0,0\n  locoman solve examples/door.loco --variant push_no_recoil --mode \"open -> gripper=front\" --reference 0,0,0,0.2 -o push.segment.json"
)]
pub struct SolveArgs {
    /// A task file (`*.loco`) or a task pack (`*.lpk`).
    pub file: PathBuf,
    /// The variant (default: the base task).
    #[arg(long)]
    pub variant: Option<String>,
    /// The mode: `ACTION` from the start contact state, or `STATE -> ACTION`.
    #[arg(long)]
    pub mode: String,
    /// The reference r̃: `x,y,yaw[,object coordinates...]` (m, rad).
    #[arg(long, allow_hyphen_values = true)]
    pub reference: String,
    /// The segment to write: JSON, or MessagePack when the name ends in `.msgpack`
    /// (default: `STEM[.VARIANT].segment.json` in the current directory).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Solve without the OCP's collision rows (only the final overlap check): to tell a
    /// collision-bound failure from another.
    #[arg(long)]
    pub no_collision_rows: bool,
    /// Replace the output file if it exists.
    #[arg(long)]
    pub force: bool,
}

/// `x,y,yaw,q...` as a reference point.
fn parse_reference(text: &str) -> Result<RefPoint, String> {
    let values: Vec<f64> = text
        .split(',')
        .map(|v| {
            let v = v.trim();
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("`{v}` is not a finite number"))
        })
        .collect::<Result<_, _>>()?;
    if values.len() < 3 {
        return Err(format!(
            "{} numbers given; the base needs x, y and yaw",
            values.len()
        ));
    }
    Ok(RefPoint::new(
        [values[0], values[1], values[2]],
        values[3..].to_vec(),
    ))
}

pub fn run(args: SolveArgs) -> ExitCode {
    let variant = args.variant.as_deref();
    let reference = match parse_reference(&args.reference) {
        Ok(r) => r,
        Err(e) => return fail(2, format!("--reference `{}`: {e}", args.reference)),
    };
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| task_output(&args.file, variant, "segment"));
    if let Err(code) = refuse_existing(&output, args.force) {
        return code;
    }
    let ir = match problem(&args.file, variant) {
        Ok(ir) => ir,
        Err(code) => return code,
    };
    let table = RuleTable::build(ir.rules().clone());
    let catalog = ir.rules().catalog();
    let (state_text, action_text) = match args.mode.split_once("->") {
        Some((s, a)) => (Some(s.trim()), a.trim()),
        None => (None, args.mode.trim()),
    };
    let state = match state_text {
        None => ir.start_state(),
        Some(s) => match parse_state(catalog, s)
            .map_err(|e| e.to_string())
            .and_then(|st| table.space().index(&st).map_err(|e| e.to_string()))
        {
            Ok(i) => i,
            Err(e) => return fail(1, format!("--mode: state `{s}`: {e}")),
        },
    };
    if state != ir.start_state() {
        eprintln!(
            "note: the mode's state is not the task's start contact state; the segment starts from the start configuration with its contacts"
        );
    }
    let action = match parse_action(catalog, action_text) {
        Ok(a) => a,
        Err(e) => return fail(1, format!("--mode: action `{action_text}`: {e}")),
    };
    let task = args
        .file
        .file_name()
        .map_or(String::new(), |n| n.to_string_lossy().into_owned());
    let outcome = match solve_mode(
        &ir,
        state,
        action,
        &reference,
        SqpSettings::default(),
        !args.no_collision_rows,
        &task,
    ) {
        Ok(o) => o,
        Err(e) => return fail(1, format!("cannot solve: {e}")),
    };
    let Some(plan) = outcome.plan else {
        return fail(
            1,
            outcome
                .failure
                .unwrap_or_else(|| "the segment did not solve".into()),
        );
    };
    if let Some(r) = &outcome.result {
        eprintln!(
            "{:?} after {} iterations in {:.0} ms: cost {:.3}, merit {:.3}, max violation {:.2e}",
            r.status,
            r.iterations,
            plan.stats.planning_time_s * 1e3,
            r.cost,
            r.merit,
            r.max_violation()
        );
    }
    let binary = output.extension().is_some_and(|e| e == "msgpack");
    let bytes = if binary {
        plan.to_binary()
    } else {
        plan.to_json().into_bytes()
    };
    if let Err(e) = write_atomic(&output, &bytes, args.force) {
        return fail(2, format!("cannot write `{}`: {e}", output.display()));
    }
    eprintln!("wrote {}", output.display());
    if plan.solved {
        ExitCode::SUCCESS
    } else {
        fail(
            1,
            "the segment fails the consistency check (written with solved: false)",
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn references_parse_with_objects_and_reject_junk() {
        let r = parse_reference("0.3, 0, -1.5,0.2").unwrap();
        assert_eq!(r.base, [0.3, 0.0, -1.5]);
        assert_eq!(r.objects, vec![0.2]);
        assert!(parse_reference("1,2").is_err());
        assert!(parse_reference("1,x,0").unwrap_err().contains("`x`"));
        assert!(parse_reference("1,nan,0").is_err());
    }
}

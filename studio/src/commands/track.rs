//! `locoman track PLAN_OR_PACK [--task FILE] [--variant V] [--push T:FX,FY,FZ:DUR]... [--mpc]
//! [--until S] [--torque-scale S] [-o tracking.json] [--rrd FILE] [--force]`: executes a plan in the rapier plant with
//! the whole-body controller at 400 Hz and writes the tracking log (references and actuals,
//! RMS errors, task success; `locoman_tracker::log`).
//!
//! The plan (JSON, or MessagePack when it does not start with `{`) names its robot but does not
//! carry the model: the model comes from `--task` (a task file or a task pack), by default the
//! plan's `task` file next to the plan. A task pack as the first argument is run from the pack
//! alone, as a robot's motion library would: its stored plan of the variant (`locoman plan
//! TASK --pack PACK`) and the robot model embedded in that variant's IR (docs/packs.md).
//!
//! Exit codes: 0 tracked with task success; 1 the run failed (fall, controller failure, final
//! pose off; the log is still written) or the plan cannot drive the robot; 2 usage or I/O
//! errors. The log is written atomically and never replaces a file without `--force`. With
//! `--rrd FILE` the scene, the plan and the tracking run beside it (reference vs actual,
//! `crate::viz::tracking`) are recorded for Rerun.

use clap::Args;
use locoman_compiler::ir::ProblemIr;
use locoman_compiler::pack::{MAGIC, Pack, variant_label};
use locoman_model::nalgebra::Vector3;
use locoman_planner::plan::Plan;
use locoman_tracker::mpc::MpcConfig;
use locoman_tracker::plant::Push;
use locoman_tracker::playback::{TrackOptions, track};
use locoman_tracker::task_objects::{TaskObject, task_objects};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::compile::write_atomic;
use super::pack::stored_plan;
use super::plan::{fail, problem, refuse_existing, task_output};

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  locoman track walk.plan.json -o walk.tracking.json\n  locoman track walk.plan.json --task walk.lpk --push 2.0:0,50,0:0.2\n  locoman track walk.lpk --rrd walk.tracked.rrd      (the pack's stored plan, pack alone)"
)]
pub struct TrackArgs {
    /// A plan (`*.plan.json` or `*.plan.msgpack`), or a task pack holding plans (`*.lpk`).
    pub file: PathBuf,
    /// The task file or pack that defines the plan's robot (default: the plan's `task` file
    /// in the plan's directory).
    #[arg(long, value_name = "FILE")]
    pub task: Option<PathBuf>,
    /// The variant of `--task` to take the robot from (default: the plan's variant); for a
    /// pack, the variant whose stored plan runs (default: the base task's, or the only one).
    #[arg(long)]
    pub variant: Option<String>,
    /// A push on the base: start time s, world force N, duration s (repeatable).
    #[arg(long, value_name = "T:FX,FY,FZ:DUR")]
    pub push: Vec<String>,
    /// Run the centroidal MPC layer (1 s horizon, 100 Hz) above the whole-body controller.
    #[arg(long)]
    pub mpc: bool,
    /// Stop after this much simulated time, s (default: the plan's end plus 0.5 s).
    #[arg(long, value_name = "S")]
    pub until: Option<f64>,
    /// Fraction of the URDF effort limits the controller may use (actuator limits; default 1).
    #[arg(long, value_name = "S", default_value_t = 1.0)]
    pub torque_scale: f64,
    /// The tracking log to write (default: `STEM.tracking.json` in the current directory).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Replace the output file if it exists.
    #[arg(long)]
    pub force: bool,
    /// Also record the scene, the plan and the tracking (reference vs actual) for Rerun.
    #[arg(long, value_name = "FILE")]
    pub rrd: Option<PathBuf>,
}

/// Parses `T:FX,FY,FZ:DUR`.
pub fn parse_push(text: &str) -> Result<Push, String> {
    let bad = || format!("--push `{text}`: expected T:FX,FY,FZ:DUR (s, N, s), e.g. 2.0:0,50,0:0.2");
    let parts: Vec<&str> = text.split(':').collect();
    let [t, f, d] = parts.as_slice() else {
        return Err(bad());
    };
    let num = |s: &str| s.trim().parse::<f64>().ok().filter(|x| x.is_finite());
    let force: Vec<f64> = f.split(',').filter_map(num).collect();
    let (Some(start), Some(duration), [fx, fy, fz]) = (num(t), num(d), force.as_slice()) else {
        return Err(bad());
    };
    if start < 0.0 || duration <= 0.0 || f.split(',').count() != 3 {
        return Err(bad());
    }
    Ok(Push {
        force: Vector3::new(*fx, *fy, *fz),
        start,
        duration,
    })
}

/// The plan and its problem from a pack alone (see the module docs).
fn from_pack(
    bytes: &[u8],
    file: &Path,
    variant: Option<&str>,
) -> Result<(Plan, ProblemIr, Option<String>), ExitCode> {
    let pack =
        Pack::from_bytes(bytes).map_err(|e| fail(1, format!("`{}`: {e}", file.display())))?;
    let (variant, plan) = stored_plan(&pack, file, variant).map_err(|e| fail(1, e))?;
    let Some(v) = pack.variant(variant.as_deref()) else {
        return Err(fail(
            1,
            format!(
                "`{}`: the stored plan names {}, which the pack does not hold",
                file.display(),
                variant_label(variant.as_deref())
            ),
        ));
    };
    if plan.robot.name != v.ir.data().robot.name {
        return Err(fail(
            1,
            format!(
                "`{}`: the plan for {} is for robot `{}`, the variant's robot is `{}`",
                file.display(),
                variant_label(variant.as_deref()),
                plan.robot.name,
                v.ir.data().robot.name
            ),
        ));
    }
    Ok((plan, v.ir.clone(), variant))
}

/// The task's objects the plant simulates for `plan`: every object of the compiled task when
/// the plan has object coordinates (the tracker refuses such a plan without them), none
/// otherwise, so a robot-only plan never builds bodies it does not need.
pub(crate) fn plan_objects(plan: &Plan, ir: &ProblemIr) -> Result<Vec<TaskObject>, String> {
    if plan.object_coordinates.is_empty() {
        return Ok(Vec::new());
    }
    task_objects(ir.data()).map_err(|e| e.to_string())
}

fn read_plan(bytes: &[u8], file: &Path) -> Result<Plan, ExitCode> {
    let trimmed = bytes.iter().find(|b| !b.is_ascii_whitespace());
    let parsed = if trimmed == Some(&b'{') {
        std::str::from_utf8(bytes)
            .map_err(|e| e.to_string())
            .and_then(|t| Plan::from_json(t).map_err(|e| e.to_string()))
    } else {
        Plan::from_binary(bytes).map_err(|e| e.to_string())
    };
    parsed.map_err(|e| fail(1, format!("`{}`: {e}", file.display())))
}

fn default_output(file: &Path) -> PathBuf {
    let name = file
        .file_name()
        .map_or("plan".into(), |s| s.to_string_lossy().into_owned());
    let stem = name
        .strip_suffix(".plan.json")
        .or_else(|| name.strip_suffix(".plan.msgpack"))
        .or_else(|| name.strip_suffix(".json"))
        .or_else(|| name.strip_suffix(".msgpack"))
        .unwrap_or(&name);
    PathBuf::from(format!("{stem}.tracking.json"))
}

/// The problem of a plan file: from `--task`, else the plan's task file next to the plan.
fn plan_problem(args: &TrackArgs, plan: &Plan) -> Result<ProblemIr, ExitCode> {
    let task = match &args.task {
        Some(t) => t.clone(),
        None => {
            let dir = args.file.parent().unwrap_or(Path::new(""));
            let guess = dir.join(&plan.task);
            if plan.task.is_empty() || !guess.exists() {
                return Err(fail(
                    2,
                    format!(
                        "the plan's task `{}` is not next to the plan; give the robot's task file \
                         or pack with --task",
                        plan.task
                    ),
                ));
            }
            guess
        }
    };
    let variant = args
        .variant
        .clone()
        .or_else(|| (!plan.variant.is_empty()).then(|| plan.variant.clone()));
    problem(&task, variant.as_deref())
}

pub fn run(args: TrackArgs) -> ExitCode {
    let mut pushes = Vec::new();
    for p in &args.push {
        match parse_push(p) {
            Ok(p) => pushes.push(p),
            Err(e) => return fail(2, e),
        }
    }
    if !(args.torque_scale.is_finite() && args.torque_scale > 0.0) {
        return fail(
            2,
            format!(
                "--torque-scale must be a positive number, got {}",
                args.torque_scale
            ),
        );
    }
    let bytes = match std::fs::read(&args.file) {
        Ok(b) => b,
        Err(e) => return fail(2, format!("cannot read `{}`: {e}", args.file.display())),
    };
    let is_pack = bytes.starts_with(&MAGIC);
    if is_pack && args.task.is_some() {
        return fail(
            2,
            "--task is for plan files: a pack carries its robot model and plans",
        );
    }
    let (plan, ir, output) = if is_pack {
        let (plan, ir, variant) = match from_pack(&bytes, &args.file, args.variant.as_deref()) {
            Ok(x) => x,
            Err(code) => return code,
        };
        let output = args
            .output
            .clone()
            .unwrap_or_else(|| task_output(&args.file, variant.as_deref(), "tracking"));
        (plan, ir, output)
    } else {
        let plan = match read_plan(&bytes, &args.file) {
            Ok(p) => p,
            Err(code) => return code,
        };
        let ir = match plan_problem(&args, &plan) {
            Ok(ir) => ir,
            Err(code) => return code,
        };
        let output = args
            .output
            .clone()
            .unwrap_or_else(|| default_output(&args.file));
        (plan, ir, output)
    };
    if let Err(code) = refuse_existing(&output, args.force) {
        return code;
    }
    if let Some(rrd) = &args.rrd
        && let Err(code) = refuse_existing(rrd, args.force)
    {
        return code;
    }
    if let Some(u) = args.until
        && !(u.is_finite() && u > 0.0)
    {
        return fail(
            2,
            format!("--until must be a positive number of seconds, got {u}"),
        );
    }
    let mut options = TrackOptions {
        pushes,
        until: args.until,
        mpc: args.mpc.then(MpcConfig::default),
        ..TrackOptions::default()
    };
    options.wbc.torque_scale = args.torque_scale;
    options.objects = match plan_objects(&plan, &ir) {
        Ok(o) => o,
        Err(e) => return fail(1, format!("cannot track `{}`: {e}", args.file.display())),
    };
    let started = std::time::Instant::now();
    let log = match track(&plan, ir.robot_model(), &options) {
        Ok(l) => l,
        Err(e) => return fail(1, format!("cannot track `{}`: {e}", args.file.display())),
    };
    let wall = started.elapsed().as_secs_f64();
    if let Err(e) = write_atomic(&output, log.to_json().as_bytes(), args.force) {
        return fail(2, format!("cannot write `{}`: {e}", output.display()));
    }
    let e = &log.errors;
    eprintln!(
        "tracked {:.2} s in {wall:.2} s ({:.1}× real time): base RMS {:.1} mm (max {:.1}), \
         end-effector RMS {:.1} mm (max {:.1}), final base error {:.1} mm",
        log.duration,
        log.duration / wall.max(1e-9),
        e.base_position_rms * 1e3,
        e.base_position_max * 1e3,
        e.ee_position_rms_all * 1e3,
        e.ee_position_max * 1e3,
        e.final_base_error * 1e3
    );
    eprintln!("wrote {}", output.display());
    if let Some(rrd) = &args.rrd {
        match crate::viz::record::save_tracking(&ir, &plan, &log, rrd, args.force) {
            Ok(warnings) => warnings.iter().for_each(|w| eprintln!("warning: {w}")),
            Err(e) => return fail(2, e),
        }
        eprintln!("wrote {}", rrd.display());
    }
    match &log.failure {
        None => ExitCode::SUCCESS,
        Some(why) => fail(1, format!("task not achieved: {why}")),
    }
}

//! Plans a task file through the real dsl, compiler and planner (or loads a plan JSON saved by
//! an earlier run) and tracks it in the plant, printing the tracking figures: the tool behind
//! the figures in docs/tracker.md.
//!
//! Run: `cargo run --release -p locoman-tracker --example track_fixture -- TASK.loco
//! [--plan PLAN.json] [--mpc] [--mpc-tol TOL] [--push T:FX,FY,FZ:DUR]... [--until S]
//! [--foothold KP,KV] [--contact-hz HZ] [--contact-gain K] [--no-limits] [--plan-torques]
//! [--log OUT.json] [--variant V] [--seed N] [--skip-polish]`. The task's objects are
//! simulated (built from the compiled task).
//! With `--plan`, the plan is read from that file when it exists, else planned and written there.

use locoman_compiler::ir::compile_document;
use locoman_dsl::{Document, SourceLoader};
use locoman_model::nalgebra::Vector3;
use locoman_planner::plan::Plan;
use locoman_planner::search::SearchControl;
use locoman_planner::task::{PlanOptions, plan_task};
use locoman_tracker::mpc::MpcConfig;
use locoman_tracker::plant::Push;
use locoman_tracker::playback::{TrackOptions, track};
use std::process::ExitCode;

struct Fs;

impl SourceLoader for Fs {
    fn load(&self, path: &str) -> Result<Vec<u8>, String> {
        std::fs::read(path).map_err(|e| e.to_string())
    }
}

fn parse_push(s: &str) -> Result<Push, String> {
    let bad = || format!("--push {s}: expected T:FX,FY,FZ:DUR");
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 3 {
        return Err(bad());
    }
    let num = |x: &str| x.trim().parse::<f64>().map_err(|_| bad());
    let f: Vec<f64> = parts[1].split(',').map(num).collect::<Result<_, _>>()?;
    if f.len() != 3 {
        return Err(bad());
    }
    Ok(Push {
        force: Vector3::new(f[0], f[1], f[2]),
        start: num(parts[0])?,
        duration: num(parts[2])?,
    })
}

fn run() -> Result<bool, String> {
    let mut args = std::env::args().skip(1);
    let mut task = None;
    let mut plan_path = None;
    let mut log_path = None;
    let mut plan_torques = false;
    let mut variant = None;
    let mut seed = None;
    let mut skip_polish = false;
    let mut options = TrackOptions::default();
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--plan" => plan_path = Some(value()?),
            "--variant" => variant = Some(value()?),
            "--seed" => seed = Some(value()?.parse().map_err(|e| format!("--seed: {e}"))?),
            "--skip-polish" => skip_polish = true,
            "--log" => log_path = Some(value()?),
            "--mpc" => options.mpc = Some(MpcConfig::default()),
            // The MPC with the planner's generic Riccati IPM (the earlier default), for
            // side-by-side timing.
            "--mpc-generic" => {
                options.mpc = Some(MpcConfig {
                    solver: locoman_tracker::mpc::MpcSolver::Generic,
                    ..MpcConfig::default()
                })
            }
            "--mpc-tol" => {
                let tol: f64 = value()?.parse().map_err(|e| format!("--mpc-tol: {e}"))?;
                let mut config = MpcConfig::default();
                config.ipm.tol_feas = tol;
                config.ipm.tol_gap_abs = tol;
                config.ipm.tol_gap_rel = tol;
                options.mpc = Some(config);
            }
            "--contact-hz" => {
                options.plant.contact_frequency = value()?.parse().map_err(|e| format!("{e}"))?
            }
            "--contact-gain" => {
                options.wbc.contact_velocity_gain = value()?.parse().map_err(|e| format!("{e}"))?
            }
            "--no-footholds" => options.footholds = None,
            "--no-object-ff" => options.object_force_feedforward = false,
            "--contact-ball" => {
                options.plant.object_contact_radius = value()?
                    .parse()
                    .map_err(|e| format!("--contact-ball: {e}"))?
            }
            "--plan-torques" => plan_torques = true,
            "--foothold" => {
                let v = value()?;
                let g: Vec<f64> = v
                    .split(',')
                    .map(|x| x.trim().parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|e| format!("--foothold {v}: {e}"))?;
                let [position_gain, velocity_gain] = g[..] else {
                    return Err(format!("--foothold {v}: expected KP,KV"));
                };
                options.footholds = Some(locoman_tracker::playback::FootholdFeedback {
                    position_gain,
                    velocity_gain,
                    ..Default::default()
                });
            }
            "--no-limits" => {
                options.plant.clamp_torques = false;
                options.wbc.torque_scale = 1e3;
            }
            "--push" => options.pushes.push(parse_push(&value()?)?),
            "--until" => {
                options.until = Some(value()?.parse().map_err(|e| format!("--until: {e}"))?)
            }
            _ if task.is_none() => task = Some(a),
            _ => return Err(format!("unexpected argument {a}")),
        }
    }
    let task = task.ok_or("usage: track_fixture TASK.loco [options]")?;
    let doc = Document::load(&task, &Fs).map_err(|e| format!("{e:?}"))?;
    let compiled = compile_document(&doc, &Fs);
    if compiled.has_errors() {
        return Err(format!("{:#?}", compiled.diagnostics));
    }
    let ir = compiled
        .variant(variant.as_deref())
        .and_then(|v| v.ir.clone())
        .ok_or("no IR for that variant")?;
    // The task's objects in the plant (the plan names their coordinates, the task models them).
    options.objects =
        locoman_tracker::task_objects::task_objects(ir.data()).map_err(|e| e.to_string())?;
    let cached = plan_path
        .as_ref()
        .and_then(|p| std::fs::read_to_string(p).ok());
    let plan = match cached {
        Some(text) => Plan::from_json(&text).map_err(|e| e.to_string())?,
        None => {
            let out = plan_task(
                &ir,
                &PlanOptions {
                    task: task.clone(),
                    seed,
                    skip_polish,
                    ..PlanOptions::default()
                },
                SearchControl::new(),
            )
            .map_err(|e| e.to_string())?;
            let plan = out.plan.ok_or(format!("{:?}", out.failure))?;
            if let Some(p) = &plan_path {
                write_atomically(p, &plan.to_json())?;
            }
            plan
        }
    };
    let model = ir.robot_model();
    if plan_torques {
        report_plan_torques(&plan, model)?;
    }
    let start = std::time::Instant::now();
    let log = track(&plan, model, &options).map_err(|e| e.to_string())?;
    let wall = start.elapsed().as_secs_f64();
    let e = &log.errors;
    println!(
        "success {} ({:?}); base RMS {:.4} m (max {:.4}), orientation RMS {:.4} rad, EE RMS \
         {:.4} m (max {:.4}, raw {:.4}), per EE {:?}, final base error {:.4} m; {} QP solves \
         ({} stalled), {} MPC solves; {:.2} s simulated in {wall:.2} s ({:.2}× real time)",
        log.success,
        log.failure,
        e.base_position_rms,
        e.base_position_max,
        e.base_orientation_rms,
        e.ee_position_rms_all,
        e.ee_position_max,
        e.ee_position_rms_raw,
        e.ee_position_rms
            .iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>(),
        e.final_base_error,
        log.qp_solves,
        log.qp_fallbacks,
        log.mpc_solves,
        log.duration,
        log.duration / wall
    );
    if let Some(last) = log.samples.last() {
        println!(
            "objects {:?}: at the plan's end {:?} from the plan, RMS {:?}, after the hold {:?} \
             (plan {:?})",
            log.object_coordinates,
            e.plan_end_object_errors,
            e.object_rms,
            last.object_positions,
            last.object_positions_ref
        );
    }
    if let Some(p) = log_path {
        write_atomically(&p, &log.to_json())?;
    }
    Ok(log.success)
}

/// The quasi-static joint torques the plan asks for, g(q) − Σ J_eᵀ f_e at every 10 ms of
/// the reference (dynamics of the legs left out), against the URDF effort limits: the plan
/// is out of the actuators' reach where the ratio exceeds 1.
fn report_plan_torques(plan: &Plan, model: &locoman_model::RobotModel) -> Result<(), String> {
    use locoman_model::KinematicsData;
    use locoman_model::dynamics::DynamicsData;
    use locoman_model::nalgebra::{DVector, Matrix6xX};
    use locoman_tracker::reference::{ContactKind, PlanReference};
    let reference = PlanReference::new(plan, model).map_err(|e| e.to_string())?;
    let mut kin = KinematicsData::new(model);
    let mut dynd = DynamicsData::new(model);
    let mut jac = Matrix6xX::zeros(model.nv());
    let nj = model.joints.len();
    let mut worst = (0.0, 0.0, 0usize);
    let steps = (reference.duration() * 100.0) as usize;
    for k in 0..=steps {
        let t = k as f64 / 100.0;
        let r = reference.at(t);
        let mut q = r.base_position.as_slice().to_vec();
        let c = r.base_rotation.coords;
        q.extend_from_slice(&[c[0], c[1], c[2], c[3]]);
        q.extend_from_slice(&r.joints);
        model.forward_kinematics(&mut kin, &q);
        let mut tau: DVector<f64> = model.gravity_forces(&kin, &mut dynd).clone();
        for (e, &frame) in reference.ee_frames.iter().enumerate() {
            if r.contacts[e] != ContactKind::Ground {
                continue;
            }
            model.frame_jacobian(&kin, frame, &mut jac);
            tau -= jac.fixed_rows::<3>(0).transpose() * r.ee_forces[e];
        }
        for j in 0..nj {
            let limit = model.joints[j].limits.effort;
            if limit > 0.0 && tau[6 + j].abs() / limit > worst.0 {
                worst = (tau[6 + j].abs() / limit, t, j);
            }
        }
    }
    println!(
        "plan's quasi-static torques: worst {:.2} × the effort limit, joint {} at t = {:.2} s",
        worst.0, model.joints[worst.2].name, worst.1
    );
    Ok(())
}

/// Writes through a temporary file beside `path` and a rename, so a reader never sees half a file.
fn write_atomically(path: &str, text: &str) -> Result<(), String> {
    let tmp = format!("{path}.tmp");
    std::fs::write(&tmp, text).map_err(|e| format!("{tmp}: {e}"))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{path}: {e}"))
}

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

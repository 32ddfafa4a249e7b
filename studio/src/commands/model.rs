//! `locoman model inspect URDF [--q FILE] [--json] [--package-path DIR]... [--srdf FILE]`.
//!
//! Loads a robot, evaluates it at one configuration and prints either a human summary or, with
//! `--json`, an object with exactly the keys `mass`, `joints`, `frames`, `com`, `jacobians` and
//! `centroidal_momentum_matrix` (see docs/model.md). Loader warnings go to stderr.

use clap::{Args, Subcommand};
use locoman_model::nalgebra::Matrix6xX;
use locoman_model::{KinematicsData, LoadOptions, RobotModel, load_urdf};
use serde_json::{Map, Value, json};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, Subcommand)]
pub enum ModelCommand {
    /// Load a URDF and print its mass, joints, frames, CoM, Jacobians and A_G at one configuration.
    Inspect(InspectArgs),
}

#[derive(Debug, Args)]
pub struct InspectArgs {
    /// The URDF file.
    pub urdf: PathBuf,
    /// Configuration file: {"base": {"position": [x,y,z], "quaternion": [x,y,z,w]}, "joints": {"NAME": value}}.
    #[arg(long)]
    pub q: Option<PathBuf>,
    /// Print JSON instead of the human summary.
    #[arg(long)]
    pub json: bool,
    /// Directory searched for package:// URIs (repeatable).
    #[arg(long = "package-path")]
    pub package_path: Vec<PathBuf>,
    /// SRDF to read instead of the one beside the URDF.
    #[arg(long)]
    pub srdf: Option<PathBuf>,
}

pub fn run(cmd: ModelCommand) -> ExitCode {
    match cmd {
        ModelCommand::Inspect(args) => inspect(&args),
    }
}

/// A failure with its exit code (1: bad input content, 2: I/O).
struct Failure(u8, String);

fn inspect(args: &InspectArgs) -> ExitCode {
    match inspect_output(args) {
        Ok((out, warnings)) => {
            for w in warnings {
                eprintln!("warning: {w}");
            }
            // A closed pipe (`| head`) is not an error worth a panic.
            use std::io::Write;
            let _ = writeln!(std::io::stdout().lock(), "{out}");
            ExitCode::SUCCESS
        }
        Err(Failure(code, msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(code)
        }
    }
}

fn inspect_output(args: &InspectArgs) -> Result<(String, Vec<String>), Failure> {
    let options = LoadOptions {
        package_paths: args.package_path.clone(),
        srdf: args.srdf.clone(),
        no_srdf: false,
    };
    let model = load_urdf(&args.urdf, &options).map_err(|e| {
        let code = if e.kind == locoman_model::ModelErrorKind::Io {
            2
        } else {
            1
        };
        Failure(code, e.to_string())
    })?;
    let q = match &args.q {
        Some(path) => read_configuration(&model, path)?,
        None => model.neutral(),
    };
    let warnings = model
        .warnings
        .iter()
        .map(|w| format!("{}: {w}", args.urdf.display()))
        .collect();
    let report = evaluate(&model, &q);
    let out = if args.json {
        serde_json::to_string_pretty(&report.json()).expect("JSON")
    } else {
        report.summary(&model)
    };
    Ok((out, warnings))
}

/// Reads `--q FILE` into a configuration vector (joints left out are 0).
fn read_configuration(model: &RobotModel, path: &Path) -> Result<Vec<f64>, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure(2, format!("{}: cannot read: {e}", path.display())))?;
    parse_configuration(model, &text).map_err(|m| Failure(1, format!("{}: {m}", path.display())))
}

fn numbers(v: &Value, n: usize, what: &str) -> Result<Vec<f64>, String> {
    let arr = v
        .as_array()
        .ok_or_else(|| format!("{what} must be an array of {n} numbers"))?;
    if arr.len() != n {
        return Err(format!("{what} must have {n} numbers, has {}", arr.len()));
    }
    arr.iter()
        .map(|x| {
            x.as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("{what} must hold finite numbers"))
        })
        .collect()
}

fn parse_configuration(model: &RobotModel, text: &str) -> Result<Vec<f64>, String> {
    let root: Value = serde_json::from_str(text).map_err(|e| format!("invalid JSON: {e}"))?;
    let obj = root
        .as_object()
        .ok_or("the configuration must be a JSON object")?;
    if let Some(k) = obj.keys().find(|k| *k != "base" && *k != "joints") {
        return Err(format!(
            "unknown key \"{k}\" (expected \"base\" and \"joints\")"
        ));
    }
    let mut q = model.neutral();
    if let Some(base) = obj.get("base") {
        let base = base.as_object().ok_or("\"base\" must be an object")?;
        if let Some(k) = base.keys().find(|k| *k != "position" && *k != "quaternion") {
            return Err(format!(
                "unknown key \"base.{k}\" (expected \"position\" and \"quaternion\")"
            ));
        }
        if let Some(p) = base.get("position") {
            q[..3].copy_from_slice(&numbers(p, 3, "base.position")?);
        }
        if let Some(r) = base.get("quaternion") {
            let r = numbers(r, 4, "base.quaternion")?;
            let norm = r.iter().map(|x| x * x).sum::<f64>().sqrt();
            if (norm - 1.0).abs() > 1e-6 {
                return Err(format!(
                    "base.quaternion [x, y, z, w] must have unit norm, has {norm}"
                ));
            }
            q[3..7].copy_from_slice(&r);
        }
    }
    if let Some(joints) = obj.get("joints") {
        let joints = joints
            .as_object()
            .ok_or("\"joints\" must be an object of name: value")?;
        for (name, value) in joints {
            let k = model.joint_id(name).ok_or_else(|| {
                let known: Vec<&str> = model.joint_names().collect();
                format!(
                    "unknown joint \"{name}\" (actuated joints: {})",
                    known.join(", ")
                )
            })?;
            q[7 + k] = value
                .as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("joints.{name} must be a finite number"))?;
        }
    }
    Ok(q)
}

/// One frame: name, world position, world rotation (rows), Jacobian (6 rows of nv).
type FrameReport = (String, [f64; 3], [[f64; 3]; 3], Vec<Vec<f64>>);

/// Everything `inspect` prints, evaluated once.
struct Report {
    mass: f64,
    joints: Vec<String>,
    frames: Vec<FrameReport>,
    com: [f64; 3],
    ag: Vec<Vec<f64>>,
}

fn rows(m: &Matrix6xX<f64>) -> Vec<Vec<f64>> {
    (0..6)
        .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect())
        .collect()
}

fn evaluate(model: &RobotModel, q: &[f64]) -> Report {
    let mut data = KinematicsData::new(model);
    model.forward_kinematics(&mut data, q);
    model.centroidal_momentum_matrix(&mut data);
    let mut jac = Matrix6xX::zeros(model.nv());
    let frames = model
        .frames
        .iter()
        .enumerate()
        .map(|(i, f)| {
            model.frame_jacobian(&data, i, &mut jac);
            let p = data.frame_position(i);
            let r = data.frame_rotation(i);
            let rot = [0, 1, 2].map(|a| [0, 1, 2].map(|b| r[(a, b)]));
            (f.name.clone(), [p.x, p.y, p.z], rot, rows(&jac))
        })
        .collect();
    let c = data.com();
    Report {
        mass: model.mass(),
        joints: model.joint_names().map(str::to_string).collect(),
        frames,
        com: [c.x, c.y, c.z],
        ag: rows(data.centroidal_momentum_matrix()),
    }
}

impl Report {
    fn json(&self) -> Value {
        let mut frames = Map::new();
        let mut jacobians = Map::new();
        for (name, p, r, j) in &self.frames {
            frames.insert(name.clone(), json!({"position": p, "rotation": r}));
            jacobians.insert(name.clone(), json!(j));
        }
        json!({
            "mass": self.mass,
            "joints": self.joints,
            "frames": frames,
            "com": self.com,
            "jacobians": jacobians,
            "centroidal_momentum_matrix": self.ag,
        })
    }

    fn summary(&self, model: &RobotModel) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "robot \"{}\": mass {:.3} kg, nq {}, nv {}",
            model.name,
            self.mass,
            model.nq(),
            model.nv()
        );
        let _ = writeln!(
            s,
            "bodies {} (fixed joints merged), frames {}, disabled collision pairs {}",
            model.bodies.len(),
            model.frames.len(),
            model.disabled_collisions.len()
        );
        let _ = writeln!(
            s,
            "\nactuated joints (velocity index, kind, limits: position, velocity, effort):"
        );
        for (k, j) in model.joints.iter().enumerate() {
            let l = &j.limits;
            let _ = writeln!(
                s,
                "  {:>3}  {:<24} {:<10} [{:>7.3}, {:>7.3}] rad|m  {:>6.2} /s  {:>7.1} N(m)",
                6 + k,
                j.name,
                format!("{:?}", j.kind).to_lowercase(),
                l.lower,
                l.upper,
                l.velocity,
                l.effort
            );
        }
        let _ = writeln!(
            s,
            "\ncentre of mass: [{:.4}, {:.4}, {:.4}] m",
            self.com[0], self.com[1], self.com[2]
        );
        let _ = writeln!(s, "\nframes (world position, m):");
        for (name, p, _, _) in &self.frames {
            let _ = writeln!(
                s,
                "  {:<40} [{:>8.4}, {:>8.4}, {:>8.4}]",
                name, p[0], p[1], p[2]
            );
        }
        let _ = write!(
            s,
            "\n(use --json for rotations, Jacobians and the centroidal momentum matrix)"
        );
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn locobot() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/robots/locobot/locobot.urdf")
    }

    #[test]
    fn json_has_exactly_the_documented_keys_and_shapes() {
        let model = load_urdf(&locobot(), &LoadOptions::default()).unwrap();
        let q = parse_configuration(&model, r#"{"base": {"position": [0, 0, 0.52], "quaternion": [0, 0, 0, 1]}, "joints": {"LF_HFE": 0.6}}"#).unwrap();
        let v = evaluate(&model, &q).json();
        let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
        assert_eq!(
            keys,
            [
                "centroidal_momentum_matrix",
                "com",
                "frames",
                "jacobians",
                "joints",
                "mass"
            ]
        );
        assert_eq!(v["joints"].as_array().unwrap().len(), 18);
        let nv = model.nv();
        let j = &v["jacobians"]["LF_FOOT"];
        assert_eq!(j.as_array().unwrap().len(), 6);
        assert!(
            j.as_array()
                .unwrap()
                .iter()
                .all(|r| r.as_array().unwrap().len() == nv)
        );
        let ag = v["centroidal_momentum_matrix"].as_array().unwrap();
        assert_eq!((ag.len(), ag[0].as_array().unwrap().len()), (6, nv));
        assert_eq!(
            v["frames"]["gripper"]["rotation"].as_array().unwrap().len(),
            3
        );
        assert!((v["frames"]["base"]["position"][2].as_f64().unwrap() - 0.52).abs() < 1e-15);
        // A_G's top-left block is mass · R for the identity base rotation.
        assert!((ag[0][0].as_f64().unwrap() - model.mass()).abs() < 1e-12);
    }

    #[test]
    fn bad_urdfs_exit_with_1_and_missing_files_with_2() {
        let args = |urdf: PathBuf| InspectArgs {
            urdf,
            q: None,
            json: true,
            package_path: vec![],
            srdf: None,
        };
        let bad =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../model/tests/bad_urdf/cycle.urdf");
        match inspect_output(&args(bad)) {
            Err(Failure(1, msg)) => assert!(msg.contains("form a loop"), "{msg}"),
            _ => panic!("expected exit code 1"),
        }
        match inspect_output(&args(PathBuf::from("/nonexistent.urdf"))) {
            Err(Failure(2, msg)) => assert!(msg.contains("cannot read"), "{msg}"),
            _ => panic!("expected exit code 2"),
        }
        let ok = inspect_output(&args(locobot()))
            .ok()
            .expect("locobot loads");
        assert!(ok.1.is_empty(), "no warnings for locobot: {:?}", ok.1);
    }

    #[test]
    fn bad_configurations_are_reported_by_name() {
        let model = load_urdf(&locobot(), &LoadOptions::default()).unwrap();
        let e = parse_configuration(&model, r#"{"joints": {"LF_KNEE": 1}}"#).unwrap_err();
        assert!(e.contains("unknown joint \"LF_KNEE\""), "{e}");
        let e =
            parse_configuration(&model, r#"{"base": {"quaternion": [0, 0, 0, 2]}}"#).unwrap_err();
        assert!(e.contains("unit norm"), "{e}");
        let e = parse_configuration(&model, r#"{"base": {"position": [0, 0]}}"#).unwrap_err();
        assert!(e.contains("base.position must have 3 numbers"), "{e}");
        assert!(
            parse_configuration(&model, "{")
                .unwrap_err()
                .contains("invalid JSON")
        );
    }
}

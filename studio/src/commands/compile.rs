//! `locoman compile FILE -o NAME.lpk`: check and lower every variant of a task file and write a
//! self-contained task pack (docs/packs.md). The file is written atomically: to a temporary file
//! in the target's directory, synced, then linked (or, with `--force`, renamed) into place, so a
//! reader never sees a partial pack and an existing file is never replaced unless asked.
//!
//! `locoman compile FILE [--variant V] --dump-ocp [--state S] [--action A] [--json]` prints the
//! OCP problem structures instead (docs/packs.md, "OCP structures"): the variant's shared OCP
//! data and the structure of every admitted (state, action) pair, of the admitted actions of
//! `--state`, or of the one pair `--state`/`--action` (the action alone: from the start
//! state). States and actions use `locoman explain`'s notation (compiler/RULES.md).

use clap::Args;
use locoman_compiler::contact::notation::{parse_action, parse_state};
use locoman_compiler::ir::{ProblemIr, compile_document};
use locoman_compiler::ocp::{OcpDump, OcpProblem};
use locoman_compiler::pack::Pack;
use locoman_compiler::{Action, ContactState, RuleTable};
use locoman_dsl::Document;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::check::{FsLoader, render};

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  locoman compile examples/door.loco -o door.lpk\n  locoman pack inspect door.lpk\n  locoman compile examples/door.loco --dump-ocp --state open --action gripper=handle\n  locoman compile examples/valve.loco --variant prehensile_low --dump-ocp --state open --json"
)]
pub struct CompileArgs {
    /// The task file (`*.loco`).
    pub file: PathBuf,
    /// The pack to write (`NAME.lpk`).
    #[arg(short, long, required_unless_present = "dump_ocp")]
    pub output: Option<PathBuf>,
    /// Replace the output file if it exists.
    #[arg(long)]
    pub force: bool,
    /// Print the OCP problem structures instead of writing a pack.
    #[arg(long, conflicts_with = "output")]
    pub dump_ocp: bool,
    /// With --dump-ocp: the variant (default: the base task).
    #[arg(long, requires = "dump_ocp")]
    pub variant: Option<String>,
    /// With --dump-ocp: only this contact state's modes (its admitted actions).
    #[arg(long, requires = "dump_ocp")]
    pub state: Option<String>,
    /// With --dump-ocp: only this action (from --state, else from the start state).
    #[arg(long, requires = "dump_ocp")]
    pub action: Option<String>,
    /// With --dump-ocp: print JSON instead of text.
    #[arg(long, requires = "dump_ocp")]
    pub json: bool,
}

pub fn run(args: CompileArgs) -> ExitCode {
    let path = args.file.to_string_lossy().into_owned();
    let doc = match Document::load(&path, &FsLoader) {
        Ok(d) => d,
        Err(why) => {
            eprintln!("error: cannot read `{path}`: {why}");
            return ExitCode::from(2);
        }
    };
    let compiled = compile_document(&doc, &FsLoader);
    if !compiled.diagnostics.is_empty() {
        eprint!("{}", render(&doc.sources, &compiled.diagnostics));
    }
    if args.dump_ocp {
        let name = args.variant.as_deref();
        let Some(v) = compiled.variant(name) else {
            let known: Vec<String> = doc.variants().into_iter().map(|v| v.value).collect();
            eprintln!(
                "error: there is no variant `{}` (variants: {})",
                name.unwrap_or(""),
                known.join(", ")
            );
            return ExitCode::from(1);
        };
        let Some(ir) = v.ir.as_ref() else {
            eprintln!("error: `{path}` has errors; no OCP structures");
            return ExitCode::from(1);
        };
        return dump_ocp(ir, &args);
    }
    if compiled.has_errors() {
        eprintln!("error: `{path}` has errors; no pack written");
        return ExitCode::from(1);
    }
    let files: Vec<(String, Vec<u8>)> = doc
        .sources
        .files()
        .map(|(_, f)| (f.path.clone(), f.text.clone().into_bytes()))
        .collect();
    let pack = match Pack::build(&compiled, &files) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let bytes = pack.to_bytes();
    let output = args
        .output
        .as_ref()
        .expect("clap requires -o without --dump-ocp");
    if let Err(e) = write_atomic(output, &bytes, args.force) {
        eprintln!("error: cannot write `{}`: {e}", output.display());
        return ExitCode::from(2);
    }
    eprintln!(
        "wrote {} ({} variants, {} bytes)",
        output.display(),
        pack.variants.len(),
        bytes.len()
    );
    ExitCode::SUCCESS
}

/// The (state, action) pairs `--state` / `--action` select: one pair, a state's admitted
/// actions, or every admitted pair.
fn selected_modes(
    ir: &ProblemIr,
    table: &RuleTable,
    args: &CompileArgs,
) -> Result<Vec<(ContactState, Action)>, String> {
    let rules = table.rules();
    let (catalog, space) = (rules.catalog(), rules.space());
    let state = match &args.state {
        Some(s) => Some(
            parse_state(catalog, s)
                .map_err(|e| e.to_string())
                .and_then(|st| space.index(&st).map_err(|e| e.to_string()))
                .map_err(|e| format!("--state `{s}`: {e}"))?,
        ),
        None => None,
    };
    let states = match (state, &args.action) {
        (Some(s), _) => vec![s],
        (None, Some(_)) => vec![ir.start_state()],
        (None, None) => space.states().collect(),
    };
    let mut out = Vec::new();
    for s in states {
        let from = space.state(s).map_err(|e| e.to_string())?;
        match &args.action {
            Some(a) => {
                let action =
                    parse_action(catalog, a).map_err(|e| format!("--action `{a}`: {e}"))?;
                space
                    .apply(&from, action)
                    .map_err(|e| format!("--action `{a}`: {e}"))?;
                out.push((from.clone(), action));
            }
            None => {
                let actions = table
                    .admitted_actions(s, None, None)
                    .map_err(|e| e.to_string())?;
                out.extend(actions.map(|a| (from.clone(), a)));
            }
        }
    }
    Ok(out)
}

/// `--dump-ocp`: the variant's OCP data and the selected modes' structures on stdout.
fn dump_ocp(ir: &ProblemIr, args: &CompileArgs) -> ExitCode {
    let problem = match OcpProblem::new(ir) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let table = RuleTable::build(ir.rules().clone());
    let modes = match selected_modes(ir, &table, args) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let dump = OcpDump::new(ir, problem, &modes);
    let text = if args.json {
        format!(
            "{}\n",
            serde_json::to_string_pretty(&dump).expect("dumps serialise")
        )
    } else {
        dump.to_string()
    };
    // A closed pipe (`| head`) is not an error worth a panic.
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
    ExitCode::SUCCESS
}

/// Writes `bytes` to `target` atomically. Without `force` an existing `target` is an error
/// (`AlreadyExists`), also when it appears while writing (the final step is a hard link, which
/// never replaces a file); with `force` the final step is a rename over it.
pub fn write_atomic(target: &Path, bytes: &[u8], force: bool) -> std::io::Result<()> {
    if !force && target.exists() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::AlreadyExists,
            "the file exists (use --force to replace it)",
        ));
    }
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = target
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "no file name"))?;
    let tmp = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        if force {
            std::fs::rename(&tmp, target)
        } else {
            std::fs::hard_link(&tmp, target).map_err(|e| match e.kind() {
                std::io::ErrorKind::AlreadyExists => {
                    std::io::Error::new(e.kind(), "the file exists (use --force to replace it)")
                }
                _ => e,
            })?;
            std::fs::remove_file(&tmp)
        }
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!(
            "locoman-compile-test-{}-{name}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn never_overwrites_without_force_and_leaves_no_temp_files() {
        let d = scratch("noclobber");
        let t = d.join("a.lpk");
        write_atomic(&t, b"one", false).unwrap();
        let e = write_atomic(&t, b"two", false).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::AlreadyExists);
        assert_eq!(std::fs::read(&t).unwrap(), b"one");
        write_atomic(&t, b"three", true).unwrap();
        assert_eq!(std::fs::read(&t).unwrap(), b"three");
        let names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.lpk")]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_failed_write_leaves_the_target_untouched() {
        let d = scratch("missingdir");
        let t = d.join("no/such/dir/a.lpk");
        assert!(write_atomic(&t, b"x", true).is_err());
        assert!(!t.exists());
        std::fs::remove_dir_all(&d).unwrap();
    }
}

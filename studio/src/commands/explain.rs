//! `locoman explain FILE [--variant V] --state S [--action A]`: which rule admits or prunes an
//! action in a contact state and why, or (without `--action`) the admitted actions of a state.
//! FILE is a task file or a task pack. States and actions use the rule table's notation
//! (compiler/RULES.md): `open`, `(0 0 2)`, `gripper=handle`; `keep`, `(5 1)`, `gripper=open`.
//! `--prev-state` gives s_{k−1} for the no-immediate-undo rule; `--at-start` evaluates the reach
//! gate at the start configuration x₀.

use clap::Args;
use locoman_compiler::contact::notation::{parse_action, parse_state};
use locoman_compiler::ir::{ProblemIr, compile_document};
use locoman_compiler::pack::{MAGIC, Pack};
use locoman_compiler::{GateContext, RuleTable, Step};
use locoman_dsl::Document;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use super::check::{FsLoader, render};

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  locoman explain examples/door.loco --state open\n  locoman explain examples/door.loco --variant pull_recoil --state open --action gripper=handle\n  locoman explain door.lpk --state gripper=handle --action gripper=open --prev-state open"
)]
pub struct ExplainArgs {
    /// A task file (`*.loco`) or a task pack (`*.lpk`).
    pub file: PathBuf,
    /// The variant (default: the base task).
    #[arg(long)]
    pub variant: Option<String>,
    /// The contact state s_k.
    #[arg(long)]
    pub state: String,
    /// The action to explain; without it, the admitted actions of the state are listed.
    #[arg(long)]
    pub action: Option<String>,
    /// The previous state s_{k−1} (for the no-immediate-undo rule).
    #[arg(long)]
    pub prev_state: Option<String>,
    /// Evaluate the reach gate at the task's start configuration x₀.
    #[arg(long)]
    pub at_start: bool,
    /// Print JSON on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

fn fail(code: u8, msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(code)
}

/// The IR and rule table of one variant, from a pack or a task file.
fn problem(args: &ExplainArgs) -> Result<(ProblemIr, RuleTable), ExitCode> {
    let bytes = std::fs::read(&args.file)
        .map_err(|e| fail(2, format!("cannot read `{}`: {e}", args.file.display())))?;
    let name = args.variant.as_deref();
    if bytes.starts_with(&MAGIC) {
        let pack = Pack::from_bytes(&bytes)
            .map_err(|e| fail(1, format!("`{}`: {e}", args.file.display())))?;
        let v = pack.variant(name).ok_or_else(|| {
            fail(
                1,
                format!("the pack has no variant {}", name.unwrap_or("(base)")),
            )
        })?;
        return Ok((v.ir.clone(), v.table.clone()));
    }
    let path = args.file.to_string_lossy().into_owned();
    let doc = Document::load(&path, &FsLoader)
        .map_err(|why| fail(2, format!("cannot read `{path}`: {why}")))?;
    let compiled = compile_document(&doc, &FsLoader);
    let Some(v) = compiled.variant(name) else {
        let known: Vec<String> = doc.variants().into_iter().map(|v| v.value).collect();
        return Err(fail(
            1,
            format!(
                "there is no variant `{}` (variants: {})",
                name.unwrap_or(""),
                known.join(", ")
            ),
        ));
    };
    if !v.diagnostics.is_empty() {
        eprint!("{}", render(&doc.sources, &v.diagnostics));
    }
    let ir = v.ir.clone().ok_or_else(|| fail(1, "the task has errors"))?;
    let table = RuleTable::build(ir.rules().clone());
    Ok((ir, table))
}

pub fn run(args: ExplainArgs) -> ExitCode {
    let (ir, table) = match problem(&args) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let rules = table.rules();
    let catalog = rules.catalog();
    let space = rules.space();
    let state = match parse_state(catalog, &args.state)
        .map_err(|e| e.to_string())
        .and_then(|s| space.index(&s).map_err(|e| e.to_string()))
    {
        Ok(s) => s,
        Err(e) => return fail(1, format!("--state `{}`: {e}", args.state)),
    };
    let prev = match &args.prev_state {
        None => None,
        Some(p) => {
            let step = parse_state(catalog, p).map_err(|e| e.to_string()).and_then(|from| {
                let to = space.state(state).map_err(|e| e.to_string())?;
                let action = space.action_between(&from, &to).map_err(|e| e.to_string())?.map_err(|(a, b)| {
                    format!("`{}` and `{}` both change: no single action leads from it to --state", catalog.ee_name(a), catalog.ee_name(b))
                })?;
                Ok(Step { from: space.index(&from).map_err(|e| e.to_string())?, action })
            });
            match step {
                Ok(s) => Some(s),
                Err(e) => return fail(1, format!("--prev-state `{p}`: {e}")),
            }
        }
    };
    let gate_data = args.at_start.then(|| ir.start_gate());
    let gate = gate_data.as_ref().map(|g| g as &dyn GateContext);
    let out = match &args.action {
        Some(a) => {
            let action = match parse_action(catalog, a) {
                Ok(x) => x,
                Err(e) => return fail(1, format!("--action `{a}`: {e}")),
            };
            rules.explain(state, action, prev, gate).map(|x| {
                if args.json {
                    serde_json::to_string_pretty(&x).expect("serialises")
                } else {
                    x.to_string()
                }
            })
        }
        None => table.list(state, prev, gate).map(|x| {
            if args.json {
                serde_json::to_string_pretty(&x).expect("serialises")
            } else {
                x.to_string()
            }
        }),
    };
    match out {
        Ok(text) => {
            // A closed pipe (`| head`) is not an error worth a panic.
            let _ = writeln!(std::io::stdout().lock(), "{}", text.trim_end());
            ExitCode::SUCCESS
        }
        Err(e) => fail(1, e),
    }
}

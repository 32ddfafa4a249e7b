//! "Save": writes a tunable's value back into the watched task file, so the file stays the
//! source of truth.
//!
//! Invariants: only ever the watched file (any other path is refused, symlinks and `..`
//! resolved); the file is re-read and its tunables found again right before writing, so an
//! edit made since the panel last looked is never lost; only the value's number text changes
//! (formatting, comments and every other byte stay as they were); the write is atomic (a
//! temporary file in the same directory, then rename), so a crash leaves the old file or the
//! new one, never half of one.

use super::tunables::{self, format_number};
use locoman_dsl::SourceMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// What was written.
#[derive(Clone, Debug, PartialEq)]
pub struct Saved {
    pub name: String,
    /// The number text now in the file.
    pub text: String,
    pub line: usize,
}

/// Writes `value` (in the tunable's written unit) for tunable `name` into `file`, which must be
/// the watched file `watched`.
pub fn save(watched: &Path, file: &Path, name: &str, value: f64) -> Result<Saved, String> {
    let target = same_file(watched, file)?;
    if !value.is_finite() {
        return Err(format!("`{name}`: {value} is not a finite number"));
    }
    let text = std::fs::read_to_string(&target)
        .map_err(|e| format!("cannot read `{}`: {e}", target.display()))?;
    let found = tunables::find(&text, &SourceMap::default());
    let Some(t) = found.iter().find(|t| t.name == name) else {
        return Err(format!(
            "`{}` has no tunable `{name}` (any more)",
            target.display()
        ));
    };
    if let Some(why) = &t.fixed {
        return Err(format!("`{name}` cannot be saved: {why}"));
    }
    if !(t.lo <= value && value <= t.hi) {
        return Err(format!(
            "`{name}` = {value} lies outside its range {}..{}",
            format_number(t.lo),
            format_number(t.hi)
        ));
    }
    let number = format_number(value);
    let mut out = String::with_capacity(text.len() + number.len());
    out.push_str(&text[..t.start]);
    out.push_str(&number);
    out.push_str(&text[t.end..]);
    write_atomic(&target, out.as_bytes())?;
    Ok(Saved {
        name: name.to_string(),
        text: number,
        line: t.line,
    })
}

/// `file` resolved, when it is the watched file; an error otherwise.
fn same_file(watched: &Path, file: &Path) -> Result<PathBuf, String> {
    let w = std::fs::canonicalize(watched).map_err(|e| {
        format!(
            "cannot resolve the watched file `{}`: {e}",
            watched.display()
        )
    })?;
    let f = std::fs::canonicalize(file)
        .map_err(|e| format!("cannot resolve `{}`: {e}", file.display()))?;
    if w == f {
        Ok(w)
    } else {
        Err(format!(
            "refusing to write `{}`: the panel only writes the watched file `{}`",
            file.display(),
            watched.display()
        ))
    }
}

/// Writes `bytes` to a temporary file beside `path`, syncs it, keeps `path`'s permissions,
/// and renames it over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map_or("task".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.locoman-{}.tmp", std::process::id()));
    write_then_rename(&tmp, path, bytes).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("cannot write `{}`: {e}", path.display())
    })
}

fn write_then_rename(tmp: &Path, path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = std::fs::File::create(tmp)?;
    f.write_all(bytes)?;
    f.sync_all()?;
    if let Ok(meta) = std::fs::metadata(path) {
        std::fs::set_permissions(tmp, meta.permissions())?;
    }
    std::fs::rename(tmp, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TASK: &str = "// the goal, tuned in the panel\nlet goal_x = tunable( 1.5 m ,  0.5 m..3 m )   // keep me\n\ntask {\n    gait = trot // and me\n}\n";

    fn dir(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("locoman-writeback-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn saves_only_the_number_keeping_comments_and_layout() {
        let d = dir("keep");
        let f = d.join("walk.loco");
        std::fs::write(&f, TASK).unwrap();
        let s = save(&f, &f, "goal_x", 2.25).unwrap();
        assert_eq!((s.text.as_str(), s.line), ("2.25", 2));
        let after = std::fs::read_to_string(&f).unwrap();
        assert_eq!(after, TASK.replace("( 1.5 m", "( 2.25 m"));
        // No temporary file is left behind.
        let left: Vec<_> = std::fs::read_dir(&d).unwrap().collect();
        assert_eq!(left.len(), 1, "{left:?}");
    }

    #[test]
    fn refuses_other_files_even_through_dot_dot() {
        let d = dir("other");
        let watched = d.join("walk.loco");
        let other = d.join("robot.loco");
        std::fs::write(&watched, TASK).unwrap();
        std::fs::write(&other, TASK).unwrap();
        let e = save(&watched, &other, "goal_x", 2.0).unwrap_err();
        assert!(e.contains("only writes the watched file"), "{e}");
        assert_eq!(std::fs::read_to_string(&other).unwrap(), TASK);
        // The same file named another way is the watched file.
        std::fs::create_dir_all(d.join("sub")).unwrap();
        let via = d.join("sub").join("..").join("walk.loco");
        save(&watched, &via, "goal_x", 2.0).unwrap();
    }

    #[test]
    fn refuses_unknown_names_out_of_range_values_and_leaves_the_file() {
        let d = dir("refuse");
        let f = d.join("walk.loco");
        std::fs::write(&f, TASK).unwrap();
        assert!(
            save(&f, &f, "goal_y", 1.0)
                .unwrap_err()
                .contains("no tunable")
        );
        assert!(
            save(&f, &f, "goal_x", 9.0)
                .unwrap_err()
                .contains("outside its range")
        );
        assert!(
            save(&f, &f, "goal_x", f64::NAN)
                .unwrap_err()
                .contains("finite")
        );
        assert_eq!(std::fs::read_to_string(&f).unwrap(), TASK);
    }

    #[test]
    fn rereads_the_file_so_concurrent_edits_survive() {
        let d = dir("reread");
        let f = d.join("walk.loco");
        std::fs::write(&f, TASK).unwrap();
        // The user edits the file (the span moves) after the panel read it.
        let edited = format!("// a new first line\n{TASK}");
        std::fs::write(&f, &edited).unwrap();
        save(&f, &f, "goal_x", 1.0).unwrap();
        assert_eq!(
            std::fs::read_to_string(&f).unwrap(),
            edited.replace("( 1.5 m", "( 1 m")
        );
    }

    #[test]
    fn atomic_write_replaces_the_file_in_one_rename() {
        let d = dir("atomic");
        let f = d.join("walk.loco");
        std::fs::write(&f, "old").unwrap();
        let before = std::fs::metadata(&f).unwrap();
        write_atomic(&f, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "new");
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            // A rename gives the path a new inode; writing in place would keep the old one.
            assert_ne!(std::fs::metadata(&f).unwrap().ino(), before.ino());
        }
        let _ = before;
    }
}

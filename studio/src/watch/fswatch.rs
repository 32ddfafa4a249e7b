//! File watching with `notify`: the *directories* holding the dependencies are watched (not
//! the files), so editors' atomic saves (write a temporary file, rename it over the original)
//! and delete-then-recreate are seen as changes of the dependency's path. A dependency whose
//! directory does not exist yet is covered by its nearest existing ancestor.
//!
//! Only events that may change a file's contents count: reads (open, close after reading) are
//! ignored, so the session's own reading never triggers a recompilation.

use notify::event::{AccessKind, AccessMode};
use notify::{Event, EventKind, RecommendedWatcher, RecursiveMode, Watcher};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Whether `event` may change `dependencies`.
pub fn relevant(event: &Event, dependencies: &BTreeSet<PathBuf>) -> bool {
    let writes = match event.kind {
        EventKind::Access(AccessKind::Close(AccessMode::Write)) => true,
        EventKind::Access(_) => false,
        _ => true,
    };
    // A path equal to a dependency, or a directory above one (created, removed, renamed).
    writes
        && event
            .paths
            .iter()
            .any(|p| dependencies.iter().any(|d| d == p || d.starts_with(p)))
}

/// The directory to watch for `dependency`: its parent, or the nearest existing ancestor.
fn watch_dir(dependency: &Path) -> Option<PathBuf> {
    let mut dir = dependency.parent()?;
    loop {
        if dir.is_dir() {
            return Some(dir.to_path_buf());
        }
        dir = dir.parent()?;
    }
}

/// The directories watched, kept in step with the dependencies.
pub struct DirWatcher {
    watcher: RecommendedWatcher,
    watched: BTreeSet<PathBuf>,
}

impl DirWatcher {
    /// A watcher that calls `handler` with every event (on notify's thread).
    pub fn new(
        handler: impl Fn(notify::Result<Event>) + Send + 'static,
    ) -> notify::Result<DirWatcher> {
        Ok(DirWatcher {
            watcher: notify::recommended_watcher(handler)?,
            watched: BTreeSet::new(),
        })
    }

    /// Watches the directories of `dependencies` and stops watching the others. Directories
    /// that vanished are dropped and re-added when they come back. Returns the problems met.
    pub fn update(&mut self, dependencies: &BTreeSet<PathBuf>) -> Vec<String> {
        let wanted: BTreeSet<PathBuf> = dependencies.iter().filter_map(|d| watch_dir(d)).collect();
        let mut problems = Vec::new();
        let stale: Vec<PathBuf> = self
            .watched
            .iter()
            .filter(|d| !wanted.contains(*d) || !d.is_dir())
            .cloned()
            .collect();
        for d in stale {
            // A removed directory is no longer watched by the OS: nothing to undo then.
            let _ = self.watcher.unwatch(&d);
            self.watched.remove(&d);
        }
        for d in wanted {
            if self.watched.contains(&d) {
                continue;
            }
            match self.watcher.watch(&d, RecursiveMode::NonRecursive) {
                Ok(()) => {
                    self.watched.insert(d);
                }
                Err(e) => problems.push(format!("cannot watch `{}`: {e}", d.display())),
            }
        }
        problems
    }

    /// The directories watched now.
    pub fn watched(&self) -> &BTreeSet<PathBuf> {
        &self.watched
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use notify::event::{CreateKind, ModifyKind, RenameMode};

    fn deps() -> BTreeSet<PathBuf> {
        ["/w/task.loco", "/w/robots/r.urdf"]
            .iter()
            .map(PathBuf::from)
            .collect()
    }

    #[test]
    fn writes_renames_and_parent_directories_count_reads_do_not() {
        let e = |kind, p: &str| Event::new(kind).add_path(PathBuf::from(p));
        let d = deps();
        assert!(relevant(
            &e(EventKind::Modify(ModifyKind::Any), "/w/task.loco"),
            &d
        ));
        assert!(relevant(
            &e(
                EventKind::Modify(ModifyKind::Name(RenameMode::To)),
                "/w/task.loco"
            ),
            &d
        ));
        assert!(relevant(
            &e(EventKind::Create(CreateKind::Folder), "/w/robots"),
            &d
        ));
        assert!(relevant(
            &e(
                EventKind::Access(AccessKind::Close(AccessMode::Write)),
                "/w/task.loco"
            ),
            &d
        ));
        assert!(!relevant(
            &e(
                EventKind::Access(AccessKind::Close(AccessMode::Read)),
                "/w/task.loco"
            ),
            &d
        ));
        assert!(!relevant(
            &e(EventKind::Modify(ModifyKind::Any), "/w/other.loco"),
            &d
        ));
        assert!(!relevant(
            &e(EventKind::Modify(ModifyKind::Any), "/w/.task.loco.swp"),
            &d
        ));
    }

    #[test]
    fn a_missing_directory_is_covered_by_its_nearest_ancestor() {
        let tmp = std::env::temp_dir();
        let dep = tmp.join("locoman-no-such-dir-7").join("sub").join("f.urdf");
        assert_eq!(watch_dir(&dep), Some(tmp));
    }
}

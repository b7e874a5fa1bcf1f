//! A folder held by one swarf process at a time: an exclusive advisory lock (flock) on a
//! lock file in it, taken before the process writes there and let go when the process
//! ends, killed or not. A run folder is locked by its `swarf run` or `swarf resume`
//! ([`RUN`]), a study folder by its `swarf sweep` ([`STUDY`]), a fit folder by its
//! `swarf fit` ([`FIT`]); a second process on a folder in use is refused instead of
//! writing into it alongside the first.

use std::path::{Path, PathBuf};

/// The lock file of a run folder.
pub const RUN: &str = "run.lock";
/// The lock file of a study folder.
pub const STUDY: &str = "study.lock";
/// The lock file of a fit folder.
pub const FIT: &str = "fit.lock";

/// A held folder: the lock lasts as long as this value lives.
#[derive(Debug)]
pub struct FolderLock {
    /// The open lock file (empty; it stays after the process ends).
    _file: std::fs::File,
}

/// Why a folder could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another process holds the lock file.
    #[error("{} is in use by another swarf process (it holds {}); wait for it to end, or stop it", .dir.display(), .file.display())]
    Busy {
        /// The folder.
        dir: PathBuf,
        /// Its lock file.
        file: PathBuf,
    },
    /// The lock file could not be opened or locked.
    #[error("cannot lock {}: {source}", .file.display())]
    Io {
        /// The lock file.
        file: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

impl FolderLock {
    /// Locks `dir` (which must exist) by its lock file `name`, without waiting.
    pub fn take(dir: &Path, name: &str) -> Result<Self, LockError> {
        let file = dir.join(name);
        let open = std::fs::OpenOptions::new().create(true).truncate(false).write(true).open(&file);
        let handle = match open {
            Ok(h) => h,
            Err(source) => return Err(LockError::Io { file, source }),
        };
        match rustix::fs::flock(&handle, rustix::fs::FlockOperation::NonBlockingLockExclusive) {
            Ok(()) => Ok(Self { _file: handle }),
            Err(rustix::io::Errno::WOULDBLOCK) => Err(LockError::Busy { dir: dir.to_path_buf(), file }),
            Err(e) => Err(LockError::Io { file, source: e.into() }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// flock locks belong to the open file, so a second take in the same process is
    /// refused while the first lives, and succeeds once it is dropped.
    #[test]
    fn a_held_folder_is_refused_until_let_go() {
        let d = std::env::temp_dir().join(format!("swarf-lock-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let first = FolderLock::take(&d, STUDY).unwrap();
        let second = FolderLock::take(&d, STUDY);
        assert!(matches!(&second, Err(LockError::Busy { file, .. }) if file.ends_with(STUDY)), "{second:?}");
        // Another lock file in the same folder is another lock.
        let other = FolderLock::take(&d, RUN);
        assert!(other.is_ok(), "{other:?}");
        drop(first);
        assert!(FolderLock::take(&d, STUDY).is_ok());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_missing_folder_is_an_io_error_naming_the_file() {
        let d = std::env::temp_dir().join(format!("swarf-lock-missing-{}", std::process::id())).join("no");
        let e = FolderLock::take(&d, FIT).unwrap_err();
        assert!(matches!(e, LockError::Io { .. }), "{e:?}");
        assert!(e.to_string().contains("fit.lock"), "{e}");
    }
}

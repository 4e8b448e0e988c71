//! Files written whole or not at all: the lab's outputs go through a file beside their path
//! that is renamed into place, so a crash or a full disk never leaves half a file under the
//! real name.

use std::path::{Path, PathBuf};

/// The temporary file beside `path` that [`write_atomically`] writes first.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    PathBuf::from(partial)
}

/// Writes `bytes` to `path` atomically: to [`partial_path`] first, then renamed over `path`
/// (the partial file is removed if the write fails).
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let partial = partial_path(path);
    let written = std::fs::write(&partial, bytes).and_then(|()| std::fs::rename(&partial, path));
    if written.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    written
}

//! Files written whole or not at all: the lab's outputs go through a file beside their path
//! that is renamed into place, so a crash or a full disk never leaves half a file under the
//! real name.

use std::path::{Path, PathBuf};

/// The most bytes a reader of the lab's input files (configurations, plans, tracks, models,
/// level splits) takes from one file: a file larger is refused, naming the limit, so that a
/// wrong path (a disk image, `/dev/zero`) can neither exhaust memory nor hang.
pub const MAX_INPUT_BYTES: u64 = 192 << 20;

/// Checks that `path` is a regular file (not a folder, a device or a FIFO that would block)
/// of at most `limit` bytes, for a reader that takes it in a stream; returns its size. The
/// error says what is wrong, without the path, which the caller's error names.
pub fn check_regular(path: &Path, limit: u64) -> Result<u64, String> {
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read: {e}"))?;
    if !meta.is_file() {
        return Err("not a regular file".into());
    }
    if meta.len() > limit {
        return Err(format!(
            "{} bytes, more than the {limit} this reader takes",
            meta.len()
        ));
    }
    Ok(meta.len())
}

/// The content of the regular file at `path` (see [`check_regular`]), at most `limit` bytes
/// even if it grows while read; the error says what is wrong, without the path.
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, String> {
    use std::io::Read as _;
    check_regular(path, limit)?;
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(limit + 1).read_to_end(&mut bytes))
        .map_err(|e| format!("cannot read: {e}"))?;
    if bytes.len() as u64 > limit {
        return Err(format!("more than the {limit} bytes this reader takes"));
    }
    Ok(bytes)
}

/// [`read_bounded`] as UTF-8 text.
pub fn read_text_bounded(path: &Path, limit: u64) -> Result<String, String> {
    String::from_utf8(read_bounded(path, limit)?)
        .map_err(|e| format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to() + 1))
}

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

/// [`write_atomically`] for a file only its owner may read (a secret: the person page's
/// token): the partial file is made with mode 0600 before a byte is written to it, so the
/// content is never readable by others, not for an instant (on Unix; elsewhere as
/// [`write_atomically`]).
pub fn write_atomically_private(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let partial = partial_path(path);
    // A partial file left behind would keep its own mode: start afresh.
    let _ = std::fs::remove_file(&partial);
    let written = (|| {
        let mut options = std::fs::OpenOptions::new();
        options.write(true).create_new(true);
        #[cfg(unix)]
        {
            use std::os::unix::fs::OpenOptionsExt as _;
            options.mode(0o600);
        }
        let mut file = options.open(&partial)?;
        std::io::Write::write_all(&mut file, bytes)?;
        drop(file);
        std::fs::rename(&partial, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    written
}

/// A fingerprint of a file's content (FNV-1a, 64 bits, as 16 hex digits): what a run records
/// of its input files so that a resume can tell that one has changed. Not a defence against
/// anyone forging a file, only against replacing one by mistake.
pub fn content_hash(bytes: &[u8]) -> String {
    let hash = bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    format!("{hash:016x}")
}

/// Reads an input file that a run recorded by its [`content_hash`], refusing it if `expected`
/// is given and the content is no longer the same.
pub fn read_pinned(path: &Path, expected: Option<&str>) -> Result<Vec<u8>, String> {
    let bytes =
        read_bounded(path, MAX_INPUT_BYTES).map_err(|e| format!("{}: {e}", path.display()))?;
    match expected {
        Some(hash) if content_hash(&bytes) != hash => Err(format!(
            "{} has changed since the run recorded it (content hash {hash}, now {}): resume \
             with the same inputs, or start a new run",
            path.display(),
            content_hash(&bytes)
        )),
        _ => Ok(bytes),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_private_file_is_its_owner_s_alone_from_its_first_byte() {
        let dir = std::env::temp_dir().join(format!("private-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("secret.toml");
        // An older readable file is replaced; a partial file left behind is started afresh.
        std::fs::write(&path, "old").unwrap();
        std::fs::write(partial_path(&path), "left behind").unwrap();
        write_atomically_private(&path, b"token = 1").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"token = 1");
        assert!(!partial_path(&path).exists());
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt as _;
            let mode = std::fs::metadata(&path).unwrap().permissions().mode();
            assert_eq!(mode & 0o777, 0o600);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

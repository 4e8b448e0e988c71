//! One module per subcommand, and the argument parsers they share.

pub mod bench;
pub mod chain;
pub mod experiment;
pub mod expert;
pub mod frames;
pub mod level;
pub mod ocr;
pub mod registry;
pub mod replay;
pub mod sweep;
pub mod theory;

use std::path::PathBuf;

/// The files matching a glob pattern, sorted (`what` names it in errors).
pub fn matching(pattern: &str, what: &str) -> anyhow::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for path in glob::glob(pattern).map_err(|e| anyhow::anyhow!("{what}: {e}"))? {
        let path = path.map_err(|e| anyhow::anyhow!("{what}: {e}"))?;
        if path.is_file() {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

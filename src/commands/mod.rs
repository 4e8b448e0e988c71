//! One module per subcommand, and the argument parsers they share.

pub mod bench;
pub mod chain;
pub mod experiment;
pub mod expert;
pub mod frames;
pub mod level;
pub mod ocr;
pub mod replay;
pub mod sweep;
pub mod theory;

use std::path::{Path, PathBuf};

use platformer::generator::TOP_DIFFICULTY;

/// The `.txt` files under `dir` and its sub-folders, sorted.
pub fn level_files_under(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    if !dir.is_dir() {
        anyhow::bail!("{}: not a folder of level files", dir.display());
    }
    let pattern = format!(
        "{}/**/*.txt",
        glob::Pattern::escape(&dir.display().to_string())
    );
    let files = matching(&pattern, &dir.display().to_string())?;
    if files.is_empty() {
        anyhow::bail!("{}: no level files (.txt) in it", dir.display());
    }
    Ok(files)
}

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

/// Stage difficulties, in the order given.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Difficulties(pub Vec<u32>);

/// One difficulty (`5`), a list (`0,5,10`) or an inclusive range (`0-10`), each in
/// `0..=TOP_DIFFICULTY`.
pub fn parse_difficulties(text: &str) -> Result<Difficulties, String> {
    let one = |s: &str| -> Result<u32, String> {
        let d: u32 = s.trim().parse().map_err(|_| {
            format!("`{s}` is not a difficulty (a whole number 0 to {TOP_DIFFICULTY})")
        })?;
        if d > TOP_DIFFICULTY {
            return Err(format!(
                "difficulty {d} is above the highest, {TOP_DIFFICULTY}"
            ));
        }
        Ok(d)
    };
    let mut out = Vec::new();
    for part in text.split(',') {
        if let Some((a, b)) = part.split_once('-') {
            let (a, b) = (one(a)?, one(b)?);
            if a > b {
                return Err(format!("the range `{part}` is empty"));
            }
            out.extend(a..=b);
        } else {
            out.push(one(part)?);
        }
    }
    Ok(Difficulties(out))
}

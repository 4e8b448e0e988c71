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

/// Checks, before any work, that a command may write the file `out`: refused when `out`
/// exists and `overwrite` is not given, and always when `out` is one of `inputs` (the command
/// would write over what it read).
pub fn claim_out_file(
    out: &std::path::Path,
    inputs: &[&std::path::Path],
    overwrite: bool,
) -> anyhow::Result<()> {
    if !out.exists() {
        return Ok(());
    }
    let same = |input: &std::path::Path| {
        matches!(
            (out.canonicalize(), input.canonicalize()),
            (Ok(a), Ok(b)) if a == b
        )
    };
    if let Some(input) = inputs.iter().find(|i| same(i)) {
        anyhow::bail!(
            "--out {} is a file it reads ({}): give another --out",
            out.display(),
            input.display()
        );
    }
    anyhow::ensure!(
        overwrite,
        "--out {} exists: give --overwrite to replace it",
        out.display()
    );
    Ok(())
}

/// Writes `text` to the file `out` atomically, creating its folder.
pub fn write_out_file(out: &std::path::Path, text: &str) -> anyhow::Result<()> {
    use anyhow::Context;
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
    }
    imitation::files::write_atomically(out, text.as_bytes())
        .with_context(|| format!("cannot write {}", out.display()))
}

//! The layout of a run's folder, in one place: the names of the files a run writes, claiming
//! a folder for a fresh run (refusing one that holds anything unless `--overwrite`, which
//! removes only what the lab writes), removing what writes cut short left, and reading back
//! the saved configuration for `--resume`. It imports nothing from the rest of the lab.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

/// The file name of the resolved configuration in an output folder.
pub const CONFIG_FILE: &str = "config.toml";

/// What a run writes in its folder (names, or `prefix*suffix` patterns): what `--overwrite`
/// removes.
pub const RUN_FILES: [&str; 18] = [
    REPORT_FILE,
    PERSON_FOLDER,
    TIMINGS_FILE,
    TIMINGS_JSON,
    GIF_FOLDER,
    CONFIG_FILE,
    "checkpoints",
    "results.csv",
    "curves.png",
    crate::plot::BY_ITERATION_FILE,
    "outcomes.csv",
    "outcomes.png",
    "disagreement.csv",
    PAIRED_FILE,
    EXPERT_FILE,
    "policy-*.json",
    "*.partial",
    "*.partial.png",
];

/// The folder of a run where a person's labels go (`--expert person`).
pub const PERSON_FOLDER: &str = "person";

/// The report's file name in a run's folder.
pub const REPORT_FILE: &str = "report.html";
/// The folder of the report's animations.
pub const GIF_FOLDER: &str = "gifs";
/// `DIR/timings.csv`: where the time went, the table the run prints at its end.
pub const TIMINGS_FILE: &str = "timings.csv";
/// `DIR/timings.json`: the same, and each algorithm's own, the run and the report, for
/// scripts (`--verbose` prints the algorithms').
pub const TIMINGS_JSON: &str = "timings.json";

pub const EXPERT_FILE: &str = "expert.csv";

/// The paired comparisons with supervised learning.
pub const PAIRED_FILE: &str = "paired.csv";

/// A file-name-safe form of an algorithm's name (`smile:0.1` -> `smile-0.1`).
pub fn file_stem(algo: &str) -> String {
    algo.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect()
}

/// `out/policy-ALGO.json`: where a run keeps an algorithm's returned policy.
pub fn policy_path(out: &Path, algo: &str) -> PathBuf {
    out.join(format!("policy-{}.json", file_stem(algo)))
}

/// Reads the configuration a run left in `dir`, for `--resume`.
pub fn saved_config(dir: &Path) -> Result<(PathBuf, String)> {
    let path = dir.join(CONFIG_FILE);
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "cannot resume from {}: no readable {CONFIG_FILE} (was it written by this command?)",
            dir.display()
        )
    })?;
    Ok((path, text))
}

/// Creates `dir` (and its parents) for a command's outputs.
pub fn create_out_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the output folder {}", dir.display()))
}

/// Whether a file name matches a pattern of [`claim_out_dir`]: a name, or `prefix*suffix`.
fn matches(name: &str, pattern: &str) -> bool {
    match pattern.split_once('*') {
        Some((prefix, suffix)) => {
            name.len() >= prefix.len() + suffix.len()
                && name.starts_with(prefix)
                && name.ends_with(suffix)
        }
        None => name == pattern,
    }
}

/// Makes `dir` the output folder of a fresh run, so that no file of an earlier run stays
/// beside the new ones: a missing or empty folder is created; a folder with anything in it is
/// refused (`again` says how to go on with the run there) unless `overwrite`, which removes
/// what the lab writes there (`ours`: names or `prefix*suffix` patterns) and keeps the rest.
pub fn claim_out_dir(dir: &Path, ours: &[&str], overwrite: bool, again: &str) -> Result<()> {
    claim_out_dir_with(dir, ours, overwrite, again, "--overwrite")
}

/// [`claim_out_dir`], its message naming `flag` as the way to overwrite (a library caller's
/// own: Python's `overwrite=True`).
pub fn claim_out_dir_with(
    dir: &Path,
    ours: &[&str],
    overwrite: bool,
    again: &str,
    flag: &str,
) -> Result<()> {
    let entries: Vec<std::fs::DirEntry> = match std::fs::read_dir(dir) {
        Ok(entries) => entries
            .collect::<std::io::Result<_>>()
            .with_context(|| format!("cannot read {}", dir.display()))?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", dir.display())),
    };
    if !entries.is_empty() && !overwrite {
        let mut names: Vec<String> = entries
            .iter()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        let shown = names.iter().take(3).cloned().collect::<Vec<_>>().join(", ");
        let more = if names.len() > 3 { ", ..." } else { "" };
        anyhow::bail!(
            "{} is not empty ({shown}{more}): {again}, or give {flag} to replace what the lab \
             wrote there",
            dir.display()
        );
    }
    remove_ours(entries, ours)?;
    create_out_dir(dir)
}

/// Removes the entries whose names match `ours` (names or `prefix*suffix` patterns).
fn remove_ours(entries: Vec<std::fs::DirEntry>, ours: &[&str]) -> Result<()> {
    for entry in entries {
        let name = entry.file_name().to_string_lossy().into_owned();
        if !ours.iter().any(|p| matches(&name, p)) {
            continue;
        }
        let path = entry.path();
        let removed = if path.is_dir() {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
        removed.with_context(|| format!("cannot remove {}", path.display()))?;
    }
    Ok(())
}

/// Removes what writes cut short left in `dir` (`*.partial`, `*.partial.png`), if it exists.
pub fn remove_partials(dir: &Path) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    let entries = entries
        .collect::<std::io::Result<_>>()
        .with_context(|| format!("cannot read {}", dir.display()))?;
    remove_ours(entries, &["*.partial", "*.partial.png"])
}

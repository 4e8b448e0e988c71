//! An experiment's checkpoints: where each finished part's files are, the sealed records
//! that say they are whole, and reading them back on resume.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use learners::model_file;

use crate::results::{Finished, ResultRow};
use crate::run_folder::{file_stem, policy_path, EXPERT_FILE};

use super::*;

pub(super) fn checkpoint_path(out: &Path, algo: &str) -> PathBuf {
    out.join("checkpoints")
        .join(format!("{}.csv", file_stem(algo)))
}

/// How the file that records a finished part's settings ends.
pub(super) const SETTINGS_SUFFIX: &str = ".settings.toml";

/// `checkpoints/<name>.settings.toml`: the configuration a finished part was made with.
pub(super) fn settings_path(out: &Path, name: &str) -> PathBuf {
    out.join("checkpoints")
        .join(format!("{}{SETTINGS_SUFFIX}", file_stem(name)))
}

/// `checkpoints/expert.record`: the sealed record of the expert's reference
/// ([`write_record`]).
pub(super) fn expert_record_path(out: &Path) -> PathBuf {
    out.join("checkpoints").join("expert.record")
}

/// The files of the expert's reference, relative to the run folder `out`.
pub(super) fn expert_files(out: &Path) -> Vec<String> {
    let settings = settings_path(out, "expert");
    let settings = settings.strip_prefix(out).expect("inside the run folder");
    vec![
        settings.to_string_lossy().into_owned(),
        EXPERT_FILE.to_string(),
    ]
}

/// The head of the expert's record.
pub(super) const EXPERT_HEAD: &str = "expert";

/// Writes `checkpoints/expert.record`, last of the expert's reference ([`write_record`]).
pub(super) fn write_expert_record(out: &Path) -> Result<()> {
    write_record(
        out,
        &expert_record_path(out),
        EXPERT_HEAD,
        &expert_files(out),
    )
}

/// Checks that the expert's reference in `out` is the one its record recorded
/// ([`check_record`]), the expert's record and not another's.
pub(super) fn check_expert_whole(out: &Path) -> Result<()> {
    let record = expert_record_path(out);
    if check_record(out, &record, &expert_files(out))? != EXPERT_HEAD {
        bail!("{}: line 1: not the expert's record", record.display());
    }
    Ok(())
}

/// A checkpoint's companion file: `checkpoints/<algo>.<what>.csv`.
pub(super) fn companion(checkpoint: &Path, what: &str) -> PathBuf {
    checkpoint.with_extension(format!("{what}.csv"))
}

pub(super) fn read_rows<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Vec<T>> {
    let mut reader =
        csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut rows = Vec::new();
    for (k, row) in reader.deserialize().enumerate() {
        rows.push(row.with_context(|| format!("{}: line {}", path.display(), k + 2))?);
    }
    Ok(rows)
}

/// The returned policy's metric on each test episode of `algo` in the run folder `out`, if
/// the run kept them.
pub fn read_test_values(out: &Path, algo: &str) -> Result<Option<Vec<f64>>> {
    let path = companion(&checkpoint_path(out, algo), "episodes");
    if !path.exists() {
        return Ok(None);
    }
    Ok(Some(
        read_rows::<EpisodeValue>(&path)?
            .into_iter()
            .map(|e| e.value)
            .collect(),
    ))
}

/// Checks that the part `name` (an algorithm, or `expert`) of the run in `out` was made with
/// `settings` (a configuration as [`crate::config::write`] writes it): a sweep's cell folder
/// moved or replaced by hand holds another cell's run.
pub fn check_made_with(out: &Path, name: &str, settings: &str) -> Result<()> {
    let path = settings_path(out, name);
    let recorded = imitation::files::read_text_bounded(&path, imitation::files::MAX_INPUT_BYTES)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    if recorded != settings {
        bail!(
            "{}: {name} was made with other settings than its cell's in the plan (was the \
             folder moved or replaced?)",
            path.display()
        );
    }
    Ok(())
}

/// A finished algorithm's rows in the run folder `out`, and the row of the iteration it returns.
pub fn read_returned(out: &Path, algo: &str) -> Result<(Vec<ResultRow>, ResultRow)> {
    let (rows, iteration) = check_whole(out, algo)?;
    let returned = rows
        .iter()
        .find(|r| r.iteration == iteration)
        .expect("check_whole checks it is there")
        .clone();
    Ok((rows, returned))
}

pub(super) fn read_checkpoint(path: &Path) -> Result<Vec<ResultRow>> {
    let rows = read_rows(path)?;
    if rows.is_empty() {
        bail!("{}: no rows", path.display());
    }
    Ok(rows)
}

/// An algorithm finished before in the run folder `out`, read back from its checkpoint and
/// policy.
pub(super) fn kept(out: &Path, name: &str, checkpoint: &Path, policy: &Path) -> Result<Finished> {
    let (rows, selected_iteration) = check_whole(out, name)?;
    let selected = model_file::load_policy(policy)?;
    if selected.algorithm != name {
        bail!(
            "{}: holds a policy of {}, not {name}",
            policy.display(),
            selected.algorithm
        );
    }
    // The record holds the test episodes' file, so it is there.
    let test_values = read_rows::<EpisodeValue>(&companion(checkpoint, "episodes"))?
        .into_iter()
        .map(|e| e.value)
        .collect();
    Ok(Finished {
        algo: name.to_string(),
        rows,
        outcomes: read_rows(&companion(checkpoint, "outcomes"))?,
        disagreement: read_rows(&companion(checkpoint, "disagreement"))?,
        time: None,
        selected_iteration,
        test_values,
    })
}

pub(super) fn selected_path(checkpoint: &Path) -> PathBuf {
    checkpoint.with_extension("selected")
}

/// The files of `algo`'s checkpoint in the run folder `out`, as paths relative to it: the
/// policy, the rows and their companions.
pub(super) fn checkpoint_files(out: &Path, algo: &str) -> Vec<String> {
    let checkpoint = checkpoint_path(out, algo);
    let files = [
        settings_path(out, algo),
        policy_path(out, algo),
        companion(&checkpoint, "episodes"),
        companion(&checkpoint, "outcomes"),
        companion(&checkpoint, "disagreement"),
        checkpoint,
    ];
    files
        .iter()
        .map(|f| {
            f.strip_prefix(out)
                .expect("inside the run folder")
                .to_string_lossy()
                .into_owned()
        })
        .collect()
}

/// Writes `checkpoints/<algo>.selected`, last of a checkpoint's files: the returned
/// iteration, then every other file of the checkpoint with its size and fingerprint
/// ([`write_record`]), so that a resume can tell a whole checkpoint from one cut short or
/// edited ([`check_whole`]).
pub(super) fn write_selected(out: &Path, algo: &str, iteration: u32) -> Result<()> {
    let path = selected_path(&checkpoint_path(out, algo));
    write_record(
        out,
        &path,
        &iteration.to_string(),
        &checkpoint_files(out, algo),
    )
}

/// Checks that every file of `algo`'s checkpoint in `out` is the one its `.selected` file
/// recorded ([`check_record`]); returns the checkpoint's rows and the iteration it returns.
pub fn check_whole(out: &Path, algo: &str) -> Result<(Vec<ResultRow>, u32)> {
    let checkpoint = checkpoint_path(out, algo);
    let selected = selected_path(&checkpoint);
    let head = check_record(out, &selected, &checkpoint_files(out, algo))?;
    let rows = read_checkpoint(&checkpoint)?;
    let iteration: u32 = head
        .parse()
        .with_context(|| format!("{}: line 1: not an iteration number", selected.display()))?;
    if !rows.iter().any(|r| r.iteration == iteration) {
        bail!(
            "{}: iteration {iteration} is not in the checkpoint",
            selected.display()
        );
    }
    Ok((rows, iteration))
}

/// How a record's last line starts: the fingerprint of the lines above it.
pub(super) const RECORD_SEAL: &str = "whole ";

/// Writes the record `path` of a finished part of the run in `out`: `head` (what it holds, as
/// the part's readers want it), then each of `files` (relative to `out`) with its size in bytes
/// and its [`imitation::files::content_hash`], then a seal, the fingerprint of all of that, so
/// that an edit of the record itself shows too.
pub(super) fn write_record(out: &Path, path: &Path, head: &str, files: &[String]) -> Result<()> {
    let mut text = format!("{head}\n");
    for file in files {
        let at = out.join(file);
        let bytes = std::fs::read(&at).with_context(|| format!("cannot read {}", at.display()))?;
        let hash = imitation::files::content_hash(&bytes);
        text += &format!("{file} {} {hash}\n", bytes.len());
    }
    text += &format!(
        "{RECORD_SEAL}{}\n",
        imitation::files::content_hash(text.as_bytes())
    );
    imitation::files::write_atomically(path, text.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Checks the record `path` ([`write_record`]): sealed, listing each of `files` once, each
/// with the size and content it records. Returns the record's head.
pub(super) fn check_record(out: &Path, path: &Path, files: &[String]) -> Result<String> {
    let limit = imitation::files::MAX_INPUT_BYTES;
    let text = imitation::files::read_text_bounded(path, limit)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    // The seal is the last line, exactly as written: nothing after it, not even a space.
    let body_end = text
        .strip_suffix('\n')
        .and_then(|t| t.rfind('\n'))
        .map_or(0, |k| k + 1);
    let (body, seal) = text.split_at(body_end);
    let hash = imitation::files::content_hash(body.as_bytes());
    if seal != format!("{RECORD_SEAL}{hash}\n") {
        bail!(
            "{}: not sealed as this version writes it (cut short, edited, or written by an \
             older version)",
            path.display()
        );
    }
    let mut lines = body.lines();
    let head = lines.next().unwrap_or("").to_string();
    let mut listed: Vec<&str> = Vec::new();
    for (k, line) in lines.enumerate() {
        let at = || format!("{}: line {}", path.display(), k + 2);
        let fields: Vec<&str> = line.split(' ').collect();
        let [file, size, hash] = fields[..] else {
            bail!("{}: not `file size hash`", at());
        };
        if !files.iter().any(|f| f == file) || listed.contains(&file) {
            bail!(
                "{}: `{file}` is not one of the files it records, once",
                at()
            );
        }
        listed.push(file);
        let size: usize = size
            .parse()
            .with_context(|| format!("{}: `{size}` is not a size", at()))?;
        let file_path = out.join(file);
        let bytes = imitation::files::read_bounded(&file_path, limit)
            .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", file_path.display()))?;
        if bytes.len() != size {
            bail!(
                "{}: {} bytes where {} recorded {size} (cut short or edited)",
                file_path.display(),
                bytes.len(),
                path.display()
            );
        }
        if imitation::files::content_hash(&bytes) != hash {
            bail!(
                "{}: not the content {} recorded (edited since)",
                file_path.display(),
                path.display()
            );
        }
    }
    if let Some(missing) = files.iter().find(|f| !listed.contains(&f.as_str())) {
        bail!("{}: does not record `{missing}`", path.display());
    }
    Ok(head)
}

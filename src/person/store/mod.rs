//! The person's labels on disk, `DIR/person/labels-NNNNN.csv`: one row a label (or an undo)
//! as it arrives, with its frame (split, iteration, episode, step, the state's fingerprint),
//! what the machine expert answered there and the time. The rows are a log: the last row of
//! a state at a place is its label there (an empty label: withdrawn). A label is kept for the
//! state *and* where it was asked, so that a person who drives the same lap in two iterations
//! drives it twice (their laps may differ), while the same state at the same place (the first
//! iteration every algorithm shares, a resumed run's replay) is asked once. Files of [`CHUNK`] rows each, the last
//! one rewritten whole (atomically) at every row, so that a kill loses nothing written and
//! a write costs at most a chunk. Each row carries a checksum of the log up to it, and
//! `log.toml` the log's length and last checksum: a row edited since, a file removed (the
//! last one too) or cut is refused on resume, by file and line.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use imitation::{Action, Query};
use serde::{Deserialize, Serialize};

use super::api::{mode_name, split_name, split_rank, ActionKind};

/// Rows a labels file holds.
pub const CHUNK: usize = 256;

/// One label (or undo) as kept.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Row {
    /// Its place in the log, from 0.
    pub n: u64,
    /// The algorithm the run trained when the label was asked for (a frame it shares with
    /// a later one, such as the first iteration, is asked once, by the first).
    pub algorithm: String,
    /// The episode's split (`train`, `validation`, `test`; `report` for the report's
    /// animation, asked outside the roll-outs).
    pub split: String,
    /// Training iteration (0 outside training).
    pub iteration: u32,
    /// The episode's index in its split.
    pub episode: Option<u64>,
    /// The decision within the episode.
    pub step: Option<u32>,
    /// `drive` (the person's action was played) or `label` (the learner's state).
    pub mode: String,
    /// The state's fingerprint, 16 hex digits.
    pub state: String,
    /// The person's action (steering, or buttons as 0/1 for left, right, jump, speed);
    /// empty: the label was withdrawn.
    pub label: String,
    /// What the machine expert answers there.
    pub expert: String,
    /// When, in seconds since 1970 (UTC).
    pub time: f64,
    /// A checksum of this row and every row before it (16 hex digits; [`Row::chained`]):
    /// a row edited since, or one taken out, breaks the chain from there on. Empty in logs
    /// from before it.
    #[serde(default)]
    pub chain: String,
}

impl Row {
    /// A row for the state `key` at `query`, written now.
    pub fn new(
        n: u64,
        algorithm: &str,
        query: Option<Query>,
        drives: bool,
        key: u64,
        label: String,
        expert: String,
    ) -> Row {
        let time = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0.0, |d| (d.as_millis() as f64) / 1e3);
        Row {
            n,
            algorithm: algorithm.to_string(),
            split: query
                .map_or("report", |q| split_name(q.episode.split))
                .to_string(),
            iteration: query.map_or(0, |q| q.episode.iteration),
            episode: query.map(|q| q.episode.index),
            step: query.map(|q| q.step),
            mode: mode_name(drives).to_string(),
            state: format!("{key:016x}"),
            label,
            expert,
            time,
            chain: String::new(),
        }
    }

    /// The chain this row carries after the row whose chain is `before` (empty for the
    /// first): a checksum of that and every field but its own chain.
    pub fn chained(&self, before: &str) -> String {
        let text = format!(
            "{before}|{}|{}|{}|{}|{:?}|{:?}|{}|{}|{}|{}|{}",
            self.n,
            self.algorithm,
            self.split,
            self.iteration,
            self.episode,
            self.step,
            self.mode,
            self.state,
            self.label,
            self.expert,
            self.time
        );
        imitation::files::content_hash(text.as_bytes())
    }
}

/// `DIR/person/log.toml`: the rows the log holds and the last one's chain, written after
/// every row, so that a labels file removed (the last one too) or cut is told on resume.
pub const LOG_FILE: &str = "log.toml";

/// What [`LOG_FILE`] holds.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LogEnd {
    /// Rows in the log.
    rows: u64,
    /// The last row's chain.
    chain: String,
}

/// Where a label belongs: a state, and the place in the run it was asked at (split,
/// iteration, episode, step; `None` outside the roll-outs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// The state's fingerprint.
    pub state: u64,
    /// Where.
    pub at: Option<(u8, u32, u64, u32)>,
}

impl Key {
    /// The key of `state` asked at `query`.
    pub fn new(state: u64, query: Option<Query>) -> Key {
        Key {
            state,
            at: query.map(|q| {
                let split = split_rank(split_name(q.episode.split)).expect("a split's name");
                (split, q.episode.iteration, q.episode.index, q.step)
            }),
        }
    }

    /// The key a row was kept under, if the row's place reads back.
    fn of_row(row: &Row, state: u64) -> Result<Key, String> {
        let split = match row.split.as_str() {
            "report" => return Ok(Key { state, at: None }),
            name => split_rank(name).ok_or_else(|| {
                format!("field split is `{name}`, not train, validation, test or report")
            })?,
        };
        match (row.episode, row.step) {
            (Some(episode), Some(step)) => Ok(Key {
                state,
                at: Some((split, row.iteration, episode, step)),
            }),
            _ => Err("fields episode and step are empty in a row of a roll-out".into()),
        }
    }
}

/// The labels kept in a run's `person` folder.
pub struct Store {
    dir: PathBuf,
    kind: ActionKind,
    rows: Vec<Row>,
    /// Each label in force (withdrawn ones left out), from the last row of its key.
    labels: HashMap<Key, Action>,
    /// The last label given to each state, wherever it was asked: what a state asked outside
    /// the roll-outs (the report's animation of a test episode the person drove) is answered
    /// with.
    by_state: HashMap<u64, Action>,
}

impl Store {
    /// The labels in `dir` (created if missing), checked row by row.
    pub fn open(dir: &Path, kind: ActionKind) -> Result<Store> {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let mut store = Store {
            dir: dir.to_path_buf(),
            kind,
            rows: Vec::new(),
            labels: HashMap::new(),
            by_state: HashMap::new(),
        };
        let files = std::fs::read_dir(dir)
            .with_context(|| format!("cannot read {}", dir.display()))?
            .filter_map(|e| e.ok())
            .filter(|e| {
                let name = e.file_name().to_string_lossy().into_owned();
                name.starts_with("labels-") && name.ends_with(".csv")
            })
            .count();
        for chunk in 0..files {
            let path = store.chunk_path(chunk);
            if !path.exists() {
                bail!(
                    "{} holds {files} labels files but not {}: they are the log's parts in \
                     order, and one is missing",
                    dir.display(),
                    path.display()
                );
            }
            store.read_chunk(&path, chunk)?;
        }
        store.check_log_end()?;
        Ok(store)
    }

    /// Checks the rows read against [`LOG_FILE`]: as many (or one more: a kill between a
    /// row's file and the log's end), the same last chain.
    fn check_log_end(&self) -> Result<()> {
        let path = self.dir.join(LOG_FILE);
        let chained = self.rows.iter().any(|r| !r.chain.is_empty());
        let last_file = self
            .chunk_path(self.rows.len().saturating_sub(1) / CHUNK)
            .display()
            .to_string();
        if !path.exists() {
            if chained {
                bail!(
                    "{} is missing, where {last_file} and the labels files before it need it \
                     (it says how many rows the log holds)",
                    path.display()
                );
            }
            return Ok(());
        }
        let end: LogEnd = crate::config::read(&path)?;
        let held = self.rows.len() as u64;
        let chain_at = |rows: u64| {
            rows.checked_sub(1)
                .map_or("", |k| self.rows[k as usize].chain.as_str())
        };
        let follows = (end.rows == held || end.rows + 1 == held) && chain_at(end.rows) == end.chain;
        if !follows {
            bail!(
                "{}: the log holds {} rows ending in chain `{}`; the labels files (the last, \
                 {last_file}) hold {held}{}: a labels file was removed, cut or edited since",
                path.display(),
                end.rows,
                end.chain,
                match held.checked_sub(1) {
                    Some(k) if held >= end.rows =>
                        format!(", row {k}'s chain `{}`", chain_at(held)),
                    _ => String::new(),
                }
            );
        }
        Ok(())
    }

    /// Writes [`LOG_FILE`] for the rows kept.
    fn write_log_end(&self) -> Result<()> {
        let end = LogEnd {
            rows: self.rows.len() as u64,
            chain: self.rows.last().map_or(String::new(), |r| r.chain.clone()),
        };
        let path = self.dir.join(LOG_FILE);
        imitation::files::write_atomically(&path, crate::config::write(&end).as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))
    }

    fn chunk_path(&self, chunk: usize) -> PathBuf {
        self.dir.join(format!("labels-{chunk:05}.csv"))
    }

    fn read_chunk(&mut self, path: &Path, chunk: usize) -> Result<()> {
        let text = imitation::files::read_text_bounded(path, imitation::files::MAX_INPUT_BYTES)
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let mut read = 0;
        for (k, record) in reader.deserialize::<Row>().enumerate() {
            let line = k + 2;
            let row = record.map_err(|e| {
                anyhow::anyhow!("{}: line {line}: not a label row ({e})", path.display())
            })?;
            let expected = (chunk * CHUNK + k) as u64;
            if row.n != expected || k >= CHUNK {
                bail!(
                    "{}: line {line}: field n is {}, where the log's row {expected} belongs \
                     ({CHUNK} rows a file, in order)",
                    path.display(),
                    row.n
                );
            }
            let key = u64::from_str_radix(&row.state, 16).map_err(|_| {
                anyhow::anyhow!(
                    "{}: line {line}: field state is `{}`, not 16 hex digits",
                    path.display(),
                    row.state
                )
            })?;
            let key = Key::of_row(&row, key)
                .map_err(|e| anyhow::anyhow!("{}: line {line}: {e}", path.display()))?;
            let action = if row.label.is_empty() {
                None
            } else {
                Some(self.kind.parse_text(&row.label).map_err(|e| {
                    anyhow::anyhow!("{}: line {line}: field label: {e}", path.display())
                })?)
            };
            let before = self.rows.last().map_or("", |r| r.chain.as_str());
            if !row.chain.is_empty() || !before.is_empty() {
                let expected = row.chained(before);
                if row.chain != expected {
                    bail!(
                        "{}: line {line}: field chain is `{}`, where the row as it reads and \
                         the rows before it give `{expected}`: the row (or one before it) \
                         was edited since it was written",
                        path.display(),
                        row.chain
                    );
                }
            }
            self.keep(key, action);
            self.rows.push(row);
            read += 1;
        }
        // Only the last file may be short: a short one before it means a file is missing.
        if read < CHUNK && self.chunk_path(chunk + 1).exists() {
            bail!(
                "{}: {read} rows where {CHUNK} belong, and {} follows it: a labels file was \
                 cut or removed",
                path.display(),
                self.chunk_path(chunk + 1).display()
            );
        }
        Ok(())
    }

    /// The label in force for `key`, if it has one (for a state asked outside the
    /// roll-outs, the last one given to the state anywhere).
    pub fn label(&self, key: Key) -> Option<Action> {
        match (self.labels.get(&key), key.at) {
            (Some(&label), _) => Some(label),
            (None, Some(_)) => None,
            (None, None) => self.by_state.get(&key.state).copied(),
        }
    }

    fn keep(&mut self, key: Key, action: Option<Action>) {
        match action {
            Some(a) => {
                self.labels.insert(key, a);
                self.by_state.insert(key.state, a);
            }
            None => {
                self.labels.remove(&key);
                // The state may still have a label elsewhere in the run.
                match self.labels.iter().find(|(k, _)| k.state == key.state) {
                    Some((_, &a)) => self.by_state.insert(key.state, a),
                    None => self.by_state.remove(&key.state),
                };
            }
        }
    }

    /// Rows in the log.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether the log is empty.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// States with a label.
    pub fn labelled(&self) -> usize {
        self.labels.len()
    }

    /// The kind of action the labels are.
    pub fn kind(&self) -> ActionKind {
        self.kind
    }

    /// Every row, in order.
    pub fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// Appends `row`, the label (or withdrawal) of `key`, and writes its file; on failure
    /// the row is not kept.
    pub fn record(&mut self, key: Key, row: Row) -> Result<()> {
        let action = if row.label.is_empty() {
            None
        } else {
            Some(
                self.kind
                    .parse_text(&row.label)
                    .map_err(anyhow::Error::msg)?,
            )
        };
        let mut row = row;
        row.chain = row.chained(self.rows.last().map_or("", |r| r.chain.as_str()));
        self.rows.push(row);
        let chunk = (self.rows.len() - 1) / CHUNK;
        if let Err(e) = self.write_chunk(chunk).and_then(|()| self.write_log_end()) {
            self.rows.pop();
            return Err(e);
        }
        self.keep(key, action);
        Ok(())
    }

    fn write_chunk(&self, chunk: usize) -> Result<()> {
        let end = self.rows.len().min((chunk + 1) * CHUNK);
        let rows = &self.rows[chunk * CHUNK..end];
        crate::results::write_csv(&self.chunk_path(chunk), rows).map(|_| ())
    }
}

#[cfg(test)]
mod tests;

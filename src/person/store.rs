//! The person's labels on disk, `DIR/person/labels-NNNNN.csv`: one row a label (or an undo)
//! as it arrives, with its frame (split, iteration, episode, step, the state's fingerprint),
//! what the machine expert answered there and the time. The rows are a log: the last row of
//! a state is its label (an empty label: withdrawn). Files of [`CHUNK`] rows each, the last
//! one rewritten whole (atomically) at every row, so that a kill loses nothing written and
//! a write costs at most a chunk.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use imitation::{Action, Query};
use serde::{Deserialize, Serialize};

use super::api::{split_name, ActionKind};

/// Rows a labels file holds.
pub const CHUNK: usize = 256;

/// One label (or undo) as kept.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Row {
    /// Its place in the log, from 0.
    pub n: u64,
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
}

impl Row {
    /// A row for the state `key` at `query`, written now.
    pub fn new(
        n: u64,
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
            split: query
                .map_or("report", |q| split_name(q.episode.split))
                .to_string(),
            iteration: query.map_or(0, |q| q.episode.iteration),
            episode: query.map(|q| q.episode.index),
            step: query.map(|q| q.step),
            mode: if drives { "drive" } else { "label" }.to_string(),
            state: format!("{key:016x}"),
            label,
            expert,
            time,
        }
    }
}

/// The labels kept in a run's `person` folder.
pub struct Store {
    dir: PathBuf,
    kind: ActionKind,
    rows: Vec<Row>,
    /// Each state's label (withdrawn ones left out), from the last row of the state.
    labels: HashMap<u64, Action>,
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
        };
        for chunk in 0.. {
            let path = store.chunk_path(chunk);
            if !path.exists() {
                break;
            }
            store.read_chunk(&path, chunk)?;
        }
        Ok(store)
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
            if row.label.is_empty() {
                self.labels.remove(&key);
            } else {
                let action = self.kind.parse_text(&row.label).map_err(|e| {
                    anyhow::anyhow!("{}: line {line}: field label: {e}", path.display())
                })?;
                self.labels.insert(key, action);
            }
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

    /// The label of the state `key`, if it has one.
    pub fn label(&self, key: u64) -> Option<Action> {
        self.labels.get(&key).copied()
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

    /// Appends `row` and writes its file; on failure the row is not kept.
    pub fn record(&mut self, row: Row) -> Result<()> {
        let key = u64::from_str_radix(&row.state, 16).expect("a row made by Row::new");
        let action = if row.label.is_empty() {
            None
        } else {
            Some(
                self.kind
                    .parse_text(&row.label)
                    .map_err(anyhow::Error::msg)?,
            )
        };
        self.rows.push(row);
        let chunk = (self.rows.len() - 1) / CHUNK;
        if let Err(e) = self.write_chunk(chunk) {
            self.rows.pop();
            return Err(e);
        }
        match action {
            Some(a) => self.labels.insert(key, a),
            None => self.labels.remove(&key),
        };
        Ok(())
    }

    fn write_chunk(&self, chunk: usize) -> Result<()> {
        let end = self.rows.len().min((chunk + 1) * CHUNK);
        let rows = &self.rows[chunk * CHUNK..end];
        crate::results::write_csv(&self.chunk_path(chunk), rows).map(|_| ())
    }
}

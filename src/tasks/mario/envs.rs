//! The `mario` task's games built from its settings: generated stages, one level file, or a
//! folder of them split into training, validation and test files.

use std::path::PathBuf;

use anyhow::Result;
use platformer::framework::{FrameworkEnv, Map, Maps};



use super::physics;
use super::settings::*;
/// The Rapier game for `c`: generated stages, one stage file or a split folder of them, each
/// lasting `time_limit`.
pub(super) fn rapier_env(c: &MarioConfig) -> Result<platformer::rapier::RapierEnv> {
    use platformer::rapier::{RapierEnv, RapierStages, Stage};
    use std::sync::Arc;
    let stages = match &c.level {
        None if c.levels.is_some() => {
            let split = checked_split(c)?;
            let read = |files: &[PathBuf]| -> Result<Vec<Arc<Stage>>> {
                files
                    .iter()
                    .map(|path| Ok(Arc::new(Stage::load(path)?)))
                    .collect()
            };
            RapierStages::Files {
                train: read(&split.train)?,
                validation: read(&split.validation)?,
                test: read(&split.test)?,
            }
        }
        Some(path) => {
            let bytes = imitation::files::read_pinned(path, c.level_hash.as_deref())
                .map_err(anyhow::Error::msg)?;
            let text = String::from_utf8_lossy(&bytes);
            RapierStages::Fixed(Arc::new(Stage::parse(&text, &path.display().to_string())?))
        }
        None => RapierStages::Generated {
            difficulty: c.difficulty,
        },
    };
    Ok(RapierEnv {
        stages,
        physics: physics(c),
        start_power: rapier_power(c.start_power),
        time_limit: Some(c.time_limit),
    })
}

/// The framework's game for `c`: generated stages, one level file or a split folder of them.
pub(super) fn framework_env(c: &MarioConfig) -> Result<FrameworkEnv> {
    use std::sync::Arc;
    let maps = match &c.level {
        None if c.levels.is_some() => {
            let split = checked_split(c)?;
            let read = |files: &[PathBuf]| -> Result<Vec<Arc<Map>>> {
                files
                    .iter()
                    .map(|path| Ok(Arc::new(Map::load(path, c.level_format.format())?)))
                    .collect()
            };
            Maps::Files {
                train: read(&split.train)?,
                validation: read(&split.validation)?,
                test: read(&split.test)?,
            }
        }
        Some(path) => {
            let bytes = imitation::files::read_pinned(path, c.level_hash.as_deref())
                .map_err(anyhow::Error::msg)?;
            let text = String::from_utf8_lossy(&bytes);
            let name = path.display().to_string();
            Maps::Fixed(Arc::new(Map::parse_as(
                &text,
                &name,
                c.level_format.format(),
            )?))
        }
        None => Maps::Generated {
            difficulty: c.difficulty,
            generator: c.generator,
        },
    };
    Ok(FrameworkEnv {
        maps,
        seconds: c.time_limit as i32,
        start_power: c.start_power.rank(),
    })
}

/// The fewest level files `--levels` splits: 2 to test, 1 to validate, 1 to train on.
pub const MIN_LEVEL_FILES: usize = 4;

/// Splits the level files of `c.levels` by a shuffle seeded by `c.seed` (the rule below), by
/// real paths, with the fingerprint of their contents.
pub(super) fn split_levels(c: &MarioConfig) -> Result<LevelSplit> {
    use rand::seq::SliceRandom;
    let dir = c.levels.as_ref().expect("called for a folder of levels");
    let mut files: Vec<PathBuf> = crate::tasks::stages::level_files_under(dir)?
        .into_iter()
        .map(|p| p.canonicalize().unwrap_or(p))
        .collect();
    // The rule (docs/marioai-levels.md): a fifth of the files are the test split, at least 2
    // (a 95% interval needs two episodes), a fifth the validation split, at least 1, the rest
    // training; each test file is played once, at most `eval_stages` of them.
    if files.len() < MIN_LEVEL_FILES {
        anyhow::bail!(
            "{}: {} level files, and a split needs {MIN_LEVEL_FILES} at least (2 test files for \
             a 95% interval, 1 validation file, 1 training file)",
            dir.display(),
            files.len()
        );
    }
    files.shuffle(&mut imitation::seed::rng(
        c.seed,
        &[imitation::seed::salt::LEVEL_SPLIT],
    ));
    let test = files.split_off(files.len() - (files.len() / 5).max(2));
    let validation = files.split_off(files.len() - (files.len() / 5).max(1));
    let mut split = LevelSplit {
        train: files,
        validation,
        test,
        hash: String::new(),
    };
    split.hash = files_hash(&split)?;
    Ok(split)
}

/// The split of `c`'s folder of level files: the one its configuration recorded, or a new
/// one; refused if a file has changed since it was recorded, or if one file (by real path)
/// is in two places of it.
pub(super) fn checked_split(c: &MarioConfig) -> Result<LevelSplit> {
    // The folder's split now; a recorded one must be it, file for file and byte for byte.
    let derived = split_levels(c)?;
    let split = c.level_split.as_ref().unwrap_or(&derived);
    let mut seen = std::collections::HashMap::new();
    for (part, files) in [
        ("train", &split.train),
        ("validation", &split.validation),
        ("test", &split.test),
    ] {
        for path in files {
            let real = path.canonicalize().unwrap_or_else(|_| path.clone());
            if let Some(other) = seen.insert(real.clone(), part) {
                anyhow::bail!(
                    "level_split: {} is in {other} and in {part} (the splits must not share a \
                     file); start a new run",
                    real.display()
                );
            }
        }
    }
    if c.level_split.is_some()
        && (&derived.train, &derived.validation, &derived.test)
            != (&split.train, &split.validation, &split.test)
    {
        anyhow::bail!(
            "level_split: not the split of `levels` ({}) with `seed` {}: the folder, its \
                 files or the seed changed since the run started, or the split was edited; \
                 start a new run",
            c.levels
                .as_deref()
                .unwrap_or(std::path::Path::new(""))
                .display(),
            c.seed
        );
    }
    // Same files, so the derived fingerprint is theirs as they are now.
    if derived.hash != split.hash {
        anyhow::bail!(
            "a level file of the split recorded in the configuration has changed \
             since the run started (level_split.hash); start a new run"
        );
    }
    Ok(split.clone())
}

/// A fingerprint of the contents of a split's files, in order.
pub(super) fn files_hash(split: &LevelSplit) -> Result<String> {
    let mut all = Vec::new();
    for path in split
        .train
        .iter()
        .chain(&split.validation)
        .chain(&split.test)
    {
        let bytes = imitation::files::read_bounded(path, platformer::level::MAX_LEVEL_BYTES)
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        all.extend_from_slice(imitation::files::content_hash(&bytes).as_bytes());
    }
    Ok(imitation::files::content_hash(&all))
}


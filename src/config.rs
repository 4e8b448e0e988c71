//! Experiment configurations as TOML files: read with errors that name the file, line and
//! field; written back resolved (every field, defaults included) into the output folder.

use std::path::Path;

use anyhow::{Context, Result};
use serde::de::DeserializeOwned;
use serde::Serialize;

/// Reads a configuration file; unknown fields and wrong types are errors naming the line.
pub fn read<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the configuration {}", path.display()))?;
    parse(&text, &path.display().to_string())
}

pub fn parse<T: DeserializeOwned>(text: &str, source: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| {
        let at = e
            .span()
            .map(|span| {
                let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
                format!(":{line}")
            })
            .unwrap_or_default();
        anyhow::anyhow!("{source}{at}: {}", e.message())
    })
}

/// The configuration as TOML, every field written.
pub fn write<T: Serialize>(value: &T) -> String {
    toml::to_string(value).expect("configurations are plain tables of numbers and strings")
}

/// An error for a field outside its range, naming where the value came from.
pub fn out_of_range(source: &str, field: &str, expected: &str, found: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("{source}: field `{field}` must be {expected}, found {found}")
}

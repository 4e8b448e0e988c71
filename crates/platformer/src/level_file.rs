//! Level files in either format: which one a text is in, and reading it into a [`Level`] (the
//! lab's format by [`Level::parse`], the Mario AI Framework's by [`crate::marioai::parse`]). The one
//! place that knows both, so that neither parser imports the other.

use crate::level::{read_text, Level, LevelError, HEADER, LAB_PREFIX, MAX_LEVEL_BYTES};

/// Which format a level file is written in (named `lab` and `marioai` on a command line and
/// in a configuration file).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "settings",
    derive(clap::ValueEnum, serde::Serialize, serde::Deserialize),
    serde(rename_all = "lowercase")
)]
pub enum LevelFormat {
    /// The lab's own (`dagger-lab level 1`, see `levels/README.md`).
    Lab,
    /// The Mario AI Framework's text grid (rows top to bottom, `M` start, `F` exit, enemies as
    /// its letters).
    #[cfg_attr(feature = "settings", value(name = "marioai"))]
    MarioAi,
}

/// How to read a level file: in the format its content shows ([`LevelFormat::detect`]), or in
/// a given one (named `auto`, `lab`, `marioai`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "settings",
    derive(clap::ValueEnum, serde::Serialize, serde::Deserialize),
    serde(rename_all = "lowercase")
)]
pub enum ReadFormat {
    /// Detected from the content: the lab's starts with `dagger-lab level 1`.
    #[default]
    Auto,
    /// The lab's own (levels/README.md).
    Lab,
    /// The Mario AI Framework's.
    #[cfg_attr(feature = "settings", value(name = "marioai"))]
    MarioAi,
}

impl ReadFormat {
    /// The format to read, `None` to tell it from the content.
    pub fn format(self) -> Option<LevelFormat> {
        match self {
            ReadFormat::Auto => None,
            ReadFormat::Lab => Some(LevelFormat::Lab),
            ReadFormat::MarioAi => Some(LevelFormat::MarioAi),
        }
    }
}

impl LevelFormat {
    /// The format of a level's text: the lab's starts with its header line (any line that
    /// starts `dagger-lab`, so that another version's or another game's header is refused by
    /// name rather than read as a grid), anything else is read as the framework's.
    pub fn detect(text: &str) -> LevelFormat {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let first = text.lines().next().map(str::trim);
        if first.is_some_and(|l| l == HEADER || l.starts_with(LAB_PREFIX)) {
            LevelFormat::Lab
        } else {
            LevelFormat::MarioAi
        }
    }
}

/// Parses `text` in `format` (detected from the content when `None`); `source_name` names it
/// in errors.
pub fn parse_level(
    text: &str,
    source_name: &str,
    format: Option<LevelFormat>,
) -> Result<Level, LevelError> {
    match format.unwrap_or_else(|| LevelFormat::detect(text)) {
        LevelFormat::Lab => Level::parse(text, source_name),
        LevelFormat::MarioAi => crate::marioai::parse(text, source_name),
    }
}

/// Reads the level file at `path` in `format` (detected from the content when `None`).
pub fn load_level(
    path: &std::path::Path,
    format: Option<LevelFormat>,
) -> Result<Level, LevelError> {
    let name = path.display().to_string();
    let text = read_text(path, &name, MAX_LEVEL_BYTES)?;
    parse_level(&text, &name, format)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_format_is_told_by_the_lab_s_header() {
        let framework = format!("{}XXXXXX\nXXXXXX\n", "------\n".repeat(14));
        let framework = framework.as_str();
        assert_eq!(LevelFormat::detect(framework), LevelFormat::MarioAi);
        let level = parse_level(framework, "small", None).unwrap();
        let lab = level.to_text();
        assert_eq!(LevelFormat::detect(&lab), LevelFormat::Lab);
        assert_eq!(
            LevelFormat::detect(&format!("\u{feff}{lab}")),
            LevelFormat::Lab
        );
        assert_eq!(parse_level(&lab, "again", None).unwrap(), level);
        // Another version's header, or another game's, is named, not read as a grid.
        for (header, expected) in [
            (
                "dagger-lab level 2",
                "header `dagger-lab level 2` is not this lab's level format",
            ),
            ("dagger-lab rapier stage 1", "a stage of the Rapier game"),
        ] {
            let text = lab.replacen(HEADER, header, 1);
            assert_eq!(LevelFormat::detect(&text), LevelFormat::Lab);
            let e = parse_level(&text, "other.txt", None)
                .unwrap_err()
                .to_string();
            assert!(
                e.starts_with("other.txt:1:1: ") && e.contains(expected),
                "{e}"
            );
            assert!(e.contains(HEADER), "{e}");
        }
    }
}

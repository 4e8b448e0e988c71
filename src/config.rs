//! Experiment configurations as TOML files: read with errors that name the file, line and
//! field; written back resolved (every field, defaults included) into the output folder.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::de::DeserializeOwned;
use serde::Serialize;

/// Reads a configuration file; unknown fields and wrong types are errors naming the line.
pub fn read<T: DeserializeOwned>(path: &Path) -> Result<T> {
    read_requiring(path, &[])
}

/// Parses a configuration; an error names the line and, where the line sets a field the
/// message does not name, the field (`bad.toml:2: field `points`: invalid type ...`).
pub fn parse<T: DeserializeOwned>(text: &str, source: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| {
        let message = e.message();
        let (mut at, mut field) = (String::new(), String::new());
        if let Some(span) = e.span() {
            let start = span.start.min(text.len());
            let line = text[..start].matches('\n').count() + 1;
            at = format!(":{line}");
            let line_text = text.lines().nth(line - 1).unwrap_or_default();
            if let Some((key, _)) = line_text.split_once('=') {
                let key = key.trim();
                let bare = !key.is_empty()
                    && key
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
                if bare && !message.contains(&format!("`{key}`")) {
                    field = format!("field `{key}`: ");
                }
            }
        }
        anyhow::anyhow!("{source}{at}: {field}{message}")
    })
}

/// Reads a configuration file as [`read`] does, then refuses it for a field of `required` it
/// leaves out (see [`parse_requiring`]).
pub fn read_requiring<T: DeserializeOwned>(path: &Path, required: &[Required]) -> Result<T> {
    parse_requiring(&read_text(path)?, &path.display().to_string(), required)
}

/// A configuration file's text, bounded in bytes; the error names the file.
fn read_text(path: &Path) -> Result<String> {
    imitation::files::read_text_bounded(path, imitation::files::MAX_INPUT_BYTES)
        .map_err(anyhow::Error::msg)
        .with_context(|| format!("cannot read the configuration {}", path.display()))
}

/// A field a configuration file must set, and why: what a file without it meant, a default of
/// an older lab that no longer exists (so no default can stand in for it).
pub type Required = (&'static str, &'static str);

/// Parses a configuration as [`parse`] does, then refuses it if it leaves out a field of
/// `required` (`old.toml: field `game` is missing: ...`, with the field's reason).
pub fn parse_requiring<T: DeserializeOwned>(
    text: &str,
    source: &str,
    required: &[Required],
) -> Result<T> {
    let value = parse(text, source)?;
    if !required.is_empty() {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| anyhow::anyhow!("{source}: {}", e.message()))?;
        if let Some((field, why)) = required.iter().find(|(f, _)| !table.contains_key(*f)) {
            anyhow::bail!("{source}: field `{field}` is missing: {why}");
        }
    }
    Ok(value)
}

/// A name a setting no longer takes, and what to say instead (`ours`, the lab's old
/// platformer, removed).
pub type Retired = (&'static str, &'static str);

/// Reads a setting's value by its name (as `#[serde(rename_all = "lowercase")]` and clap's
/// `ValueEnum` name it), refusing a retired name with its message and naming the names it
/// takes otherwise: what a setting's `Deserialize` calls.
pub fn named_value<'de, D, E>(deserializer: D, retired: &[Retired]) -> Result<E, D::Error>
where
    D: serde::Deserializer<'de>,
    E: clap::ValueEnum,
{
    use serde::de::Error as _;
    let name = <String as serde::Deserialize>::deserialize(deserializer)?;
    if let Some((_, why)) = retired.iter().find(|(old, _)| *old == name) {
        return Err(D::Error::custom(format!("`{name}`: {why}")));
    }
    E::from_str(&name, false).map_err(|_| {
        let names: Vec<String> = E::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value())
            .map(|v| format!("`{}`", v.get_name()))
            .collect();
        D::Error::custom(format!(
            "unknown variant `{name}`, expected {}",
            names.join(" or ")
        ))
    })
}

/// A flag's value parser for the names of `E`, refusing a retired name with its message
/// (clap's own parser would say only that it is not one of the names).
#[derive(Clone)]
pub struct RetiringParser<E> {
    retired: &'static [Retired],
    values: std::marker::PhantomData<fn() -> E>,
}

impl<E> RetiringParser<E> {
    /// The parser of `E`'s names that refuses `retired`'s.
    pub fn new(retired: &'static [Retired]) -> Self {
        RetiringParser {
            retired,
            values: std::marker::PhantomData,
        }
    }
}

impl<E: clap::ValueEnum + Clone + Send + Sync + 'static> clap::builder::TypedValueParser
    for RetiringParser<E>
{
    type Value = E;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<E, clap::Error> {
        if let Some((old, why)) = self
            .retired
            .iter()
            .find(|(old, _)| value.to_str() == Some(*old))
        {
            let flag = arg.map_or_else(|| "the value".to_string(), |a| format!("'{a}'"));
            return Err(cmd.clone().error(
                clap::error::ErrorKind::InvalidValue,
                format!("invalid value '{old}' for {flag}: {why}"),
            ));
        }
        clap::builder::EnumValueParser::<E>::new().parse_ref(cmd, arg, value)
    }

    fn possible_values(
        &self,
    ) -> Option<Box<dyn Iterator<Item = clap::builder::PossibleValue> + '_>> {
        Some(Box::new(
            E::value_variants()
                .iter()
                .filter_map(clap::ValueEnum::to_possible_value),
        ))
    }
}

/// The configuration as TOML, every field written.
pub fn write<T: Serialize>(value: &T) -> String {
    toml::to_string(value).expect("configurations are plain tables of numbers and strings")
}

/// An error for a field outside its range, naming where the value came from.
pub fn out_of_range(
    source: &str,
    field: &str,
    expected: &str,
    found: impl std::fmt::Display,
) -> anyhow::Error {
    anyhow::anyhow!(
        "{} must be {expected}, found {found}",
        where_set(source, field)
    )
}

/// How an error names a setting: its flag (`--eval-stages`) when it came from the command
/// line, else its file and field (`bad.toml: field `eval_stages``).
pub fn where_set(source: &str, field: &str) -> String {
    if source == COMMAND_LINE {
        format!("--{}", field.replace('_', "-"))
    } else {
        format!("{source}: field `{field}`")
    }
}

/// The source of settings that came from flags alone.
pub const COMMAND_LINE: &str = "the command line";

/// A configuration as a command resolved it from its flags.
pub struct Resolved<C> {
    pub config: C,
    /// Where the values came from, for errors (a file, or "the command line").
    pub source: String,
    pub out: PathBuf,
    /// Whether this goes on with an interrupted run in `out`.
    pub resume: bool,
    /// Whether a fresh run may replace what the lab wrote in `out` before.
    pub overwrite: bool,
}

/// The flags every experiment command has besides its settings.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct RunFlags {
    /// Read the settings from this TOML file (flags given as well override it).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Go on with an interrupted run in this folder, with the settings saved there.
    #[arg(long, conflicts_with_all = ["config", "out"])]
    pub resume: Option<PathBuf>,
    /// Output folder: report.html, results.csv, curves.png, policy-ALGO.json, config.toml.
    #[arg(long, required_unless_present = "resume")]
    pub out: Option<PathBuf>,
    /// Write into a folder that is not empty, removing what the lab wrote there before.
    #[arg(long, conflicts_with = "resume")]
    pub overwrite: bool,
}

impl RunFlags {
    /// The settings these flags ask for: `--resume DIR` takes DIR's saved configuration (and
    /// no other settings; with `read_saved` false the caller reads its own file there and
    /// gets the default); otherwise the defaults or `--config FILE`, with the flags given on
    /// top (`apply` copies them and says whether there were any; `more_given` says whether a
    /// sweep's own flags were given). A file, saved or given, must set every field of
    /// `required` ([`parse_requiring`]).
    pub fn resolve<C: Default + Serialize + DeserializeOwned>(
        &self,
        more_given: bool,
        read_saved: bool,
        required: &[Required],
        alternatives: &[OtherDefaults<C>],
        apply: impl Fn(&mut C) -> bool,
    ) -> Result<Resolved<C>> {
        if let Some(dir) = &self.resume {
            if more_given || apply(&mut C::default()) {
                anyhow::bail!(
                    "--resume takes every setting from {}; drop the other flags",
                    dir.display()
                );
            }
            if !read_saved {
                return Ok(Resolved {
                    config: C::default(),
                    source: String::new(),
                    out: dir.clone(),
                    resume: true,
                    overwrite: false,
                });
            }
            let (path, text) = crate::run_folder::saved_config(dir)?;
            let source = path.display().to_string();
            return Ok(Resolved {
                config: parse_requiring(&text, &source, required)?,
                source,
                out: dir.clone(),
                resume: true,
                overwrite: false,
            });
        }
        let (config, source) = chosen(self.config.as_deref(), required, alternatives, apply)?;
        let out = self
            .out
            .clone()
            .ok_or_else(|| anyhow::anyhow!("--out DIR is needed (or --resume DIR)"))?;
        Ok(Resolved {
            config,
            source,
            out,
            resume: false,
            overwrite: self.overwrite,
        })
    }
}

/// Defaults of their own for one value of one setting (the Rapier game's run is smaller than
/// the framework game's): a field that neither the file nor a flag sets takes `config`'s
/// value when the settings as chosen give `field` the value `config` gives it.
pub struct OtherDefaults<C> {
    /// The setting whose value has defaults of its own (`game`).
    pub field: &'static str,
    /// The defaults, `field` set to the value they go with.
    pub config: C,
}

impl<C: Serialize> OtherDefaults<C> {
    /// `field`'s value in `config`, as a file writes it.
    fn value_in(&self, config: &C) -> Option<toml::Value> {
        toml::Table::try_from(config).ok()?.remove(self.field)
    }

    /// Whether `config` gives `field` the value these defaults go with.
    pub fn applies(&self, config: &C) -> bool {
        self.value_in(config) == self.value_in(&self.config)
    }

    /// The choice as its flag is written (`--game rapier`).
    pub fn when(&self) -> String {
        let value = match self.value_in(&self.config) {
            Some(toml::Value::String(s)) => s,
            Some(other) => other.to_string(),
            None => String::new(),
        };
        format!("--{} {value}", self.field.replace('_', "-"))
    }
}

/// The settings of `file` (or none) and the flags `apply` copies on top, over the plain
/// defaults or, where the settings so chosen make one of `alternatives`' choices, over its
/// defaults; and where they came from, for errors.
pub fn chosen<C: Default + Serialize + DeserializeOwned>(
    file: Option<&Path>,
    required: &[Required],
    alternatives: &[OtherDefaults<C>],
    apply: impl Fn(&mut C) -> bool,
) -> Result<(C, String)> {
    let text = file.map(read_text).transpose()?;
    let source = file.map_or(COMMAND_LINE.to_string(), |p| p.display().to_string());
    let mut plain = match &text {
        Some(text) => parse_requiring::<C>(text, &source, required)?,
        None => C::default(),
    };
    apply(&mut plain);
    let Some(other) = alternatives.iter().find(|a| a.applies(&plain)) else {
        return Ok((plain, source));
    };
    // The file's fields (checked whole above) over the choice's defaults, then the flags.
    let mut table = toml::Table::try_from(&other.config).expect("configurations are plain tables");
    if let Some(text) = &text {
        let given: toml::Table =
            toml::from_str(text).map_err(|e| anyhow::anyhow!("{source}: {}", e.message()))?;
        table.extend(given);
    }
    let mut config: C = table
        .try_into()
        .map_err(|e: toml::de::Error| anyhow::anyhow!("{source}: {}", e.message()))?;
    apply(&mut config);
    Ok((config, source))
}

/// The settings (dotted names, `level_split.test`) whose values differ between two
/// configurations written by [`write()`]; a text that does not parse differs everywhere (`*`).
pub fn changed_fields(a: &str, b: &str) -> Vec<String> {
    fn walk(prefix: &str, a: &toml::Value, b: &toml::Value, out: &mut Vec<String>) {
        match (a, b) {
            (toml::Value::Table(a), toml::Value::Table(b)) => {
                let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
                for key in keys {
                    let name = if prefix.is_empty() {
                        key.clone()
                    } else {
                        format!("{prefix}.{key}")
                    };
                    match (a.get(key), b.get(key)) {
                        (Some(x), Some(y)) => walk(&name, x, y, out),
                        _ => out.push(name),
                    }
                }
            }
            _ if a != b => out.push(prefix.to_string()),
            _ => {}
        }
    }
    match (a.parse::<toml::Table>(), b.parse::<toml::Table>()) {
        (Ok(a), Ok(b)) => {
            let mut out = Vec::new();
            walk("", &toml::Value::Table(a), &toml::Value::Table(b), &mut out);
            out
        }
        _ => vec!["*".to_string()],
    }
}

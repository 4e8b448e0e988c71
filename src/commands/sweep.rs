//! `dagger-lab sweep mario|kart`: one experiment per stage difficulty (or track), each in its
//! own sub-folder, gathered into `results.csv` with the difficulty (or track) as an extra first
//! column and `final.png`, the last iteration's metric against difficulty. `--resume DIR` goes
//! on with an interrupted sweep: finished experiments are kept, the others resume.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::kart::{KartArgs, KartConfig};
use super::mario::{MarioArgs, MarioConfig};
use crate::config;
use crate::experiment::{expert_reference, run_settings, Settings};
use crate::plot::{learning_curves, XAxis};
use crate::results::{create_out_dir, print_table, ResultRow};

/// Test episodes the expert plays (at most) in each experiment of a sweep, for the reference
/// line.
const EXPERT_EPISODES: usize = 48;

/// The file in a sweep's folder that holds what it sweeps over and the base settings.
const SWEEP_FILE: &str = "sweep.toml";

#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub game: SweepGame,
}

#[derive(Subcommand, Debug)]
pub enum SweepGame {
    /// The Mario experiment at each difficulty (every `mario` flag applies to each).
    Mario(MarioSweepArgs),
    /// The kart experiment on each track (every `kart` flag applies to each).
    Kart(KartSweepArgs),
}

#[derive(Args, Debug)]
pub struct MarioSweepArgs {
    /// Difficulties: a list (0,5,10) or a range (0-10) [default: 0-10].
    #[arg(long, value_parser = super::parse_difficulties)]
    pub difficulties: Option<super::Difficulties>,
    #[command(flatten)]
    pub base: MarioArgs,
}

#[derive(Args, Debug)]
pub struct KartSweepArgs {
    /// Tracks, comma-separated: built-in names or files [default: oval,kidney,star].
    #[arg(long, value_delimiter = ',')]
    pub tracks: Option<Vec<String>>,
    #[command(flatten)]
    pub base: KartArgs,
}

/// What a sweep's folder records.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile<C> {
    /// The swept values, as given (difficulties or tracks).
    points: Vec<String>,
    base: C,
}

pub fn run(args: &SweepArgs) -> Result<()> {
    match &args.game {
        SweepGame::Mario(a) => {
            if a.base.difficulty.is_some() {
                bail!("sweep mario takes --difficulties, not --difficulty");
            }
            let resolved = a.base.resolve_for_sweep(a.difficulties.is_some())?;
            let points = a
                .difficulties
                .clone()
                .unwrap_or(super::Difficulties((0..=10).collect()))
                .0
                .iter()
                .map(u32::to_string)
                .collect();
            sweep(
                resolved,
                points,
                "difficulty",
                |base: &MarioConfig, point: &str| -> Result<MarioConfig> {
                    let mut c = base.clone();
                    c.difficulty = point.parse().context("a difficulty")?;
                    Ok(c)
                },
                "distance travelled",
            )
        }
        SweepGame::Kart(a) => {
            if a.base.track.is_some() {
                bail!("sweep kart takes --tracks, not --track");
            }
            let resolved = a.base.resolve_for_sweep(a.tracks.is_some())?;
            let points = a
                .tracks
                .clone()
                .unwrap_or_else(|| ["oval", "kidney", "star"].map(String::from).to_vec());
            sweep(
                resolved,
                points,
                "track",
                |base: &KartConfig, point: &str| -> Result<KartConfig> {
                    let mut c = base.clone();
                    c.track = point.to_string();
                    Ok(c)
                },
                "falls per lap",
            )
        }
    }
}

/// A sweep's folder name for one swept value.
fn sub_folder(out: &Path, column: &str, k: usize, point: &str) -> PathBuf {
    let safe: String = point
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect();
    out.join(format!("{column}-{:02}-{safe}", k))
}

fn sweep<C>(
    resolved: config::Resolved<C>,
    points: Vec<String>,
    column: &'static str,
    at: impl Fn(&C, &str) -> Result<C>,
    y_label: &'static str,
) -> Result<()>
where
    C: Settings + DeserializeOwned,
{
    let out = &resolved.out;
    create_out_dir(out)?;
    let sweep_path = out.join(SWEEP_FILE);
    let (points, base, source) = if resolved.resume {
        let source = sweep_path.display().to_string();
        let text = std::fs::read_to_string(&sweep_path)
            .with_context(|| format!("cannot resume: cannot read {source}"))?;
        let file: SweepFile<C> = config::parse(&text, &source)?;
        (file.points, file.base, source)
    } else {
        let file = SweepFile {
            points,
            base: resolved.config,
        };
        std::fs::write(&sweep_path, config::write(&file))
            .with_context(|| format!("cannot write {}", sweep_path.display()))?;
        (file.points, file.base, resolved.source)
    };
    if points.is_empty() {
        bail!("{source}: nothing to sweep over");
    }
    let mut finals: Vec<ResultRow> = Vec::new();
    let mut all: Vec<(String, ResultRow)> = Vec::new();
    for (k, point) in points.iter().enumerate() {
        let config = at(&base, point)?;
        let dir = sub_folder(out, column, k, point);
        let resume = resolved.resume && dir.join(crate::experiment::CONFIG_FILE).exists();
        eprintln!("{column} {point}: {}", dir.display());
        let expert_episodes = config.test_episodes().min(EXPERT_EPISODES);
        let finished = run_settings(&config, &source, &dir, resume, true, expert_episodes)?;
        // The plot's x rides in `iteration`: the difficulty, or the track's place (from 1).
        let x = point.parse().unwrap_or(k as u32 + 1);
        for f in &finished {
            all.extend(f.rows.iter().map(|r| (point.clone(), r.clone())));
            finals.push(ResultRow {
                iteration: x,
                ..f.returned().clone()
            });
        }
        if let Some(expert) = expert_reference(&dir)? {
            finals.push(ResultRow {
                iteration: x,
                ..expert
            });
        }
    }
    let path = out.join("results.csv");
    let cannot = || format!("cannot write {}", path.display());
    let mut writer = csv::WriterBuilder::new()
        .has_headers(false)
        .from_path(&path)
        .with_context(cannot)?;
    writer
        .write_record([
            column,
            "algo",
            "iteration",
            "data_points",
            "metric",
            "mean",
            "ci_low",
            "ci_high",
            "n",
        ])
        .with_context(cannot)?;
    for (point, r) in &all {
        writer
            // The swept value, then the row as in every results.csv.
            .serialize((point, r))
            .with_context(cannot)?;
    }
    writer.flush().with_context(cannot)?;
    let (axis, title) = if column == "track" {
        (
            XAxis::Other("track (1, 2, ...: the order given)"),
            format!("final {y_label} by track: {}", points.join(", ")),
        )
    } else {
        (
            XAxis::Other(column),
            format!("{y_label} of the returned policies by {column}"),
        )
    };
    // One series per algorithm, the expert's last.
    finals.sort_by_key(|r| r.algo == "expert");
    learning_curves(&out.join("final.png"), &finals, axis, &title, y_label)?;
    let table: Vec<Vec<String>> = finals
        .iter()
        .map(|r| {
            vec![
                r.iteration.to_string(),
                r.algo.clone(),
                format!("{:.2} [{:.2}, {:.2}]", r.mean, r.ci_low, r.ci_high),
            ]
        })
        .collect();
    print_table(&[column, "algo", "returned policy (95% CI)"], &table);
    println!("wrote {}", path.display());
    Ok(())
}

//! `dagger-lab theory`: the bounds of the paper seen on Kääriäinen's chain.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use imitation::theory::{self, TheoryConfig};
use imitation::Algorithm;
use serde::Serialize;

use crate::results::{print_table, write_csv};
use crate::run_folder::claim_out_dir;

#[derive(Args, Debug)]
pub struct TheoryArgs {
    /// Horizons T to measure, comma-separated, each 1 to 10000.
    #[arg(long, value_delimiter = ',', default_value = "10,20,40,80", value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub horizons: Vec<u32>,
    /// Probability that the hidden bit flips at a step (the supervised learner's error rate).
    #[arg(long, default_value_t = 0.002, value_parser = parse_epsilon)]
    pub epsilon: f64,
    /// Training iterations, 1 to 1000.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=1_000))]
    pub iterations: u32,
    /// Episodes of data per iteration, 1 to 1000000.
    #[arg(long, default_value_t = 2_000, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub episodes: u64,
    /// Test episodes for each returned policy, 2 to 10000000.
    #[arg(long, default_value_t = 40_000, value_parser = clap::value_parser!(u64).range(2..=10_000_000))]
    pub test_episodes: u64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder: writes theory.csv.
    #[arg(long)]
    pub out: PathBuf,
    /// Write into a folder that is not empty, replacing the files this command wrote there
    /// before (anything else is kept).
    #[arg(long)]
    pub overwrite: bool,
}

/// Parses a chain's flip probability for clap.
pub(crate) fn parse_epsilon(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(e) if e > 0.0 && e < 0.25 => Ok(e),
        _ => Err(format!("must be a number in (0, 0.25), got `{text}`")),
    }
}

#[derive(Serialize)]
struct TheoryRow {
    algo: String,
    horizon: u32,
    epsilon: f64,
    mistakes_mean: f64,
    ci_low: f64,
    ci_high: f64,
}

pub fn run(args: &TheoryArgs) -> Result<()> {
    claim_out_dir(
        &args.out,
        &["theory.csv", "*.partial"],
        args.overwrite,
        "choose another --out",
    )?;
    let config = TheoryConfig {
        epsilon: args.epsilon,
        iterations: args.iterations,
        episodes: args.episodes as usize,
        validation_episodes: (args.test_episodes as usize / 8).max(2),
        test_episodes: args.test_episodes as usize,
        seed: args.seed,
    };
    let algos = [
        Algorithm::Supervised,
        "dagger".parse().expect("a known name"),
    ];
    let mut rows = Vec::new();
    let mut table = Vec::new();
    for algo in &algos {
        for &horizon in &args.horizons {
            let s = theory::measure(algo, horizon, &config)?;
            let closed = match algo {
                Algorithm::Supervised => theory::copy_mistakes(horizon, args.epsilon),
                _ => theory::reading_mistakes(horizon, args.epsilon),
            };
            table.push(vec![
                algo.to_string(),
                horizon.to_string(),
                format!("{:.4}", s.mean),
                format!("[{:.4}, {:.4}]", s.ci_low, s.ci_high),
                format!("{closed:.4}"),
            ]);
            rows.push(TheoryRow {
                algo: algo.to_string(),
                horizon,
                epsilon: args.epsilon,
                mistakes_mean: s.mean,
                ci_low: s.ci_low,
                ci_high: s.ci_high,
            });
        }
    }
    let path = write_csv(&args.out.join("theory.csv"), &rows)?;
    println!(
        "Kääriäinen's chain, epsilon = {}: mistakes per episode of the returned policy",
        args.epsilon
    );
    print_table(&["algo", "T", "mistakes", "95% CI", "closed form"], &table);
    if args.horizons.len() >= 2 {
        let xs: Vec<f64> = args.horizons.iter().map(|&t| f64::from(t)).collect();
        for algo in &algos {
            let ys: Vec<f64> = rows
                .iter()
                .filter(|r| r.algo == algo.to_string())
                .map(|r| r.mistakes_mean)
                .collect();
            println!(
                "log-log slope of mistakes against T, {algo}: {:.2}",
                theory::log_log_slope(&xs, &ys)
            );
        }
    }
    println!("wrote {}", path.display());
    Ok(())
}

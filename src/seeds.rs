//! `mario --seeds N`, `kart --seeds N`: N independent training runs of one configuration, with
//! training seeds S, S+1, ..., S+N-1 (S: the configuration's `seed`) and everything else
//! shared, the validation and test episodes included (they all derive from S: `eval_seed`), so
//! that the runs' policies can be compared episode by episode. Into `DIR`:
//!
//! - `DIR/config.toml`: the shared configuration; `DIR/seeds.toml`: how many seeds;
//! - `DIR/seed-K/`: training seed K's run, a whole run folder of its own (resumable as any);
//! - `DIR/results.csv`: every seed's rows (`seed` = K) and, per algorithm and iteration, the
//!   across-seed mean with its 95% t interval over the seeds (`seed` = `mean`, `n` = seeds);
//!   `returned` marks each seed's returned iteration (and, on the mean rows, every seed's
//!   returned policy averaged, at iteration 0);
//! - `DIR/curves.png`: the across-seed mean curves with their intervals as bands;
//! - `DIR/paired.csv`: each algorithm against supervised learning on the shared test
//!   episodes, per seed, pooled over seeds, and across seeds (see [`crate::experiment::PairedRow`]).
//!
//! Each seed's run is deterministic whatever the thread count, and so is what is pooled from
//! them; a resumed run keeps the seeds that finished and resumes the one that did not.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};

use crate::config::Resolved;
use crate::experiment::{
    expert_line, paired_differences, paired_row, paired_rows, run_plan, PairedRow, RunOptions,
};
use crate::plot::{run_curves, Marks, BY_ITERATION_FILE};
use crate::results::{print_table, write_csv, Finished, ResultRow};
use crate::run_folder::{claim_out_dir, create_out_dir, CONFIG_FILE, PAIRED_FILE};
use crate::tasks::{Plan, Task};

/// The file that makes a folder a run over seeds, and says how many.
pub const SEEDS_FILE: &str = "seeds.toml";

/// Most training seeds one command runs.
pub const MAX_SEEDS: u32 = 100;

/// What a run over seeds writes in its folder, for `--overwrite`.
const SEEDS_RUN_FILES: [&str; 7] = [
    CONFIG_FILE,
    SEEDS_FILE,
    "seed-*",
    "results.csv",
    "curves.png",
    BY_ITERATION_FILE,
    PAIRED_FILE,
];

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SeedsFile {
    seeds: u32,
}

/// One row of a run over seeds' `results.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
struct SeedRow {
    /// The training seed, or `mean`.
    seed: String,
    algo: String,
    iteration: u32,
    data_points: usize,
    expert_labels: usize,
    metric: String,
    mean: f64,
    ci_low: f64,
    ci_high: f64,
    n: usize,
    /// Whether this is the seed's returned iteration (on `mean` rows at iteration 0: the
    /// returned policies' mean).
    returned: bool,
}

impl SeedRow {
    fn of(seed: &str, row: &ResultRow, returned: bool) -> SeedRow {
        SeedRow {
            seed: seed.to_string(),
            algo: row.algo.clone(),
            iteration: row.iteration,
            data_points: row.data_points,
            expert_labels: row.expert_labels,
            metric: row.metric.clone(),
            mean: row.mean,
            ci_low: row.ci_low,
            ci_high: row.ci_high,
            n: row.n,
            returned,
        }
    }
}

/// Refuses `seeds` training seeds from `first` when the last would pass the largest seed (they
/// would wrap round to 0, 1, ...), naming the flags and the largest `--seed` that fits.
pub fn check_seed_range(first: u64, seeds: u32) -> Result<()> {
    check_seeds_counted(first, u64::from(seeds), "--seeds")
}

/// Checks that `count` seeds from `first` (`--seed` and the flag `count_flag`, as
/// `--stages` is for `expert mario`) stay within the largest seed: they would wrap to 0.
pub fn check_seeds_counted(first: u64, count: u64, count_flag: &str) -> Result<()> {
    let more = count.max(1) - 1;
    anyhow::ensure!(
        first.checked_add(more).is_some(),
        "--seed {first} with {count_flag} {count}: the seeds {first} to {first} + {more} pass \
         the largest seed, {}; give a --seed of at most {}",
        u64::MAX,
        u64::MAX - more
    );
    Ok(())
}

/// How many seeds the run in `dir` has, if it is a run over seeds.
pub fn seeds_of(dir: &Path) -> Result<Option<u32>> {
    let path = dir.join(SEEDS_FILE);
    if !path.exists() {
        return Ok(None);
    }
    let file: SeedsFile = crate::config::read(&path)?;
    if !(1..=MAX_SEEDS).contains(&file.seeds) {
        bail!(
            "{}: field `seeds` must be 1 to {MAX_SEEDS}, found {}",
            path.display(),
            file.seeds
        );
    }
    Ok(Some(file.seeds))
}

/// Runs `seeds` training runs of the resolved configuration into its folder (see the module's
/// documentation), then pools them and prints the tables.
pub fn run_seeds<T: Task>(resolved: Resolved<T::Config>, seeds: u32, verbose: bool) -> Result<()> {
    let Resolved {
        config,
        source,
        out,
        resume,
        overwrite,
    } = resolved;
    let base = Plan::<T>::for_run(config, &source, resume)?;
    let first_seed = T::protocol(base.config()).seed;
    check_seed_range(first_seed, seeds)?;
    let eval_seed = T::protocol(base.config()).eval_seed.unwrap_or(first_seed);
    let config_toml = crate::config::write(base.config());
    let seeds_toml = crate::config::write(&SeedsFile { seeds });
    if resume {
        let saved = std::fs::read_to_string(out.join(SEEDS_FILE))
            .with_context(|| format!("cannot read {}", out.join(SEEDS_FILE).display()))?;
        if saved != seeds_toml {
            bail!(
                "{}: another number of seeds",
                out.join(SEEDS_FILE).display()
            );
        }
    } else {
        let again = format!(
            "give --resume {} to go on with the run there",
            out.display()
        );
        claim_out_dir(&out, &SEEDS_RUN_FILES, overwrite, &again)?;
        create_out_dir(&out)?;
        for (file, text) in [(CONFIG_FILE, &config_toml), (SEEDS_FILE, &seeds_toml)] {
            let path = out.join(file);
            imitation::files::write_atomically(&path, text.as_bytes())
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
    }
    let expert_episodes =
        (T::protocol(base.config()).test.value as usize).min(crate::experiment::REFERENCE_EPISODES);
    let mut runs: Vec<(u64, Vec<Finished>)> = Vec::new();
    for k in 0..u64::from(seeds) {
        let seed = first_seed.wrapping_add(k);
        let mut config = base.config().clone();
        T::set_seeds(&mut config, seed, Some(eval_seed));
        let dir = seed_folder(&out, seed);
        let resume_seed = resume && dir.join(CONFIG_FILE).exists();
        // A seed's folder is the lab's own: one that never got its configuration is started
        // afresh.
        let plan = Plan::<T>::new(config, &source)?;
        eprintln!(
            "training seed {seed} ({} of {seeds}) into {}",
            k + 1,
            dir.display()
        );
        let options = RunOptions {
            resume: resume_seed,
            overwrite: !resume_seed,
            progress: true,
            expert_episodes,
            person: None,
        };
        let finished = run_plan(&plan, &dir, options)
            .with_context(|| format!("training seed {seed}"))?
            .finished;
        if verbose {
            println!("seed {seed}:");
            crate::experiment::print_algorithm_times(&finished);
        }
        runs.push((seed, finished));
    }
    let title = format!(
        "{}: mean of {seeds} training seeds, 95% CI over seeds",
        T::title(base.config())
    );
    let mean_rows = write_pooled(&out, &runs, &title, T::Y_LABEL)?;
    let paired = pooled_paired(&runs);
    write_csv(&out.join(PAIRED_FILE), &paired)?;
    println!("{}", base.headline());
    println!("returned policies, {seeds} training seeds (95% CI over seeds):");
    print_table(
        &[
            "algo",
            "per seed",
            "mean (95% CI)",
            "expert labels, returned",
            "expert labels, all",
        ],
        &returned_table(&runs, &mean_rows),
    );
    if !paired.is_empty() {
        println!(
            "paired differences with {} on the same test episodes:",
            crate::experiment::BASELINE
        );
        print_table(
            &["algo", "seed", "mean difference (95% CI)", "n"],
            &paired
                .iter()
                .map(|p| {
                    vec![
                        p.algo.clone(),
                        p.seed.clone(),
                        format!(
                            "{:.2} [{:.2}, {:.2}]",
                            p.mean_difference, p.ci_low, p.ci_high
                        ),
                        p.n.to_string(),
                    ]
                })
                .collect::<Vec<_>>(),
        );
    }
    println!("wrote {}", out.join("results.csv").display());
    Ok(())
}

fn seed_folder(out: &Path, seed: u64) -> PathBuf {
    out.join(format!("seed-{seed}"))
}

/// Writes `results.csv` and `curves.png` of the pooled runs; returns the mean rows (iteration
/// 0: the returned policies).
fn write_pooled(
    out: &Path,
    runs: &[(u64, Vec<Finished>)],
    title: &str,
    y_label: &str,
) -> Result<Vec<ResultRow>> {
    let mut rows: Vec<SeedRow> = Vec::new();
    for (seed, finished) in runs {
        for f in finished {
            for r in &f.rows {
                rows.push(SeedRow::of(
                    &seed.to_string(),
                    r,
                    r.iteration == f.selected_iteration,
                ));
            }
        }
    }
    let (_, first) = &runs[0];
    let mut means: Vec<ResultRow> = Vec::new();
    let mut returned_means: Vec<ResultRow> = Vec::new();
    for algo in first.iter().map(|f| f.algo.as_str()) {
        let of_algo: Vec<&Finished> = runs
            .iter()
            .filter_map(|(_, fs)| fs.iter().find(|f| f.algo == algo))
            .collect();
        let iterations = of_algo.iter().map(|f| f.rows.len()).min().unwrap_or(0);
        for i in 0..iterations {
            let at: Vec<&ResultRow> = of_algo.iter().map(|f| &f.rows[i]).collect();
            means.push(mean_row(algo, at[0].iteration, &at));
        }
        let returned: Vec<&ResultRow> = of_algo.iter().map(|f| f.returned()).collect();
        returned_means.push(mean_row(algo, 0, &returned));
    }
    for m in &means {
        rows.push(SeedRow::of("mean", m, false));
    }
    for m in &returned_means {
        rows.push(SeedRow::of("mean", m, true));
    }
    write_csv(&out.join("results.csv"), &rows)?;
    let expert = expert_line(&seed_folder(out, runs[0].0))?;
    run_curves(
        out,
        &means,
        title,
        y_label,
        &Marks {
            returned: &[],
            reference: expert.as_ref().map(|(label, mean)| (label.as_str(), *mean)),
        },
    )?;
    Ok(returned_means)
}

/// The mean over seeds of one iteration's rows, its interval a t interval over the seeds.
fn mean_row(algo: &str, iteration: u32, rows: &[&ResultRow]) -> ResultRow {
    let means: Vec<f64> = rows.iter().map(|r| r.mean).collect();
    let mean_of = |count: fn(&ResultRow) -> usize| {
        (rows.iter().map(|r| count(r) as f64).sum::<f64>() / rows.len() as f64).round() as usize
    };
    ResultRow::new(
        algo,
        iteration,
        (mean_of(|r| r.data_points), mean_of(|r| r.expert_labels)),
        &rows[0].metric,
        &imitation::Summary::of(&means),
    )
}

/// Every seed's paired rows, then per algorithm the pooled and across-seed rows.
fn pooled_paired(runs: &[(u64, Vec<Finished>)]) -> Vec<PairedRow> {
    let mut rows: Vec<PairedRow> = Vec::new();
    for (seed, finished) in runs {
        rows.extend(paired_rows(finished, &seed.to_string()));
    }
    let algos: Vec<String> = runs[0]
        .1
        .iter()
        .map(|f| f.algo.clone())
        .filter(|a| a != crate::experiment::BASELINE)
        .collect();
    for algo in algos {
        let mut pooled = Vec::new();
        let mut per_seed = Vec::new();
        for (_, finished) in runs {
            let find = |name: &str| finished.iter().find(|f| f.algo == name);
            let (Some(ours), Some(baseline)) = (find(&algo), find(crate::experiment::BASELINE))
            else {
                continue;
            };
            if let Some(d) = paired_differences(&ours.test_values, &baseline.test_values) {
                per_seed.push(d.iter().sum::<f64>() / d.len() as f64);
                pooled.extend(d);
            }
        }
        if per_seed.len() == runs.len() {
            rows.push(paired_row(&algo, "pooled", &pooled));
            rows.push(paired_row(&algo, "across seeds", &per_seed));
        }
    }
    rows
}

fn returned_table(runs: &[(u64, Vec<Finished>)], means: &[ResultRow]) -> Vec<Vec<String>> {
    means
        .iter()
        .map(|m| {
            let of_algo: Vec<&Finished> = runs
                .iter()
                .filter_map(|(_, fs)| fs.iter().find(|f| f.algo == m.algo))
                .collect();
            let per_seed: Vec<String> = of_algo
                .iter()
                .map(|f| format!("{:.2}", f.returned().mean))
                .collect();
            let all_labels = of_algo
                .iter()
                .filter_map(|f| f.rows.last())
                .map(|r| r.expert_labels as f64)
                .sum::<f64>()
                / of_algo.len().max(1) as f64;
            vec![
                m.algo.clone(),
                per_seed.join(" "),
                format!("{:.2} [{:.2}, {:.2}]", m.mean, m.ci_low, m.ci_high),
                m.expert_labels.to_string(),
                format!("{all_labels:.0}"),
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run_folder::RUN_FILES;

    #[test]
    fn a_folder_of_seeds_and_a_single_run_share_only_the_files_both_write() {
        for name in ["seed-*", SEEDS_FILE] {
            assert!(!RUN_FILES.contains(&name), "{name}");
        }
    }
}
